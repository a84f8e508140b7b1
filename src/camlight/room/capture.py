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

A bracketed sweep (`SweepBracket`, ``capture --bracket``): the camera's own exposure (EV 0,
its auto exposure or the level it was locked at) alternates frame by frame with darker stops,
down to its shortest exposure. The frames at most TRACK_EV below the camera's own level are
registered, their gains found from the overlap as an LDR sweep's are, the tracker told the
frame intervals between two of them (a darker frame set aside between: its motion model
carries the turn over both). A frame 6 stops darker shows little but its lights, so each
darker frame takes the rotation interpolated between the registered frames on either side of
it (the cubic through those two and the next ones out, `interpolate_rotation`: a hand's turn
is smooth over a few frames, and the slerp between the two neighbours alone misses its
acceleration by 0.4 degrees in the median of a 5 s sweep; where a neighbour did not register,
the next registered frame out takes its place, up to PLACE_GAP frame intervals) and the gain
of the registered frame after it times 2^(its ev - that frame's) (the camera's level is the
one its last metering set, which the next frame keeps), and all of them are merged per direction
by the one accumulator (camlight.merge): a lamp clipped at EV 0 is measured wherever some
darker frame unclipped it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..camera import Camera
from ..colour import SRGB_DECODE_LUT
from ..errors import InputError, UsageError
from ..extrapolation import PRIOR_FLOOR, LightingPrior, frame_features
from ..extrapolation import shipped_prior
from ..pipeline import Pipeline, Settings
from ..projections import get_projection
from ..response import ResponseCurve
from ..sh import sh_basis
from .accumulate import ReducedFrame, RoomAccumulator
from .highlights import HighlightModel
from .registration import (RegistrationOptions, RotationTracker, interpolate_rotation,
                           rotation_exp, rotation_log)
from .roommap import RoomMap

__all__ = ["BLUR_FRACTION", "CaptureProgress", "MIN_COVERAGE", "SweepBracket", "blur_weights",
           "capture_room", "codes_from_linear", "parse_bracket", "slerp_rotation"]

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


#: frames of a bracket this many EV below the camera's own exposure or less are registered (a
#: frame 3 EV darker still shows the room's texture); darker ones are placed between them
TRACK_EV = 3.0
#: a darker frame is placed between registered frames at most this many frame intervals apart:
#: its own two neighbours (2), or one of them and the next one out where that neighbour did
#: not register (3 or 4: on the 5 s sweep's path the cubic then misses by 0.06 degrees in the
#: median); beyond, it misses by 0.18 in the median and up to 3 (6 intervals), and the frame is
#: left out
PLACE_GAP = 4
#: auto bracketing: the darker stops are this many EV apart (the trust weights' range of codes
#: spans about 6 EV, so 3 EV steps overlap well)
AUTO_STEP_EV = 3.0
#: auto bracketing: a darker frame with at least this fraction of clipped pixels asks for a stop
#: further down (a lamp small in the frame is a few hundred pixels of 640 x 480)
AUTO_CLIPPED = 2e-4
#: auto bracketing: after this many frames at the deepest stop without clipping, it goes up
AUTO_RELAX_FRAMES = 8


def parse_bracket(text: str) -> tuple[float, ...] | str:
    """``--bracket``'s value: "auto", or EV stops "EV,EV,..." (any order, at least 2 distinct),
    given back relative to the one nearest 0 (the reference, the camera's own exposure), the
    others sorted from the brightest down.

    Parameters
    ----------
    text : "auto" or comma-separated EV stops.

    Returns
    -------
    "auto", or a tuple of EV stops (0 first).

    Raises
    ------
    UsageError
        For anything else, a stop that is not finite, or fewer than 2 distinct stops.

    Examples
    --------
    >>> parse_bracket("-6,0,-3"), parse_bracket("-7,-1"), parse_bracket("auto")
    ((0.0, -3.0, -6.0), (0.0, -6.0), 'auto')
    """
    text = str(text).strip()
    if text.lower() == "auto":
        return "auto"
    try:
        stops = sorted({float(v) for v in text.split(",") if v.strip()}, reverse=True)
    except ValueError:
        raise UsageError(f"expected auto or EV stops like 0,-3,-6, got {text!r}",
                         param="bracket") from None
    if len(stops) < 2 or not all(math.isfinite(v) for v in stops):
        raise UsageError(f"expected auto or at least 2 finite EV stops like 0,-3,-6, got "
                         f"{text!r}", param="bracket")
    ref = min(stops, key=abs)
    return (0.0,) + tuple(v - ref for v in stops if v != ref)


class SweepBracket:
    """The exposures of a bracketed sweep: the reference (EV 0) every other frame, the darker
    stops in turn between them (0, s1, 0, s2, ..., 0, s1, ...): the tracker sees every other
    frame, and every direction the sweep passes is seen at every stop.

    ``auto`` starts with one darker stop at -AUTO_STEP_EV and chooses the rest from what clips:
    a darker frame at the deepest stop with clipped pixels (AUTO_CLIPPED of the frame) adds a
    stop AUTO_STEP_EV further down, until the camera's shortest exposure (a frame that came
    back brighter than asked: the stop it got is the last); AUTO_RELAX_FRAMES frames at the
    deepest stop with nothing clipped remove it again (never the first).

    Parameters
    ----------
    stops : "auto", the EV stops of `parse_bracket` (0 first), or a text it parses.

    Attributes
    ----------
    requested, received : the EV asked for and the EV got, one per frame so far.
    """

    def __init__(self, stops: str | Sequence[float] = "auto"):
        if isinstance(stops, str):
            stops = parse_bracket(stops)
        self.auto = stops == "auto"
        self.stops = [-AUTO_STEP_EV] if self.auto else [float(v) for v in stops if v != 0]
        if not self.stops:
            raise UsageError("a bracket needs a stop other than 0", param="bracket")
        self.requested: list[float] = []
        self.received: list[float] = []
        self.shortest: float | None = None
        self._turn = 0
        self._quiet = 0

    @property
    def deepest(self) -> float:
        """The darkest stop now in the cycle, EV."""
        return min(self.stops)

    def next_ev(self) -> float:
        """The EV to ask for the next frame.

        Returns
        -------
        float : 0 for a reference frame, a darker stop between them.
        """
        if len(self.requested) % 2 == 0:
            ev = 0.0
        else:
            ev = self.stops[self._turn % len(self.stops)]
            self._turn += 1
        self.requested.append(ev)
        return ev

    def observe(self, codes: np.ndarray, ev: float | None) -> None:
        """What the frame asked for with the last `next_ev` came back as.

        Parameters
        ----------
        codes : (H, W, 3) uint8, the frame.
        ev : the EV it really got (None: what was asked).
        """
        asked = self.requested[-1] if self.requested else 0.0
        got = asked if ev is None else float(ev)
        self.received.append(got)
        if not self.auto or asked == 0.0:
            return
        if got > asked + 0.25:  # the camera's shortest exposure
            self.shortest = got
            self.stops = sorted({s for s in self.stops if s > got + 0.25} | {got}, reverse=True)
        if asked != self.deepest:
            return
        sub = np.asarray(codes)[::2, ::2]
        clipped = float((sub.max(axis=-1) >= 255).mean())
        if clipped >= AUTO_CLIPPED:
            self._quiet = 0
            floor = self.shortest if self.shortest is not None else -math.inf
            nxt = max(self.deepest - AUTO_STEP_EV, floor)
            if nxt < self.deepest - 0.25:
                self.stops.append(nxt)
        else:
            self._quiet += 1
            if self._quiet >= AUTO_RELAX_FRAMES and len(self.stops) > 1:
                self.stops.remove(self.deepest)
                self._quiet = 0


def slerp_rotation(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """The rotation a fraction `t` of the way from `a` to `b` (both (3, 3)), along the
    shortest arc: a exp(t log(a^T b)).

    Parameters
    ----------
    a, b : (3, 3) rotation matrices.
    t : the fraction, 0 gives `a`, 1 gives `b`.

    Returns
    -------
    (3, 3) float64 rotation.

    Examples
    --------
    >>> from camlight.room.registration import rotation_exp
    >>> half = slerp_rotation(np.eye(3), rotation_exp(np.array([0.0, 0.4, 0.0])), 0.5)
    >>> np.allclose(half, rotation_exp(np.array([0.0, 0.2, 0.0])))
    True
    """
    a = np.asarray(a, np.float64)
    return a @ rotation_exp(t * rotation_log(a.T @ np.asarray(b, np.float64)))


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
                 exposure_ev: Sequence[float] | None = None,
                 blur_fraction: float = BLUR_FRACTION,
                 response: ResponseCurve | None = None) -> RoomMap:
    """Build the room map of a sweep: `frames` are 8-bit RGB codes (H, W, 3) uint8 of
    `camera` in its response (`response`; sRGB unless known), the first at the home pose. Raises InputError when nothing registers or the
    sweep covers less than `min_coverage` of the sphere (saying how many frames registered and
    what they covered).

    `highlights`: the lights that clipped in every frame are raised from their floors by this
    model (camlight.room.highlights; True: the shipped one; False: kept as floors), or by
    any object with the same ``apply`` (camlight.room.highlights.ProfileEstimate).

    `exposure_ev`: a bracketed sweep (module docstring): frame i's exposure in EV relative to
    the camera's own level (0: a reference frame, registered; below 0: a darker frame, placed
    between its neighbours). It is read for frame i once frame i was delivered, so a list the
    frames' generator appends to works.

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
    exposure_ev : each frame's EV stop, or None (every frame a reference).
    blur_fraction : the exposure time as a fraction of the frame interval (0 turns the blur
        weighting off): a frame's blur is taken as its registered turn per frame times this,
        and its weight in the merge is 1 / (1 + (blur / one map pixel)^2).
    response : the camera's response curve the codes are decoded by (camlight.response;
        None: sRGB), e.g. the one `camlight.room.selfcal.estimate_response` found; recorded
        in the info's ``response``.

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
    response = response if response is not None else ResponseCurve()
    t0 = time.perf_counter()
    sweep = _track(frames, home, options, rows, response, exposure_ev, progress)
    elapsed = time.perf_counter() - t0
    rotations = sweep.tracker.rotations()
    # the vignetting the tracker measured from its tracked frames (or was given) is divided out
    final = RoomAccumulator(home, rows, vignetting=sweep.tracker.vignetting, response=response)
    weights = blur_weights(rotations, 2 * math.pi / final.shape[1], blur_fraction)
    used, used_darker = _merge_registered(final, sweep, rotations, weights)
    cov = final.coverage()
    _check_registered(len(used), sweep, cov["sphere"], min_coverage)
    merged = final.merge
    # every seen direction is measured (a clipped one as a floor, a black one as its darkest
    # reading): the trust weights already chose among its observations
    coverage = merged.seen.astype(np.float32)
    fill = prior_fill(sweep.home_codes, home, final.shape, prior, response)
    radiance = coverage[..., None] * merged.radiance + (1.0 - coverage[..., None]) * fill
    info = _capture_info(sweep, final, cov, (used, used_darker), weights, rotations, elapsed)
    if exposure_ev is not None:
        info["bracket"] = _bracket_info(exposure_ev, sweep.frames, len(sweep.darker),
                                        used_darker)
    room = RoomMap(radiance.astype(np.float32), coverage, home, info,
                   clipped=merged.clipped_channels)
    return room if highlights is False else \
        room.raised(HighlightModel.shipped() if highlights is True else highlights)


@dataclass
class _TrackedSweep:
    """`capture_room`'s first pass over the frames (`_track`): the tracker, the reduced
    frames it registered and the darker frames of a bracket set aside."""

    tracker: RotationTracker
    kept: list[tuple[int, ReducedFrame]] = field(default_factory=list)  # registered
    darker: list[tuple[int, float, ReducedFrame]] = field(default_factory=list)  # (frame, ev,
    # reduced) of a bracket
    order: list = field(default_factory=list)  # the sweep's frame of each tracked frame
    order_ev: list = field(default_factory=list)  # and its EV
    home_codes: np.ndarray | None = None
    frames: int = 0


def _track(frames: Iterable[np.ndarray], home: Camera, options, rows: int,
           response: ResponseCurve, exposure_ev, progress) -> _TrackedSweep:
    """Every frame checked and tracked (a bracket's darker ones set aside), the registered
    ones accumulated online for `progress`. Raises InputError for a wrong frame or none."""
    sweep = _TrackedSweep(RotationTracker(home, options, decode=response.table()))
    tracker = sweep.tracker
    acc = RoomAccumulator(home, rows, response=response)
    for n, codes in enumerate(frames, start=1):
        sweep.frames = n
        codes = np.asarray(codes)
        if codes.shape != (home.height, home.width, 3) or codes.dtype != np.uint8:
            raise InputError(f"frame {n}: expected {home.width}x{home.height} 8-bit RGB, got "
                             f"shape {codes.shape} {codes.dtype}")
        ev = float(exposure_ev[n - 1]) if exposure_ev is not None else 0.0
        if sweep.home_codes is not None and ev < -TRACK_EV:
            sweep.darker.append((n - 1, ev, acc.reduce(codes)))
            continue
        # a darker frame set aside between two tracked ones: the turn spans two intervals
        res = tracker.add(codes, steps=n - 1 - sweep.order[-1] if sweep.order else 1)
        sweep.order.append(n - 1)
        sweep.order_ev.append(ev)
        if sweep.home_codes is None:
            sweep.home_codes = codes.copy()
        if res.rotation is not None:
            small = acc.reduce(codes)
            if not res.floating:  # a floating stretch waits until it is linked home
                acc.add(small, res.rotation)
            sweep.kept.append((res.index, small))
        if progress and (n % 10 == 1 or res.rotation is None):
            cov = acc.coverage()
            progress(CaptureProgress(n, len(sweep.kept), tracker.skipped, cov["sphere"],
                                     cov["view_diffuse"], res.status), acc)
    if sweep.home_codes is None:
        raise InputError("the source delivered no frames")
    return sweep


def _merge_registered(final: RoomAccumulator, sweep: _TrackedSweep, rotations: list,
                      weights) -> tuple[list, int]:
    """The registered frames added to `final` at their final rotations, each bracket's
    darker frames at the level of the reference frame after them; (the tracked indices
    used, the darker frames used)."""
    used = []
    used_darker = 0
    pending = iter(_place_darker(sweep.darker, sweep.order, rotations))
    nxt = next(pending, None)
    for index, small in sweep.kept:
        r = rotations[index]
        if r is None:
            continue
        final.add(small, r, weight=weights[index])
        used.append(index)
        gain = final.gains[-1]
        while nxt is not None and nxt[0] < sweep.order[index]:  # the darker frames before it
            final.add(nxt[3], nxt[2], gain * 2.0 ** (nxt[1] - sweep.order_ev[index]),
                      weight=weights[index])
            used_darker += 1
            final.gains.pop()  # per_frame below lists the references' gains
            nxt = next(pending, None)
    return used, used_darker


def _check_registered(used: int, sweep: _TrackedSweep, sphere: float,
                      min_coverage: float) -> None:
    """Raise InputError when no frame after the first registered (with `min_coverage` > 0)
    or the sweep covered less than `min_coverage` of the sphere."""
    n, skipped = sweep.frames, sweep.tracker.skipped
    if used <= 1 and min_coverage > 0:
        raise InputError(f"no frame after the first registered ({n} frames, {skipped} "
                         "skipped): turn the camera slowly, facing more than a blank wall")
    if sphere < min_coverage:
        raise InputError(f"the sweep covered {100 * sphere:.0f}% of the sphere ("
                         f"{used} of {n} frames registered); at least "
                         f"{100 * min_coverage:.0f}% is needed: turn the camera around the room "
                         "and up to the ceiling")


def _capture_info(sweep: _TrackedSweep, final: RoomAccumulator, cov: dict, used_frames,
                  weights, rotations: list, elapsed: float) -> dict:
    """The room's info (`capture_room`'s Returns) but the bracket's, `used_frames` being
    (the tracked indices used, the darker frames used)."""
    used, used_darker = used_frames
    tracker = sweep.tracker
    n = sweep.frames
    return {
        "frames": n, "frames_used": len(used) + used_darker,
        "frames_skipped": n - len(used) - used_darker,
        "keyframes": len(tracker.keyframes), "loop_closures": tracker.loop_closures,
        "coverage_sphere": round(cov["sphere"], 4),
        "coverage_view_diffuse": round(cov["view_diffuse"], 4),
        "clipped_fraction": round(float(final.merge.clipped.mean()), 4),
        "seconds_processing": round(elapsed, 3),
        "photometric_frames": tracker.photometric,
        "vignetting": round(tracker.vignetting, 4),
        "mean_blur_weight": round(float(np.mean([weights[i] for i in used])), 4)
        if used else 1.0,
        "fill": "prior", "response": final.response.to_dict(),
        "per_frame": _per_frame(tracker, rotations, used, final.gains),
    }


def _per_frame(tracker: RotationTracker, rotations: list, used: list, gains: list) -> list:
    """The info's ``per_frame``: each tracked frame's status, and a used one's rotation and
    gain."""
    per_frame = []
    gains = iter(gains)
    used_set = set(used)
    for f, r in zip(tracker.frames, rotations):
        entry = {"index": f.index, "status": f.status if f.index in used_set else "skipped"}
        if f.index in used_set:
            entry["rotation"] = np.round(r, 6).tolist()
            entry["rotation_deg"] = round(math.degrees(float(np.linalg.norm(rotation_log(r)))),
                                          4)
            entry["gain"] = np.round(next(gains), 6).tolist()
        per_frame.append(entry)
    return per_frame


def _bracket_info(exposure_ev: Sequence[float], n: int, darker: int, used_darker: int) -> dict:
    """The info's ``bracket``: the stops of the first `n` frames and the darker frames."""
    evs = sorted({round(float(e), 3) for e in list(exposure_ev)[:n]}, reverse=True)
    return {"stops_ev": evs, "frames_below_0": sum(1 for e in list(exposure_ev)[:n] if e < 0),
            "darker_frames": darker, "darker_frames_used": used_darker}


def _place_darker(darker, order, rotations):
    """(frame, ev, rotation, reduced) of each darker frame of a bracket between two registered
    frames at most PLACE_GAP frame intervals apart (the tracked frames on either side of it,
    or the next one out where one of those did not register): the rotation interpolated
    between theirs, along the cubic through the next registered frame out on each side where
    those lie within PLACE_GAP too (module docstring)."""
    if not darker:
        return []
    frame_of = np.asarray(order)
    have = np.flatnonzero([r is not None for r in rotations])  # registered tracked indices
    out = []
    for frame, ev, small in darker:
        i = int(np.searchsorted(frame_of[have], frame))  # the registered frame after it
        if i == 0 or i >= have.size:
            continue
        a, b = have[i - 1], have[i]  # the registered frames on either side of it
        if frame_of[b] - frame_of[a] > PLACE_GAP:
            continue
        near = [a, b]
        if i >= 2 and i + 1 < have.size and \
                frame_of[have[i + 1]] - frame_of[have[i - 2]] <= 3 * PLACE_GAP:
            near = [have[i - 2], a, b, have[i + 1]]
        base = near.index(a if frame - frame_of[a] <= frame_of[b] - frame else b)
        r = interpolate_rotation([rotations[k] for k in near], frame_of[near].tolist(),
                                 float(frame), base)
        out.append((frame, ev, r, small))
    return out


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
               prior: LightingPrior | None = None, response: ResponseCurve | None = None
               ) -> np.ndarray:
    """The ``prior`` mode's fill F(w) (camlight.extrapolation) predicted from the home frame
    (its codes decoded by `response`, None: sRGB), on a lat-long map of `shape`: (H, W, 3)
    float32, in the home frame's units."""
    pipe = Pipeline(camera, Settings(filter="montecarlo", samples=1, angular_size=200))
    table = SRGB_DECODE_LUT if response is None else response.table()
    angular = pipe.shown_angular(table[home_codes].astype(np.float32))
    model = prior if prior is not None else shipped_prior()
    mu, mean_rgb, f = frame_features(angular, pipe.known)
    coeffs = model.coefficients(mu, mean_rgb, f)
    dirs, _ = get_projection("latlong").pixel_directions(*shape)
    fill = sh_basis(dirs) @ coeffs
    return np.maximum(fill, PRIOR_FLOOR * mean_rgb).astype(np.float32)
