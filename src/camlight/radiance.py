"""The estimate's full-sphere radiance: what the camera saw, and the fill everywhere else.

`radiance_map(pipeline, frame)` gives the filled environment map an engine takes (cube faces,
GGX mips, SH, lights): a lat-long map (docs/conventions.md: centre +z, right toward -x), 256 x
128 by default, linear RGB in the frame's units. Each pixel is the mean radiance over its solid
angle, computed on a SUPERSAMPLE x SUPERSAMPLE grid of sub-directions:

    R(pixel) = (1/S) sum_s  [ L_frame(w_s)   if the camera sees w_s
                              F(w_s)         otherwise ]

with L_frame the frame read bilinearly (as the pipeline reads it) and F the fill's radiance, the
same F whose lobe integrals make the fill's X (camlight.extrapolation): a constant for
``average`` and ``constant``, the frame's nearest border pixel for ``border``, an elevation
profile for ``elevation``, the predicted order-2 SH (floored as the fill floors it) for
``prior``. Filtering R with the diffuse and glossy lobes gives back the estimate's diffuse and
glossy maps (tests/test_radiance.py states by how much: the fills' X(d) integrate F over the
whole lobe where R holds it only on the unseen part).

256 x 128 pixels are 1.4 degrees wide, about a tenth of the glossy lobe's half width (12
degrees at the half maximum of cos^32): enough for the maps and a GGX chain down to roughness
~0.1, and small enough to write ten times a second. Larger: `height`.
"""

from __future__ import annotations

import functools
import math
from typing import Callable

import cv2
import numpy as np

from .camera import Camera
from .envmap import EnvMap
from .errors import UsageError
from .extrapolation import (PRIOR_FLOOR, sample_elevation_profile, sample_features,
                            shipped_prior)
from .projections import get_projection
from .sh import sh_basis

__all__ = ["FILL_RADIANCE", "RADIANCE_HEIGHT", "SUPERSAMPLE", "fill_radiance",
           "radiance_map"]

#: rows of the lat-long radiance map (twice as many columns)
RADIANCE_HEIGHT = 128
#: sub-directions per pixel side
SUPERSAMPLE = 4

#: F(dirs (K, 3)) -> (K, 3) float32 linear RGB
FillRadiance = Callable[[np.ndarray], np.ndarray]


class _Grid:
    """Per camera and size: the sub-directions, where the frame is read at each (or -16 where
    the camera does not see it), the border pixel read there instead, and the seen share."""

    def __init__(self, camera: Camera, height: int):
        ss = SUPERSAMPLE
        h, w = height, 2 * height
        latlong = get_projection("latlong")
        sub, _ = latlong.pixel_directions(h * ss, w * ss)
        rows, cols, seen = camera.direction_to_pixel(sub)
        cw, ch = camera.width, camera.height
        self.map_x = np.where(seen, np.clip(cols, 0, cw - 1), -16).astype(np.float32)
        self.map_y = np.where(seen, np.clip(rows, 0, ch - 1), -16).astype(np.float32)
        self._camera, self._height = camera, height
        self.seen_fraction = seen.reshape(h, ss, w, ss).mean(axis=(1, 3)).astype(np.float32)
        self.dirs, _ = latlong.pixel_directions(h, w)
        self.shape = (h, w)

    @functools.cached_property
    def border(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) remap tables of the border pixel read at the unseen sub-directions (a border
        fill's): built only where one asks."""
        ss, h = SUPERSAMPLE, self._height
        sub, _ = get_projection("latlong").pixel_directions(h * ss, 2 * h * ss)
        seen = self._camera.direction_to_pixel(sub)[2]
        b_rows, b_cols = self._camera.border_pixel(sub)
        return (np.where(seen, -16, b_cols).astype(np.float32),
                np.where(seen, -16, b_rows).astype(np.float32))


@functools.lru_cache(maxsize=4)
def _grid(camera: Camera, height: int) -> _Grid:
    return _Grid(camera, height)


def _area_mean(sub_rgb: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The mean of each SUPERSAMPLE x SUPERSAMPLE block (INTER_AREA at an integer factor)."""
    h, w = shape
    return cv2.resize(sub_rgb, (w, h), interpolation=cv2.INTER_AREA)


def radiance_map(pipeline, frame, estimate=None, height: int = RADIANCE_HEIGHT) -> EnvMap:
    """The full-sphere radiance of `pipeline`'s estimate of `frame`: a lat-long EnvMap
    (height x 2 height, float32, linear RGB in the frame's units).

    Parameters
    ----------
    pipeline : the camlight.pipeline.Pipeline that made (or makes) the estimate; its camera and
        fill say what was seen and what fills the rest.
    frame : what the estimate was made from (the linear frame (H, W, 3), or what the
        pipeline's first frame stage takes).
    estimate : that estimate (its filter result serves the fills that read it, e.g.
        ``average``); None filters the frame again.
    height : rows of the map (default RADIANCE_HEIGHT, 128).

    Returns
    -------
    EnvMap : lat-long (height, 2 height, 3) float32; each pixel is the seen share of its
        SUPERSAMPLE^2 sub-directions read from the frame (bilinear) plus the unseen share
        filled with F (or, for a border fill, the frame's border pixel).
    """
    projected = pipeline.project(frame)
    filtered = estimate.filtered if estimate is not None else \
        pipeline.filter_projected(projected)
    linear = projected.frame
    grid = _grid(pipeline.camera, int(height))
    seen_part = _area_mean(cv2.remap(linear, grid.map_x, grid.map_y, cv2.INTER_LINEAR,
                                     borderMode=cv2.BORDER_CONSTANT, borderValue=0), grid.shape)
    fill = fill_radiance(pipeline, projected, filtered)
    if fill is None:  # a prefill (border) fill: the frame's border pixel, per sub-direction
        unseen_part = _area_mean(cv2.remap(linear, *grid.border,
                                           cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                                           borderValue=0), grid.shape)
    else:
        f = np.asarray(fill(grid.dirs.reshape(-1, 3)), np.float32).reshape(grid.shape + (3,))
        unseen_part = (1.0 - grid.seen_fraction)[..., None] * f
    return EnvMap((seen_part + unseen_part).astype(np.float32), "latlong")


def fill_radiance(pipeline, projected, filtered) -> FillRadiance | None:
    """F, the radiance the pipeline's fill gives the unseen directions of this frame, as a
    function of directions; None for a fill that completes the frame from its border.

    A fill states its own F with a method ``radiance(seen, filtered, dirs) -> (K, 3)``;
    camlight's fills are in FILL_RADIANCE.

    Parameters
    ----------
    pipeline : the camlight.pipeline.Pipeline whose ``fill`` is asked.
    projected : that pipeline's projection of the frame (`Pipeline.project`).
    filtered : the filter result of it (`Pipeline.filter_projected`).

    Returns
    -------
    callable or None : F(dirs (K, 3) world unit directions) -> (K, 3) float32 linear RGB;
        None for a prefill (border) fill.

    Raises
    ------
    UsageError
        If the fill has neither a ``radiance`` method nor an entry in FILL_RADIANCE.
    """
    fill = pipeline.fill
    own = getattr(fill, "radiance", None)
    if callable(own):
        return lambda dirs: own(projected.seen, filtered, dirs)
    if fill.prefill:
        return None
    make = FILL_RADIANCE.get(fill.name)
    if make is None:
        raise UsageError(f"fill {fill.name!r} states no radiance (a radiance(seen, filtered, "
                         f"dirs) method); fills with one: {', '.join(FILL_RADIANCE)}")
    return make(fill, projected.seen, filtered)


def _constant(fill, seen, filtered) -> FillRadiance:
    x, _ = fill.values(seen, filtered)
    x = np.asarray(x, np.float32).reshape(3)
    return lambda dirs: np.broadcast_to(x, (len(dirs), 3))


def _elevation(fill, seen, filtered) -> FillRadiance:
    profile = np.asarray(sample_elevation_profile(seen), np.float32)
    bins = profile.shape[0]

    def by_elevation(dirs):
        elev = np.arcsin(np.clip(dirs[:, 1], -1, 1))
        return profile[np.clip(((elev + math.pi / 2) / math.pi * bins).astype(int), 0,
                               bins - 1)]
    return by_elevation


def _prior(fill, seen, filtered) -> FillRadiance:
    prior = fill.prior if fill.prior is not None else shipped_prior()
    features = sample_features(seen)
    coeffs = prior.coefficients(*features)  # (9, 3) radiance SH of F
    floor = np.maximum(PRIOR_FLOOR * np.asarray(features[1]), 0.0).astype(np.float32)
    return lambda dirs: np.maximum(sh_basis(dirs) @ coeffs, floor).astype(np.float32)


#: F of camlight's fills, by name: (fill, seen, filtered) -> F(dirs)
FILL_RADIANCE: dict[str, Callable] = {"average": _constant, "constant": _constant,
                                      "elevation": _elevation, "prior": _prior}
