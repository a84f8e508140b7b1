"""The fill's base and registry: `Fill` (the X of final = X + (1 - alpha) (P - X)), `FILLS` and
`register_fill`, and `Extrapolation`, the spec `Settings` carries that names a registered fill.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import ClassVar, Literal

import numpy as np

from ..errors import UsageError
from ..filtering import FilterResult
from ..filtering.kernels import blend
from ._lobes import _output_valid
from .options import FillOption, FillOptions, read_options
from .seen import Seen, SeenGeometry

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
    leaves alpha above 0. Its parameters are its own: it declares them in `options` (each a
    keyword of its constructor, with its default and check), and `from_options` builds it
    from an `Extrapolation`'s. A fill bound to one camera refuses others in
    :meth:`check_camera`, which the pipeline calls. It never blends: the pipeline does, once.
    Register a new one with :func:`register_fill`.
    """

    name: ClassVar[str] = ""
    prefill: ClassVar[bool] = False
    #: what follows ``name:`` in a mode's text (``constant:R,G,B``), or None for a fill that
    #: takes nothing: the command line's help and serve's /capabilities show it
    parameter: ClassVar[str | None] = None
    #: the options this fill takes (`FillOption`: name, default, check), each a keyword of
    #: its constructor: an `Extrapolation` naming the fill carries them, and only the fill
    #: reads them
    options: ClassVar[tuple[FillOption, ...]] = ()

    @classmethod
    def read_options(cls, given: Mapping[str, object] | None = None) -> FillOptions:
        """This fill's options from those given: each one it declares checked, the others
        their defaults.

        Parameters
        ----------
        given : option names to values (None: all defaults).

        Returns
        -------
        FillOptions : every option of `options`, checked.

        Raises
        ------
        UsageError
            If an option is not one this fill takes, or its check refuses the value.
        """
        return read_options(cls.name, cls.options, given)

    @classmethod
    def from_options(cls, options: Mapping[str, object] | None = None) -> "Fill":
        """The fill these options make (an `Extrapolation`'s, or given here).

        Parameters
        ----------
        options : option names to values, checked by `read_options` (None: the defaults).

        Returns
        -------
        Fill : ``cls(**options)``, a new fill of this class.

        Raises
        ------
        UsageError
            As `read_options`.
        """
        return cls(**cls.read_options(options))

    @classmethod
    def parse_parameter(cls, text: str) -> dict:
        """The options that a mode's text gives after ``name:`` (``constant:0.5``), for a fill
        whose `parameter` is not None; the base reads none.

        Parameters
        ----------
        text : what follows ``name:``, not empty.

        Returns
        -------
        dict : option names to values (checked later, by `read_options`).

        Raises
        ------
        UsageError
            From this base: the fill takes no value.
        """
        raise UsageError(f"extrapolation {cls.name!r} takes no value, got "
                         f"{cls.name + ':' + text!r}")

    @classmethod
    def format_parameter(cls, options: Mapping[str, object]) -> str | None:
        """What follows ``name:`` in the text of a spec with these options, the inverse of
        `parse_parameter`; None (the base): the text is the name alone.

        Parameters
        ----------
        options : the fill's checked options.

        Returns
        -------
        str or None
        """
        return None

    def check_camera(self, camera) -> None:
        """Refuse a camera this fill cannot serve; the pipeline asks every fill it is given or
        builds, before any frame (the base serves every camera).

        Parameters
        ----------
        camera : the pipeline's camera (`camlight.Camera`).

        Raises
        ------
        InputError
            From a fill bound to one camera (the room's: the camera the room was captured
            with); never from this base.
        """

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
    """An extrapolation mode by name (default ``prior``; any of FILLS) and that fill's own
    options: the spec Settings carries; :meth:`fill` makes the Fill.

    The spec reads none of the options: the fill `mode` names declares them (`Fill.options`),
    checks them (`Fill.read_options`) and builds itself from them (`Fill.from_options`).

    Attributes
    ----------
    mode : the fill's name in `FILLS` (``average``, ``constant``, ``border``, ``elevation``,
        ``prior`` and any registered since).
    options : the fill's options by name (a mapping; kept as checked `FillOptions`, every
        option the fill declares, defaults filled in): ``constant`` takes ``rgb`` (a linear
        RGB colour, each in [0, MAX_RADIANCE]), ``prior`` takes ``prior`` (the learned
        `LightingPrior`; None loads the shipped one; kept out of equality and repr), ``room``
        (registered by `camlight.room`) takes ``room`` (the captured `camlight.room.RoomMap`,
        the one way to choose a room; kept out of equality and repr).
    glossy_exponent : the Phong exponent of the glossy map for `apply` (the pipeline uses its
        Settings').

    Raises
    ------
    UsageError
        If the mode is not registered, or the options are not ones its fill takes (the
        constant colour not three finite values in range, say).

    Examples
    --------
    >>> from camlight.extrapolation import parse_extrapolation
    >>> ext = parse_extrapolation("constant:0.5")
    >>> ext.mode, ext.options["rgb"], str(ext)
    ('constant', (0.5, 0.5, 0.5), 'constant:0.5,0.5,0.5')
    >>> ext == Extrapolation("constant", {"rgb": (0.5, 0.5, 0.5)})
    True
    >>> type(ext.fill()).__name__, ext.prefill, parse_extrapolation("border").prefill
    ('ConstantFill', False, True)
    >>> Extrapolation("average", {"rgb": (1, 1, 1)})
    Traceback (most recent call last):
    ...
    camlight.errors.UsageError: fill 'average' takes no option 'rgb'; it takes none
    """

    mode: ExtrapolationName = "prior"
    #: the fill's options (checked by it, as FillOptions); only the fill reads them
    options: Mapping[str, object] = field(default_factory=FillOptions)
    #: the Phong exponent of the glossy map for `apply` (the pipeline uses its Settings')
    glossy_exponent: float = 32.0

    def __post_init__(self) -> None:
        if self.mode not in FILLS:
            raise UsageError(f"unknown extrapolation {self.mode!r}; expected one of: "
                             f"{', '.join(FILLS)}, constant:R,G,B")
        object.__setattr__(self, "options", FILLS[self.mode].read_options(self.options))

    @property
    def prefill(self) -> bool:
        """Whether the mode completes the frame before filtering (``border``)."""
        return FILLS[self.mode].prefill

    def __str__(self) -> str:
        parameter = FILLS[self.mode].format_parameter(self.options)
        return self.mode if parameter is None else f"{self.mode}:{parameter}"

    def with_options(self, **changes: object) -> "Extrapolation":
        """This spec with some of its fill's options changed (e.g. ``prior=model``).

        Parameters
        ----------
        **changes : option names to new values, checked by the fill.

        Returns
        -------
        Extrapolation : a new spec; this one is unchanged.
        """
        return replace(self, options={**self.options, **changes})

    def fill(self) -> Fill:
        """The registered Fill this spec names.

        Returns
        -------
        Fill : a new fill of the mode's class, made from this spec's options.
        """
        return FILLS[self.mode].from_options(self.options)

    def apply(self, result: FilterResult, angular_rgb: np.ndarray, known: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
        """Final (diffuse, glossy) maps of a filtered angular map (M, M, 3) with the mask the
        filter saw: X + (1 - alpha) (P - X), invalid pixels 0. For a prefill mode `known` is
        every valid direction, and the fill reads the map as the filter did.

        The pipeline's fill-and-blend step (`Pipeline.estimate`) on an angular map, for a
        reference made without a pipeline (``camlight bench``'s): the fill gives X, and the
        blend is this spec's, `camlight.filtering.kernels.blend`, as it is the pipeline's (a
        fill never blends).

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
