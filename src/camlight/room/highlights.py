"""Lights clipped in every frame of a sweep: their floors raised to a learned estimate.

A webcam's auto exposure meters the whole frame, so a lamp, the sun or a small bright window
stays clipped in every frame of a sweep: the merge knows only a floor, the largest lower bound
any frame gave (camlight.merge). On the project's 19 panoramas those floors hold 45-85% of the
true energy of the scenes with such lights and show 7-40% of it, which is most of what is left
of a room capture's error once the rotations are right (docs/room-capture.md).

No frame says how much brighter a clipped light is, so camlight estimates it from what lights
of that size are like. The clipped map pixels are grouped into lights (pixels closer than
`group_deg` to each other are one light: a cluster of clipped leaves or a window's panes is one
bright area, not many lamps), and each light's floor is multiplied by

    g(omega) = max(1, exp(a + b ln omega))

with omega the light's solid angle (steradians). On the panoramas the true energy over the
floor energy falls with size: 20-160 for a light of a few map pixels (the sun, a bulb), 4-12
for one of about 0.03 sr (a softbox), about 1 for a sky of 0.2 sr that barely clipped. `a` and
`b` are a least-squares fit of ln(true / floor) over the lights of simulated sweeps of the
panoramas (`fit_highlight_model`), weighted by the square root of each light's share of its
scene's energy (the large lights are what the lighting shows); g is never below 1: the floor is
a lower bound. The shipped fit is `camlight/data/highlight_model.json`; the sweep evaluation
refits it leaving each panorama out.

Only the channels that clipped every time are raised; the others were measured. A light of a
single map pixel, with no other clipped pixel near, is a glint and keeps its floor.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError
from ..io import data_file, write_json
from ..projections import get_projection

__all__ = ["ClippedLight", "HighlightModel", "HighlightSample", "ProfileEstimate", "clipped_lights",
           "fit_highlight_model", "highlight_samples"]

#: clipped map pixels closer than this (degrees) are one light
GROUP_DEG = 28.0
#: a light of fewer map pixels is a glint, left at its floor: on the 19 panoramas' sweeps every
#: isolated one-pixel clipped spot had a true energy at most its floor's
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


@dataclass(frozen=True)
class HighlightModel:
    """g(omega) = max(1, exp(intercept + slope ln omega)) (module docstring).

    Attributes
    ----------
    intercept, slope : a and b of the fit (omega in steradians).
    group_deg : the grouping distance of `clipped_lights`, degrees.
    trained_on : the panoramas the fit saw.
    min_pixels : lights of fewer map pixels keep their floor (glints).
    """

    intercept: float
    slope: float
    group_deg: float = GROUP_DEG
    trained_on: tuple[str, ...] = field(default_factory=tuple)
    min_pixels: int = MIN_PIXELS

    def gain(self, solid_angle_sr: float) -> float:
        """The factor a light of this solid angle (sr) gets over its floor, >= 1.

        Parameters
        ----------
        solid_angle_sr : the light's solid angle, steradians (floored at 1e-12).

        Returns
        -------
        float : g(omega) >= 1.

        Examples
        --------
        >>> model = HighlightModel(intercept=0.0, slope=-1.0)
        >>> model.gain(0.25), model.gain(4.0)
        (4.0, 1.0)
        """
        return max(1.0, math.exp(self.intercept + self.slope * math.log(max(solid_angle_sr,
                                                                            1e-12))))

    def apply(self, radiance: np.ndarray, clipped_channels: np.ndarray
              ) -> tuple[np.ndarray, list[dict]]:
        """Raise the clipped channels of a lat-long map. `radiance` (H, 2H, 3) float32 with
        floors where `clipped_channels` (H, 2H, 3) is True.

        Parameters
        ----------
        radiance : (H, 2H, 3) float32 linear lat-long map (not changed: a copy is raised).
        clipped_channels : (H, 2H, 3) bool, the channels that clipped every time.

        Returns
        -------
        radiance : (H, 2H, 3) float32, each light's clipped channels times its gain.
        records : one JSON-ready dict per light raised: direction (world, unit),
            solid_angle_sr, gain.
        """
        rad = np.array(radiance, np.float32, copy=True)
        cc = np.asarray(clipped_channels, bool)
        records = []
        for light in clipped_lights(cc.any(axis=-1), rad, self.group_deg, self.min_pixels):
            g = self.gain(light.solid_angle_sr)
            sel = light.mask[..., None] & cc
            rad[sel] *= np.float32(g)
            records.append({"direction": np.round(light.direction, 5).tolist(),
                            "solid_angle_sr": round(light.solid_angle_sr, 6),
                            "gain": round(g, 4)})
        return rad, records

    def summary(self) -> dict:
        """What a room map records of the model that raised its lights.

        Returns
        -------
        dict : kind ("law"), intercept, slope (rounded), group_deg, min_pixels.
        """
        return {"kind": "law", "intercept": round(self.intercept, 5),
                "slope": round(self.slope, 5), "group_deg": self.group_deg,
                "min_pixels": self.min_pixels}

    def to_dict(self) -> dict:
        """The model as JSON-ready values.

        Returns
        -------
        dict : intercept, slope, group_deg, min_pixels, trained_on (a list).
        """
        return {"intercept": self.intercept, "slope": self.slope, "group_deg": self.group_deg,
                "min_pixels": self.min_pixels, "trained_on": list(self.trained_on)}

    @classmethod
    def from_dict(cls, data: dict) -> "HighlightModel":
        """The model `to_dict` wrote (group_deg, trained_on, min_pixels optional).

        Parameters
        ----------
        data : a mapping with at least "intercept" and "slope".

        Returns
        -------
        HighlightModel

        Raises
        ------
        InputError
            If intercept or slope is missing, or a value is not a number.
        """
        try:
            return cls(float(data["intercept"]), float(data["slope"]),
                       float(data.get("group_deg", GROUP_DEG)),
                       tuple(str(n) for n in data.get("trained_on", ())),
                       int(data.get("min_pixels", MIN_PIXELS)))
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"a highlight model needs intercept and slope: {exc}") from None

    @classmethod
    def shipped(cls) -> "HighlightModel":
        """The fit on the project's 19 panoramas (docs/room-capture.md).

        Returns
        -------
        HighlightModel : read from the package's data/highlight_model.json.
        """
        return cls.from_dict(json.loads(data_file("highlight_model.json").read_text()))

    def save(self, path: str | Path) -> None:
        """Write `to_dict` as JSON (atomically).

        Parameters
        ----------
        path : the JSON file.
        """
        write_json(path, self.to_dict())


@dataclass(frozen=True)
class HighlightSample:
    """One clipped light of a simulated sweep, for the fit: where from, its solid angle (sr),
    the energies (radiance x solid angle, mean of RGB) of its floor and of the truth, and the
    truth's share of its scene's energy.

    Attributes
    ----------
    panorama : the panorama's name.
    solid_angle_sr : the light's solid angle, steradians.
    floor_energy, true_energy : sum of mean-RGB radiance x solid angle over the light, of the
        floors and of the truth.
    energy_share : true_energy over the truth's energy on the whole sphere.
    """

    panorama: str
    solid_angle_sr: float
    floor_energy: float
    true_energy: float
    energy_share: float


def highlight_samples(panorama: str, truth: np.ndarray, floors: np.ndarray,
                      clipped_channels: np.ndarray, group_deg: float = GROUP_DEG,
                      min_pixels: int = MIN_PIXELS) -> list[HighlightSample]:
    """The lights of one sweep's merged map `floors` (H, 2H, 3) against the true panorama
    `truth` (H, 2H, 3) in the same units and frame.

    Parameters
    ----------
    panorama : the panorama's name (kept in each sample).
    truth : (H, 2H, 3) linear truth radiance, lat-long.
    floors : (H, 2H, 3) the sweep's merged map (floors where clipped).
    clipped_channels : (H, 2H, 3) bool, the channels that clipped every time.
    group_deg, min_pixels : as for `clipped_lights`.

    Returns
    -------
    list of HighlightSample : the lights whose floor and true energy are both positive.

    Raises
    ------
    InputError
        If `truth` and `floors` differ in shape.
    """
    h, w = floors.shape[:2]
    if truth.shape != floors.shape:
        raise InputError(f"truth {truth.shape} and map {floors.shape} differ")
    omega = get_projection("latlong").solid_angles(h, w)
    t = np.asarray(truth, np.float64).mean(axis=-1) * omega
    f = np.asarray(floors, np.float64).mean(axis=-1) * omega
    total = max(float(t.sum()), 1e-30)
    out = []
    for light in clipped_lights(np.asarray(clipped_channels).any(axis=-1), floors, group_deg,
                                min_pixels):
        fe, te = float(f[light.mask].sum()), float(t[light.mask].sum())
        if fe > 0 and te > 0:
            out.append(HighlightSample(panorama, light.solid_angle_sr, fe, te, te / total))
    return out


def fit_highlight_model(samples: list[HighlightSample], group_deg: float = GROUP_DEG
                        ) -> HighlightModel:
    """Weighted least squares of ln(true / floor) on (1, ln omega) (module docstring).

    Each light's row is scaled by sqrt(energy share) + 1e-3.

    Parameters
    ----------
    samples : the lights of the training sweeps.
    group_deg : the grouping distance they were found with (kept in the model).

    Returns
    -------
    HighlightModel : ``trained_on`` the samples' panoramas, sorted.

    Raises
    ------
    InputError
        For fewer than 2 samples.
    """
    if len(samples) < 2:
        raise InputError(f"fitting the highlight model needs at least 2 clipped lights, got "
                         f"{len(samples)}")
    x = np.array([[1.0, math.log(s.solid_angle_sr)] for s in samples])
    y = np.array([math.log(s.true_energy / s.floor_energy) for s in samples])
    wt = np.sqrt([s.energy_share for s in samples]) + 1e-3
    coef, *_ = np.linalg.lstsq(x * wt[:, None], y * wt, rcond=None)
    names = tuple(sorted({s.panorama for s in samples}))
    return HighlightModel(float(coef[0]), float(coef[1]), group_deg, names)


#: the profile's thresholds: from the light's clip level down to 1/PROFILE_DEPTH of it
PROFILE_DEPTH = 32.0
#: the largest gain the profile gives a light over its floor (a survival exponent beta <= 1
#: has no finite energy above the clip level: its glow says only that the light is steep)
PROFILE_MAX_GAIN = 10.0


@dataclass(frozen=True)
class ProfileEstimate:
    """What still clips at the shortest exposure, estimated from the light's own profile,
    fitted to nothing: no panorama's truth enters it.

    Each light is one connected region of clipped pixels at the map's own resolution (8
    neighbours, across the seam; no grouping distance). Its clip level T is the median floor
    of its pixels (the darkest exposure's clip level where a bracket reached it). The glow
    around it is the connected region of pixels brighter than T / PROFILE_DEPTH that holds
    it; over it the area above a level, A(L) (steradians), is what the sweep measured: the
    clipped area at T (where the light clipped in every frame, what each exposure's clipped
    extent narrowed it to) and the measured pixels below. A power law A(L) = A(T) (L / T)^-beta
    is fitted to ln A against ln L over the levels T 2^(-j/2), j = 0..10, and continued above
    T: the energy above the floor's level is then A(T) T beta / (beta - 1), so every clipped
    channel of the light is multiplied by g = beta / (beta - 1), at most PROFILE_MAX_GAIN (a
    beta near or below 1, a steep light with a faint halo, gets the cap), at least 1.

    A clipped spot with a measured neighbour brighter than its floor is no peak: it was seen
    only at the brighter exposures of a sweep whose darker frames measured the light beside
    it (a bracket's edge, a direction passed once). Its gain is that neighbour's value over
    its floor (at most the cap): the light is as bright as what was measured next to it.

    PROFILE_DEPTH and PROFILE_MAX_GAIN were set once, before any panorama was scored with
    them, and not tuned.

    Attributes
    ----------
    depth : PROFILE_DEPTH.
    max_gain : PROFILE_MAX_GAIN.
    min_pixels : lights of fewer map pixels keep their floor (glints; MIN_PIXELS, the law's
        rule).
    """

    depth: float = PROFILE_DEPTH
    max_gain: float = PROFILE_MAX_GAIN
    min_pixels: int = MIN_PIXELS

    def summary(self) -> dict:
        """What a room map records of the estimate that raised its lights.

        Returns
        -------
        dict : kind ("profile"), depth, max_gain, min_pixels.
        """
        return {"kind": "profile", "depth": self.depth, "max_gain": self.max_gain,
                "min_pixels": self.min_pixels}

    def gain(self, lum: np.ndarray, omega: np.ndarray, light: np.ndarray,
             region: np.ndarray) -> tuple[float, float]:
        """(gain, beta) of one light: `lum` (H, W) the map's mean-RGB radiance (floors where
        clipped), `omega` (H, W) the pixels' solid angles, `light` (H, W) bool its clipped
        pixels, `region` (H, W) bool its glow (the light included).

        Parameters
        ----------
        lum, omega : (H, W) float arrays.
        light, region : (H, W) bool masks.

        Returns
        -------
        gain : in [1, max_gain].
        beta : the fitted survival exponent (nan when the glow gave fewer than 2 levels).

        Examples
        --------
        A light whose area halves with every doubling of the level (beta = 1) has no finite
        energy above its clip level: it gets the cap; one whose area falls as L^-3 gets 1.5:

        >>> levels = 2.0 ** -np.arange(0, 6)          # a ring per level, brightest inside
        >>> def rings(beta):
        ...     area = levels ** -beta                # A(L) of the levels
        ...     omega = np.diff(np.concatenate([[0.0], area]))
        ...     return levels[None], omega[None]
        >>> lum, om = rings(3.0)
        >>> light = np.zeros((1, 6), bool); light[0, 0] = True
        >>> g, beta = ProfileEstimate(depth=32.0).gain(lum * 1.0001, om, light, lum > 0)
        >>> round(beta, 2), round(g, 2)
        (3.0, 1.5)
        """
        t = float(np.median(lum[light]))
        if not t > 0:
            return 1.0, math.nan
        levels = t * 2.0 ** (-np.arange(0, 11) / 2.0)
        levels = levels[levels >= t / self.depth]
        area = np.array([float(omega[region & ((lum >= lv) | light)].sum()) for lv in levels])
        ok = area > 0
        if np.count_nonzero(ok) < 2 or np.ptp(area[ok]) <= 0:
            return self.max_gain, math.nan
        slope = np.polyfit(np.log(levels[ok]), np.log(area[ok]), 1)[0]
        beta = float(-slope)
        g = beta / (beta - 1.0) if beta > 1.0 else math.inf
        return float(min(max(g, 1.0), self.max_gain)), beta

    def apply(self, radiance: np.ndarray, clipped_channels: np.ndarray
              ) -> tuple[np.ndarray, list[dict]]:
        """Raise every light's clipped channels by its profile's gain (class docstring).

        Parameters
        ----------
        radiance : (H, 2H, 3) float32 linear lat-long map, floors where clipped (a copy is
            raised).
        clipped_channels : (H, 2H, 3) bool, the channels that clipped every time.

        Returns
        -------
        radiance : (H, 2H, 3) float32.
        records : one JSON-ready dict per light: direction, solid_angle_sr, gain, beta, and
            "from" ("profile", or "neighbours" where a measured neighbour was brighter).
        """
        rad = np.array(radiance, np.float32, copy=True)
        cc = np.asarray(clipped_channels, bool)
        clipped = cc.any(axis=-1)
        h, w = clipped.shape
        omega = get_projection("latlong").solid_angles(h, w)
        lum = np.asarray(radiance, np.float64).mean(axis=-1)
        records = []
        for light in clipped_lights(clipped, rad, 0.0, self.min_pixels):
            t = float(np.median(lum[light.mask]))
            ring = _ring(light.mask) & ~clipped
            brighter = float(lum[ring].max()) if ring.any() else 0.0
            if brighter >= t:  # measured beside it, brighter than its floor: no peak
                g, beta, how = float(min(brighter / t, self.max_gain)), math.nan, "neighbours"
            else:
                region = _component_holding(lum >= t / self.depth, light.mask)
                (g, beta), how = self.gain(lum, omega, light.mask, region), "profile"
            rad[light.mask[..., None] & cc] *= np.float32(g)
            records.append({"direction": np.round(light.direction, 5).tolist(),
                            "solid_angle_sr": round(light.solid_angle_sr, 6),
                            "gain": round(g, 4), "from": how,
                            "beta": None if math.isnan(beta) else round(beta, 4)})
        return rad, records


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
