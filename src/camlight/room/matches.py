"""Matched pixels between the frames of a sweep (`camlight.room.selfcal`, step 1): Shi-Tomasi
corners tracked with pyramidal Lucas-Kanade, checked forward and backward, on the
registration's exposure-invariant tracking image.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from ..camera import Camera
from .registration import RegistrationOptions, RotationTracker

__all__ = ["FrameMatches", "track_matches"]

#: Lucas-Kanade settings of the matches (as the tracker's, on the full frame); maxLevel is
#: that of a frame 320 wide (`_pyramid_levels` adds one per doubling of the width)
_LK = dict(winSize=(15, 15), maxLevel=3,
           criteria=(cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01))


def _pyramid_levels(width: int) -> int:
    """The Lucas-Kanade pyramid's levels for frames `width` pixels wide: the tracker's 3 at
    320 (a reach of about 60 pixels, a fifth of the frame), one more per doubling, so that the
    coarsest level is about 40 pixels wide at every size and a turn moves corners by the same
    fraction of the frame it can follow. At 3 levels a 640 x 480 frame reached a tenth of its
    width, and the default sweep turns corners by up to about 45 pixels a frame there: the
    shipped room's sweep matched 34 pairs of frames, the aperture found 0.52 degrees off; at
    4 levels 84 pairs, 0.07 degrees."""
    return 3 + max(0, int(round(math.log2(max(width, 1) / 320.0))))


@dataclass(frozen=True, eq=False)
class FrameMatches:
    """The same points seen in two frames of a sweep.

    Attributes
    ----------
    frame_a, frame_b : the frames' indices in the sweep.
    points_a, points_b : (k, 2) float64 pixel positions (x = col, y = row; pixel centres at
        whole numbers) in frame a and frame b.
    """

    frame_a: int
    frame_b: int
    points_a: np.ndarray
    points_b: np.ndarray


def track_matches(frames: Sequence[np.ndarray], *, every: int = 3, spans: Sequence[int] = (4, 8),
                  corners: int = 150, min_points: int = 20) -> list[FrameMatches]:
    """Matched pixels between frames of a sweep (module docstring, step 1).

    Parameters
    ----------
    frames : the sweep's frames, (H, W, 3) uint8 sRGB RGB codes, in order.
    every : a fresh set of corners every `every` frames.
    spans : the frame gaps at which each set's surviving corners are recorded as a pair.
    corners : Shi-Tomasi corners per set.
    min_points : pairs with fewer surviving points are left out.

    Returns
    -------
    list of FrameMatches
    """
    if not frames:
        return []
    h, w = frames[0].shape[:2]
    lk = dict(_LK, maxLevel=_pyramid_levels(w))
    tracker = RotationTracker(Camera.from_degrees(w, h, 60.0, 45.0),
                              RegistrationOptions(track_width=w))
    min_distance = max(w / 40.0, 4.0)
    greys: dict[int, np.ndarray] = {}
    trackable: dict[int, np.ndarray] = {}

    erode = np.ones((5, 5), np.uint8)

    def grey(i: int) -> np.ndarray:
        if i not in greys:
            greys[i] = tracker.grey(frames[i])
            # corners at the edge of a clipped region move with the exposure: not tracked
            unclipped = cv2.inRange(np.ascontiguousarray(frames[i]), (0, 0, 0), (240,) * 3)
            trackable[i] = cv2.erode(unclipped, erode) > 0
            for old in [k for k in greys if k < i - max(spans) - 1]:
                del greys[old], trackable[old]
        return greys[i]

    span = max(spans)
    out: list[FrameMatches] = []
    for start in range(0, len(frames) - min(spans), every):
        g0 = grey(start)
        mask = trackable[start].astype(np.uint8)
        p0 = cv2.goodFeaturesToTrack(g0, corners, 0.01, min_distance, blockSize=5, mask=mask)
        if p0 is None or len(p0) < min_points:
            continue
        p0 = p0.reshape(-1, 2).astype(np.float32)
        cur = p0.copy()
        alive = np.ones(len(p0), bool)
        prev = g0
        for step in range(1, span + 1):
            j = start + step
            if j >= len(frames) or not alive.any():
                break
            g = grey(j)
            pts = cur[alive].reshape(-1, 1, 2)
            p1, st, _ = cv2.calcOpticalFlowPyrLK(prev, g, pts, None, **lk)
            pb, stb, _ = cv2.calcOpticalFlowPyrLK(g, prev, p1, None, **lk)
            fb = np.linalg.norm((pb - pts).reshape(-1, 2), axis=1)
            p1 = p1.reshape(-1, 2)
            ok = (st.ravel() == 1) & (stb.ravel() == 1) & (fb < 0.3) & \
                (p1[:, 0] >= 0) & (p1[:, 0] <= w - 1) & (p1[:, 1] >= 0) & (p1[:, 1] <= h - 1)
            at = np.clip(np.round(p1), 0, [w - 1, h - 1]).astype(np.intp)
            ok &= trackable[j][at[:, 1], at[:, 0]]
            idx = np.flatnonzero(alive)
            cur[idx[ok]] = p1[ok]
            alive[idx[~ok]] = False
            prev = g
            if step in spans and np.count_nonzero(alive) >= min_points:
                out.append(FrameMatches(start, j, p0[alive].astype(np.float64),
                                        cur[alive].astype(np.float64)))
    return out


