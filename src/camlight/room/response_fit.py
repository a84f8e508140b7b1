"""A sweep camera's response curve from the codes of the same points seen at different
exposures (auto exposure) in overlapping frames (docs/camera.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import cv2
import numpy as np

from ..camera import Camera
from ..colour import SRGB_DECODE_LUT
from ..errors import InputError
from ..response import ResponseCurve
from .capture import slerp_rotation
from .matches import FrameMatches, track_matches
from .registration import kabsch_rotation
from .vignetting import Vignetting, estimate_vignetting

__all__ = ["MIN_EXPOSURE_SPREAD", "RESPONSE_DEGREE", "ResponseFit", "ResponsePair",
           "estimate_response", "fit_response", "response_from_sweep", "response_pairs"]


_RESPONSE_BOX = 5
_RESPONSE_FLAT = 10
#: codes compared only inside this range (in the box and at its every pixel): the trusted
#: codes of camlight.merge, a little narrower
_RESPONSE_LOW, _RESPONSE_HIGH = 6, 245
#: the least spread of the unknown exposure ratios (standard deviation of their logs over the
#: frame pairs) that says anything of the curve when no ratio is known: below it the frames
#: were taken at one exposure and every pair reads the same codes
MIN_EXPOSURE_SPREAD = 0.08
#: weights of the fit's smoothness (of (log g - log sRGB)'' per code) and of its anchors
_SMOOTH = 100.0
_ANCHOR = 1e4
#: the degree of the Mitsunaga-Nayar polynomial the curve is stored as (lowered where a
#: higher one would not be monotonic)
RESPONSE_DEGREE = 6


@dataclass(frozen=True, eq=False)
class ResponseFit:
    """A sweep's response curve (`estimate_response`).

    Attributes
    ----------
    curve : the fitted inverse response, a Mitsunaga-Nayar polynomial
        (camlight.response.ResponseCurve).
    log_table : (256,) float64 the least-squares log g per code before the polynomial
        (beyond the codes seen, sRGB's shape continued).
    codes_seen : (lo, hi) the range of codes that had data.
    pairs, known_pairs : frame pairs compared at unknown exposure ratios, and at ratios the
        camera reported (a bracket's darker frame and the frame after it).
    points : observations (pixel and channel) kept.
    exposure_spread : the standard deviation of the unknown ratios' logs over the pairs.
    anchored : True where no ratio was known: the curve is then found up to an exponent
        (g and g^k explain the same pairs at ratios R^k: Grossberg and Nayar 2003,
        "Determining the camera response from images: what is knowable?"), which is set by
        sRGB's log ratio between the 10th and 90th percentile codes compared.
    """

    curve: ResponseCurve
    log_table: np.ndarray
    codes_seen: tuple[int, int]
    pairs: int
    known_pairs: int
    points: int
    exposure_spread: float
    anchored: bool

    def to_dict(self) -> dict:
        """JSON-ready fields (ROOM.json's ``self_calibration.response``).

        Returns
        -------
        dict : curve (kind, params), codes_seen, pairs, known_pairs, points, exposure_spread,
            anchored.
        """
        return {"curve": self.curve.to_dict(), "codes_seen": list(self.codes_seen),
                "pairs": self.pairs, "known_pairs": self.known_pairs, "points": self.points,
                "exposure_spread": round(self.exposure_spread, 4), "anchored": self.anchored}


def _flat_codes(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(box-mean codes (H, W, 3) float32, (H, W) bool where the box is flat and trusted)."""
    c = np.ascontiguousarray(codes)
    k = np.ones((_RESPONSE_BOX, _RESPONSE_BOX), np.uint8)
    hi, lo = cv2.dilate(c, k), cv2.erode(c, k)
    ok = ((hi.astype(np.int16) - lo) <= _RESPONSE_FLAT).all(axis=-1) & \
        (lo >= _RESPONSE_LOW).all(axis=-1) & (hi <= _RESPONSE_HIGH).all(axis=-1)
    return cv2.blur(c.astype(np.float32), (_RESPONSE_BOX, _RESPONSE_BOX)), ok


def _pair_samples(frame_a, frame_b, rotation_ba, camera, vignetting, step):
    """Box-mean codes (k, 3) of the same directions in frames a and b (b's rays = rotation a's)
    and log V_a - log V_b (k,), on a grid of a's pixels."""
    za, oka = frame_a
    zb, okb = frame_b
    h, w = camera.height, camera.width
    m = _RESPONSE_BOX
    rows, cols = np.mgrid[m:h - m:step, m:w - m:step]
    rows, cols = rows.ravel().astype(np.float64), cols.ravel().astype(np.float64)
    keep = oka[rows.astype(np.intp), cols.astype(np.intp)]
    rows, cols = rows[keep], cols[keep]
    rays = camera.pixel_to_direction(rows, cols) @ np.asarray(rotation_ba, np.float64).T
    rb, cb, valid = camera.direction_to_pixel(rays)
    valid &= (rb >= m) & (rb <= h - 1 - m) & (cb >= m) & (cb <= w - 1 - m)
    rows, cols, rb, cb = rows[valid], cols[valid], rb[valid], cb[valid]
    ib, jb = np.round(rb).astype(np.intp), np.round(cb).astype(np.intp)
    ok = okb[ib, jb]
    ia, ja = rows[ok].astype(np.intp), cols[ok].astype(np.intp)
    ib, jb = ib[ok], jb[ok]
    dv = np.zeros(ia.size)
    if vignetting is not None:
        dv = np.log(vignetting.factor(camera, ia, ja)) - np.log(vignetting.factor(camera, ib, jb))
    return za[ia, ja], zb[ib, jb], dv


class ResponsePair(NamedTuple):
    """The same directions seen in two frames (`response_pairs`).

    Attributes
    ----------
    codes_a, codes_b : (k, 3) float32 box-mean codes of each direction in frames a and b.
    log_vignetting : (k,) log V_a - log V_b (0 without vignetting).
    log_ratio : log of the exposure ratio of a over b where the camera reported it, else None
        (unknown, per channel).
    """

    codes_a: np.ndarray
    codes_b: np.ndarray
    log_vignetting: np.ndarray
    log_ratio: float | None


def estimate_response(frames: Sequence[np.ndarray], camera: Camera,
                      matches: Sequence[FrameMatches], *,
                      reference: Sequence[int] | None = None,
                      exposure_ev: Sequence[float] | None = None,
                      vignetting: Vignetting | None = None, step: int = 6) -> ResponseFit:
    """The camera's response curve from the same directions seen at different exposures in a
    sweep (docs/camera.md, "The response curve").

    Each pair of frames a, b of `matches` gives its rotation (Kabsch, from the matched rays
    through `camera`); a grid of a's pixels is carried into b along it, and where both frames
    are flat and unclipped around the point (5 x 5 box, codes 6-245 varying by at most 10)
    the box-mean codes z_a, z_b of each channel are one observation of

        log g(z_a) - log g(z_b) = log R_ab + log V_a - log V_b

    with g the inverse response, V the vignetting (`vignetting`, divided out; None: none) and
    R_ab the pair's exposure ratio per channel: unknown (auto exposure, white balance), or,
    for a bracket's darker frame j and the reference frame after it (the same auto exposure
    level: camlight.room.capture), 2^ev_j, known. Its rotation is interpolated between the
    reference pair's (`camlight.room.capture.slerp_rotation`). Least squares over log g at
    the 256 codes (linear between them) and the unknown log R (Debevec and Malik 1997,
    "Recovering High Dynamic Range Radiance Maps from Photographs", in ratios rather than
    radiances), with a smoothness weight on (log g - log g_sRGB)'' (so that where the data are
    sparse the curve bends as sRGB's does, not in steps) and log g(255) = 0; observations beyond
    3 robust standard deviations are dropped twice. Beyond the codes seen the curve is
    continued with sRGB's shape (above the brightest code seen, with the log slope the fit has
    over its last 16 codes relative to sRGB's there, within 0.5-2 times), and then scaled to
    g(255) = 1: the smoothness alone would bend it toward g(255) = 1 and misplace the codes
    seen. With no known ratio the exponent of g is
    free (`ResponseFit.anchored`) and is set by sRGB's: log g(z90) - log g(z10) is held at
    sRGB's, z10 and z90 the 10th and 90th percentiles of the codes compared. The table is then stored
    as the Mitsunaga-Nayar polynomial of `RESPONSE_DEGREE` (g(0) = 0, g(1) = 1) nearest it
    over the codes seen.

    Parameters
    ----------
    frames : the sweep's frames, (H, W, 3) uint8 codes of `camera`'s size, in order.
    camera : the sweep's (self-calibrated) camera.
    matches : matched points of the reference frames (`track_matches`).
    reference : the index in `frames` of each frame `matches` counts (default: the same).
    exposure_ev : each frame's EV stop relative to the camera's level (a bracket), or None.
    vignetting : the lens's vignetting (`estimate_vignetting`), or None.
    step : the grid's spacing in pixels.

    Returns
    -------
    ResponseFit

    Raises
    ------
    InputError : too few flat, unclipped overlaps (under 2000 observations), too little
        exposure variation to say anything of the curve (no known ratio and a spread of the
        pairs' ratios below MIN_EXPOSURE_SPREAD: a sweep at one fixed exposure), or no curve
        found that explains the observations better than sRGB (their weighted RMS residual,
        each unknown ratio at its best, no smaller than under sRGB's curve).
    """
    return fit_response(response_pairs(frames, camera, matches, reference=reference,
                                       exposure_ev=exposure_ev, vignetting=vignetting,
                                       step=step))


def response_pairs(frames: Sequence[np.ndarray], camera: Camera,
                   matches: Sequence[FrameMatches], *,
                   reference: Sequence[int] | None = None,
                   exposure_ev: Sequence[float] | None = None,
                   vignetting: Vignetting | None = None, step: int = 6) -> list[ResponsePair]:
    """The observations `estimate_response` fits: one `ResponsePair` per pair of `matches`
    (unknown ratio) and per darker frame of a bracket with the reference frame after it (known
    ratio 2^ev). The parameters are `estimate_response`'s.

    Parameters
    ----------
    frames, camera, matches, reference, exposure_ev, vignetting, step : as
        `estimate_response`.

    Returns
    -------
    list of ResponsePair
    """
    ref = list(range(len(frames))) if reference is None else [int(i) for i in reference]
    evs = None if exposure_ev is None else np.asarray(exposure_ev, np.float64)
    flat: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def at(i: int):
        if i not in flat:
            flat[i] = _flat_codes(frames[i])
        return flat[i]

    groups = []  # (z_a (k, 3), z_b (k, 3), dv (k,), known log ratio or None)
    rotations = []
    for m in sorted(matches, key=lambda m: (m.frame_a, m.frame_b)):
        ra = camera.pixel_to_direction(m.points_a[:, 1], m.points_a[:, 0])
        rb = camera.pixel_to_direction(m.points_b[:, 1], m.points_b[:, 0])
        r = kabsch_rotation(ra, rb)
        rotations.append((ref[m.frame_a], ref[m.frame_b], r))
        groups.append(_pair_samples(at(ref[m.frame_a]), at(ref[m.frame_b]), r, camera,
                                    vignetting, step) + (None,))
    if evs is not None:
        shortest = {}  # the darker frame -> the shortest reference pair around it and the next
        for fa, fb, r in rotations:
            for j in range(fa + 1, fb - 1):
                if evs[j] < 0 and evs[j + 1] == 0 and (j not in shortest or
                                                       fb - fa < shortest[j][1] - shortest[j][0]):
                    shortest[j] = (fa, fb, r)
        for j, (fa, fb, r) in sorted(shortest.items()):
            rj = slerp_rotation(np.eye(3), r, (j - fa) / (fb - fa))
            rn = slerp_rotation(np.eye(3), r, (j + 1 - fa) / (fb - fa))
            groups.append(_pair_samples(at(j), at(j + 1), rn @ rj.T, camera, vignetting, step)
                          + (float(evs[j]) * math.log(2.0),))
    return [ResponsePair(*g) for g in groups]


def fit_response(pairs: Sequence[ResponsePair]) -> ResponseFit:
    """The least-squares response curve of `response_pairs`' observations (`estimate_response`,
    whose docstring states the fit).

    Parameters
    ----------
    pairs : the frame pairs' observations; a pair with ``log_ratio`` None has its ratio (per
        channel) among the unknowns.

    Returns
    -------
    ResponseFit

    Raises
    ------
    InputError : as `estimate_response`.
    """
    known = sum(1 for p in pairs if p.log_ratio is not None)
    srgb = SRGB_DECODE_LUT.astype(np.float64)
    obs, spread = _response_observations(pairs, srgb)
    if known == 0 and spread < MIN_EXPOSURE_SPREAD:
        raise InputError(f"the sweep's exposure hardly changed (the pairs' ratios spread "
                         f"{spread:.3f} in log, under {MIN_EXPOSURE_SPREAD}): too little to "
                         "fit its response curve; keeping sRGB")
    n = 256 + obs.n_unknown
    # the smoothness is of log g - log sRGB: where the data are sparse (a bracket's single
    # stop links codes far apart) the curve bends as sRGB's does rather than in steps
    log_srgb = np.log(np.maximum(srgb, 1e-12))
    log_srgb[0] = 2 * log_srgb[1] - log_srgb[2]
    prior, prior_rhs = _response_prior(obs, n, log_srgb, srgb, known)
    x, keep = obs.solve(prior, prior_rhs)
    za, zb = obs.za, obs.zb
    lo = int(np.ceil(min(za[keep].min(), zb[keep].min())))
    hi = int(np.floor(max(za[keep].max(), zb[keep].max())))
    # beyond the codes seen the data say nothing: sRGB's shape there (docstring)
    log_g = x[:256].copy()
    base = max(hi - 16, lo)  # sRGB's shape at the fitted curve's own log slope there
    slope = (log_g[hi] - log_g[base]) / max(log_srgb[hi] - log_srgb[base], 1e-9)
    log_g[hi + 1:] = log_g[hi] + float(np.clip(slope, 0.5, 2.0)) * (log_srgb[hi + 1:] -
                                                                       log_srgb[hi])
    log_g[:lo] = log_g[lo] + log_srgb[:lo] - log_srgb[lo]
    log_g -= log_g[255]
    counts = np.bincount(np.concatenate([obs.ia0[keep], obs.ib0[keep]]), minlength=256)
    curve = _polynomial_curve(np.maximum.accumulate(np.exp(log_g)), counts, lo, hi)
    if curve is None or obs.misfit(curve.table(), keep) >= obs.misfit(srgb, keep):
        raise InputError("no response curve explains the sweep's overlaps better than sRGB "
                         "does; keeping sRGB")
    return ResponseFit(curve, log_g, (lo, hi), len(pairs) - known, known,
                       int(np.count_nonzero(keep)), spread, known == 0)


class _ResponseSystem:
    """`fit_response`'s observations, one per (pixel, channel) of every pair, as rows of a
    linear system in log g(0..255) and each unknown ratio (pair, channel): codes `za`, `zb`
    (linear interpolation between the table's entries), right-hand sides `rhs`, the unknown
    each row's ratio is (`unk`, -1 for a known ratio) and its trust."""

    def __init__(self, za, zb, dv, unk, rhs0, n_unknown: int):
        self.za, self.zb, self.unk, self.n_unknown = za, zb, unk, n_unknown
        self.rhs = rhs0 + dv
        self.ia0 = np.floor(za).astype(np.intp)
        fa = za - self.ia0
        self.ib0 = np.floor(zb).astype(np.intp)
        fb = zb - self.ib0
        ia1, ib1 = np.minimum(self.ia0 + 1, 255), np.minimum(self.ib0 + 1, 255)
        self.cols = np.stack([self.ia0, ia1, self.ib0, ib1, np.where(unk >= 0, 256 + unk, 0)],
                             axis=1)
        self.vals = np.stack([1 - fa, fa, -(1 - fb), -fb, np.where(unk >= 0, -1.0, 0.0)],
                             axis=1)
        self.trust = np.minimum(np.minimum(za, zb) - _RESPONSE_LOW + 1, _RESPONSE_HIGH + 1 -
                                np.maximum(za, zb)).clip(1, 20) / 20.0  # a hat, as merge's

    def solve(self, prior: np.ndarray, prior_rhs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(the unknowns, the rows kept): the regularized weighted least squares, solved three
        times, each time without the rows beyond 3 robust sigmas of the last solution."""
        cols, vals, rhs = self.cols, self.vals, self.rhs
        n = prior.shape[0]
        keep = np.ones(self.za.size, bool)
        for _ in range(3):
            w = self.trust * keep
            ata = np.zeros(n * n)
            for p in range(5):
                for q in range(5):
                    np.add.at(ata, cols[:, p] * n + cols[:, q], w * vals[:, p] * vals[:, q])
            atb = np.zeros(n)
            for p in range(5):
                np.add.at(atb, cols[:, p], w * vals[:, p] * rhs)
            x = np.linalg.solve(ata.reshape(n, n) + prior, atb + prior_rhs)
            res = (vals * x[cols]).sum(axis=1) - rhs
            robust = 1.4826 * float(np.median(np.abs(res[keep])))
            keep = np.abs(res) < 3.0 * max(robust, 1e-3)
        return x, keep

    def misfit(self, table: np.ndarray, keep: np.ndarray) -> float:
        """The weighted RMS residual of the observations kept under a curve, each unknown
        ratio at its best (the weighted mean of its pair's residuals)."""
        cols, unk, n_unknown = self.cols, self.unk, self.n_unknown
        lg = np.log(np.maximum(np.asarray(table, np.float64), 1e-9))
        r = (self.vals[:, :4] * lg[cols[:, :4]]).sum(axis=1) - self.rhs
        w = self.trust * keep
        free = unk >= 0
        best = np.bincount(unk[free], w[free] * r[free], n_unknown) / \
            np.maximum(np.bincount(unk[free], w[free], n_unknown), 1e-12)
        r[free] -= best[unk[free]]
        return float(np.sqrt(np.sum(w * r * r) / np.sum(w)))


def _response_observations(pairs: Sequence[ResponsePair], srgb: np.ndarray
                           ) -> tuple[_ResponseSystem, float]:
    """(the pairs' observations as a _ResponseSystem, the spread (std) of the unknown
    ratios' sRGB log ratios). Raises InputError for too few observations."""
    # observations: one per (pixel, channel); each unknown ratio (pair, channel) an unknown
    za, zb, dv, unk, rhs0 = [], [], [], [], []
    n_unknown = 0
    spread_logs = []
    for a, b, d, log_r in pairs:
        if a.shape[0] < 5:
            continue
        for c in range(3):
            za.append(a[:, c])
            zb.append(b[:, c])
            dv.append(d)
            if log_r is None:
                unk.append(np.full(a.shape[0], n_unknown))
                rhs0.append(np.zeros(a.shape[0]))
                spread_logs.append(float(np.median(
                    np.log(np.interp(a[:, c], np.arange(256), srgb)) -
                    np.log(np.interp(b[:, c], np.arange(256), srgb)))))
                n_unknown += 1
            else:
                unk.append(np.full(a.shape[0], -1))
                rhs0.append(np.full(a.shape[0], log_r))
    if not za or sum(v.size for v in za) < 2000:
        raise InputError("too few flat, unclipped overlaps between the sweep's frames to "
                         "measure its response curve; keeping sRGB")
    za, zb, dv, unk, rhs0 = (np.concatenate(v) for v in (za, zb, dv, unk, rhs0))
    spread = float(np.std(spread_logs)) if spread_logs else 0.0
    return _ResponseSystem(za, zb, dv, unk, rhs0, n_unknown), spread


def _response_prior(obs: _ResponseSystem, n: int, log_srgb: np.ndarray, srgb: np.ndarray,
                    known: int) -> tuple[np.ndarray, np.ndarray]:
    """The prior rows' normal equations (n x n, n): smoothness of log g - log sRGB,
    log g(255) = 0 and, with no known ratio, sRGB's log ratio between the 10th and 90th
    percentile codes."""
    d2 = np.zeros((254, n))
    idx = np.arange(254)
    d2[idx, idx], d2[idx, idx + 1], d2[idx, idx + 2] = 1.0, -2.0, 1.0
    prior = d2.T @ d2 * _SMOOTH ** 2
    prior_rhs = d2.T @ (d2[:, :256] @ log_srgb) * _SMOOTH ** 2
    prior[255, 255] += _ANCHOR ** 2  # log g(255) = 0
    if not known:  # the exponent: sRGB's log ratio between the 10th and 90th percentile codes
        z1, z2 = (int(round(v)) for v in np.percentile(np.concatenate([obs.za, obs.zb]),
                                                       [10, 90]))
        row = np.zeros(n)
        row[z1], row[z2] = -1.0, 1.0
        prior += _ANCHOR ** 2 * np.outer(row, row)
        prior_rhs += _ANCHOR ** 2 * row * float(np.log(srgb[z2] / srgb[z1]))
    prior[np.arange(n), np.arange(n)] += 1e-9
    return prior, prior_rhs


def _polynomial_curve(table: np.ndarray, counts: np.ndarray, lo: int, hi: int
                      ) -> ResponseCurve | None:
    """The Mitsunaga-Nayar polynomial g(m) = m^N + sum_(n<N) c_n (m^n - m^N) (so that g(1) = 1,
    g(0) = 0) nearest `table` over codes lo..hi, weighted by the square root of each code's
    observations (and a floor, so that rare codes still count) over g there (relative
    errors, as the fit's log g has them): the highest degree up to
    RESPONSE_DEGREE, and at least 3, that is monotonic; None if none is."""
    z = np.arange(256)
    m = z / 255.0
    sel = z >= 0  # every code: beyond those seen, the table's continuation keeps it monotone
    t = table / table[255]
    # relative errors (the fit and its check are in log g): each code weighted by 1 / g
    w = np.sqrt(counts + 0.05 * max(counts.max(), 1)) / np.maximum(t, 1e-3)
    for degree in range(RESPONSE_DEGREE, 2, -1):
        basis = np.stack([m ** k - m ** degree for k in range(1, degree)], axis=1) \
            if degree > 1 else np.zeros((256, 0))
        target = t - m ** degree
        if degree > 1:
            c, *_ = np.linalg.lstsq(basis[sel] * w[:, None], target[sel] * w, rcond=None)
        else:
            c = np.zeros(0)
        coeffs = tuple(c) + (1.0 - float(np.sum(c)),)
        try:
            return ResponseCurve("polynomial", coeffs)
        except InputError:
            continue
    return None


def response_from_sweep(frames: Sequence[np.ndarray], camera: Camera, *,
                        exposure_ev: Sequence[float] | None = None,
                        matches: Sequence[FrameMatches] | None = None) -> ResponseFit:
    """`estimate_response` of a whole sweep, as `camlight capture` runs it: the matches of its
    reference frames (EV 0; every frame without `exposure_ev`), the vignetting measured from
    them (`estimate_vignetting`; none where too few points) divided out, a bracket's darker
    frames at their known stops.

    Parameters
    ----------
    frames : the sweep's frames, (H, W, 3) uint8 codes of `camera`'s size, in order.
    camera : the sweep's camera (self-calibrated or given).
    exposure_ev : each frame's EV stop (a bracket), or None.
    matches : the reference frames' matches, when already made (`track_matches` of the
        reference frames alone).

    Returns
    -------
    ResponseFit

    Raises
    ------
    InputError : as `estimate_response` (too few overlaps, too little exposure variation).
    """
    evs = None if exposure_ev is None else [float(e) for e in exposure_ev][:len(frames)]
    reference = list(range(len(frames))) if evs is None else \
        [i for i, e in enumerate(evs) if e == 0]
    refs = [frames[i] for i in reference]
    if matches is None:
        matches = track_matches(refs)
    try:
        vignetting = estimate_vignetting(refs, matches, camera)
    except InputError:
        vignetting = None
    return estimate_response(frames, camera, matches, reference=reference, exposure_ev=evs,
                             vignetting=vignetting)