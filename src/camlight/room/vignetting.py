"""A sweep camera's vignetting from the same points seen at different distances from the
frame's centre (the matches of `camlight.room.matches`; docs/camera.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from ..camera import Camera
from ..colour import SRGB_DECODE_LUT, luminance
from ..errors import InputError
from .matches import FrameMatches

__all__ = ["Vignetting", "estimate_vignetting"]


@dataclass(frozen=True)
class Vignetting:
    """A radial vignetting law, V(rho) = exp(w1 rho^2 + w2 rho^4), rho the distance from the
    principal point over the half-diagonal (1 at the frame's corners).

    Attributes
    ----------
    w1, w2 : the law's coefficients.
    points : the matched points it was fitted to.
    """

    w1: float
    w2: float
    points: int

    @property
    def corner_falloff(self) -> float:
        """V(1): the corners' brightness relative to the centre (0.7: 30% vignetting)."""
        return math.exp(self.w1 + self.w2)

    def factor(self, camera: Camera, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """V at pixels of `camera`'s frame (what a frame's linear values are multiplied by).

        Parameters
        ----------
        camera : the camera (its principal point and size).
        rows, cols : (...) pixel coordinates.

        Returns
        -------
        numpy.ndarray : (...) float64 factors, 1 at the principal point.
        """
        rho2 = _rho2(camera, np.asarray(rows, np.float64), np.asarray(cols, np.float64))
        return np.exp(self.w1 * rho2 + self.w2 * rho2 * rho2)


def _rho2(camera: Camera, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    half_diag2 = (camera.width ** 2 + camera.height ** 2) / 4.0
    return ((cols - camera.cx) ** 2 + (rows - camera.cy) ** 2) / half_diag2


def estimate_vignetting(frames: Sequence[np.ndarray], matches: Sequence[FrameMatches],
                        camera: Camera) -> Vignetting:
    """The vignetting of a sweep's camera from the same points seen at different distances
    from the frame's centre (the overlaps of `track_matches`).

    A point of radiance L seen in frames a and b reads g_a V(rho_a) L and g_b V(rho_b) L, with
    g the frames' gains (auto exposure): log of their ratio = log(g_a / g_b) + w1 (rho_a^2 -
    rho_b^2) + w2 (rho_a^4 - rho_b^4). The gains are removed per pair (its mean), w1 and w2
    fitted by least squares on the luminance of the 8-bit codes decoded by sRGB (3 x 3 box
    averages, codes 12-240 in every channel), refitted twice without residuals beyond 3 robust
    standard deviations.

    Parameters
    ----------
    frames : the sweep's frames, (H, W, 3) uint8 sRGB RGB codes.
    matches : their matched points (`track_matches`).
    camera : the sweep's camera (its principal point and size).

    Returns
    -------
    Vignetting

    Raises
    ------
    InputError : fewer than 200 usable matched points.
    """
    d_all, x1_all, x2_all, group = [], [], [], []
    blurred: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def sample(i: int, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if i not in blurred:
            codes = np.ascontiguousarray(frames[i])
            lin = luminance(SRGB_DECODE_LUT[codes]).astype(np.float32)
            ok = cv2.inRange(codes, (12, 12, 12), (240, 240, 240))
            blurred[i] = (cv2.blur(lin, (3, 3)), cv2.erode(ok, np.ones((3, 3), np.uint8)) > 0)
            for old in [k for k in blurred if k < i - 16]:
                del blurred[old]
        lin, ok = blurred[i]
        at = np.clip(np.round(pts), 0, [lin.shape[1] - 1, lin.shape[0] - 1]).astype(np.intp)
        return lin[at[:, 1], at[:, 0]], ok[at[:, 1], at[:, 0]]

    for g, m in enumerate(sorted(matches, key=lambda m: m.frame_b)):
        la, oka = sample(m.frame_a, m.points_a)
        lb, okb = sample(m.frame_b, m.points_b)
        use = oka & okb & (la > 0) & (lb > 0)
        if np.count_nonzero(use) < 5:
            continue
        ra = _rho2(camera, m.points_a[use, 1], m.points_a[use, 0])
        rb = _rho2(camera, m.points_b[use, 1], m.points_b[use, 0])
        d_all.append(np.log(la[use]) - np.log(lb[use]))
        x1_all.append(ra - rb)
        x2_all.append(ra * ra - rb * rb)
        group.append(np.full(np.count_nonzero(use), g))
    if not d_all or sum(len(d) for d in d_all) < 200:
        raise InputError("too few matched points in the sweep's overlaps to measure its "
                         "vignetting")
    d, x1, x2, grp = (np.concatenate(v) for v in (d_all, x1_all, x2_all, group))
    keep = np.ones(d.size, bool)
    w = np.zeros(2)
    for _ in range(3):
        # remove each pair's gain: subtract the pair's means over the points kept
        dm, x1m, x2m = (np.zeros(d.size) for _ in range(3))
        for g in np.unique(grp):
            sel = grp == g
            k = sel & keep
            if not k.any():
                continue
            dm[sel], x1m[sel], x2m[sel] = d[k].mean(), x1[k].mean(), x2[k].mean()
        a = np.stack([x1 - x1m, x2 - x2m], axis=-1)
        w, *_ = np.linalg.lstsq(a[keep], (d - dm)[keep], rcond=None)
        res = (d - dm) - a @ w
        robust = 1.4826 * float(np.median(np.abs(res[keep])))
        keep = np.abs(res) < 3.0 * max(robust, 1e-3)
    return Vignetting(float(w[0]), float(w[1]), int(np.count_nonzero(keep)))
