"""The modes camlight ships, by name: `EXTRAPOLATIONS` (the built-in fills in their order,
registered first by importing their modules), `fill_capabilities` and `parse_extrapolation`.
"""

from __future__ import annotations

from ..errors import UsageError
from . import paper, elevation, prior_fill  # noqa: F401  (registered, in this order, first)
from .base import Extrapolation, FILLS

__all__ = [
    "EXTRAPOLATIONS",
    "fill_capabilities",
    "parse_extrapolation",
]

#: the modes camlight ships, in the order `camlight live` cycles them: the fills the modules
#: imported above register, in their order (FILLS may hold more: the room's, a user's)
EXTRAPOLATIONS: tuple[str, ...] = tuple(FILLS)


def fill_capabilities() -> list[dict]:
    """The modes camlight ships as JSON (serve's ``/capabilities``; the studio builds its
    extrapolation menu from it).

    Returns
    -------
    list of dict : {"name", "parameter" (what follows ``name:``, or None), "prefill"} per mode
        of `EXTRAPOLATIONS`, in its order.
    """
    return [{"name": name, "parameter": FILLS[name].parameter, "prefill": FILLS[name].prefill}
            for name in EXTRAPOLATIONS]


def parse_extrapolation(text: str) -> Extrapolation:
    """The Extrapolation that a mode's text names, as ``--extrapolation`` takes it.

    Parameters
    ----------
    text : 'average' | 'border' | 'elevation' | 'prior' (or any registered fill) | 'constant'
        | 'constant:V' (grey) | 'constant:R,G,B' (linear RGB): a fill's name, and after
        ``name:`` the value of a fill that takes one (its `Fill.parameter`), which the fill
        reads (`Fill.parse_parameter`).

    Returns
    -------
    Extrapolation

    Raises
    ------
    UsageError
        If the mode is unknown, a mode that takes no value (all but ``constant``) is given
        one, or the fill refuses it (the colour not 1 or 3 numbers in range).
    """
    name, _, arg = text.partition(":")
    cls = FILLS.get(name)
    if not arg:
        return Extrapolation(name)  # type: ignore[arg-type]
    if cls is None or cls.parameter is None:
        raise UsageError(f"extrapolation {name!r} takes no value, got {text!r}")
    return Extrapolation(name, cls.parse_parameter(arg))  # type: ignore[arg-type]
