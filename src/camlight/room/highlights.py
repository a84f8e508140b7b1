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
a lower bound. A second form adds c ln(T / m), T the light's clip level and m the map's median
radiance (how far above the room the camera's clip sat where it clipped: an LDR sweep's auto
exposure drops for a frame full of bright light, so a light that still clipped there is
brighter); `fit_highlight_model` chooses between the forms by leaving each of its own training
panoramas out in turn, so the form, like a and b, is never chosen on the panorama scored. The
shipped fit is `camlight/data/highlight_model.json`; the sweep evaluation refits it leaving
each panorama out.

Only the channels that clipped every time are raised; the others were measured. A light of a
single map pixel, with no other clipped pixel near, is a glint and keeps its floor.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io import data_file, write_json
from ..projections import get_projection
from ._clipped import (GROUP_DEG, MIN_PIXELS, ClippedLight, _component_holding, _ring,
                       clipped_lights)

__all__ = ["HIGHLIGHT_FORMS", "ClippedLight", "HighlightModel", "HighlightSample",
           "ProfileEstimate", "clipped_lights", "fit_highlight_model", "highlight_samples",
           "map_median"]


@dataclass(frozen=True)
class HighlightModel:
    """g = max(1, exp(intercept + slope ln omega + level_slope ln(T / m))) (module docstring).

    T is the light's clip level (the median floor of its pixels) and m the median radiance of
    the map's measured pixels: how far above the room the camera's clip sat where the light
    clipped. The shipped law and any model written before the level term have level_slope 0.

    Attributes
    ----------
    intercept, slope : a and b of the fit (omega in steradians).
    group_deg : the grouping distance of `clipped_lights`, degrees.
    trained_on : the panoramas the fit saw.
    min_pixels : lights of fewer map pixels keep their floor (glints).
    level_slope : c, the weight of ln(T / m) (0: the size law alone).
    """

    intercept: float
    slope: float
    group_deg: float = GROUP_DEG
    trained_on: tuple[str, ...] = field(default_factory=tuple)
    min_pixels: int = MIN_PIXELS
    level_slope: float = 0.0

    def gain(self, solid_angle_sr: float, level_ratio: float = 1.0) -> float:
        """The factor a light of this solid angle (sr) and clip level over the map's median
        (`level_ratio`, T / m) gets over its floor, >= 1.

        Parameters
        ----------
        solid_angle_sr : the light's solid angle, steradians (floored at 1e-12).
        level_ratio : T / m (floored at 1e-12); ignored when level_slope is 0.

        Returns
        -------
        float : g >= 1.

        Examples
        --------
        >>> model = HighlightModel(intercept=0.0, slope=-1.0)
        >>> model.gain(0.25), model.gain(4.0)
        (4.0, 1.0)
        >>> round(HighlightModel(0.0, -1.0, level_slope=0.5).gain(0.25, level_ratio=4.0), 9)
        8.0
        """
        x = self.intercept + self.slope * math.log(max(solid_angle_sr, 1e-12))
        if self.level_slope:
            x += self.level_slope * math.log(max(level_ratio, 1e-12))
        return max(1.0, math.exp(x))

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
        lum = np.asarray(radiance, np.float64).mean(axis=-1)
        median = map_median(lum)
        for light in clipped_lights(cc.any(axis=-1), rad, self.group_deg, self.min_pixels):
            g = self.gain(light.solid_angle_sr, float(np.median(lum[light.mask])) / median)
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
        dict : kind ("law"), intercept, slope (rounded), group_deg, min_pixels, and
            level_slope where it is not 0.
        """
        out = {"kind": "law", "intercept": round(self.intercept, 5),
               "slope": round(self.slope, 5), "group_deg": self.group_deg,
               "min_pixels": self.min_pixels}
        if self.level_slope:
            out["level_slope"] = round(self.level_slope, 5)
        return out

    def to_dict(self) -> dict:
        """The model as JSON-ready values.

        Returns
        -------
        dict : intercept, slope, group_deg, min_pixels, trained_on (a list), and
            level_slope where it is not 0.
        """
        out = {"intercept": self.intercept, "slope": self.slope, "group_deg": self.group_deg,
               "min_pixels": self.min_pixels, "trained_on": list(self.trained_on)}
        if self.level_slope:
            out["level_slope"] = self.level_slope
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "HighlightModel":
        """The model `to_dict` wrote (group_deg, trained_on, min_pixels, level_slope
        optional).

        Parameters
        ----------
        data : a mapping with at least "intercept" and "slope".

        Returns
        -------
        HighlightModel

        Raises
        ------
        InputError
            If intercept or slope is missing, or a value is not a finite number.
        """
        try:
            model = cls(float(data["intercept"]), float(data["slope"]),
                        float(data.get("group_deg", GROUP_DEG)),
                        tuple(str(n) for n in data.get("trained_on", ())),
                        int(data.get("min_pixels", MIN_PIXELS)),
                        float(data.get("level_slope", 0.0)))
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"a highlight model needs intercept and slope: {exc}") from None
        numbers = (model.intercept, model.slope, model.group_deg, model.level_slope)
        if not all(math.isfinite(v) for v in numbers):
            raise InputError(f"a highlight model's intercept, slope, group_deg and level_slope "
                             f"must be finite numbers, got {numbers}")
        return model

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
    level_ratio : the light's clip level over the map's median (`HighlightModel`'s T / m).
    """

    panorama: str
    solid_angle_sr: float
    floor_energy: float
    true_energy: float
    energy_share: float
    level_ratio: float = 1.0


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
    lum = np.asarray(floors, np.float64).mean(axis=-1)
    f = lum * omega
    total = max(float(t.sum()), 1e-30)
    median = map_median(lum)
    out = []
    for light in clipped_lights(np.asarray(clipped_channels).any(axis=-1), floors, group_deg,
                                min_pixels):
        fe, te = float(f[light.mask].sum()), float(t[light.mask].sum())
        if fe > 0 and te > 0:
            level = float(np.median(lum[light.mask])) / median
            out.append(HighlightSample(panorama, light.solid_angle_sr, fe, te, te / total,
                                       level))
    return out


def map_median(lum: np.ndarray) -> float:
    """The median of a map's measured (positive) mean-RGB radiance `lum` (H, W): the m of
    `HighlightModel`'s T / m (1 where nothing was measured).

    Parameters
    ----------
    lum : (H, W) mean-RGB radiance, 0 where unseen.

    Returns
    -------
    float : > 0.

    Examples
    --------
    >>> map_median(np.array([[0.0, 1.0, 2.0, 9.0]]))
    2.0
    """
    seen = np.asarray(lum)[np.asarray(lum) > 0]
    return float(np.median(seen)) if seen.size else 1.0


#: the law's forms: its columns besides the constant (``size``: ln omega; ``size+level``: and
#: ln(T / m)); `fit_highlight_model` picks one by leave-one-panorama-out inside its samples
HIGHLIGHT_FORMS = ("size", "size+level")


def fit_highlight_model(samples: list[HighlightSample], group_deg: float = GROUP_DEG,
                        forms: tuple[str, ...] = HIGHLIGHT_FORMS) -> HighlightModel:
    """Weighted least squares of ln(true / floor) on (1, ln omega[, ln(T / m)]) (module
    docstring).

    Each light's row is scaled by sqrt(energy share) + 1e-3. Of `forms`, the one whose fit
    predicts the held-out panorama's lights best, leaving each of the samples' panoramas out
    in turn (energy-share-weighted RMS of ln gain, g >= 1 as applied; the first on a tie), is
    fitted on all the samples: the form is chosen inside the training set, never on the
    panorama scored. With fewer than 3 panoramas the first form is fitted.

    Parameters
    ----------
    samples : the lights of the training sweeps.
    group_deg : the grouping distance they were found with (kept in the model).
    forms : the candidate forms (names of HIGHLIGHT_FORMS).

    Returns
    -------
    HighlightModel : ``trained_on`` the samples' panoramas, sorted; level_slope 0 for the
        ``size`` form.

    Raises
    ------
    InputError
        For fewer than 2 samples.
    """
    if len(samples) < 2:
        raise InputError(f"fitting the highlight model needs at least 2 clipped lights, got "
                         f"{len(samples)}")
    unknown = [f for f in forms if f not in HIGHLIGHT_FORMS]
    if unknown or not forms:
        raise InputError(f"unknown highlight law form {unknown or forms!r}; expected some of "
                         f"{', '.join(HIGHLIGHT_FORMS)}")
    x = np.array([[1.0, math.log(s.solid_angle_sr), math.log(max(s.level_ratio, 1e-12))]
                  for s in samples])
    y = np.array([math.log(s.true_energy / s.floor_energy) for s in samples])
    share = np.array([s.energy_share for s in samples])
    wt = np.sqrt(share) + 1e-3
    panos = np.array([s.panorama for s in samples])
    names = tuple(sorted(set(panos.tolist())))
    form = forms[0] if len(names) < 3 or len(forms) == 1 else min(
        forms, key=lambda f: _held_out_error(x[:, :_FORM_COLUMNS[f]], y, wt, share, panos))
    coef = _weighted_fit(x[:, :_FORM_COLUMNS[form]], y, wt)
    level = float(coef[2]) if coef.size > 2 else 0.0
    return HighlightModel(float(coef[0]), float(coef[1]), group_deg, names,
                          level_slope=level)


#: the columns of the fit's design matrix each form uses (1, ln omega, ln(T / m))
_FORM_COLUMNS = {"size": 2, "size+level": 3}


def _weighted_fit(x: np.ndarray, y: np.ndarray, wt: np.ndarray) -> np.ndarray:
    """Least squares of y on the columns of x, rows scaled by wt."""
    return np.linalg.lstsq(x * wt[:, None], y * wt, rcond=None)[0]


def _held_out_error(x: np.ndarray, y: np.ndarray, wt: np.ndarray, share: np.ndarray,
                    panos: np.ndarray) -> float:
    """Leave-one-panorama-out error of a form: the energy-share-weighted RMS of the held-out
    lights' ln gain (floored at 0, as applied) against the truth's."""
    err = np.zeros(len(y))
    for p in np.unique(panos):
        test = panos == p
        coef = _weighted_fit(x[~test], y[~test], wt[~test])
        err[test] = np.maximum(x[test] @ coef, 0.0) - y[test]
    return float(np.sqrt(np.sum(share * err ** 2) / max(float(share.sum()), 1e-30)))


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
