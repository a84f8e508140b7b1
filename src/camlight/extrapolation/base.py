"""The fill's base and registry: `Fill` (the X of final = X + (1 - alpha) (P - X)), `FILLS` and
`register_fill`, and `Extrapolation`, the spec `Settings` carries that names a registered fill.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np

from .._checks import MAX_RADIANCE
from ..errors import UsageError
from ..filtering import FilterResult
from ..filtering.kernels import blend
from ._lobes import _output_valid
from .seen import Seen, SeenGeometry

if TYPE_CHECKING:
    from .prior import LightingPrior

__all__ = [
    "FILLS",
    "Extrapolation",
    "ExtrapolationName",
    "Fill",
    "register_fill",
]

#: the names of the fills camlight ships (a Literal cannot be derived from FILLS:
#: tests/test_extrapolation_modes.py holds it equal to EXTRAPOLATIONS)
ExtrapolationName = Literal["average", "constant", "border", "elevation", "prior"]


# ----------------------------------------------------------------------------------------------
# fills: the X of final = X + (1 - alpha) (P - X), one small registered object a mode


class Fill:
    """The radiance X given to the unseen part of every lobe (a mode of paper section 5).

    A fill's :meth:`values` returns (X of the diffuse lobes, X of the glossy lobes), each
    either one linear RGB colour (3,) or one per output direction, an (N, N, 3) angular map;
    the pipeline blends them with the filter's P and alpha (`camlight.filtering.kernels.blend`).
    A fill with ``prefill = True`` instead completes the frame before filtering (the projection
    gives every direction a value; nothing is unknown), and its X only serves where rounding
    leaves alpha above 0. Register a new one with :func:`register_fill`.
    """

    name: ClassVar[str] = ""
    prefill: ClassVar[bool] = False
    #: what follows ``name:`` in a mode's text (``constant:R,G,B``), or None for a fill that
    #: takes nothing: the command line's help and serve's /capabilities show it
    parameter: ClassVar[str | None] = None

    @classmethod
    def from_extrapolation(cls, ext: "Extrapolation") -> "Fill":
        """The fill an Extrapolation (the Settings' spec) names.

        Parameters
        ----------
        ext : the spec; a fill reads what it needs of it (``constant`` its colour, ``prior``
            its model).

        Returns
        -------
        Fill : a new fill of this class (the base reads nothing of `ext`).
        """
        return cls()

    def values(self, seen: Seen, filtered: FilterResult) -> tuple[np.ndarray, np.ndarray]:
        """The fill X of the diffuse and of the glossy lobes.

        Parameters
        ----------
        seen : the frame's seen samples.
        filtered : the filter's P and alpha (``centre_p`` and ``centre_alpha`` give L_avg).

        Returns
        -------
        x_diffuse, x_glossy : each (3,) or (N, N, 3) float32, linear RGB.
        """
        raise NotImplementedError

    def radiance(self, seen: Seen, filtered: FilterResult, dirs: np.ndarray
                 ) -> np.ndarray | None:
        """F, the radiance this fill gives the unseen directions of this frame, at `dirs`: the
        same F whose lobe integrals make `values`' X (the filled radiance map of every
        estimate, `camlight.radiance.radiance_map`, reads it).

        Parameters
        ----------
        seen : the frame's seen samples.
        filtered : the filter's P and alpha.
        dirs : (K, 3) world unit directions.

        Returns
        -------
        (K, 3) float32 linear RGB, or None for a ``prefill`` fill, whose F is the frame's own
        border (the radiance map reads the frame there).

        Raises
        ------
        UsageError
            From this base: the fill states no radiance.
        """
        stated = [name for name, cls in FILLS.items() if cls.radiance is not Fill.radiance]
        raise UsageError(f"fill {self.name!r} states no radiance (a radiance(seen, filtered, "
                         f"dirs) method); fills with one: {', '.join(stated)}")


#: fills by mode name (see Fill); camlight's are below
FILLS: dict[str, type[Fill]] = {}


def register_fill(cls: type[Fill]) -> type[Fill]:
    """Class decorator: register a Fill subclass under its ``name``.

    The class (its one argument) must have a non-empty ``name``; it replaces any fill
    registered under that name.

    Returns
    -------
    type : `cls` itself.

    Raises
    ------
    ValueError
        If `cls` has no name.
    """
    if not cls.name:
        raise ValueError(f"{cls.__name__} has no name")
    FILLS[cls.name] = cls
    return cls


@dataclass(frozen=True)
class Extrapolation:
    """An extrapolation mode by name (default ``prior``; any of FILLS) and, for ``constant``,
    its linear RGB colour: the spec Settings carries; :meth:`fill` makes the Fill.

    Attributes
    ----------
    mode : the fill's name in `FILLS` (``average``, ``constant``, ``border``, ``elevation``,
        ``prior`` and any registered since).
    rgb : for ``constant``: the linear RGB colour, each in [0, MAX_RADIANCE].
    prior : for ``prior``: the learned model (`LightingPrior`); None loads the shipped one.
    glossy_exponent : the Phong exponent of the glossy map for `apply` (the pipeline uses its
        Settings').

    Raises
    ------
    UsageError
        If the mode is not registered, or the colour is not three finite values in range.

    Examples
    --------
    >>> from camlight.extrapolation import parse_extrapolation
    >>> ext = parse_extrapolation("constant:0.5")
    >>> ext.mode, ext.rgb, str(ext)
    ('constant', (0.5, 0.5, 0.5), 'constant:0.5,0.5,0.5')
    >>> type(ext.fill()).__name__, ext.prefill, parse_extrapolation("border").prefill
    ('ConstantFill', False, True)
    """

    mode: ExtrapolationName = "prior"
    rgb: tuple[float, float, float] = (0.18, 0.18, 0.18)
    #: for ``prior``: the learned model; None loads the shipped one
    prior: "LightingPrior | None" = field(default=None, compare=False, repr=False)
    #: the Phong exponent of the glossy map for `apply` (the pipeline uses its Settings')
    glossy_exponent: float = 32.0

    def __post_init__(self) -> None:
        if self.mode not in FILLS:
            raise UsageError(f"unknown extrapolation {self.mode!r}; expected one of: "
                             f"{', '.join(FILLS)}, constant:R,G,B")
        if len(self.rgb) != 3 or not all(math.isfinite(c) and 0 <= c <= MAX_RADIANCE
                                         for c in self.rgb):
            raise UsageError(f"constant colour must be three values from 0 to {MAX_RADIANCE:g}, "
                             f"got {tuple(self.rgb)}")

    @property
    def prefill(self) -> bool:
        """Whether the mode completes the frame before filtering (``border``)."""
        return FILLS[self.mode].prefill

    def __str__(self) -> str:
        return f"constant:{','.join(f'{c:g}' for c in self.rgb)}" if self.mode == "constant" \
            else self.mode

    def fill(self) -> Fill:
        """The registered Fill this spec names.

        Returns
        -------
        Fill : a new fill of the mode's class, made from this spec.
        """
        return FILLS[self.mode].from_extrapolation(self)

    def apply(self, result: FilterResult, angular_rgb: np.ndarray, known: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
        """Final (diffuse, glossy) maps of a filtered angular map (M, M, 3) with the mask the
        filter saw: X + (1 - alpha) (P - X), invalid pixels 0. For a prefill mode `known` is
        every valid direction, and the fill reads the map as the filter did.

        Parameters
        ----------
        result : the filter's P and alpha of the map (N x N).
        angular_rgb : (M, M, 3) linear RGB angular map the filter read.
        known : (M, M) bool, the mask the filter saw.

        Returns
        -------
        diffuse, glossy : (N, N, 3) float32 linear RGB angular maps, 0 outside the disk.
        """
        n = result.p_diffuse.shape[0]
        geometry = SeenGeometry(known, n, self.glossy_exponent)
        x_d, x_g = self.fill().values(Seen.from_map(geometry, angular_rgb, known), result)
        valid = _output_valid(n)
        return (blend(result.p_diffuse, result.alpha_diffuse, x_d, valid),
                blend(result.p_glossy, result.alpha_glossy, x_g, valid))
