"""A room sweep in, a `RoomMap` out: registration, accumulation, the fill of what was never
seen (docs/room-capture.md).

Online, every frame is registered (camlight.room.registration) and accumulated at its current
rotation, which gives the progress figures and the preview; the reduced frames (about the
map's resolution, a few kB each) are kept. At the end the keyframe graph is optimized once
more and the map is accumulated again from the kept frames at the refined rotations, so loop
closures found late correct every frame. Directions never seen take the learned prior's fill
F (camlight.extrapolation, ``prior`` mode, predicted from the home frame), blended by the
coverage weight c: L = c X + (1 - c) F. Lights that clipped in every frame are raised from
their floors by the learned highlight model (camlight.room.highlights).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace

import numpy as np

from ..camera import Camera
from ..colour import SRGB_DECODE_LUT
from ..errors import InputError
from ..extrapolation import PRIOR_FLOOR, LightingPrior, frame_features
from ..io import shipped_prior
from ..pipeline import Pipeline, Settings
from ..projections import get_projection
from ..sh import sh_basis
from .accumulate import ReducedFrame, RoomAccumulator
from .highlights import HighlightModel
from .registration import RegistrationOptions, RotationTracker, rotation_log
from .roommap import RoomMap

__all__ = ["BLUR_FRACTION", "CaptureProgress", "MIN_COVERAGE", "blur_weights", "capture_room",
           "codes_from_linear"]

#: a sweep that sees less of the sphere than this is refused (the home frame alone sees 7%)
MIN_COVERAGE = 0.10
#: the exposure time as a fraction of the frame interval that the blur weighting assumes (a
#: webcam indoors at 30 frames/s exposes about 1/60 s)
BLUR_FRACTION = 0.5

#: linear [0, 1] in 65536 steps -> the nearest 8-bit sRGB code (the decode table's inverse)
_MID = (SRGB_DECODE_LUT[1:] + SRGB_DECODE_LUT[:-1]) / 2
_ENCODE = np.searchsorted(_MID, (np.arange(65536) + 0.5) / 65536).astype(np.uint8)


def codes_from_linear(linear: np.ndarray) -> np.ndarray:
    """Linear [0, 1] RGB (H, W, 3) decoded from 8-bit sRGB -> those codes again, uint8 (values
    above 1, from an HDR frame, become 255).

    Parameters
    ----------
    linear : (H, W, 3) linear RGB (any shape works: the lookup is per value).

    Returns
    -------
    uint8 codes of the same shape: the nearest sRGB code of each value.

    Examples
    --------
    >>> codes = np.array([0, 1, 128, 254, 255], np.uint8)
    >>> codes_from_linear(SRGB_DECODE_LUT[codes]).tolist()
    [0, 1, 128, 254, 255]
    """
    idx = np.clip(np.asarray(linear, np.float32) * 65536.0, 0, 65535).astype(np.uint16)
    return _ENCODE[idx]


@dataclass(frozen=True)
class CaptureProgress:
    """What a capture reports as it goes (`capture_room`'s ``progress``).

    Attributes
    ----------
    frame : frames read so far (from 1).
    registered : frames registered so far.
    skipped : frames the tracker skipped so far.
    coverage_sphere : the seen fraction of the sphere's solid angle, in [0, 1].
    coverage_view_diffuse : the seen share of the cosine lobe about the home view axis +z.
    status : the last frame's registration status ("home", "tracked", "skipped", ...).
    """

    frame: int
    registered: int
    skipped: int
    coverage_sphere: float
    coverage_view_diffuse: float
    status: str


def capture_room(frames: Iterable[np.ndarray], camera: Camera, *, rows: int = 128,
                 options: RegistrationOptions | None = None,
                 prior: LightingPrior | None = None,
                 progress: Callable[[CaptureProgress, RoomAccumulator], None] | None = None,
                 min_coverage: float = MIN_COVERAGE,
                 highlights: HighlightModel | bool = True,
                 blur_fraction: float = BLUR_FRACTION) -> RoomMap:
    """Build the room map of a sweep: `frames` are 8-bit sRGB RGB codes (H, W, 3) uint8 of
    `camera`, the first at the home pose. Raises InputError when nothing registers or the
    sweep covers less than `min_coverage` of the sphere (saying how many frames registered and
    what they covered).

    `highlights`: the lights that clipped in every frame are raised from their floors by this
    model (camlight.room.highlights; True: the shipped one; False: kept as floors).

    Parameters
    ----------
    frames : the sweep's frames, (H, W, 3) uint8 sRGB RGB codes of `camera`'s size, in order.
    camera : the webcam (its orientation is ignored: the first frame is the home pose).
    rows : the room map's rows (2 rows columns).
    options : the tracker's settings (default `RegistrationOptions()`).
    prior : the lighting prior whose fill F takes the directions never seen (None: shipped).
    progress : called (CaptureProgress, the online accumulator) after the first frame, every
        10th and every skipped one, or None.
    min_coverage : the least seen fraction of the sphere accepted (0 accepts any sweep).
    highlights : the highlight model, True or False (above).
    blur_fraction : the exposure time as a fraction of the frame interval (0 turns the blur
        weighting off): a frame's blur is taken as its registered turn per frame times this,
        and its weight in the merge is 1 / (1 + (blur / one map pixel)^2).

    Returns
    -------
    RoomMap : lat-long, home-pose world frame, in the home frame's exposure units; its info
        records frames used and skipped, keyframes, loop closures, coverage, timing and each
        frame's rotation and gain.

    Raises
    ------
    InputError
        For a frame of another size or type, no frames, no frame registered after the first
        (with `min_coverage` > 0), or coverage below `min_coverage`.
    """
    home = replace(camera, yaw_rad=0.0, pitch_rad=0.0, roll_rad=0.0)
    tracker = RotationTracker(home, options)
    acc = RoomAccumulator(home, rows)
    kept: list[tuple[int, ReducedFrame]] = []
    home_codes = None
    t0 = time.perf_counter()
    n = 0
    for n, codes in enumerate(frames, start=1):
        codes = np.asarray(codes)
        if codes.shape != (home.height, home.width, 3) or codes.dtype != np.uint8:
            raise InputError(f"frame {n}: expected {home.width}x{home.height} 8-bit RGB, got "
                             f"shape {codes.shape} {codes.dtype}")
        res = tracker.add(codes)
        if home_codes is None:
            home_codes = codes.copy()
        if res.rotation is not None:
            small = acc.reduce(codes)
            if not res.floating:  # a floating stretch waits until it is linked home
                acc.add(small, res.rotation)
            kept.append((res.index, small))
        if progress:
            cov = acc.coverage() if (n % 10 == 1 or res.rotation is None) else None
            if cov is not None:
                progress(CaptureProgress(n, len(kept), tracker.skipped, cov["sphere"],
                                         cov["view_diffuse"], res.status), acc)
    if home_codes is None:
        raise InputError("the source delivered no frames")
    elapsed = time.perf_counter() - t0
    rotations = tracker.rotations()
    # the vignetting the tracker measured from its tracked frames (or was given) is divided out
    final = RoomAccumulator(home, rows, vignetting=tracker.vignetting)
    used = []
    weights = blur_weights(rotations, 2 * math.pi / final.shape[1], blur_fraction)
    for index, small in kept:
        r = rotations[index]
        if r is None:
            continue
        final.add(small, r, weight=weights[index])
        used.append(index)
    cov = final.coverage()
    if len(used) <= 1 and min_coverage > 0:
        raise InputError(f"no frame after the first registered ({n} frames, {tracker.skipped} "
                         "skipped): turn the camera slowly, facing more than a blank wall")
    if cov["sphere"] < min_coverage:
        raise InputError(f"the sweep covered {100 * cov['sphere']:.0f}% of the sphere ("
                         f"{len(used)} of {n} frames registered); at least "
                         f"{100 * min_coverage:.0f}% is needed: turn the camera around the room "
                         "and up to the ceiling")
    merged = final.merge
    # every seen direction is measured (a clipped one as a floor, a black one as its darkest
    # reading): the trust weights already chose among its observations
    coverage = merged.seen.astype(np.float32)
    fill = prior_fill(home_codes, home, final.shape, prior)
    radiance = coverage[..., None] * merged.radiance + (1.0 - coverage[..., None]) * fill
    per_frame = []
    gains = iter(final.gains)
    used_set = set(used)
    for f, r in zip(tracker.frames, rotations):
        entry = {"index": f.index, "status": f.status if f.index in used_set else "skipped"}
        if f.index in used_set:
            entry["rotation"] = np.round(r, 6).tolist()
            entry["rotation_deg"] = round(math.degrees(float(np.linalg.norm(rotation_log(r)))),
                                          4)
            entry["gain"] = np.round(next(gains), 6).tolist()
        per_frame.append(entry)
    info = {
        "frames": n, "frames_used": len(used), "frames_skipped": n - len(used),
        "keyframes": len(tracker.keyframes), "loop_closures": tracker.loop_closures,
        "coverage_sphere": round(cov["sphere"], 4),
        "coverage_view_diffuse": round(cov["view_diffuse"], 4),
        "clipped_fraction": round(float(merged.clipped.mean()), 4),
        "seconds_processing": round(elapsed, 3),
        "photometric_frames": tracker.photometric,
        "vignetting": round(tracker.vignetting, 4),
        "mean_blur_weight": round(float(np.mean([weights[i] for i in used])), 4)
        if used else 1.0,
        "fill": "prior", "per_frame": per_frame,
    }
    room = RoomMap(radiance.astype(np.float32), coverage, home, info,
                   clipped=merged.clipped_channels)
    if highlights is False:
        return room
    return room.raised(HighlightModel.shipped() if highlights is True else highlights)


def blur_weights(rotations: list, pixel_rad: float, blur_fraction: float = 0.5
                 ) -> np.ndarray:
    """Each frame's weight in the merge from its motion blur, estimated from the registration:
    the blur is the turn per frame interval (half the angle between its neighbours'
    rotations, or to its one registered neighbour) times the exposure's share of the
    interval, and the weight 1 / (1 + (blur / pixel)^2): a frame smeared over two map pixels
    counts a fifth of a still one. Frames without a rotation get 1 (unused).

    Parameters
    ----------
    rotations : per frame (3, 3) world_from_camera or None.
    pixel_rad : the map's pixel, radians.
    blur_fraction : the exposure time over the frame interval, in [0, 1] (0: all weights 1).

    Returns
    -------
    (n,) float64 weights in (0, 1].

    Examples
    --------
    >>> from camlight.room.registration import rotation_exp
    >>> turn = [rotation_exp([0.0, 0.02 * i, 0.0]) for i in range(3)]
    >>> blur_weights(turn, 0.01, 0.5).round(3).tolist()
    [0.5, 0.5, 0.5]
    """
    n = len(rotations)
    out = np.ones(n)
    if blur_fraction <= 0:
        return out
    for i, r in enumerate(rotations):
        if r is None:
            continue
        turns = []
        for j in (i - 1, i + 1):
            if 0 <= j < n and rotations[j] is not None:
                turns.append(float(np.linalg.norm(rotation_log(r.T @ rotations[j]))))
        if turns:
            blur = np.mean(turns) * blur_fraction / pixel_rad
            out[i] = 1.0 / (1.0 + blur * blur)
    return out


def prior_fill(home_codes: np.ndarray, camera: Camera, shape: tuple[int, int],
               prior: LightingPrior | None = None) -> np.ndarray:
    """The ``prior`` mode's fill F(w) (camlight.extrapolation) predicted from the home frame,
    on a lat-long map of `shape`: (H, W, 3) float32, in the home frame's units."""
    pipe = Pipeline(camera, Settings(filter="montecarlo", samples=1, angular_size=200))
    angular = pipe.shown_angular(SRGB_DECODE_LUT[home_codes].astype(np.float32))
    model = prior if prior is not None else shipped_prior()
    mu, mean_rgb, f = frame_features(angular, pipe.known)
    coeffs = model.coefficients(mu, mean_rgb, f)
    dirs, _ = get_projection("latlong").pixel_directions(*shape)
    fill = sh_basis(dirs) @ coeffs
    return np.maximum(fill, PRIOR_FLOOR * mean_rgb).astype(np.float32)
