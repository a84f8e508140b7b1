"""Radiance accumulation of a room sweep onto a lat-long map (camlight.merge does the merge).

Every registered frame is reduced to about the map's resolution (an area average of its linear
radiance, re-encoded to codes so that camlight.merge's trust weights and clipping rule apply;
a reduced pixel that covers any clipped pixel counts as clipped, with the area mean of its
clipped linear values as its floor: a true lower bound of its radiance), then pulled onto the map
pixels it covers (nearest reduced pixel; the rotation of the frame picks them) and added to a
`RadianceAccumulator` at the frame's gain. The gain (per channel: exposure and white balance)
comes from the frame's overlap with what is already accumulated (`relative_gain`), so the map
stays in the units of the home frame (gain 1), whatever the auto exposure did.

Map: lat-long (docs/conventions.md), `rows` x 2 `rows`, in the home pose's world frame. The
default 128 rows (1.4 degrees a pixel) is what the lighting resolves: the glossy lobe (Phong
32) is about 20 degrees wide and the evaluation's truth is computed on the same grid; a pixel
four times smaller costs four times as much per frame and changes no figure we measured.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import cv2
import numpy as np

from ..camera import Camera
from ..colour import SRGB_DECODE_LUT, linear_to_srgb
from ..merge import CLIP_CODE, RadianceAccumulator, relative_gain, trust_weights
from ..projections import get_projection
from ..response import ResponseCurve
from .registration import vignetting_falloff

__all__ = ["ReducedFrame", "RoomAccumulator", "coverage_figures"]

_DECODE = SRGB_DECODE_LUT.astype(np.float32)


def coverage_figures(seen: np.ndarray) -> dict[str, float]:
    """Coverage of a lat-long `seen` mask (H, W) (or weights in [0, 1]): the seen fraction of
    the sphere (solid angle), and of the diffuse (cosine) weight about the home view axis +z,
    the hemisphere a viewer's object faces.

    Parameters
    ----------
    seen : (H, W) bool mask or weights in [0, 1] over a lat-long map (docs/conventions.md).

    Returns
    -------
    dict : {"sphere": fraction of 4 pi sr seen, "view_diffuse": seen share of the cosine
        weight max(0, w_z) dw}, both in [0, 1].

    Examples
    --------
    The front half of the map (|phi| < 90 degrees: the hemisphere about +z) is half the sphere
    and all of the cosine lobe about +z:

    >>> seen = np.zeros((64, 128), bool)
    >>> seen[:, 32:96] = True
    >>> {k: round(v, 6) for k, v in coverage_figures(seen).items()}
    {'sphere': 0.5, 'view_diffuse': 1.0}
    """
    h, w = seen.shape
    ll = get_projection("latlong")
    omega = ll.solid_angles(h, w)
    dirs, _ = ll.pixel_directions(h, w)
    s = np.asarray(seen, np.float64)
    cos = np.maximum(dirs[..., 2], 0.0) * omega
    return {"sphere": float((omega * s).sum() / omega.sum()),
            "view_diffuse": float((cos * s).sum() / cos.sum())}


class ReducedFrame(NamedTuple):
    """A frame reduced to about the map's resolution (`RoomAccumulator.reduce`).

    Attributes
    ----------
    codes : (h, w, 3) uint8 sRGB codes; 255 in every channel where any pixel under the reduced
        pixel clipped.
    hot : (m,) int32 flat indices of those clipped reduced pixels.
    floor : (m, 3) float32 their area-mean linear value, clipped pixels counted at 1: a lower
        bound of the radiance there (the code 255 alone would claim the whole reduced pixel
        at least 1, more than a small lamp inside it proves).
    """

    codes: np.ndarray
    hot: np.ndarray
    floor: np.ndarray

    @classmethod
    def of_codes(cls, codes: np.ndarray) -> "ReducedFrame":
        """Codes already at the reduced size: every clipped code's floor is its own value.

        Parameters
        ----------
        codes : (h, w, 3) uint8 sRGB codes.

        Returns
        -------
        ReducedFrame
        """
        codes = np.ascontiguousarray(codes, np.uint8)
        hot = np.flatnonzero((codes >= CLIP_CODE).any(axis=-1)).astype(np.int32)
        return cls(codes, hot, _DECODE[codes.reshape(-1, 3)[hot]])

    def floors(self) -> np.ndarray:
        """(h w, 3) float32 linear floor of every reduced pixel (the decoded code where nothing
        clipped).

        Returns
        -------
        (h w, 3) float32 linear RGB, flat in row-major order.
        """
        out = _DECODE[self.codes.reshape(-1, 3)]
        out[self.hot] = self.floor
        return out


@dataclass(frozen=True)
class _Geometry:
    dirs: np.ndarray          # (N, 3) float32 map pixel directions
    sample_camera: Camera     # the reduced frame's camera
    cos_limit: float          # map pixels farther than this from the axis cannot be in view


class RoomAccumulator:
    """Frames in (8-bit codes and world_from_camera), a lat-long room map out.

    Parameters
    ----------
    camera : the webcam at the home pose (its orientation is ignored).
    rows : map height; the map is rows x 2 rows.
    vignetting : the lens's vignetting exponent c (camlight.room.registration.
        vignetting_falloff: V = (1 + x^2 + y^2)^-c), divided out of every frame (0: none).
    response : the camera's response curve the full frames' codes are decoded by
        (camlight.response; None: sRGB). The reduced frames are re-encoded in sRGB whatever
        it is, so that everything after `reduce` reads them the one way.
    """

    def __init__(self, camera: Camera, rows: int = 128, vignetting: float = 0.0,
                 response: ResponseCurve | None = None):
        self.camera = replace(camera, yaw_rad=0.0, pitch_rad=0.0, roll_rad=0.0)
        self.rows = int(rows)
        self.shape = (self.rows, 2 * self.rows)
        ll = get_projection("latlong")
        dirs, _ = ll.pixel_directions(*self.shape)
        px = 2 * math.pi / self.shape[1]
        sw = max(int(math.ceil(camera.fov_x_eff / px * 1.25)), 4)
        sh = max(int(round(sw * camera.height / camera.width)), 3)
        sample = self.camera.with_size(min(sw, camera.width), min(sh, camera.height))
        # the corner farthest from the axis (a principal point off the centre moves it)
        corners = sample.pixel_to_direction(np.array([0.0, 0.0, 1.0, 1.0]) * (sample.height - 1),
                                            np.array([0.0, 1.0, 0.0, 1.0]) * (sample.width - 1))
        half_diag = math.acos(float(np.clip(corners[:, 2].min(), -1, 1))) \
            if camera.lens.corners_bound_view else math.pi
        self.geometry = _Geometry(dirs.reshape(-1, 3).astype(np.float32), sample,
                                  math.cos(min(half_diag + 2 * px, math.pi)))
        self.merge = RadianceAccumulator(self.shape)
        self.gains: list[np.ndarray] = []
        self.vignetting = float(vignetting)
        self.response = response if response is not None else ResponseCurve()
        #: the camera's codes -> linear values (the sRGB table unless a curve is known)
        self._decode = self.response.table()
        rr, cc = np.meshgrid(np.arange(sample.height), np.arange(sample.width), indexing="ij")
        #: (h w, 1) the vignetting V of every reduced pixel, or None
        self._vignette = np.exp(-self.vignetting * vignetting_falloff(sample, rr, cc)
                                ).reshape(-1, 1) if self.vignetting else None

    @property
    def sample_size(self) -> tuple[int, int]:
        """(width, height) frames are reduced to before accumulation."""
        cam = self.geometry.sample_camera
        return cam.width, cam.height

    def reduce(self, codes: np.ndarray) -> ReducedFrame:
        """A full frame's codes (H, W, 3) uint8 -> the reduced frame: the area average of the
        linear radiance, re-encoded; 255 where any pixel clipped, with its floor.

        Parameters
        ----------
        codes : (H, W, 3) uint8 codes of the full frame, in the camera's response (already at
            `sample_size` with an sRGB camera: kept).

        Returns
        -------
        ReducedFrame : at `sample_size`.
        """
        w, h = self.sample_size
        codes = np.ascontiguousarray(codes)
        if codes.shape[:2] == (h, w) and self.response.is_srgb:
            return ReducedFrame.of_codes(codes.copy())
        lin = cv2.LUT(codes, self._decode)
        small = cv2.resize(lin, (w, h), interpolation=cv2.INTER_AREA)
        below = cv2.inRange(codes, (0, 0, 0), (CLIP_CODE - 1,) * 3)  # 255 where none clipped
        hot = cv2.resize(below, (w, h), interpolation=cv2.INTER_AREA) < 255
        out = np.clip(np.round(linear_to_srgb(np.clip(small, 0.0, 1.0)) * 255.0), 0, 255
                      ).astype(np.uint8)
        out[hot] = 255
        flat = np.flatnonzero(hot).astype(np.int32)
        return ReducedFrame(out, flat, small.reshape(-1, 3)[flat].astype(np.float32))

    def footprint(self, world_from_camera: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(flat map indices, flat reduced-frame pixel indices) of the map pixels a frame at
        this rotation sees.

        Parameters
        ----------
        world_from_camera : (3, 3) rotation of the frame's camera (camera to home world frame).

        Returns
        -------
        map_index, pixel_index : (k,) intp each, the nearest reduced pixel of each map pixel.
        """
        g = self.geometry
        r = np.asarray(world_from_camera, np.float32)
        near = np.nonzero(g.dirs @ r[:, 2] > g.cos_limit)[0]
        cam_dirs = g.dirs[near] @ r  # R^T w, as rows
        rows, cols, valid = g.sample_camera.direction_to_pixel(cam_dirs)
        rows = np.clip(np.round(rows[valid]), 0, g.sample_camera.height - 1).astype(np.intp)
        cols = np.clip(np.round(cols[valid]), 0, g.sample_camera.width - 1).astype(np.intp)
        return near[valid], rows * g.sample_camera.width + cols

    def add(self, reduced: ReducedFrame | np.ndarray, world_from_camera: np.ndarray,
            gain: np.ndarray | None = None, weight: float = 1.0) -> np.ndarray:
        """Accumulate one reduced frame (see `reduce`; plain codes at the reduced size are
        taken as they are); the gain is estimated from the overlap unless given.

        Parameters
        ----------
        reduced : the reduced frame, or its (h, w, 3) uint8 codes at `sample_size`.
        world_from_camera : (3, 3) rotation of the frame's camera in the home world frame.
        gain : (3,) or scalar gain relative to the home frame, or None to estimate it
            (`relative_gain` against the map so far; the first frame gets 1, a frame that
            overlaps too little the previous frame's gain).
        weight : the frame's weight in the merge (> 0; less for a blurred frame).

        Returns
        -------
        (3,) float64 : the gain used, per channel.
        """
        if not isinstance(reduced, ReducedFrame):
            reduced = ReducedFrame.of_codes(reduced)
        index, pix = self.footprint(world_from_camera)
        codes = reduced.codes.reshape(-1, 3)[pix]
        v = None if self._vignette is None else self._vignette[pix]
        if gain is None:
            gain = self._gain(index, codes, v)
        gain = np.asarray(gain, np.float64) * np.ones(3)
        if index.size:
            floor = reduced.floors()[pix] if reduced.hot.size else None
            self.merge.add(index, codes, gain if v is None else gain * v, floor=floor,
                           weight=weight)
        self.gains.append(gain)
        return gain

    def _gain(self, index: np.ndarray, codes: np.ndarray, vignette: np.ndarray | None
              ) -> np.ndarray:
        if not self.gains:
            return np.ones(3)  # the home frame defines the units
        prev = self.gains[-1]
        ref, ref_w = self.merge.radiance_at(index)
        seen = ref_w.min(axis=-1) > 0
        if np.count_nonzero(seen) < 50:
            return prev
        c = codes[seen]
        lin = _DECODE[c] if vignette is None else _DECODE[c] / vignette[seen]
        g = relative_gain(lin, trust_weights(c), ref[seen], ref_w[seen])
        return prev if g is None else g

    def coverage(self) -> dict[str, float]:
        """`coverage_figures` of the pixels seen so far.

        Returns
        -------
        dict : {"sphere", "view_diffuse"} fractions in [0, 1].
        """
        return coverage_figures(self.merge.seen)
