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
   that survive 4 and 8 frames give two pairs of matched pixels. A bracket's corners are
   tracked through every frame, across its stops (`calibration_matches`).
2. Start: with no field of view given, the horizontal aperture (square pixels, no distortion)
   that minimises the pairs' truncated reprojection error over 30-120 degrees; otherwise the
   camera given.
3. Refinement (`self_calibrate`): Levenberg-Marquardt over theta = (log fx, log fy, k1) (and
   the principal point where asked), minimising the reprojection error in pixels of every
   match, sum |pi(R_ab r(x_a; theta); theta) - x_b|^2, where each pair's rotation R_ab is the
   closed-form (Kabsch) best fit of its rays for the current theta (variable projection: the
   rotations never enter the parameter vector), plus one prior term: a webcam's pixels are
   square, log(fy / fx) ~ N(0, PIXEL_ASPECT_SIGMA^2), weighted against the matches' own
   residual RMS s as the row (s / PIXEL_ASPECT_SIGMA) log(fy / fx). A sweep that nods
   determines fy itself (thousands of points outweigh the one row); one that only turns
   left and right says nothing of fy (a pure yaw moves no point's row by anything fy
   scales) and gets square pixels, where the free fit wandered (sim:demo's turn: fy 2.3
   times fx, docs/camera.md). Matches with errors beyond 3 times the robust RMS (and 2
   pixels) are dropped, and the fit is run again.

The result is an "opencv" camera (a "fisheye" one from an equidistant or fisheye start) with
the fitted fx, fy, k1 and the other coefficients of the start.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..camera import Camera
from ..errors import InputError
from .matches import FrameMatches, track_matches
from .registration import kabsch_rotation
# the sweep's other estimates, importable from here as before the split
from .response_fit import (MIN_EXPOSURE_SPREAD, RESPONSE_DEGREE, ResponseFit, ResponsePair,
                           estimate_response, fit_response, response_from_sweep,
                           response_pairs)
from .vignetting import Vignetting, estimate_vignetting

__all__ = ["FrameMatches", "MIN_EXPOSURE_SPREAD", "RESPONSE_DEGREE", "ResponseFit",
           "ResponsePair", "SelfCalibration", "Vignetting", "calibration_matches",
           "estimate_response",
           "estimate_vignetting", "fit_response", "response_pairs",
           "response_from_sweep", "self_calibrate", "track_matches"]


#: the prior's spread of a webcam's pixel aspect, log(fy / fx) (module docstring, step 3): a
#: stated prior (sensors' pixels are square; a resolution scaled from another aspect is
#: not), not fitted to any room
PIXEL_ASPECT_SIGMA = 0.01
#: the largest median reprojection error (over every match, pixels of a frame 320 wide;
#: proportionally more for a wider one) a fit may leave and still be a camera that turns
#: about its centre (docs/camera.md): a handheld clip that moves past near objects (OpenCV's
#: box.mp4) leaves 1.74 at 320 (3.48 at its 640) while its fit bends to k1 -1.46. A bound on
#: the rotation model's residual, not fitted to any room. The median, not the RMS: a few
#: mismatches kept by the 3-sigma rule lift the RMS of a good fit to 4 px (pmndrs_sunset's
#: realistic bracketed sweep, median 0.46).
MAX_MEDIAN_PX_320 = 1.0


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
    median_px : the median reprojection error over every match (kept or not), pixels.
    """

    camera: Camera
    start: Camera
    rms_px: float
    pairs: int
    points: int
    rms_start_px: float
    matches: list = field(default_factory=list, repr=False)
    extra: dict = field(default_factory=dict)
    median_px: float = math.nan

    def to_dict(self) -> dict:
        """The result as JSON-ready fields (ROOM.json's ``self_calibration``).

        Returns
        -------
        dict : fov_x_deg, fov_y_deg, fx, fy, cx, cy, distortion, model, rms_px, rms_start_px,
            median_px,
            pairs, points, start_fov_deg, and `extra`'s entries.
        """
        c = self.camera
        return {"model": c.model, "fov_x_deg": round(math.degrees(c.fov_x_rad), 4),
                "fov_y_deg": round(math.degrees(c.fov_y_rad), 4), "fx": round(c.fx, 4),
                "fy": round(c.fy, 4), "cx": round(c.cx, 4), "cy": round(c.cy, 4),
                "distortion": [round(v, 6) for v in c.distortion_coefficients],
                "rms_px": round(self.rms_px, 4), "rms_start_px": round(self.rms_start_px, 4),
                "median_px": None if math.isnan(self.median_px) else round(self.median_px, 4),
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
        self.aspect_weight = 0.0  # the prior row's weight, s / PIXEL_ASPECT_SIGMA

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
        """The kept matches' pixel residuals, then the pixel-aspect prior's row."""
        res = self.residuals(self.camera(theta))[self.keep].ravel()
        return np.append(res, self.aspect_weight * (theta[1] - theta[0]))

    def weigh_aspect(self, theta: np.ndarray) -> None:
        """The prior row's weight: the kept matches' RMS residual over PIXEL_ASPECT_SIGMA."""
        res = self.residuals(self.camera(theta))[self.keep]
        rms = float(np.sqrt(np.mean(np.sum(res ** 2, axis=1)) / 2)) if len(res) else 0.0
        self.aspect_weight = rms / PIXEL_ASPECT_SIGMA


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


def calibration_matches(frames: Sequence[np.ndarray],
                        exposure_ev: Sequence[float] | None = None,
                        reference: Sequence[FrameMatches] | None = None) -> list[FrameMatches]:
    """The matches `self_calibrate` fits for a sweep, frame indices into `frames`: an LDR
    sweep's own (`track_matches`); a bracket's tracked through every frame, whatever its
    stop (the tracking image is exposure-free), or its reference (EV 0) frames' where
    those give more pairs.

    Tracked through the reference frames alone, a bracket's corners step two or more frames
    of the turn at a time and few survive (docs/camera.md: on the 19 panoramas' realistic
    bracketed sweeps 8 pairs in the median, the aperture found 0.46 degrees off in the
    median; through every frame 64 pairs, 0.18 degrees). A room whose darker frames show
    too little to track (blender_interior's: 2 pairs) keeps its reference frames' (8).

    Parameters
    ----------
    frames : the sweep's frames, (H, W, 3) uint8 codes, in order.
    exposure_ev : each frame's EV stop (a bracket), or None (an LDR sweep).
    reference : the reference frames' matches, when already made (`track_matches` of the
        EV 0 frames alone, their indices counted among those frames).

    Returns
    -------
    list of FrameMatches : indices into `frames`.
    """
    frames = list(frames)
    if exposure_ev is None:
        return list(reference) if reference is not None else track_matches(frames)
    index = [i for i, ev in enumerate(exposure_ev) if ev == 0]
    if reference is None:
        reference = track_matches([frames[i] for i in index])
    home = [replace(m, frame_a=index[m.frame_a], frame_b=index[m.frame_b]) for m in reference]
    every = track_matches(frames)
    return every if len(every) > len(home) else home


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
        turns, or a blank room; or matches no turning camera explains (the fit's median
        reprojection error above MAX_MEDIAN_PX_320, scaled to the frame's width): a camera
        that moved as well as turned, near the room's surfaces.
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
        problem.weigh_aspect(theta)
        theta = _levenberg_marquardt(problem, theta)
        err = np.hypot(*problem.residuals(problem.camera(theta)).T)
        robust = 1.4826 * float(np.median(err[problem.keep]))
        keep = err < max(3.0 * robust, 2.0)
        if np.array_equal(keep, problem.keep):
            break
        problem.keep = keep
    cam = problem.camera(theta)
    every = np.hypot(*problem.residuals(cam).T)
    err = every[problem.keep]
    err_start = np.hypot(*problem.residuals(start_cam).T)[problem.keep]
    median = float(np.median(every))
    bound = MAX_MEDIAN_PX_320 * base.width / 320.0
    if not median <= bound:
        raise InputError(f"the sweep's matches fit no camera turning about its centre (a "
                         f"median {median:.2f} px of reprojection error after the fit, at "
                         f"most {bound:.2f} for a turn): the camera moved as well as turned, "
                         "near what it saw; turn it in place, or state the field of view or "
                         "a calibrated camera instead")
    return SelfCalibration(cam, base, float(np.sqrt(np.mean(err ** 2))), len(matches),
                           int(np.count_nonzero(problem.keep)),
                           float(np.sqrt(np.mean(err_start ** 2))), list(matches),
                           median_px=median)

