"""The lights of a room map: its clipped pixels grouped into lights (`clipped_lights`), and
the pixel-neighbourhood helpers the profile estimate reads. Re-exported by
camlight.room.highlights, whose laws raise them.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..projections import get_projection

#: clipped map pixels closer than this (degrees) are one light
GROUP_DEG = 28.0
#: a light of fewer map pixels is a glint, left at its floor: of the isolated one-pixel clipped
#: spots of the 19 panoramas' sweeps (true rotations), 21 of 25 hold 0.5-1.4 times their
#: floor's energy; blender_interior's sun in the bracketed sweep holds 3.8 times (13% of the
#: scene), three others 4-7 times (under 0.4% of theirs)
MIN_PIXELS = 2


@dataclass(frozen=True)
class ClippedLight:
    """One group of clipped map pixels (`clipped_lights`).

    Attributes
    ----------
    mask : (H, W) bool, the group's pixels of the lat-long map.
    solid_angle_sr : their solid angle, steradians.
    direction : (3,) unit direction toward the light, world frame: the floor-energy-weighted
        mean of its pixels' directions.
    """

    mask: np.ndarray
    solid_angle_sr: float
    direction: np.ndarray


def clipped_lights(clipped: np.ndarray, radiance: np.ndarray, group_deg: float = GROUP_DEG,
                   min_pixels: int = 1) -> list[ClippedLight]:
    """The lights of a lat-long map: `clipped` (H, 2H) bool (a channel clipped every time),
    `radiance` (H, 2H, 3) its floors; pixels within `group_deg` of each other are grouped, and
    a group of fewer than `min_pixels` map pixels is no light.

    The grouping wraps around the map's left and right edges (one meridian).

    Parameters
    ----------
    clipped : (H, 2H) bool, lat-long (docs/conventions.md).
    radiance : (H, 2H, 3) linear floors (they weight each light's direction).
    group_deg : pixels closer than about this (degrees) are one light: each pixel is grown by
        a square of half that size (in map rows' degrees) and touching groups join.
    min_pixels : the fewest map pixels of a light.

    Returns
    -------
    list of ClippedLight : in label order; empty when nothing clipped.

    Examples
    --------
    Two clipped pixels on either side of the seam are one light:

    >>> clipped = np.zeros((16, 32), bool)
    >>> clipped[8, 0] = clipped[8, 31] = True
    >>> lights = clipped_lights(clipped, np.ones((16, 32, 3), np.float32))
    >>> len(lights), int(lights[0].mask.sum())
    (1, 2)
    """
    clipped = np.asarray(clipped, bool)
    h, w = clipped.shape
    if not clipped.any():
        return []
    ll = get_projection("latlong")
    omega = ll.solid_angles(h, w)
    dirs, _ = ll.pixel_directions(h, w)
    radius = max(int(round(group_deg / (180.0 / h) / 2)), 0)
    # the lat-long's left and right edges are one meridian: grow and label a copy padded with
    # the other edge's columns, then join the two labels every edge pixel got (its own, and its
    # copy's in the other side's padding)
    pad = radius + 1
    m = clipped.astype(np.uint8)
    wrapped = np.concatenate([m[:, -pad:], m, m[:, :pad]], axis=1)
    if radius:
        wrapped = cv2.dilate(wrapped, np.ones((2 * radius + 1, 2 * radius + 1), np.uint8))
    _, lab = cv2.connectedComponents(wrapped, connectivity=8)
    parent: dict[int, int] = {}

    def root(i: int) -> int:
        while parent.get(i, i) != i:
            i = parent[i]
        return i

    for copy_col, own_col in ((pad - 1, pad + w - 1), (pad + w, pad)):
        for a, b in zip(lab[:, copy_col], lab[:, own_col]):
            if a and b:
                ra, rb = root(int(a)), root(int(b))
                if ra != rb:
                    parent[max(ra, rb)] = min(ra, rb)
    labels = lab[:, pad:pad + w]
    if parent:
        table = np.arange(int(lab.max()) + 1)
        for i in range(table.size):
            table[i] = root(i)
        labels = table[labels]
    lum = np.asarray(radiance, np.float64).mean(axis=-1)
    out = []
    for j in np.unique(labels[clipped]):
        if j == 0:
            continue
        mask = clipped & (labels == j)
        if int(mask.sum()) < min_pixels:
            continue
        e = (lum * omega)[mask]
        d = (dirs[mask] * e[:, None]).sum(axis=0)
        n = float(np.linalg.norm(d))
        out.append(ClippedLight(mask, float(omega[mask].sum()),
                                d / n if n > 0 else dirs[mask][0]))
    return out



def _ring(mask: np.ndarray) -> np.ndarray:
    """The pixels 8-adjacent to `mask` (H, W) and not in it, across the seam."""
    m = np.asarray(mask, np.uint8)
    grown = cv2.dilate(np.concatenate([m[:, -1:], m, m[:, :1]], axis=1),
                       np.ones((3, 3), np.uint8))[:, 1:-1]
    return grown.astype(bool) & ~np.asarray(mask, bool)


def _component_holding(mask: np.ndarray, seed: np.ndarray) -> np.ndarray:
    """The 8-connected regions of `mask` (H, W) that hold a pixel of `seed`, across the seam
    (the map's left and right columns are neighbours)."""
    m = (np.asarray(mask, bool) | seed).astype(np.uint8)
    w = m.shape[1]
    wrapped = np.concatenate([m, m[:, :1]], axis=1)
    _, lab = cv2.connectedComponents(wrapped, connectivity=8)
    labels = set(np.unique(lab[:, :w][seed]).tolist()) - {0}
    joined = True
    while joined:  # labels meeting across the seam are one region
        joined = False
        for a, b in zip(lab[:, 0], lab[:, w]):
            if a and b and (a in labels) != (b in labels):
                labels |= {int(a), int(b)}
                joined = True
    return np.isin(lab[:, :w], list(labels))
