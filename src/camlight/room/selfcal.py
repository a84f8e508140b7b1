"""Self-calibration from a sweep: the camera's focal lengths and radial distortion from the
video of a camera turning about its centre, with no board (docs/camera.md).

Model. A camera that only rotates sees a world direction at ray r_a in frame a and at
r_b = R_ba r_a in frame b, whatever the depth; with the intrinsics K and the distortion d, a
pixel x has the ray r(x; K, d). Wrong intrinsics bend the rays so that no rotation maps one
frame's matched points onto the other's (with a pinhole and no distortion this is the
homography H = K R K^-1 of Hartley 1994, "Self-calibration from multiple views with a rotating
camera", and de Agapito, Hayman and Reid 1998, "Self-calibration of a rotating camera with
varying intrinsic parameters").

Method.

1. Matches (`track_matches`): Shi-Tomasi corners of every third frame are tracked with
   pyramidal Lucas-Kanade through the following frames (checked forward and backward at every
   step), on the registration's exposure-invariant tracking image
   (`RotationTracker.grey`: high-passed log luminance) at the frame's full size; the corners
   that survive 4 and 8 frames give two pairs of matched pixels.
2. Start: with no field of view given, the horizontal aperture (square pixels, no distortion)
   that minimises the pairs' truncated reprojection error over 30-120 degrees; otherwise the
   camera given.
3. Refinement (`self_calibrate`): Levenberg-Marquardt over theta = (log fx, log fy, k1) (and
   the principal point where asked), minimising the reprojection error in pixels of every
   match, sum |pi(R_ab r(x_a; theta); theta) - x_b|^2, where each pair's rotation R_ab is the
   closed-form (Kabsch) best fit of its rays for the current theta (variable projection: the
   rotations never enter the parameter vector). Matches with errors beyond 3 times the robust
   RMS (and 2 pixels) are dropped, and the fit is run again.

The result is an "opencv" camera (a "fisheye" one from an equidistant or fisheye start) with
the fitted fx, fy, k1 and the other coefficients of the start.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from ..camera import Camera
from ..colour import SRGB_DECODE_LUT, luminance
from ..errors import InputError
from .registration import RegistrationOptions, RotationTracker, kabsch_rotation

__all__ = ["FrameMatches", "SelfCalibration", "Vignetting", "estimate_vignetting",
           "self_calibrate", "track_matches"]

#: Lucas-Kanade settings of the matches (as the tracker's, on the full frame)
_LK = dict(winSize=(15, 15), maxLevel=3,
           criteria=(cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01))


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
            p1, st, _ = cv2.calcOpticalFlowPyrLK(prev, g, pts, None, **_LK)
            pb, stb, _ = cv2.calcOpticalFlowPyrLK(g, prev, p1, None, **_LK)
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


@dataclass(frozen=True, eq=False)
class SelfCalibration:
    """A sweep's self-calibration.

    Attributes
    ----------
    camera : the calibrated camera (home pose).
    start : the camera the refinement started from.
    rms_px : the RMS reprojection error of the matches kept, pixels.
    pairs, points : the frame pairs and matched points used.
    rms_start_px : the same error for the starting camera (over the same matches).
    matches : the matches it was fitted to (for `estimate_vignetting`).
    extra : further measurements recorded with it (``to_dict`` adds them: the vignetting).
    """

    camera: Camera
    start: Camera
    rms_px: float
    pairs: int
    points: int
    rms_start_px: float
    matches: list = field(default_factory=list, repr=False)
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """The result as JSON-ready fields (ROOM.json's ``self_calibration``).

        Returns
        -------
        dict : fov_x_deg, fov_y_deg, fx, fy, cx, cy, distortion, model, rms_px, rms_start_px,
            pairs, points, start_fov_deg, and `extra`'s entries.
        """
        c = self.camera
        return {"model": c.model, "fov_x_deg": round(math.degrees(c.fov_x_rad), 4),
                "fov_y_deg": round(math.degrees(c.fov_y_rad), 4), "fx": round(c.fx, 4),
                "fy": round(c.fy, 4), "cx": round(c.cx, 4), "cy": round(c.cy, 4),
                "distortion": [round(v, 6) for v in c.distortion_coefficients],
                "rms_px": round(self.rms_px, 4), "rms_start_px": round(self.rms_start_px, 4),
                "pairs": self.pairs, "points": self.points,
                "start_fov_deg": [round(math.degrees(self.start.fov_x_rad), 4),
                                  round(math.degrees(self.start.fov_y_rad), 4)], **self.extra}


class _Problem:
    """The matches and the camera a parameter vector stands for."""

    def __init__(self, matches: Sequence[FrameMatches], start: Camera, principal: bool):
        self.start = replace(start, yaw_rad=0.0, pitch_rad=0.0, roll_rad=0.0)
        self.principal = principal
        self.model = "fisheye" if start.model in ("fisheye", "equidistant") else "opencv"
        n = 4 if self.model == "fisheye" else 5
        rest = start.distortion_coefficients if start.model == self.model else (0.0,) * n
        self.rest = tuple(rest)
        self.sizes = np.array([len(m.points_a) for m in matches])
        self.a = np.concatenate([m.points_a for m in matches])
        self.b = np.concatenate([m.points_b for m in matches])
        self.keep = np.ones(len(self.a), bool)
        self.bounds = np.concatenate([[0], np.cumsum(self.sizes)])

    def theta0(self) -> np.ndarray:
        s = self.start
        t = [math.log(s.fx), math.log(s.fy), self.rest[0]]
        if self.principal:
            t += [s.cx, s.cy]
        return np.array(t, np.float64)

    def camera(self, theta: np.ndarray) -> Camera:
        s = self.start
        cx, cy = (theta[3], theta[4]) if self.principal else (s.cx, s.cy)
        w, h = s.width, s.height
        cx = float(np.clip(cx, 0.25 * w, 0.75 * w))
        cy = float(np.clip(cy, 0.25 * h, 0.75 * h))
        return Camera.from_intrinsics(w, h, math.exp(theta[0]), math.exp(theta[1]), cx, cy,
                                      model=self.model,
                                      distortion=(float(theta[2]),) + self.rest[1:],
                                      mirrored=s.mirrored)

    def residuals(self, cam: Camera) -> np.ndarray:
        """(n, 2) pixel residuals of every match (kept or not) for `cam`."""
        ra = cam.pixel_to_direction(self.a[:, 1], self.a[:, 0])
        rb = cam.pixel_to_direction(self.b[:, 1], self.b[:, 0])
        out = np.zeros((len(self.a), 2))
        for lo, hi in zip(self.bounds[:-1], self.bounds[1:]):
            k = self.keep[lo:hi]
            if np.count_nonzero(k) < 3:
                out[lo:hi] = 0.0
                continue
            r = kabsch_rotation(ra[lo:hi][k], rb[lo:hi][k])
            rows, cols, _ = cam.direction_to_pixel(ra[lo:hi] @ r.T)
            out[lo:hi, 0] = cols - self.b[lo:hi, 0]
            out[lo:hi, 1] = rows - self.b[lo:hi, 1]
        return np.nan_to_num(out, nan=1e3, posinf=1e3, neginf=-1e3)

    def cost_vector(self, theta: np.ndarray) -> np.ndarray:
        return self.residuals(self.camera(theta))[self.keep].ravel()


def _levenberg_marquardt(problem: _Problem, theta: np.ndarray, iterations: int = 30
                         ) -> np.ndarray:
    """Minimise |problem.cost_vector(theta)|^2 (numeric Jacobian, central differences)."""
    lam = 1e-3
    r = problem.cost_vector(theta)
    cost = float(r @ r)
    steps = np.array([1e-5, 1e-5, 1e-5] + ([0.01, 0.01] if problem.principal else []))
    for _ in range(iterations):
        done = False
        jac = np.empty((r.size, theta.size))
        for k in range(theta.size):
            d = np.zeros_like(theta)
            d[k] = steps[k]
            jac[:, k] = (problem.cost_vector(theta + d) - problem.cost_vector(theta - d)) / \
                (2 * steps[k])
        jtj = jac.T @ jac
        g = jac.T @ r
        improved = False
        for _ in range(8):
            step = np.linalg.solve(jtj + lam * np.diag(np.diag(jtj) + 1e-12), -g)
            trial = theta + step
            rt = problem.cost_vector(trial)
            ct = float(rt @ rt)
            if ct < cost:
                theta, r, improved = trial, rt, True
                lam = max(lam / 4, 1e-9)
                done = cost - ct < 1e-10 * cost
                cost = ct
                break
            lam *= 8
        if not improved or done:
            break
    return theta


def self_calibrate(frames: Sequence[np.ndarray] | None, start: Camera, *,
                   fov_given: bool = True, principal: bool = False,
                   matches: Sequence[FrameMatches] | None = None) -> SelfCalibration:
    """The camera of a sweep, from the sweep itself (module docstring).

    Parameters
    ----------
    frames : the sweep's frames, (H, W, 3) uint8 sRGB RGB codes of `start`'s size (unused
        when `matches` are given).
    start : the starting camera (its size, feed and the coefficients not fitted are kept).
    fov_given : whether `start`'s apertures were stated; if not, step 2 of the module
        docstring searches them first.
    principal : also fit the principal point (weakly constrained by rotations alone).
    matches : the matched points, when already made (`track_matches`).

    Returns
    -------
    SelfCalibration

    Raises
    ------
    InputError : too few matched points (fewer than 5 pairs of 20): a sweep that barely
        turns, or a blank room.
    """
    if matches is None:
        matches = track_matches(frames or [])
    matches = [m for m in matches if len(m.points_a) >= 20]
    if len(matches) < 5:
        raise InputError(f"self-calibration needs the camera to turn over a textured room: "
                         f"{len(matches)} pairs of frames matched (at least 5 are needed); "
                         "state the field of view or a calibrated camera instead")
    problem = _Problem(matches, start, principal)
    base = problem.start
    if not fov_given:
        best = None
        for fov_deg in np.arange(30.0, 120.5, 1.0):
            f = base.width / 2 / math.tan(math.radians(fov_deg) / 2)
            theta = np.array([math.log(f), math.log(f), 0.0])
            if principal:
                theta = np.concatenate([theta, [base.cx, base.cy]])
            res = problem.residuals(problem.camera(theta))
            cost = float(np.minimum(np.sum(res ** 2, axis=1), 9.0).sum())
            if best is None or cost < best[0]:
                best = (cost, theta)
        theta = best[1]
    else:
        theta = problem.theta0()
    start_cam = problem.camera(theta)
    res0 = problem.residuals(start_cam)
    # robust start: drop gross mismatches first
    err0 = np.hypot(res0[:, 0], res0[:, 1])
    problem.keep = err0 < max(5.0 * float(np.median(err0)), 3.0)
    for _ in range(3):
        theta = _levenberg_marquardt(problem, theta)
        err = np.hypot(*problem.residuals(problem.camera(theta)).T)
        robust = 1.4826 * float(np.median(err[problem.keep]))
        keep = err < max(3.0 * robust, 2.0)
        if np.array_equal(keep, problem.keep):
            break
        problem.keep = keep
    cam = problem.camera(theta)
    err = np.hypot(*problem.residuals(cam).T)[problem.keep]
    err_start = np.hypot(*problem.residuals(start_cam).T)[problem.keep]
    return SelfCalibration(cam, base, float(np.sqrt(np.mean(err ** 2))), len(matches),
                           int(np.count_nonzero(problem.keep)),
                           float(np.sqrt(np.mean(err_start ** 2))), list(matches))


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
