"""The two passes of `camlight eval --sweep` (`camlight.room.evaluation.evaluate_sweep`): the
job its arguments make, pass 1 (each panorama's sweep simulated and captured, and accumulated
at the true rotations) and pass 2 (the clipped lights raised, the home view scored), with the
simulated sweeps and their decoding.
"""

from __future__ import annotations

import math
import time
import zlib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ..camera import Camera
from ..capture import CameraEffects, simulate_webcam
from ..evaluation import Config, PanoramaTruth, _extrapolations, _Runner, exact_lobe_maps, metrics
from ..errors import InputError, UsageError
from ..extrapolation import Extrapolation, shipped_prior
from ..pipeline import Settings
from ..projections import get_projection
from ..response import ResponseCurve, curve_errors
from .accumulate import RoomAccumulator
from .capture import TRACK_EV, SweepBracket, capture_room, prior_fill
from .highlights import (HighlightModel, HighlightSample, ProfileEstimate, fit_highlight_model,
                         highlight_samples)
from .registration import angle_between_rad
from .roommap import RoomMap
from .selfcal import calibration_matches, response_from_sweep, self_calibrate
from .sweep import SweepPath, simulate_sweep
from .sweep_result import (HIGHLIGHT_LOO_MIN, HIGHLIGHT_METHODS, SweepEvalResult,
                           brightest_light, config_label, panorama_source)

__all__ = ["RESPONSE_MODES"]


@dataclass
class _Captured:
    """Pass 1 of `evaluate_sweep` for one panorama: the rooms with their clipped floors."""

    file: str | Path
    name: str
    room: RoomMap
    true_room: RoomMap
    home_codes: np.ndarray
    capture_s: float
    errors_deg: list
    bracket: dict | None
    response: dict | None = None


def _power(radiance: np.ndarray, mask: np.ndarray) -> float:
    h, w = mask.shape
    omega = get_projection("latlong").solid_angles(h, w)
    return float((np.asarray(radiance, np.float64).mean(axis=-1) * omega)[mask].sum())


def _prior_without(prior, names) -> object:
    """The lighting prior refitted without the training panoramas named (those it knows)."""
    model = prior if prior is not None else shipped_prior()
    for name in names:
        if name in model.names:
            model = model.without(model.names.index(name))
    return model


def _refilled(room: RoomMap, home_codes: np.ndarray, prior, base_prior) -> RoomMap:
    """The room with what the sweep never saw filled by `prior` instead of `base_prior`."""
    if prior is base_prior:
        return room
    curve = ResponseCurve.from_dict(room.info["response"]) if room.info.get("response") \
        else None
    old = prior_fill(home_codes, room.camera, room.radiance.shape[:2], base_prior, curve)
    new = prior_fill(home_codes, room.camera, room.radiance.shape[:2], prior, curve)
    c = 1.0 - np.asarray(room.coverage, np.float32)[..., None]
    return replace(room, radiance=(room.radiance + c * (new - old)).astype(np.float32))


@dataclass
class _SweepJob:
    """`evaluate_sweep`'s arguments and what it builds once from them, for its two passes."""

    path: SweepPath
    sweep_camera: Camera
    settings: Settings
    truth_rows: int
    rows: int
    prior: object
    base_prior: object
    methods: list
    bracket: str | Sequence[float] | None
    effects: CameraEffects | None
    self_calibrate: bool
    response: str
    keep_maps: bool
    progress: Callable[[int, int, str], None] | None
    steps: int
    camera: Camera
    runner: _Runner
    cfg: Config = field(default_factory=lambda: Config("prior"))

    def say(self, step: int, what: str) -> None:
        """Report progress, where asked to."""
        if self.progress:
            self.progress(step, self.steps, what)


def _highlight_methods(highlights, n_panoramas: int) -> list:
    """`evaluate_sweep`'s ``highlights`` as (method name, HighlightModel or None) pairs."""
    if highlights is None:
        highlights = ("loo",) if n_panoramas >= HIGHLIGHT_LOO_MIN else ("shipped",)
    elif isinstance(highlights, (str, HighlightModel)):
        highlights = (highlights,)
    methods = []
    for h in highlights:
        if isinstance(h, HighlightModel):
            methods.append(("file", h))
        elif h in HIGHLIGHT_METHODS:
            methods.append((h, None))
        else:
            raise UsageError(f"expected {', '.join(HIGHLIGHT_METHODS)} or a model file, got "
                             f"{h!r}", param="highlights")
    return methods


def _capture_one(job: _SweepJob, file, step: int
                 ) -> tuple[_Captured, list[HighlightSample]]:
    """Pass 1 for one panorama, from progress step `step`: its sweep simulated and captured,
    the same frames accumulated at the true rotations, and the clipped lights of the latter
    against the truth."""
    pano = PanoramaTruth.load(file, job.truth_rows)
    job.say(step, f"{pano.name} sweep")
    schedule = SweepBracket(job.bracket) if job.bracket is not None else None
    sweep = _sweep_of(pano, job.sweep_camera, job.path, schedule, job.effects)
    step += 1
    job.say(step, f"{pano.name} capture")
    loo_prior = _prior_without(job.base_prior, [pano.name])
    t0 = time.perf_counter()
    room, curve, curve_info = _capture_sweep(job, sweep, schedule, loo_prior, pano.name, step)
    capture_s = time.perf_counter() - t0
    errs = _rotation_errors_deg(room, sweep)
    true_room = _true_rotation_room(sweep, job.rows, loo_prior, curve)
    truth = _latlong(pano.small, job.rows) * np.float32(sweep.exposure[0])
    samples = highlight_samples(pano.name, truth, true_room.radiance, true_room.clipped)
    return _Captured(file, pano.name, room, true_room, sweep.codes[0].copy(), capture_s, errs,
                     _bracket_info(sweep, schedule), curve_info), samples


def _capture_sweep(job: _SweepJob, sweep, schedule, loo_prior, name: str, step: int):
    """(the room `capture_room` makes of the sweep, the curve it decoded by, what to record
    of that curve)."""
    # min_coverage 0: a sweep that registers little still gives its room (mostly the
    # prior's fill), scored as it is, rather than ending the evaluation
    def frames(p, acc, at=step, n=len(sweep.codes)):
        # a sweep's capture takes a while: say how far it is, every 10th frame
        job.progress(at, job.steps, f"{name} frame {p.frame}/{n}")
    capture_camera = sweep.camera
    if job.self_calibrate:  # the lens found from the sweep itself, as `camlight capture` does
        capture_camera = _self_calibrated_camera(sweep)
    curve, curve_info = _sweep_response(sweep, capture_camera, job.response, schedule)
    room = capture_room(list(sweep.codes), capture_camera, rows=job.rows, prior=loo_prior,
                        min_coverage=0.0, highlights=False,
                        exposure_ev=None if schedule is None else sweep.exposure_ev,
                        progress=frames if job.progress else None, response=curve)
    if job.self_calibrate:  # the live window is the scoring camera's, whatever the sweep's lens
        found = {"model": capture_camera.model,
                 "fov_x_deg": round(math.degrees(capture_camera.fov_x_rad), 4),
                 "distortion": [round(float(v), 5)
                                for v in capture_camera.distortion_coefficients]}
        room = replace(room, camera=sweep.camera, info={**room.info, "capture_camera": found})
    return room, curve, curve_info


def _sweep_evs(sweep) -> np.ndarray:
    """The EV of each of the sweep's frames (zeros for an LDR sweep)."""
    return sweep.exposure_ev if sweep.exposure_ev is not None else np.zeros(len(sweep.codes))


def _rotation_errors_deg(room: RoomMap, sweep) -> list:
    """The angle between each registered frame's rotation and the true one, degrees."""
    est = {f["index"]: f.get("rotation") for f in room.info["per_frame"]}
    tracked = _sweep_evs(sweep) >= -TRACK_EV
    tracked[0] = True
    reference = np.flatnonzero(tracked)  # the registered frames, in the tracker's order
    return [math.degrees(angle_between_rad(np.asarray(est[i]), sweep.world_from_camera[j]))
            for i, j in enumerate(reference) if est.get(i) is not None]


def _bracket_info(sweep, schedule) -> dict | None:
    """What to record of a bracketed sweep's stops (None for an LDR sweep)."""
    if schedule is None:
        return None
    evs = _sweep_evs(sweep)
    return {"stops_ev": sorted({round(float(e), 3) for e in evs}, reverse=True),
            "darker_frames": int(np.count_nonzero(evs != 0)),
            "shortest_ev": round(float(evs.min()), 3)}


@dataclass
class _HomeView:
    """The home view of one panorama through the public pipeline, as convert and live run it:
    one projection and one filter call, then each fill's estimate (`estimate`)."""

    pipe: object
    projected: object
    filtered: object

    def estimate(self, fill):
        """The pipeline's estimate (maps only) with `fill`."""
        return self.pipe.estimate(self.projected, self.filtered, fill=fill, maps_only=True)


def _score_one(job: _SweepJob, cap: _Captured, samples: list, split_priors: dict, step: int,
               result: SweepEvalResult) -> None:
    """Pass 2 for one panorama: the home view scored with the single frame's prior and with
    the rooms raised by every highlight method; its rows and sweep record added to
    `result`."""
    pano = PanoramaTruth.load(cap.file, job.truth_rows)
    job.say(step, f"{pano.name} score")
    source = panorama_source(cap.name)
    if source not in split_priors:
        split_priors[source] = _prior_without(
            job.base_prior, [n for n in job.base_prior.names if panorama_source(n) == source])
    loo_prior = _prior_without(job.base_prior, [cap.name])
    result.rotation_errors_deg[pano.name] = np.asarray(cap.errors_deg)
    frame = simulate_webcam(pano.full, job.camera)
    k = frame.exposure
    true_d, true_g = exact_lobe_maps(pano.small, job.settings.output_size,
                                     job.settings.glossy_exponent)
    true_d, true_g = true_d * k, true_g * k
    exts, prior_loo = _extrapolations([job.cfg], cap.file, job.prior, job.settings)
    ext = exts[job.cfg]
    pipe = job.runner.pipeline(job.camera, ext)
    projected = pipe.project(frame.linear)
    view = _HomeView(pipe, projected, pipe.filter_projected(projected))
    estimates, loos = _prior_estimates(job, view, ext, prior_loo, split_priors[source])
    truth_ll = _latlong(pano.small, job.rows) * np.float32(k)
    rooms = _room_estimates(job, view, cap, samples, source, split_priors[source], loo_prior,
                            brightest_light(truth_ll), truth_ll)
    estimates.update(rooms.estimates)
    loos.update(rooms.loos)
    for label, (d, g, _) in estimates.items():
        row = {"panorama": pano.name, "config": label, "source": source,
               "prior_loo": prior_loo if label == "prior" else True,
               "fitted": loos[label]}
        row.update(metrics(d, g, true_d, true_g))
        result.rows.append(row)
    result.sweeps.append(_sweep_record(pano.name, source, cap, rooms, truth_ll))
    if job.keep_maps:
        result.maps[pano.name] = {"truth": (true_d, true_g), **estimates}
        result.rooms[pano.name] = (pano.small.data * np.float32(k), rooms.first_room)


def _prior_estimates(job: _SweepJob, view: _HomeView, ext, prior_loo, split_prior
                     ) -> tuple[dict, dict]:
    """The single frame's estimates with the prior fill ("prior", and "prior-split" when a
    method splits by source), and how each prior left the panorama out."""
    est = view.estimate(ext.fill())
    estimates = {"prior": (est.diffuse, est.glossy, est.alpha)}
    loos = {"prior": prior_loo}
    if any(m.endswith("split") for m, _ in job.methods):
        est = view.estimate(ext.with_options(prior=split_prior).fill())
        estimates["prior-split"] = (est.diffuse, est.glossy, est.alpha)
        loos["prior-split"] = "split"
    return estimates, loos


@dataclass
class _RoomScores:
    """The room configs of one panorama (`_room_estimates`), per config label or method."""

    bright: np.ndarray
    true_power: float
    estimates: dict = field(default_factory=dict)
    loos: dict = field(default_factory=dict)
    scales: dict = field(default_factory=dict)
    ratios: dict = field(default_factory=dict)
    true_ratios: dict = field(default_factory=dict)
    records: dict = field(default_factory=dict)
    first_room: RoomMap | None = None


@dataclass(frozen=True)
class _TruthOfClipped:
    """The "oracle" method: every channel that clipped in every frame takes the truth's
    radiance at that map pixel (`truth`, (H, 2H, 3), the room's units); what was measured
    keeps its value. No camera has it: it says how much of a room's error is what no frame
    measured."""

    truth: np.ndarray

    def apply(self, radiance: np.ndarray, clipped_channels: np.ndarray
              ) -> tuple[np.ndarray, list[dict]]:
        """(the map with its clipped channels given the truth's values, no light records)."""
        rad = np.array(radiance, np.float32, copy=True)
        cc = np.asarray(clipped_channels, bool)
        rad[cc] = self.truth[cc]
        return rad, []

    def summary(self) -> dict:
        """What a room map records of it."""
        return {"kind": "oracle"}


def _method_model(method: str, given, others: list, truth: np.ndarray):
    """The highlight model of a method (None: the floors kept), `others` the samples it fits
    on, `truth` the panorama's lat-long truth in the room's units (the oracle's)."""
    if method == "floor":
        return None
    if method == "oracle":
        return _TruthOfClipped(truth)
    if method.startswith("profile"):
        return ProfileEstimate()
    if method in ("loo", "split") and len({s.panorama for s in others}) >= 1 \
            and len(others) >= 2:
        return fit_highlight_model(others)
    if method == "file":
        return given
    return HighlightModel.shipped()  # shipped, or too few other lights to fit


def _room_estimates(job: _SweepJob, view: _HomeView, cap: _Captured, samples: list,
                    source: str, split_prior, loo_prior, bright: np.ndarray,
                    truth_ll: np.ndarray) -> _RoomScores:
    """The home view's estimates with both rooms (estimated and true rotations) raised by
    each highlight method, and the brightest light's power each recovers."""
    out = _RoomScores(bright, _power(truth_ll, bright))
    for method, given in job.methods:
        others = [s for s in samples if s.panorama != cap.name] if method == "loo" else \
            [s for s in samples if panorama_source(s.panorama) != source] \
            if method == "split" else []
        fill_prior = split_prior if method.endswith("split") else loo_prior
        model = _method_model(method, given, others, truth_ll)
        pair = {}
        for label, base in (("room", cap.room), ("room-true-rotations", cap.true_room)):
            r = _refilled(base, cap.home_codes, fill_prior, loo_prior)
            r = r.raised(model) if model is not None else \
                replace(r, info={**r.info, "clipped_lights": []})
            pair[label] = r
            # the room chosen as any room is, the fill checked against the camera by the
            # pipeline's estimate
            fill = Extrapolation("room", {"room": r}).fill()
            est = view.estimate(fill)
            pre = fill.precomputed(view.pipe.geometry)
            name = config_label(label, method)
            out.scales[name] = pre.scale(view.projected.seen.radiance).tolist()
            out.estimates[name] = (est.diffuse, est.glossy, pre.unmeasured)
            out.loos[name] = method
        out.ratios[method] = _power(pair["room"].radiance, bright) / max(out.true_power, 1e-30)
        out.true_ratios[method] = _power(pair["room-true-rotations"].radiance, bright) / \
            max(out.true_power, 1e-30)
        out.records[method] = pair["room"].info.get("clipped_lights", [])
        if out.first_room is None:
            out.first_room = pair["room"]
    return out


def _sweep_record(name: str, source: str, cap: _Captured, rooms: _RoomScores,
                  truth_ll: np.ndarray) -> dict:
    """One panorama's entry of `SweepEvalResult.sweeps`."""
    info = cap.room.info
    errs = cap.errors_deg
    clipped = cap.room.clipped
    bright = rooms.bright
    return {
        "panorama": name, "source": source, "frames": info["frames"],
        "frames_used": info["frames_used"], "frames_skipped": info["frames_skipped"],
        "keyframes": info["keyframes"], "loop_closures": info["loop_closures"],
        "photometric_frames": info.get("photometric_frames", 0),
        "vignetting": info.get("vignetting", 0.0),
        "coverage_sphere": info["coverage_sphere"],
        "coverage_view_diffuse": info["coverage_view_diffuse"],
        "capture_camera": info.get("capture_camera"),
        "rotation_median_deg": float(np.median(errs)) if errs else None,
        "rotation_p95_deg": float(np.percentile(errs, 95)) if errs else None,
        "rotation_max_deg": float(np.max(errs)) if errs else None,
        "rotation_errors_deg": [round(e, 4) for e in errs],
        "capture_fps": info["frames"] / max(cap.capture_s, 1e-9),
        "room_scale": rooms.scales,
        "bracket": cap.bracket,
        "response": cap.response,
        "brightest": {
            "solid_angle_sr": round(float(get_projection("latlong").solid_angles(
                *bright.shape)[bright].sum()), 6),
            "energy_share": round(rooms.true_power / max(
                _power(truth_ll, np.ones_like(bright)), 1e-30), 4),
            "unclipped": bool(clipped is None or not clipped[bright].any()),
            "ratio": {m: round(v, 4) for m, v in rooms.ratios.items()},
            "ratio_true_rotations": {m: round(v, 4) for m, v in rooms.true_ratios.items()},
        },
        "clipped_lights": rooms.records,
    }


def _latlong(env, rows: int) -> np.ndarray:
    """The panorama as a rows x 2 rows lat-long map (H, W, 3) float32, the room map's grid."""
    small = env if env.projection == "latlong" and env.shape[0] == rows else \
        env.convert("latlong", rows)
    return np.asarray(small.data, np.float32)


def _self_calibrated_camera(sweep) -> Camera:
    """The camera `self_calibrate` finds from a sweep's `calibration_matches`, starting at
    the sweep camera; the sweep camera where the sweep is too poor to calibrate."""
    try:
        return self_calibrate(None, sweep.camera, fov_given=True,
                              matches=calibration_matches(sweep.codes, sweep.exposure_ev)).camera
    except InputError:
        return sweep.camera


def _sweep_of(pano: PanoramaTruth, sweep_camera: Camera, path: SweepPath, exposure=None,
              effects: CameraEffects | None = None):
    """The evaluation's simulated sweep of a panorama (its noise seeded by the name)."""
    return simulate_sweep(pano.full, sweep_camera, path,
                          rng=np.random.default_rng(zlib.crc32(pano.name.encode())),
                          exposure=exposure, effects=effects)


def _true_rotation_merge(sweep, rows: int, response: ResponseCurve | None = None):
    """The sweep accumulated at its true rotations (the EV 0 frames' gains still estimated
    from the overlap, a darker frame's the EV 0 frame's after it times 2^ev, as
    `capture_room` does), its codes decoded by `response` (None: sRGB): the accumulator's
    RadianceAccumulator."""
    acc = RoomAccumulator(sweep.camera, rows, response=response)
    evs = sweep.exposure_ev if sweep.exposure_ev is not None else np.zeros(len(sweep.codes))
    waiting = []
    for codes, r, ev in zip(sweep.codes, sweep.world_from_camera, evs):
        if ev != 0.0 and acc.gains:
            waiting.append((codes, r, float(ev)))
            continue
        gain = acc.add(acc.reduce(codes), r)
        for c, rd, e in waiting:  # the darker frames before it, at its level
            acc.add(acc.reduce(c), rd, gain * 2.0 ** e)
            acc.gains.pop()
        waiting = []
    return acc.merge


def _true_rotation_room(sweep, rows: int, prior, response: ResponseCurve | None = None
                        ) -> RoomMap:
    """`_true_rotation_merge` as a room map, the prior filling what was never seen."""
    m = _true_rotation_merge(sweep, rows, response)
    coverage = m.seen.astype(np.float32)
    fill = prior_fill(sweep.codes[0], sweep.camera, m.shape, prior, response)
    radiance = coverage[..., None] * m.radiance + (1 - coverage[..., None]) * fill
    info = {} if response is None else {"response": response.to_dict()}
    return RoomMap(radiance, coverage, sweep.camera, info, clipped=m.clipped_channels)


#: how `evaluate_sweep` decodes a sweep's codes (its ``response``)
RESPONSE_MODES = ("srgb", "fit", "known")


def _sweep_response(sweep, camera: Camera, mode: str, schedule
                    ) -> tuple[ResponseCurve | None, dict]:
    """(the curve the capture decodes by (None: sRGB), what to record of it) for
    `evaluate_sweep`'s ``response``: the fitted curve's errors against the simulated one."""
    true = sweep.effects.response
    if mode == "srgb":
        curve, info = None, {"mode": mode}
    elif mode == "known":
        curve, info = true, {"mode": mode}
    else:
        try:
            fit = response_from_sweep(list(sweep.codes), camera, exposure_ev=None
                                      if schedule is None else sweep.exposure_ev)
            curve, info = fit.curve, {"mode": mode, **fit.to_dict()}
        except InputError as exc:
            curve, info = None, {"mode": mode, "kept_srgb": str(exc)}
    used = curve if curve is not None else ResponseCurve()
    info["errors"] = {k: round(v, 5) for k, v in curve_errors(used, true).items()}
    return curve, info
