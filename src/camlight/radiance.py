"""The estimate's full-sphere radiance: what the camera saw, and the fill everywhere else.

`radiance_map(estimate)` gives the filled environment map an engine takes (cube faces,
GGX mips, SH, lights): a lat-long map (docs/conventions.md: centre +z, right toward -x), 256 x
128 by default, linear RGB in the frame's units. Each pixel is the mean radiance over its solid
angle, computed on a SUPERSAMPLE x SUPERSAMPLE grid of sub-directions:

    R(pixel) = (1/S) sum_s  [ L_frame(w_s)   if the camera sees w_s
                              F(w_s)         otherwise ]

with L_frame the frame read bilinearly (as the pipeline reads it) and F the fill's radiance, the
same F whose lobe integrals make the fill's X, stated by the fill itself (`Fill.radiance` in
camlight.extrapolation): a constant for ``average`` and ``constant``, the frame's nearest
border pixel for ``border``, an elevation profile for ``elevation``, the predicted order-2 SH
(floored as the fill floors it) for ``prior``. The estimate carries the frame, its seen
samples and its fill, so that no pipeline is asked and nothing is projected again.
Filtering R with the diffuse and glossy lobes gives back the estimate's diffuse and glossy maps
(tests/test_radiance.py states by how much: the fills' X(d) integrate F over the whole lobe
where R holds it only on the unseen part).

256 x 128 pixels are 1.4 degrees wide, about a tenth of the glossy lobe's half width (12
degrees at the half maximum of cos^32): enough for the maps and a GGX chain down to roughness
~0.1, and small enough to write ten times a second. Larger: `height`.
"""

from __future__ import annotations

import functools

import cv2
import numpy as np

from .camera import Camera
from .envmap import EnvMap
from .errors import UsageError
from .projections import get_projection

__all__ = ["RADIANCE_HEIGHT", "SUPERSAMPLE", "radiance_map"]

#: rows of the lat-long radiance map (twice as many columns)
RADIANCE_HEIGHT = 128
#: sub-directions per pixel side
SUPERSAMPLE = 4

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


def radiance_map(estimate, height: int = RADIANCE_HEIGHT) -> EnvMap:
    """The full-sphere radiance of an estimate: a lat-long EnvMap (height x 2 height,
    float32, linear RGB in the frame's units).

    Parameters
    ----------
    estimate : the camlight.pipeline.Estimate (as `Pipeline.process` or `Pipeline.estimate`
        made it): its frame, seen samples and fill say what was seen and what fills the rest,
        its camera where the frame lands, its filter result what the fills read (e.g.
        ``average``'s L_avg).
    height : rows of the map (default RADIANCE_HEIGHT, 128).

    Returns
    -------
    EnvMap : lat-long (height, 2 height, 3) float32; each pixel is the seen share of its
        SUPERSAMPLE^2 sub-directions read from the frame (bilinear) plus the unseen share
        filled with F (`Fill.radiance`; for a border fill, the frame's border pixel).

    Raises
    ------
    UsageError
        For an estimate that does not carry its frame, seen samples and fill (one built by
        hand), or a fill that states no radiance.
    """
    if estimate.frame is None or estimate.seen is None or estimate.fill is None:
        raise UsageError("estimate: it does not carry its frame, seen samples and fill; "
                         "expected one made by Pipeline.process or Pipeline.estimate",
                         param="estimate")
    frame = estimate.frame
    linear = getattr(frame, "linear", frame)  # an 8-bit EncodedFrame is decoded here
    grid = _grid(estimate.camera, int(height))
    seen_part = _area_mean(cv2.remap(linear, grid.map_x, grid.map_y, cv2.INTER_LINEAR,
                                     borderMode=cv2.BORDER_CONSTANT, borderValue=0), grid.shape)
    f = estimate.fill.radiance(estimate.seen, estimate.filtered, grid.dirs.reshape(-1, 3))
    if f is None:  # a prefill (border) fill: the frame's border pixel, per sub-direction
        unseen_part = _area_mean(cv2.remap(linear, *grid.border,
                                           cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                                           borderValue=0), grid.shape)
    else:
        f = np.asarray(f, np.float32).reshape(grid.shape + (3,))
        unseen_part = (1.0 - grid.seen_fraction)[..., None] * f
    return EnvMap((seen_part + unseen_part).astype(np.float32), "latlong")
