"""Extrapolation of the directions the camera never sees (paper section 5).

Every mode gives the final filtered maps as final(d) = (1 - alpha(d)) P(d) + alpha(d) X(d),
computed as X + (1 - alpha) (P - X) so that P = X gives X exactly (white furnace); the blend
is the pipeline's (`camlight.filtering.kernels.blend`). Each mode is a small registered `Fill`
(`FILLS`, `register_fill`) that gives X from the frame's seen samples (`Seen`: the radiance
the filter read at the seen directions, with their `SeenGeometry`), so that the fast filter's
sample points serve the fills as they are and no angular map is built. `Extrapolation`
is the spec `Settings` carries; `Extrapolation.fill()` makes its Fill. Modes:

- ``average`` (the paper's choice): X = L_avg, the P of the diffuse lobe about +z (the centre of
  the virtual mirror ball). If the camera saw nothing of that lobe, the mean of the known
  directions' radiance.
- ``constant`` (paper figure 3b): X = a user-given colour, ``constant:R,G,B``.
- ``border`` (paper figure 3a, "no extrapolation"): before filtering, every unknown direction
  takes the frame's border pixel nearest in image space (radial clamp from the image centre);
  the filled map is then filtered with nothing unknown (alpha = 0).

camlight's own modes give X a value per output direction, X(d), the lobe integral of a fill
radiance F(w) over the whole sphere, so that final(d) = X(d) + (1 - alpha(d)) (P(d) - X(d)).
(Exactly, the unknown part of the lobe integrates F over the unknown directions only; using the
whole lobe's mean of F is exact where alpha is 0 or 1 and F is smooth, and keeps X(d) a
per-direction post-filter that needs no pass over the angular map.)

- ``elevation``: F depends on elevation only. The seen directions are binned by elevation
  (5 degree bins, solid-angle weighted mean RGB); bins above and below the frame repeat the
  highest and lowest seen bin. Real rooms and skies are bright above and dark below, and look
  alike in every azimuth far more than they look like the frame's edge stretched behind.
- ``prior``: F is an order-2 spherical harmonic expansion of luminance, predicted from the frame
  by a linear model learned from real panoramas (camlight/data/lighting_prior.npz; how it was
  made: docs/evaluation.md), coloured by the frame's mean chromaticity:
  F(w) = mu c_rgb sum_j t_j Y_j(w), t = W f, with mu the seen directions' mean luminance and f
  nine resolution-, scale- and aperture-independent features of how the seen luminance is spread over
  the frame (:func:`frame_features`). Its lobe integrals are analytic: band l is scaled by
  1, 2/3, 1/4 for the diffuse lobe and 1, (s+1)/(s+2), s/(s+3) for the Phong lobe.

``prior`` is camlight's default: on real panoramas through a simulated webcam it has the lowest
diffuse error of all modes, scored leave-one-out (docs/evaluation.md). ``average`` remains the
paper's reference mode.
"""

from __future__ import annotations

import math
import os
import zipfile
import zlib
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import BinaryIO, Callable, ClassVar, Literal

import cv2
import numpy as np

from ._cache import KeyedCache
from ._checks import MAX_RADIANCE
from .colour import LUMA_WEIGHTS
from .errors import InputError, UsageError
from .filtering import FilterResult
from .filtering.kernels import blend, lobe_kernel, output_directions
from .io import PRIOR_FILE, atomic_write, check_readable, data_file
from .projections import get_projection
from .sh import sh_basis

__all__ = ["EXTRAPOLATIONS", "FILLS", "AverageFill", "BorderFill", "ConstantFill",
           "ElevationFill", "Extrapolation", "ExtrapolationName", "Fill", "LightingPrior",
           "PriorFill", "Seen", "SeenGeometry", "elevation_profile", "fill_capabilities",
           "frame_features",
           "parse_extrapolation", "read_prior", "register_fill", "sample_elevation_profile",
           "sample_features", "shipped_prior", "write_prior"]

#: the names of the fills camlight ships (a Literal cannot be derived from FILLS:
#: tests/test_extrapolation_modes.py holds it equal to EXTRAPOLATIONS)
ExtrapolationName = Literal["average", "constant", "border", "elevation", "prior"]
#: luminance weights (camlight.colour), in float64 for the features' sums
LUMINANCE_WEIGHTS = LUMA_WEIGHTS.astype(np.float64)
LUMINANCE_WEIGHTS_32 = LUMA_WEIGHTS.astype(np.float32)


# ----------------------------------------------------------------------------------------------
# the seen directions, as every fill reads them


class SeenGeometry:
    """The seen sample directions of one camera configuration, constant from frame to frame.

    The samples are the seen pixels of the pipeline's M x M angular map (known and of solid
    angle > 0), in row-major order: the directions the fast filter's operator reads the frame
    at, and the pixels the map filters read. Fills keep what they precompute per camera in
    :meth:`memo`, so that a frame costs only its own arithmetic.

    Parameters
    ----------
    known : (M, M) bool, the known mask of the angular map.
    output_size : N, the side of the output angular maps.
    glossy_exponent : s, the Phong exponent of the glossy lobe.
    order : another layout of the same samples (a filter's own, e.g. the fast operator's
        points): for each position, the index of its sample among the row-major seen pixels,
        or -1 for padding (solid angle 0); None keeps the row-major order.

    Attributes
    ----------
    index : (n,) flat indices of the samples' pixels in the M x M map.
    directions : (n, 3) float32 world unit directions of the samples.
    solid_angles : (n,) float32 solid angles of the samples, steradians (0: padding).
    """

    def __init__(self, known: np.ndarray, output_size: int = 64, glossy_exponent: float = 32.0,
                 order: np.ndarray | None = None):
        self.known = np.asarray(known, dtype=bool)
        self.output_size = int(output_size)
        self.glossy_exponent = float(glossy_exponent)
        dirs, w, index = _seen_pixels(self.known.shape[0], self.known)
        self._size = int(index.size)
        if order is not None and index.size:
            # another layout of the same samples (a filter's own), -1 for padding of weight 0
            order = np.asarray(order, dtype=np.int64)
            real = order >= 0
            index = index[np.where(real, order, 0)]
            w_seen = np.where(real, w[index], 0.0).astype(np.float32)
        else:
            w_seen = w[index]
        #: (n,) flat indices of the samples' pixels in the M x M map
        self.index = index
        #: (n, 3) float32 world unit directions of the samples
        self.directions = dirs.reshape(-1, 3)[index]
        #: (n,) float32 solid angles of the samples, steradians (0: padding)
        self.solid_angles = w_seen
        self._memo: dict = {}

    @property
    def size(self) -> int:
        """The number of seen directions (padding not counted)."""
        return self._size

    def memo(self, key, build: Callable[[], object]):
        """The value cached under `key` for this geometry, built once by `build()`.

        Parameters
        ----------
        key : any hashable name of the value (a fill's own, e.g. ``"features"``).
        build : called with no arguments the first time `key` is asked for.

        Returns
        -------
        object : what `build()` returned, the same object every later call.
        """
        if key not in self._memo:
            self._memo[key] = build()
        return self._memo[key]


class Seen:
    """What one frame shows of the seen directions: their radiance, and the paper's fallback.

    Parameters
    ----------
    geometry : the samples' SeenGeometry.
    radiance : (n, 3) float32 linear RGB at the samples (the angular map's values there).
    mean : a callable giving (3,) float32, the plain mean radiance the filter saw (the paper's
        fallback X where the centre lobe sees nothing); computed at most once, when asked.
    """

    def __init__(self, geometry: SeenGeometry, radiance: np.ndarray,
                 mean: Callable[[], np.ndarray]):
        self.geometry = geometry
        self.radiance = radiance
        self._mean_fn = mean
        self._mean: np.ndarray | None = None

    @property
    def mean(self) -> np.ndarray:
        """(3,) float32 linear RGB: the plain mean radiance the filter saw (computed once)."""
        if self._mean is None:
            self._mean = np.asarray(self._mean_fn(), dtype=np.float32)
        return self._mean

    @classmethod
    def from_map(cls, geometry: SeenGeometry, angular_rgb: np.ndarray,
                 mask: np.ndarray | None = None) -> "Seen":
        """The seen samples of an angular map (M, M, 3); the fallback mean is over `mask`
        (default the geometry's known mask), as the filter saw it.

        Parameters
        ----------
        geometry : the samples' SeenGeometry (its known mask is the map's).
        angular_rgb : (M, M, 3) linear RGB angular map.
        mask : (M, M) bool, the pixels the fallback mean is taken over, or None.

        Returns
        -------
        Seen : the map's values at the geometry's samples, (n, 3).
        """
        mask = geometry.known if mask is None else mask
        radiance = angular_rgb.reshape(-1, 3)[geometry.index]

        def mean():
            return angular_rgb[mask].mean(axis=0) if np.any(mask) else np.zeros(3)
        return cls(geometry, radiance, mean)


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


@register_fill
class AverageFill(Fill):
    """The paper's choice: X = L_avg, the P of the diffuse lobe about +z; if that lobe saw
    nothing, the mean radiance of the seen directions."""

    name = "average"

    def values(self, seen, filtered):
        """X = L_avg (the diffuse P about +z), or the seen mean when that lobe saw nothing.

        Parameters
        ----------
        seen, filtered : as in `Fill.values`.

        Returns
        -------
        x_diffuse, x_glossy : the same (3,) float32 linear RGB colour.
        """
        if filtered.centre_alpha < 1.0:
            x = np.asarray(filtered.centre_p, dtype=np.float32)
        else:
            x = seen.mean
        return x, x

    def radiance(self, seen, filtered, dirs):
        """F = X everywhere: the one colour of `values`.

        Parameters
        ----------
        seen, filtered, dirs : as in `Fill.radiance`.

        Returns
        -------
        (K, 3) float32 linear RGB (a read-only broadcast of the colour).
        """
        x, _ = self.values(seen, filtered)
        x = np.asarray(x, np.float32).reshape(3)
        return np.broadcast_to(x, (len(dirs), 3))


@register_fill
class ConstantFill(Fill):
    """Paper figure 3b: X = a given linear RGB colour.

    Parameters
    ----------
    rgb : the colour, linear RGB (3,) (18% grey by default).
    """

    name = "constant"
    parameter = "R,G,B"

    def __init__(self, rgb=(0.18, 0.18, 0.18)):
        self.rgb = np.asarray(rgb, dtype=np.float32)

    @classmethod
    def from_extrapolation(cls, ext):
        """The fill of ``ext.rgb``.

        Parameters
        ----------
        ext : an Extrapolation of mode ``constant``.

        Returns
        -------
        ConstantFill
        """
        return cls(ext.rgb)

    def values(self, seen, filtered):
        """X = the colour, for both lobes.

        Parameters
        ----------
        seen, filtered : as in `Fill.values` (unused).

        Returns
        -------
        x_diffuse, x_glossy : the colour, (3,) float32 linear RGB.
        """
        return self.rgb, self.rgb

    def radiance(self, seen, filtered, dirs):
        """F = X everywhere: the one colour of `values`.

        Parameters
        ----------
        seen, filtered, dirs : as in `Fill.radiance`.

        Returns
        -------
        (K, 3) float32 linear RGB (a read-only broadcast of the colour).
        """
        x, _ = self.values(seen, filtered)
        x = np.asarray(x, np.float32).reshape(3)
        return np.broadcast_to(x, (len(dirs), 3))


@register_fill
class BorderFill(Fill):
    """Paper figure 3a, "no extrapolation": every unknown direction takes the frame's border
    pixel nearest in image space before filtering (`Camera.border_pixel`)."""

    name = "border"
    prefill = True

    def values(self, seen, filtered):
        """X only where rounding leaves alpha above 0 (the frame was completed before
        filtering): the mean of the filled map.

        Parameters
        ----------
        seen, filtered : as in `Fill.values`.

        Returns
        -------
        x_diffuse, x_glossy : the seen mean, (3,) float32 linear RGB.
        """
        return seen.mean, seen.mean

    def radiance(self, seen, filtered, dirs):
        """None: F is the frame's border pixel nearest in image space, which the frame itself
        gives (a prefill; the radiance map reads it there).

        Parameters
        ----------
        seen, filtered, dirs : as in `Fill.radiance` (unused).

        Returns
        -------
        None
        """
        return None


def _on_maps(kind: str, values: np.ndarray, n: int, exponent: float, floor=0.0
             ) -> tuple[np.ndarray, np.ndarray]:
    """The diffuse and glossy lobe integrals of F (the operator `kind` applied to its values
    (K, 3)) as two (N, N, 3) float32 maps, at least `floor`; one product for both."""
    # (3, K) @ (K, 2 N N), the wide product (3x faster than the tall one), then one transpose
    # to two contiguous (N, N, 3) halves (the blend reads them at full speed)
    both = cv2.transpose(values.T.astype(np.float32) @ _full_grid(kind, n, exponent))
    np.maximum(both, np.asarray(floor, np.float32).reshape(1, -1), out=both)
    both = both.reshape(2, n, n, 3)
    return both[0], both[1]


@lru_cache(maxsize=16)
def _full_grid(kind: str, n: int, exponent: float) -> np.ndarray:
    """The operator `kind` ('sh' or 'elevation') of the diffuse lobe then of the glossy one of
    exponent s on every pixel of the N x N map, stored as (K, 2 N N), pixels outside the disk
    0: one product gives both maps, no scatter."""
    build = _sh_operator if kind == "sh" else _elevation_operator
    valid = _output_valid(n).ravel()
    parts = []
    for e in (None, exponent):
        op = build(n, e)
        full = np.zeros((n * n, op.shape[1]), np.float32)
        full[valid] = op
        parts.append(full)
    return np.ascontiguousarray(np.concatenate(parts).T)  # (K, 2 N N)


@register_fill
class ElevationFill(Fill):
    """camlight's: F depends on elevation only (the seen mean per 5-degree elevation bin, the
    highest and lowest repeated beyond the frame); X(d) is F's lobe integral."""

    name = "elevation"

    def values(self, seen, filtered):
        """X(d), the lobe integrals of the elevation profile F (`sample_elevation_profile`).

        Parameters
        ----------
        seen, filtered : as in `Fill.values` (`filtered` unused).

        Returns
        -------
        x_diffuse, x_glossy : (N, N, 3) float32 linear RGB angular maps, >= 0, 0 outside the
            disk.
        """
        geo = seen.geometry
        n = geo.output_size
        profile = sample_elevation_profile(seen)
        return _on_maps("elevation", profile, n, geo.glossy_exponent)

    def radiance(self, seen, filtered, dirs):
        """F at `dirs`: the elevation profile's bin of each direction's elevation.

        Parameters
        ----------
        seen, filtered, dirs : as in `Fill.radiance` (`filtered` unused).

        Returns
        -------
        (K, 3) float32 linear RGB.
        """
        profile = np.asarray(sample_elevation_profile(seen), np.float32)
        bins = profile.shape[0]
        elev = np.arcsin(np.clip(dirs[:, 1], -1, 1))
        return profile[np.clip(((elev + math.pi / 2) / math.pi * bins).astype(int), 0,
                               bins - 1)]


@register_fill
class PriorFill(Fill):
    """camlight's default: F an order-2 SH expansion predicted by the learned LightingPrior
    from the frame's features (:func:`sample_features`); X(d) its analytic lobe integral.

    Parameters
    ----------
    prior : the model; None uses the shipped one (`shipped_prior`).
    """

    name = "prior"

    def __init__(self, prior: "LightingPrior | None" = None):
        self.prior = prior

    @classmethod
    def from_extrapolation(cls, ext):
        """The fill of ``ext.prior`` (None: the shipped model).

        Parameters
        ----------
        ext : an Extrapolation of mode ``prior``.

        Returns
        -------
        PriorFill
        """
        return cls(ext.prior)

    def values(self, seen, filtered):
        """X(d), the analytic lobe integrals of the predicted SH fill F, at least
        `PRIOR_FLOOR` times the seen mean per channel.

        Parameters
        ----------
        seen, filtered : as in `Fill.values` (`filtered` unused).

        Returns
        -------
        x_diffuse, x_glossy : (N, N, 3) float32 linear RGB angular maps (outside the disk
            the floor; the blend's P and alpha are 0 there).
        """
        geo = seen.geometry
        n = geo.output_size
        prior = self.prior if self.prior is not None else LightingPrior.shipped()
        features = sample_features(seen)
        coeffs = prior.coefficients(*features)  # (9, 3) radiance SH of F
        # an order-2 expansion rings below 0 opposite a bright region: no fill is darker
        # than PRIOR_FLOOR x the seen mean (0.1-0.2 measured best, leave-one-out)
        floor = np.maximum(PRIOR_FLOOR * features[1], 0.0).astype(np.float32)
        return _on_maps("sh", coeffs, n, geo.glossy_exponent, floor)

    def radiance(self, seen, filtered, dirs):
        """F at `dirs`: the predicted order-2 SH, at least `PRIOR_FLOOR` times the seen mean
        (floored as `values` floors X).

        Parameters
        ----------
        seen, filtered, dirs : as in `Fill.radiance` (`filtered` unused).

        Returns
        -------
        (K, 3) float32 linear RGB.
        """
        prior = self.prior if self.prior is not None else shipped_prior()
        features = sample_features(seen)
        coeffs = prior.coefficients(*features)  # (9, 3) radiance SH of F
        floor = np.maximum(PRIOR_FLOOR * np.asarray(features[1]), 0.0).astype(np.float32)
        return np.maximum(sh_basis(dirs) @ coeffs, floor).astype(np.float32)


#: the modes camlight ships, in the order `camlight live` cycles them: the fills registered
#: above, in their order (FILLS may hold more: the room's, a user's)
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


# ----------------------------------------------------------------------------------------------
# geometry shared by the directional modes (cached per size)

@lru_cache(maxsize=4)
def _angular_geometry(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Directions (M, M, 3) and solid angles (M, M) of an M x M angular map (0 outside)."""
    ang = get_projection("angular")
    dirs, valid = ang.pixel_directions(m, m)
    omega = ang.solid_angles(m, m) * valid
    return dirs.astype(np.float32), omega.astype(np.float32)


@lru_cache(maxsize=4)
def _output_valid(n: int) -> np.ndarray:
    return get_projection("angular").pixel_directions(n, n)[1]


def _lobe_weights(axes: np.ndarray, dirs: np.ndarray, omega: np.ndarray,
                  exponent: float | None) -> np.ndarray:
    """Rows normalized to 1: Omega_j max(0, a_i . w_j)^e (e = 1 for the cosine lobe)."""
    w = lobe_kernel(axes, dirs, omega, exponent, dtype=np.float64)
    return w / np.maximum(w.sum(axis=1, keepdims=True), 1e-30)


#: elevation bins of the ``elevation`` mode: 36 bins of 5 degrees from -90 to +90
ELEVATION_BINS = 36


@lru_cache(maxsize=8)
def _elevation_operator(n: int, exponent: float | None) -> np.ndarray:
    """(K, B): the lobe integral over each elevation bin, for the K valid output directions."""
    ll = get_projection("latlong")
    rows = ELEVATION_BINS * 4
    dirs, _ = ll.pixel_directions(rows, 2 * rows)
    omega = ll.solid_angles(rows, 2 * rows)
    bins = np.repeat(np.arange(ELEVATION_BINS)[::-1], 4)  # top row = +90 degrees = last bin
    onehot = np.zeros((rows, ELEVATION_BINS))
    onehot[np.arange(rows), bins] = 1.0
    onehot = np.repeat(onehot[:, None, :], 2 * rows, axis=1).reshape(-1, ELEVATION_BINS)
    axes = output_directions(n)[0][:-1]  # the valid output pixels, without +z
    w = _lobe_weights(axes, dirs.reshape(-1, 3), omega.ravel(), exponent)
    return (w @ onehot).astype(np.float32)


def sample_elevation_profile(seen: Seen) -> np.ndarray:
    """(B, 3): solid-angle weighted mean seen RGB per elevation bin; an unseen bin repeats the
    nearest seen one (below the lowest the lowest, above the highest the highest).

    Parameters
    ----------
    seen : the frame's seen samples.

    Returns
    -------
    numpy.ndarray : (ELEVATION_BINS, 3) float32 linear RGB, bin 0 from -90 to -85 degrees of
        elevation (asin of the world y) up to the last, 85 to 90; zeros when nothing is seen.
    """
    geo = seen.geometry.memo("elevation_bins", lambda: _elevation_bins(seen.geometry))
    if geo is None:
        return np.zeros((ELEVATION_BINS, 3), dtype=np.float32)
    b, w, weights, idx = geo
    rgb = seen.radiance
    sums = np.stack([np.bincount(b, w * rgb[:, c], minlength=ELEVATION_BINS)
                     for c in range(3)], axis=-1)
    profile = sums / np.maximum(weights, 1e-300)[:, None]
    return profile[idx].astype(np.float32)


def elevation_profile(angular_rgb: np.ndarray, known: np.ndarray) -> np.ndarray:
    """:func:`sample_elevation_profile` of the seen pixels of an angular map (M, M, 3).

    Parameters
    ----------
    angular_rgb : (M, M, 3) linear RGB angular map.
    known : (M, M) bool, its known mask.

    Returns
    -------
    numpy.ndarray : (ELEVATION_BINS, 3) float32 linear RGB, lowest elevation first.
    """
    return sample_elevation_profile(Seen.from_map(_geometry_of(known), angular_rgb))


def _mask_key(known: np.ndarray) -> tuple:
    """A cache key for a known mask."""
    return known.shape, hash(np.packbits(known).tobytes())


#: SeenGeometry by known mask, for the map-level helpers (a camera's mask is constant)
_GEOMETRIES: KeyedCache[SeenGeometry] = KeyedCache(maxsize=8)


def _geometry_of(known: np.ndarray) -> SeenGeometry:
    known = np.asarray(known, dtype=bool)
    return _GEOMETRIES.get(_mask_key(known), lambda: SeenGeometry(known))


def _seen_pixels(m: int, known: np.ndarray):
    """(directions, solid angles masked by `known` (flat), flat indices of the seen pixels)."""
    dirs, omega = _angular_geometry(m)
    w = (omega * known).ravel()
    return dirs, w, np.nonzero(w > 0)[0]


def _elevation_bins(geo: SeenGeometry):
    """The seen samples' elevation bins and solid angles, each bin's total, and for every bin
    the seen bin it takes its value from; None when nothing is seen."""
    if not geo.size:
        return None
    e = np.arcsin(np.clip(geo.directions[:, 1], -1.0, 1.0))
    b = np.clip(((e + np.pi / 2) / np.pi * ELEVATION_BINS).astype(np.int64), 0,
                ELEVATION_BINS - 1)
    w = geo.solid_angles.astype(np.float64)
    weights = np.bincount(b, w, minlength=ELEVATION_BINS)
    seen = np.nonzero(weights > 0)[0]
    idx = seen[np.clip(np.searchsorted(seen, np.arange(ELEVATION_BINS)), 0, seen.size - 1)]
    return b, w, weights, idx


@lru_cache(maxsize=8)
def _sh_operator(n: int, exponent: float | None) -> np.ndarray:
    """(K, 9): lobe integrals of the 9 SH basis functions at the K valid output directions."""
    axes = output_directions(n)[0][:-1]  # the valid output pixels, without +z
    band = np.array([0, 1, 1, 1, 2, 2, 2, 2, 2])
    if exponent is None:
        factors = np.array([1.0, 2.0 / 3.0, 0.25])
    else:
        s = float(exponent)
        factors = np.array([1.0, (s + 1) / (s + 2), s / (s + 3)])
    return (sh_basis(axes) * factors[band]).astype(np.float32)


# ----------------------------------------------------------------------------------------------
# the learned prior

#: the ``prior`` mode's fill is at least this fraction of the seen mean RGB
PRIOR_FLOOR = 0.1

#: features of :func:`frame_features`, in order
FEATURES = ("one", "u", "v", "uu", "vv", "uv", "log_contrast", "log_u", "log_v")


def sample_features(seen: Seen) -> tuple[float, np.ndarray, np.ndarray]:
    """(mu, mean RGB (3,), features (9,)) of the seen samples of a frame.

    With Y the luminance, Omega the solid angle and E[.] the Omega-weighted mean over the seen
    directions, u = (w_x - E[w_x]) / sd(w_x) and v = (w_y - E[w_y]) / sd(w_y) are the seen
    directions' standardized horizontal and vertical coordinates (so the features do not depend
    on the aperture or resolution), mu = E[Y], l = log(max(Y, 1e-4 mu)), and the features are
    1, E[Y u]/mu, E[Y v]/mu, E[Y u^2]/mu - 1, E[Y v^2]/mu - 1, E[Y u v]/mu - E[u v],
    log(E[Y^2]/mu^2), E[(l - E[l]) u], E[(l - E[l]) v]: where in the frame the light is (in
    linear and in log terms), and how peaked it is. All are unchanged when the frame is scaled.

    Parameters
    ----------
    seen : the frame's seen samples.

    Returns
    -------
    mu : E[Y], the seen mean luminance (0 when nothing is seen or everything is black).
    mean_rgb : (3,) E[rgb], linear RGB.
    f : (9,) the features, in the order of `FEATURES` (1 then zeros when mu is 0).
    """
    nf = len(FEATURES)
    none = np.array([1.0] + [0.0] * (nf - 1))
    geo = seen.geometry.memo("features", lambda: _feature_geometry(seen.geometry))
    if geo is None:
        return 0.0, np.zeros(3), none
    bw, uv, eu, ev = geo
    # two small float32 matrix products over the samples carry every sum: bw holds the rows
    # w, w u, w v, w u^2, w v^2, w u v (w the normalized solid angles). (Matrix-matrix products
    # only: OpenBLAS runs a matrix-vector or dot product over this many samples on its threads,
    # which costs milliseconds a frame when the cores are busy.)
    rgb = seen.radiance
    sums = (bw @ rgb).astype(np.float64)  # (6, 3): E[rgb], E[rgb u], ...
    mean_rgb = sums[0]
    mu = float(mean_rgb @ LUMINANCE_WEIGHTS)
    if mu <= 0:
        return 0.0, mean_rgb, none
    m = sums[1:] @ LUMINANCE_WEIGHTS / mu  # E[Y u]/mu, E[Y v]/mu, E[Y u^2]/mu, ...
    yn = rgb @ LUMINANCE_WEIGHTS_32
    yn *= np.float32(1.0 / mu)
    z = np.empty((2, yn.size), np.float32)
    np.multiply(yn, yn, out=z[0])
    np.log(np.maximum(yn, np.float32(1e-4), out=yn), out=z[1])
    t = (bw[:3] @ z.T).astype(np.float64)  # E[yn^2], E[l]; E[l u], E[l v]
    e_l = t[0, 1]
    f = np.array([1.0, m[0], m[1], m[2] - 1.0, m[3] - 1.0, m[4] - uv,
                  math.log(max(t[0, 0], 1e-12)), t[1, 1] - e_l * eu, t[2, 1] - e_l * ev])
    return mu, mean_rgb, f


def frame_features(angular_rgb: np.ndarray, known: np.ndarray
                   ) -> tuple[float, np.ndarray, np.ndarray]:
    """:func:`sample_features` of the seen pixels of an angular map (M, M, 3).

    Parameters
    ----------
    angular_rgb : (M, M, 3) linear RGB angular map.
    known : (M, M) bool, its known mask.

    Returns
    -------
    mu, mean_rgb, f : as `sample_features`: the seen mean luminance, (3,) mean RGB, (9,)
        features.
    """
    return sample_features(Seen.from_map(_geometry_of(known), angular_rgb))


def _feature_geometry(geo: SeenGeometry):
    """The rows w, w u, w v, w u^2, w v^2, w u v (6, n) of the seen samples (w their normalized
    solid angles, u and v their standardized coordinates), and E[u v], E[u], E[v]."""
    if not geo.size:
        return None
    w = geo.solid_angles.astype(np.float64)
    w /= w.sum()
    d = geo.directions.astype(np.float64)
    u = d[:, 0] - w @ d[:, 0]
    v = d[:, 1] - w @ d[:, 1]
    u /= max(math.sqrt(w @ (u * u)), 1e-9)
    v /= max(math.sqrt(w @ (v * v)), 1e-9)
    bw = np.stack([w, w * u, w * v, w * u * u, w * v * v, w * u * v]).astype(np.float32)
    return bw, float(w @ (u * v)), float(w @ u), float(w @ v)


@dataclass(frozen=True, eq=False)
class LightingPrior:
    """t = W f: the order-2 SH luminance of the whole sphere, in units of the seen mean mu,
    from the frame's features; W is (9, F).

    It keeps the sufficient statistics of every training frame (`stats`, see
    camlight.evaluation.fit_prior) and the panorama each came from, so that a panorama it was
    fitted on can be scored by the model refitted without it (leave-one-out): `without(i)`.
    Fitting minimizes the scale-invariant error of the final diffuse map over the visible
    hemisphere, sum_i min_s_i ||s_i y_i(W) - t_i||^2 / ||t_i||^2, by alternating: solve W for
    fixed scales s_i (a ridge least squares), then set each s_i to its best fit, `iters` times.
    Its file is read and written beside it (read_prior, write_prior, shipped_prior); `to_arrays` and
    `from_arrays` are the model as named arrays.

    Attributes
    ----------
    weights : (9, F) W, F = len(FEATURES): SH coefficients (three.js order) per feature.
    ridge : the ridge strength, relative to the mean diagonal of the normal matrix.
    iters : the alternations of the fit.
    names, digests : the training panoramas' names and content digests, in panorama order.
    stats : per training frame, arrays keyed ``panorama`` (its index), ``a``, ``gy``, ``gs``,
        ``tt``, ``ts``, ``ss`` (see `solve`); None for a model without them (no `without`).
    """

    weights: np.ndarray
    ridge: float = 1e-2
    iters: int = 3
    names: tuple[str, ...] = ()
    digests: tuple[str, ...] = ()
    stats: dict | None = None  # per training frame: panorama, a, gy, gs, tt, ts, ss

    def predict(self, angular_rgb: np.ndarray, known: np.ndarray) -> np.ndarray:
        """(9, 3) radiance SH of the fill F for the frame an angular map (M, M, 3) holds.

        Parameters
        ----------
        angular_rgb : (M, M, 3) linear RGB angular map of the frame.
        known : (M, M) bool, its known mask.

        Returns
        -------
        numpy.ndarray : (9, 3) float32 radiance SH (three.js order, world frame), linear RGB.
        """
        return self.coefficients(*frame_features(angular_rgb, known))

    def coefficients(self, mu: float, mean_rgb: np.ndarray, f: np.ndarray) -> np.ndarray:
        """(9, 3) radiance SH of F from the frame's features (frame_features):
        mu t c_rgb with t = W f and c_rgb = mean_rgb / mu.

        Parameters
        ----------
        mu : the seen mean luminance.
        mean_rgb : (3,) the seen mean linear RGB.
        f : (F,) the features.

        Returns
        -------
        numpy.ndarray : (9, 3) float32 radiance SH, linear RGB; zeros when mu <= 0.
        """
        if mu <= 0:
            return np.zeros((9, 3), dtype=np.float32)
        t = self.weights @ f
        chroma = mean_rgb / mu
        return (mu * t[:, None] * chroma[None, :]).astype(np.float32)

    def without(self, index: int) -> "LightingPrior":
        """The model refitted on every panorama but number `index` (same ridge, iterations).

        Parameters
        ----------
        index : the panorama's position in `names`.

        Returns
        -------
        LightingPrior : fitted on the other panoramas' frames (their indices renumbered).

        Raises
        ------
        InputError
            If the model keeps no training statistics.
        """
        if self.stats is None:
            raise InputError("this prior has no training statistics to refit")
        keep = self.stats["panorama"] != index
        stats = {k: v[keep] for k, v in self.stats.items()}
        names = tuple(n for i, n in enumerate(self.names) if i != index)
        digests = tuple(n for i, n in enumerate(self.digests) if i != index)
        stats["panorama"] = np.searchsorted(np.delete(np.arange(len(self.names)), index),
                                            stats["panorama"])
        return LightingPrior.solve(stats, self.ridge, self.iters, names, digests)

    @classmethod
    def solve(cls, stats: dict, ridge: float = 1e-2, iters: int = 3, names=(), digests=()
              ) -> "LightingPrior":
        """Fit W from per-frame statistics: with X_i the frame's design matrix (the fill's
        contribution per weight), w the visible-hemisphere solid angles, t_i the truth and
        y_s,i the seen part: a = X^T w X / ||t||^2, gy = X^T w t / ||t||^2,
        gs = X^T w y_s / ||t||^2, tt = 1, ts = <t, y_s>_w / ||t||^2, ss = <y_s, y_s>_w / ||t||^2.

        Parameters
        ----------
        stats : per-frame arrays keyed ``a`` (S, K, K), ``gy``, ``gs`` (S, K), ``ts``, ``ss``
            (S,), and ``panorama`` (S,), kept in the model; K = 9 F.
        ridge : the ridge strength, relative to the mean diagonal of the normal matrix.
        iters : the alternations of W and the scales after the first solve.
        names, digests : the training panoramas' names and digests, kept in the model.

        Returns
        -------
        LightingPrior : W (9, F) and what it was fitted from.
        """
        a, gy, gs = stats["a"].astype(np.float64), stats["gy"].astype(np.float64), \
            stats["gs"].astype(np.float64)
        ts, ss = stats["ts"].astype(np.float64), stats["ss"].astype(np.float64)
        k = a.shape[1]
        scale = np.ones(a.shape[0])
        for it in range(int(iters) + 1):
            s2 = scale ** 2
            big_a = np.einsum("i,ijk->jk", s2, a)
            big_b = np.einsum("i,ij->j", scale, gy) - np.einsum("i,ij->j", s2, gs)
            x = np.linalg.solve(big_a + ridge * np.trace(big_a) / k * np.eye(k), big_b)
            # best scale of each frame's final map e = y_s + X x: <e, t> / <e, e>
            et = ts + gy @ x
            ee = ss + 2 * (gs @ x) + np.einsum("j,ijk,k->i", x, a, x)
            scale = np.where(ee > 0, et / np.maximum(ee, 1e-30), 1.0)
        return cls(x.reshape(9, -1), float(ridge), int(iters), tuple(names), tuple(digests),
                   stats)

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The model as named arrays, the inverse of `from_arrays` (what
        `write_prior` stores).

        Returns
        -------
        dict of str to numpy.ndarray : ``weights`` (9, F), ``ridge`` and ``iters`` (0-d),
            ``names`` and ``digests`` (str, one per panorama), ``features`` (the names of
            `FEATURES` it was fitted for) and ``stats_<key>`` for each training statistic.
        """
        return {"weights": self.weights, "ridge": np.asarray(self.ridge),
                "iters": np.asarray(self.iters), "names": np.array(self.names),
                "digests": np.array(self.digests), "features": np.array(FEATURES),
                **{f"stats_{k}": v for k, v in (self.stats or {}).items()}}

    @classmethod
    def from_arrays(cls, arrays) -> "LightingPrior":
        """The model of the named arrays `to_arrays` gives, checked.

        Parameters
        ----------
        arrays : a mapping of str to array, with the keys of `to_arrays` (``stats_<key>``
            optional: without them the model has no `without`).

        Returns
        -------
        LightingPrior

        Raises
        ------
        InputError
            If an array is missing or malformed, the model was fitted for other features, or
            the weights are not (9, F) finite numbers.
        """
        try:
            features = tuple(str(f) for f in np.atleast_1d(arrays["features"]))
            if features != FEATURES:
                raise InputError(f"a prior for other features {features}")
            weights = arrays["weights"]
            if weights.shape != (9, len(FEATURES)) or weights.dtype.kind not in "fiu" \
                    or not np.all(np.isfinite(weights)):
                raise InputError(f"not a camlight lighting prior (weights of shape "
                                 f"{weights.shape}, {weights.dtype}; expected (9, "
                                 f"{len(FEATURES)}) finite numbers)")
            stats = {k[6:]: v for k, v in arrays.items() if k.startswith("stats_")} or None
            return cls(weights, float(arrays["ridge"]), int(arrays["iters"]),
                       tuple(str(n) for n in arrays["names"]),
                       tuple(str(d) for d in arrays["digests"]), stats)
        except InputError:
            raise
        except KeyError as exc:
            raise InputError(f"not a camlight lighting prior (no {exc} array)") from None
        except (AttributeError, TypeError, ValueError) as exc:
            raise InputError(f"not a camlight lighting prior ({exc})") from None

    @staticmethod
    def shipped() -> "LightingPrior":
        """The shipped prior: the same as `shipped_prior`.

        Returns
        -------
        LightingPrior : the package's camlight/data/lighting_prior.npz (loaded once).
        """
        return shipped_prior()


# -- the prior's file (a compressed .npz; the shipped one among the package data) -----------

def write_prior(prior: LightingPrior, path: str | os.PathLike) -> Path:
    """Write a LightingPrior as a compressed ``.npz``, atomically: the arrays of
    `LightingPrior.to_arrays`, the symmetric per-frame matrices ``stats_a`` (S, K, K) as their
    upper triangles (S, K (K + 1) / 2) in float32.

    Parameters
    ----------
    prior : the model.
    path : the file; ``.npz`` is added when the name does not end with it (as numpy does).

    Returns
    -------
    Path : the file written.

    Raises
    ------
    InputError
        If the file cannot be written (it is then as it was).
    """
    path = Path(path)
    if not path.name.endswith(".npz"):
        path = path.with_name(path.name + ".npz")
    arrays = {k: _upper_triangles(v) if k == "stats_a" else v
              for k, v in prior.to_arrays().items()}

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:  # a file object: numpy adds no suffix to the temporary
            np.savez_compressed(f, **arrays)
    return atomic_write(path, write)


def read_prior(path: str | os.PathLike | BinaryIO) -> LightingPrior:
    """Read a LightingPrior that `write_prior` wrote.

    Parameters
    ----------
    path : the ``.npz`` file (a path or a binary file object).

    Returns
    -------
    LightingPrior

    Raises
    ------
    InputError
        If the file is missing or cannot be read, is not a prior, was made for other features
        or holds weights of another shape.
    """
    if isinstance(path, (str, os.PathLike)):
        check_readable(Path(path))
    try:
        loaded = np.load(path, allow_pickle=False)
    except (ValueError, EOFError):  # numpy's word for anything but .npy/.npz is about pickles
        loaded = None
    except (OSError, zipfile.BadZipFile) as exc:
        raise InputError(f"{path}: not a camlight lighting prior ({exc})") from None
    if not isinstance(loaded, np.lib.npyio.NpzFile):
        raise InputError(f"{path}: not a camlight lighting prior (not an .npz archive)")
    try:
        with loaded as z:
            arrays = {k: z[k] for k in z.files}
        if "stats_a" in arrays:
            arrays["stats_a"] = _symmetric(arrays["stats_a"])
    except (OSError, EOFError, ValueError, zipfile.BadZipFile, zlib.error) as exc:
        raise InputError(f"{path}: not a camlight lighting prior ({exc})") from None
    try:
        return LightingPrior.from_arrays(arrays)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None


@lru_cache(maxsize=1)
def shipped_prior() -> LightingPrior:
    """The prior the ``prior`` extrapolation uses by default: camlight/data/lighting_prior.npz,
    fitted on the 19 panoramas of data/envmaps (docs/evaluation.md). Read once (cached).

    Returns
    -------
    LightingPrior

    Raises
    ------
    InputError
        If the package lacks the file.
    """
    file = data_file(PRIOR_FILE)
    if not file.is_file():
        raise InputError(f"the shipped lighting prior (camlight/data/{PRIOR_FILE}) is "
                         "missing; regenerate it with 'camlight eval --fit-prior'")
    with resources.as_file(file) as path:
        return read_prior(path)


def _upper_triangles(value: np.ndarray) -> np.ndarray:
    """Symmetric (S, K, K) matrices as their upper triangles (S, K (K + 1) / 2), float32."""
    rows, cols = np.triu_indices(value.shape[1])
    return value[:, rows, cols].astype(np.float32)


def _symmetric(value: np.ndarray) -> np.ndarray:
    """The inverse of `_upper_triangles`: (S, T) upper triangles as (S, K, K) float32."""
    if value.ndim != 2:
        raise ValueError(f"stats_a of shape {value.shape}, expected (S, K (K + 1) / 2)")
    k = int((math.isqrt(8 * value.shape[1] + 1) - 1) // 2)
    if k * (k + 1) // 2 != value.shape[1]:
        raise ValueError(f"stats_a rows of {value.shape[1]}, not a triangle's K (K + 1) / 2")
    out = np.zeros((value.shape[0], k, k), dtype=np.float32)
    rows, cols = np.triu_indices(k)
    out[:, rows, cols] = value
    out[:, cols, rows] = value
    return out


def parse_extrapolation(text: str) -> Extrapolation:
    """The Extrapolation that a mode's text names, as ``--extrapolation`` takes it.

    Parameters
    ----------
    text : 'average' | 'border' | 'elevation' | 'prior' (or any registered fill) | 'constant'
        | 'constant:V' (grey) | 'constant:R,G,B' (linear RGB).

    Returns
    -------
    Extrapolation

    Raises
    ------
    UsageError
        If the mode is unknown, a mode other than ``constant`` is given a value, or the colour
        is not 1 or 3 numbers in range.
    """
    name, _, arg = text.partition(":")
    if name != "constant":
        if arg:
            raise UsageError(f"extrapolation {name!r} takes no value, got {text!r}")
        return Extrapolation(name)  # type: ignore[arg-type]
    if not arg:
        return Extrapolation("constant")
    try:
        values = tuple(float(v) for v in arg.split(","))
    except ValueError:
        raise UsageError(f"constant:R,G,B expects numbers, got {arg!r}",
                         param="extrapolation") from None
    if len(values) == 1:
        values = values * 3
    if len(values) != 3:
        raise UsageError(f"constant:R,G,B expects 1 or 3 values, got {arg!r}",
                         param="extrapolation")
    return Extrapolation("constant", values)  # type: ignore[arg-type]
