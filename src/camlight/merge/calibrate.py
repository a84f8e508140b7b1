"""A camera's response curve from a bracketed capture of a static scene (`calibrate_response`:
Debevec-Malik through OpenCV, anchored at `ANCHOR_CODE`)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from ..colour import SRGB_DECODE_LUT
from ..errors import InputError, UsageError
from .curve import ANCHOR_CODE, Response
from .ev import gains_from_ev, parse_ev
from .trust import _as_codes

__all__ = ["calibrate_response"]


def calibrate_response(frames: Sequence[np.ndarray], ev: Sequence[float] | np.ndarray, *,
                       samples: int = 256, smoothness: float = 10.0,
                       name: str = "calibrated") -> Response:
    """Recover a camera's response from a bracketed capture of a static scene.

    Debevec and Malik 1997 ("Recovering High Dynamic Range Radiance Maps from Photographs",
    section 2.1) through OpenCV's `CalibrateDebevec`: the log inverse response g(z) = ln f⁻¹(z)
    and the log radiances of `samples` pixels are solved for together by least squares, with
    the smoothness term `smoothness` * g''(z), weighted by a hat function of z.

    Parameters
    ----------
    frames : n >= 2 frames (H, W, 3) uint8 RGB of one static view.
    ev : their EV stops (relative exposure 2^EV), one per frame.
    samples : pixels the least squares solves for (picked to cover the codes of every frame).
    smoothness : the weight lambda of the smoothness term.
    name : the curve's name.

    Returns
    -------
    Response whose table is f⁻¹ per channel, made non-decreasing (least squares can dip where a
    code is rare) and scaled by one factor for all channels so that the mean over channels at
    code 128 (`ANCHOR_CODE`) equals the sRGB decoding's (0.2159): the curve's own scale is
    arbitrary (g is known up to a constant), and this keeps frames in the units the sRGB
    assumption gives them at mid grey and keeps the white balance the channels measured.

    Raises
    ------
    UsageError
        For fewer than two frames, or stops spanning less than 1 EV (or unusable, `parse_ev`).
    InputError
        For frames of different sizes, flat frames, or a curve that cannot be recovered.
    """
    if len(frames) < 2:
        raise UsageError(f"calibrating a response needs at least 2 exposures, got {len(frames)}")
    codes = [_as_codes(f, f"frame {i + 1}") for i, f in enumerate(frames)]
    if any(c.shape != codes[0].shape or c.ndim != 3 for c in codes):
        sizes = ", ".join(f"{c.shape[1]}x{c.shape[0]}" for c in codes)
        raise InputError(f"the frames differ in size ({sizes}); a bracket is one view")
    ev = parse_ev(list(ev), len(codes))
    if np.ptp(ev) < 1.0:
        raise UsageError("calibrating a response needs exposures at least 1 EV apart in all")
    spread = [float(np.std(c[::4, ::4])) for c in codes]
    if max(spread) < 1.0:
        raise InputError("the frames are flat (one value everywhere): nothing to calibrate on")
    times = gains_from_ev(ev).astype(np.float32)
    picked = _stratified_pixels(codes, int(samples))
    side = int(math.ceil(math.sqrt(picked.size)))
    picked = np.resize(picked, side * side)  # repeat a few to fill the square
    # OpenCV samples a regular grid; on a side x side image of the chosen pixels with
    # side^2 samples that grid is every pixel, so the samples cover the codes evenly
    calib = cv2.createCalibrateDebevec(samples=side * side, lambda_=float(smoothness),
                                       random=False)
    bgr = [np.ascontiguousarray(c.reshape(-1, 3)[picked].reshape(side, side, 3)[..., ::-1])
           for c in codes]
    curve = calib.process(bgr, times).reshape(256, 3)[:, ::-1].astype(np.float64)  # RGB
    if not np.all(np.isfinite(curve)) or np.any(curve <= 0):
        raise InputError("the response could not be recovered from these frames (too few "
                         "distinct codes; use a scene with dark and bright parts)")
    curve = np.maximum.accumulate(curve, axis=0)
    scale = float(SRGB_DECODE_LUT[ANCHOR_CODE]) / float(curve[ANCHOR_CODE].mean())
    return Response(curve * scale, name)


def _stratified_pixels(codes: list[np.ndarray], count: int) -> np.ndarray:
    """Flat indices of about `count` pixels whose codes cover the range in every exposure:
    for each frame, an equal share from each of 16 bins of its green code (seeded, so a
    calibration is repeatable). A grid of pixels would mostly sample the common dark and mid
    codes and leave the bright end of the curve to the smoothness term."""
    rng = np.random.default_rng(0)
    bins = 16
    share = max(1, count // (bins * len(codes)))
    chosen = []
    for c in codes:
        g = c[..., 1].ravel()
        for b in range(bins):
            at = np.flatnonzero((g >= 256 * b // bins) & (g < 256 * (b + 1) // bins))
            if at.size:
                chosen.append(rng.choice(at, min(share, at.size), replace=False))
    return np.unique(np.concatenate(chosen))
