"""Extrapolation of the directions the camera never sees (paper section 5).

Every mode gives the final filtered maps as final(d) = (1 - alpha(d)) P(d) + alpha(d) X(d),
computed as X + (1 - alpha) (P - X) so that P = X gives X exactly (white furnace). Modes:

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
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from typing import Literal

import numpy as np

from .errors import InputError, UsageError
from .filtering import FilterResult
from .projections import get_projection
from .sh import sh_basis

__all__ = ["EXTRAPOLATIONS", "Extrapolation", "ExtrapolationName", "LightingPrior",
           "frame_features", "parse_extrapolation"]

ExtrapolationName = Literal["average", "constant", "border", "elevation", "prior"]
EXTRAPOLATIONS = ("average", "constant", "border", "elevation", "prior")
#: modes that give X per output direction (a post-filter X(d))
DIRECTIONAL_MODES = ("elevation", "prior")
#: modes that fill the angular map before filtering rather than blending after it
PREFILL_MODES = ("border",)


@dataclass(frozen=True)
class Extrapolation:
    """An extrapolation mode (default ``prior``) and, for ``constant``, its linear RGB colour."""

    mode: ExtrapolationName = "prior"
    rgb: tuple[float, float, float] = (0.18, 0.18, 0.18)
    #: for ``prior``: the learned model; None loads the shipped one
    prior: "LightingPrior | None" = field(default=None, compare=False, repr=False)
    #: the Phong exponent of the glossy map, for the directional modes' X(d) (the pipeline's
    #: Settings.glossy_exponent; 32 by default)
    glossy_exponent: float = 32.0

    def __post_init__(self) -> None:
        if self.mode not in EXTRAPOLATIONS:
            raise UsageError(f"unknown extrapolation {self.mode!r}; expected one of: "
                             f"{', '.join(EXTRAPOLATIONS)}, constant:R,G,B")
        from ._checks import MAX_RADIANCE
        if len(self.rgb) != 3 or not all(math.isfinite(c) and 0 <= c <= MAX_RADIANCE
                                         for c in self.rgb):
            raise UsageError(f"constant colour must be three values from 0 to {MAX_RADIANCE:g}, "
                             f"got {tuple(self.rgb)}")

    @property
    def prefill(self) -> bool:
        return self.mode in PREFILL_MODES

    def __str__(self) -> str:
        return f"constant:{','.join(f'{c:g}' for c in self.rgb)}" if self.mode == "constant" \
            else self.mode

    def fill_value(self, result: FilterResult, angular_rgb: np.ndarray, known: np.ndarray
                   ) -> np.ndarray:
        """X, the radiance given to unknown directions: (3,) float32."""
        if self.mode == "constant":
            return np.asarray(self.rgb, dtype=np.float32)
        if self.mode == "average" and result.centre_alpha < 1.0:
            return np.asarray(result.centre_p, dtype=np.float32)
        if np.any(known):
            return angular_rgb[known].mean(axis=0).astype(np.float32)
        return np.zeros(3, dtype=np.float32)

    def apply(self, result: FilterResult, angular_rgb: np.ndarray, known: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
        """Final (diffuse, glossy) maps: X + (1 - alpha) (P - X)."""
        if self.mode in DIRECTIONAL_MODES:
            x_d, x_g = self.fill_maps(result, angular_rgb, known)
            diffuse = x_d + (1.0 - result.alpha_diffuse[..., None]) * (result.p_diffuse - x_d)
            glossy = x_g + (1.0 - result.alpha_glossy[..., None]) * (result.p_glossy - x_g)
            return diffuse.astype(np.float32), glossy.astype(np.float32)
        x = self.fill_value(result, angular_rgb, known)
        diffuse = x + (1.0 - result.alpha_diffuse[..., None]) * (result.p_diffuse - x)
        glossy = x + (1.0 - result.alpha_glossy[..., None]) * (result.p_glossy - x)
        valid = result.alpha_diffuse >= 0  # every pixel; invalid ones are zeroed by the caller
        return diffuse.astype(np.float32) * valid[..., None], glossy.astype(np.float32)


    def fill_maps(self, result: FilterResult, angular_rgb: np.ndarray, known: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
        """X(d) of a directional mode: the (diffuse, glossy) lobe integrals of F, (N, N, 3)."""
        n = result.p_diffuse.shape[0]
        exponent = float(self.glossy_exponent)
        if self.mode == "elevation":
            profile = elevation_profile(angular_rgb, known)
            x_d = _elevation_operator(n, None) @ profile
            x_g = _elevation_operator(n, exponent) @ profile
        else:
            prior = self.prior if self.prior is not None else LightingPrior.shipped()
            features = frame_features(angular_rgb, known)
            coeffs = prior.coefficients(*features)  # (9, 3) radiance SH of F
            x_d = _sh_operator(n, None) @ coeffs
            x_g = _sh_operator(n, exponent) @ coeffs
            # an order-2 expansion rings below 0 opposite a bright region: no fill is darker
            # than PRIOR_FLOOR x the seen mean (0.1-0.2 measured best, leave-one-out)
            floor = PRIOR_FLOOR * features[1]
            x_d, x_g = np.maximum(x_d, floor), np.maximum(x_g, floor)
        out = []
        valid = _output_valid(n)
        for x in (x_d, x_g):
            m = np.zeros((n, n, 3), dtype=np.float32)
            m[valid] = np.maximum(x, 0.0)
            out.append(m)
        return out[0], out[1]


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
    w = np.clip(axes @ dirs.T, 0.0, None)
    if exponent is not None:
        w = w ** exponent
    w = w * omega[None, :]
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
    axes = get_projection("angular").pixel_directions(n, n)
    axes = axes[0][axes[1]]
    w = _lobe_weights(axes, dirs.reshape(-1, 3), omega.ravel(), exponent)
    return (w @ onehot).astype(np.float32)


def elevation_profile(angular_rgb: np.ndarray, known: np.ndarray) -> np.ndarray:
    """(B, 3): mean seen RGB per elevation bin; unseen bins repeat the nearest seen one."""
    geo = _seen_bins(angular_rgb.shape[0], np.asarray(known, dtype=bool))
    if geo is None:
        return np.zeros((ELEVATION_BINS, 3), dtype=np.float32)
    index, b, w, weights, idx = geo
    rgb = angular_rgb.reshape(-1, 3)[index]
    sums = np.stack([np.bincount(b, w * rgb[:, c], minlength=ELEVATION_BINS)
                     for c in range(3)], axis=-1)
    profile = sums / np.maximum(weights, 1e-300)[:, None]
    return profile[idx].astype(np.float32)


_BINS_CACHE: dict = {}


def _mask_key(m: int, known: np.ndarray) -> tuple:
    """A cache key for a camera's known mask on the M x M angular map."""
    return m, hash(np.packbits(known).tobytes())


def _seen_pixels(m: int, known: np.ndarray):
    """(directions, solid angles masked by `known` (flat), flat indices of the seen pixels)."""
    dirs, omega = _angular_geometry(m)
    w = (omega * known).ravel()
    return dirs, w, np.nonzero(w > 0)[0]


def _seen_bins(m: int, known: np.ndarray):
    """Per known mask (cached by its bits): the seen pixels' flat indices, elevation bins and
    solid angles, each bin's total, and for every bin the seen bin it takes its value from:
    below the lowest seen bin the lowest, above the highest the highest, a gap the next one."""
    key = _mask_key(m, known)
    if key in _BINS_CACHE:
        return _BINS_CACHE[key]
    dirs, w, index = _seen_pixels(m, known)
    geo = None
    if index.size:
        e = np.arcsin(np.clip(dirs.reshape(-1, 3)[index, 1], -1.0, 1.0))
        b = np.clip(((e + np.pi / 2) / np.pi * ELEVATION_BINS).astype(np.int64), 0,
                    ELEVATION_BINS - 1)
        w = w[index].astype(np.float64)
        weights = np.bincount(b, w, minlength=ELEVATION_BINS)
        seen = np.nonzero(weights > 0)[0]
        idx = seen[np.clip(np.searchsorted(seen, np.arange(ELEVATION_BINS)), 0, seen.size - 1)]
        geo = (index, b, w, weights, idx)
    if len(_BINS_CACHE) > 8:
        _BINS_CACHE.clear()
    _BINS_CACHE[key] = geo
    return geo


@lru_cache(maxsize=8)
def _sh_operator(n: int, exponent: float | None) -> np.ndarray:
    """(K, 9): lobe integrals of the 9 SH basis functions at the K valid output directions."""
    axes = get_projection("angular").pixel_directions(n, n)
    axes = axes[0][axes[1]]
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


def frame_features(angular_rgb: np.ndarray, known: np.ndarray
                   ) -> tuple[float, np.ndarray, np.ndarray]:
    """(mu, mean RGB (3,), features (9,)) of the seen directions of an angular map.

    With Y the luminance, Omega the solid angle and E[.] the Omega-weighted mean over the seen
    directions, u = (w_x - E[w_x]) / sd(w_x) and v = (w_y - E[w_y]) / sd(w_y) are the seen
    directions' standardized horizontal and vertical coordinates (so the features do not depend
    on the aperture or resolution), mu = E[Y], l = log(max(Y, 1e-4 mu)), and the features are
    1, E[Y u]/mu, E[Y v]/mu, E[Y u^2]/mu - 1, E[Y v^2]/mu - 1, E[Y u v]/mu - E[u v],
    log(E[Y^2]/mu^2), E[(l - E[l]) u], E[(l - E[l]) v]: where in the frame the light is (in
    linear and in log terms), and how peaked it is. All are unchanged when the frame is scaled.
    """
    nf = len(FEATURES)
    none = np.array([1.0] + [0.0] * (nf - 1))
    geo = _seen_geometry(angular_rgb.shape[0], np.asarray(known, dtype=bool))
    if geo is None:
        return 0.0, np.zeros(3), none
    index, w, u, v, uv = geo
    rgb = angular_rgb.reshape(-1, 3)[index].astype(np.float64)
    mean_rgb = w @ rgb
    mu = float(mean_rgb @ np.array([0.2126, 0.7152, 0.0722]))
    if mu <= 0:
        return 0.0, mean_rgb, none
    yn = rgb @ (np.array([0.2126, 0.7152, 0.0722]) / mu)
    wy = w * yn
    ly = np.log(np.maximum(yn, 1e-4))
    ly -= w @ ly
    wl = w * ly
    f = np.array([1.0, wy @ u, wy @ v, wy @ (u * u) - 1.0, wy @ (v * v) - 1.0, wy @ (u * v) - uv,
                  math.log(max(wy @ yn, 1e-12)), wl @ u, wl @ v])
    return mu, mean_rgb, f


_SEEN_CACHE: dict = {}


def _seen_geometry(m: int, known: np.ndarray):
    """Per known mask (a camera's, constant from frame to frame; cached by its bits): the seen
    pixels' flat indices, normalized solid-angle weights, standardized u, v and E[u v]."""
    key = _mask_key(m, known)
    if key in _SEEN_CACHE:
        return _SEEN_CACHE[key]
    dirs, w, index = _seen_pixels(m, known)
    geo = None
    if index.size:
        w = w[index].astype(np.float64)
        w /= w.sum()
        d = dirs.reshape(-1, 3)[index].astype(np.float64)
        u = d[:, 0] - w @ d[:, 0]
        v = d[:, 1] - w @ d[:, 1]
        u /= max(math.sqrt(w @ (u * u)), 1e-9)
        v /= max(math.sqrt(w @ (v * v)), 1e-9)
        geo = (index, w, u, v, float(w @ (u * v)))
    if len(_SEEN_CACHE) > 8:
        _SEEN_CACHE.clear()
    _SEEN_CACHE[key] = geo
    return geo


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
    """

    weights: np.ndarray
    ridge: float = 1e-2
    iters: int = 3
    names: tuple[str, ...] = ()
    digests: tuple[str, ...] = ()
    stats: dict | None = None  # per training frame: panorama, a, gy, gs, tt, ts, ss

    def predict(self, angular_rgb: np.ndarray, known: np.ndarray) -> np.ndarray:
        """(9, 3) radiance SH of the fill F for this frame."""
        return self.coefficients(*frame_features(angular_rgb, known))

    def coefficients(self, mu: float, mean_rgb: np.ndarray, f: np.ndarray) -> np.ndarray:
        """(9, 3) radiance SH of F from the frame's features (frame_features)."""
        if mu <= 0:
            return np.zeros((9, 3), dtype=np.float32)
        t = self.weights @ f
        chroma = mean_rgb / mu
        return (mu * t[:, None] * chroma[None, :]).astype(np.float32)

    def without(self, index: int) -> "LightingPrior":
        """The model refitted on every panorama but number `index` (same ridge, iterations)."""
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
        gs = X^T w y_s / ||t||^2, tt = 1, ts = <t, y_s>_w / ||t||^2, ss = <y_s, y_s>_w / ||t||^2."""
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

    def save(self, path) -> None:
        np.savez_compressed(path, weights=self.weights, ridge=self.ridge, iters=self.iters,
                            names=np.array(self.names), digests=np.array(self.digests),
                            features=np.array(FEATURES),
                            **{f"stats_{k}": _pack(k, v) for k, v in (self.stats or {}).items()})

    @classmethod
    def load(cls, path) -> "LightingPrior":
        try:
            with np.load(path, allow_pickle=False) as z:
                if tuple(z["features"]) != FEATURES:
                    raise InputError(f"{path}: a prior for other features {tuple(z['features'])}")
                stats = {k[6:]: _unpack(k[6:], z[k]) for k in z.files
                         if k.startswith("stats_")} or None
                return cls(z["weights"], float(z["ridge"]), int(z["iters"]),
                           tuple(str(n) for n in z["names"]),
                           tuple(str(d) for d in z["digests"]), stats)
        except (OSError, KeyError, ValueError) as exc:
            raise InputError(f"{path}: not a camlight lighting prior ({exc})") from None

    @staticmethod
    @lru_cache(maxsize=1)
    def shipped() -> "LightingPrior":
        """The prior fitted on the 11 panoramas of data/envmaps (docs/evaluation.md)."""
        path = resources.files("camlight") / "data" / "lighting_prior.npz"
        if not path.is_file():
            raise InputError("the shipped lighting prior (camlight/data/lighting_prior.npz) is "
                             "missing; regenerate it with 'camlight eval --fit-prior'")
        return LightingPrior.load(path)


def _pack(key: str, value: np.ndarray) -> np.ndarray:
    """The symmetric (S, K, K) matrices as their upper triangles (S, K (K + 1) / 2)."""
    if key != "a":
        return value
    rows, cols = np.triu_indices(value.shape[1])
    return value[:, rows, cols].astype(np.float32)


def _unpack(key: str, value: np.ndarray) -> np.ndarray:
    if key != "a":
        return value
    k = int((math.isqrt(8 * value.shape[1] + 1) - 1) // 2)
    out = np.zeros((value.shape[0], k, k), dtype=np.float32)
    rows, cols = np.triu_indices(k)
    out[:, rows, cols] = value
    out[:, cols, rows] = value
    return out


def parse_extrapolation(text: str) -> Extrapolation:
    """'average' | 'border' | 'elevation' | 'prior' | 'constant' | 'constant:R,G,B' (linear)."""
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
        raise UsageError(f"--extrapolation constant:R,G,B expects numbers, got {arg!r}") from None
    if len(values) == 1:
        values = values * 3
    if len(values) != 3:
        raise UsageError(f"--extrapolation constant:R,G,B expects 1 or 3 values, got {arg!r}")
    return Extrapolation("constant", values)  # type: ignore[arg-type]
