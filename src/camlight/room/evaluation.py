"""`camlight eval --sweep`: the room capture scored against real ground truth.

For each panorama (docs/room-capture.md):

1. A simulated sweep from the home pose (camlight.room.sweep: yaw out to +-160 degrees and
   back while nodding from -40 to +70, 10 s at 30 frames/s, lagging auto exposure, noise,
   8-bit sRGB), given to `capture_room` as frames only.
2. Rotation error of every registered frame against the true rotation (which the capture never
   reads), coverage, frames skipped, capture speed.
3. The home view scored as the single-frame protocol scores it (camlight.evaluation: the
   800 x 600 webcam, the exact filter, the metrics over the visible hemisphere), in three
   configs: ``prior`` (the single frame, learned prior fill, leave-one-out), ``room`` (the live
   window plus the captured room), and ``room-true-rotations`` (the same frames accumulated at
   the true rotations: what is left when registration is perfect).
"""

from __future__ import annotations

import math
import zlib
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ..camera import Camera
from ..capture import CameraEffects, default_webcam, simulate_webcam
from ..evaluation import (METRICS, Config, PanoramaTruth, TRUTH_ROWS, _extrapolations, _Runner,
                          exact_lobe_maps, metrics)
from ..pipeline import Settings
from .accumulate import RoomAccumulator
from .capture import capture_room, prior_fill
from .fill import RoomMapFill
from .highlights import HighlightModel, HighlightSample, fit_highlight_model, highlight_samples
from .registration import angle_between_rad
from .roommap import RoomMap
from .sweep import SweepPath, simulate_sweep

__all__ = ["HIGHLIGHT_LOO_MIN", "SWEEP_CONFIGS", "SweepEvalResult", "default_sweep_camera",
           "evaluate_sweep", "sweep_highlight_samples"]

SWEEP_CONFIGS = ("prior", "room", "room-true-rotations")


def default_sweep_camera() -> Camera:
    """The sweep's webcam: 62 x 48 degrees like the evaluation's, at 320 x 240 pixels (the
    capture tracks at 320 wide and accumulates at about the map's resolution, so a larger
    frame changes nothing but the time to simulate it).

    Returns
    -------
    Camera : pinhole, 320 x 240, 62 x 48 degrees, at the home pose.
    """
    return Camera.from_degrees(320, 240, 62.0, 48.0)


@dataclass
class SweepEvalResult:
    """What `evaluate_sweep` measured.

    Attributes
    ----------
    rows : one dict per (panorama, config of SWEEP_CONFIGS): the evaluation's metrics.
    sweeps : one dict per panorama: frames used and skipped, keyframes, loop closures,
        coverage, rotation error percentiles (degrees), capture speed, the room's scale, the
        clipped lights raised.
    rotation_errors_deg : panorama -> (n,) angle between each registered frame's rotation
        and the true one, degrees.
    maps : with ``keep_maps``: panorama -> the (N, N, 3) truth and estimated maps per config.
    rooms : with ``keep_maps``: panorama -> (true lat-long radiance, captured RoomMap).
    """

    rows: list[dict] = field(default_factory=list)       # one per (panorama, config)
    sweeps: list[dict] = field(default_factory=list)     # one per panorama
    rotation_errors_deg: dict = field(default_factory=dict)  # panorama -> (n,) registered
    maps: dict = field(default_factory=dict)             # panorama -> figure maps
    rooms: dict = field(default_factory=dict)            # panorama -> (truth lat-long, RoomMap)

    def summary(self) -> dict:
        """Mean metrics per config; pooled rotation error percentiles; mean coverage.

        Returns
        -------
        dict : "configs" (config -> metric -> mean), rotation_median/p95/max_deg (pooled over
            the panoramas, when any frame registered), mean_coverage_sphere,
            mean_coverage_view_diffuse, mean_frames_skipped, mean_capture_fps,
            frames_skipped_total, frames_total.
        """
        out: dict = {"configs": {}}
        for c in SWEEP_CONFIGS:
            rows = [r for r in self.rows if r["config"] == c]
            if rows:
                out["configs"][c] = {m: float(np.mean([r[m] for r in rows])) for m in METRICS}
        errs = np.concatenate([np.asarray(v) for v in self.rotation_errors_deg.values()]) \
            if self.rotation_errors_deg else np.zeros(0)
        if errs.size:
            out["rotation_median_deg"] = float(np.median(errs))
            out["rotation_p95_deg"] = float(np.percentile(errs, 95))
            out["rotation_max_deg"] = float(errs.max())
        if self.sweeps:
            for key in ("coverage_sphere", "coverage_view_diffuse", "frames_skipped",
                        "capture_fps"):
                out[f"mean_{key}"] = float(np.mean([s[key] for s in self.sweeps]))
            out["frames_skipped_total"] = int(sum(s["frames_skipped"] for s in self.sweeps))
            out["frames_total"] = int(sum(s["frames"] for s in self.sweeps))
        return out


#: with at least this many panoramas the highlight model is refitted leaving each one out
HIGHLIGHT_LOO_MIN = 5


@dataclass
class _Captured:
    """Pass 1 of `evaluate_sweep` for one panorama: the rooms with their clipped floors."""

    file: str | Path
    name: str
    room: RoomMap
    true_room: RoomMap
    capture_s: float
    errors_deg: list


def evaluate_sweep(panoramas: Sequence[str | Path], *, path: SweepPath | None = None,
                   sweep_camera: Camera | None = None, settings: Settings | None = None,
                   truth_rows: int = TRUTH_ROWS, rows: int = 128, prior=None,
                   highlights: HighlightModel | None = None, keep_maps: bool = True,
                   progress: Callable[[int, int, str], None] | None = None,
                   effects: CameraEffects | None = None) -> SweepEvalResult:
    """Run the protocol of the module docstring on every panorama.

    `highlights`: the model that raises the lights clipped in every frame (camlight.room.
    highlights). None: refitted on the other panoramas' sweeps, leaving each one out, when at
    least HIGHLIGHT_LOO_MIN panoramas are evaluated; the shipped model otherwise.

    Parameters
    ----------
    panoramas : paths of the truth panoramas.
    path : the sweep (default `SweepPath()`).
    sweep_camera : the sweep's webcam (default `default_sweep_camera`).
    settings : the pipeline's settings for the home view (default `Settings()`).
    truth_rows : rows of the reduced truth panorama.
    rows : rows of the room map (2 rows columns).
    prior : the camlight.extrapolation.LightingPrior of the ``prior`` config and of the
        rooms' fill of what the sweep never saw (None: the shipped one); the ``prior`` config
        leaves out the panorama when the prior was trained on it.
    highlights : the highlight model, or None (above).
    keep_maps : keep the maps and rooms for figures.
    progress : called (step, steps, what) as it goes, three steps a panorama.
    effects : the sweep camera's defects (camlight.capture.CameraEffects; default none).

    Returns
    -------
    SweepEvalResult
    """
    path = path or SweepPath()
    sweep_camera = sweep_camera or default_sweep_camera()
    settings = settings or Settings()
    camera = default_webcam()
    runner = _Runner(settings)
    result = SweepEvalResult()
    cfg = Config("prior")
    steps = len(panoramas) * 3
    step = 0
    captured: list[_Captured] = []
    samples: list[HighlightSample] = []
    for file in panoramas:  # pass 1: sweep and capture, floors kept
        pano = PanoramaTruth.load(file, truth_rows)
        if progress:
            progress(step, steps, f"{pano.name} sweep")
        sweep = _sweep_of(pano, sweep_camera, path, effects)
        step += 1
        if progress:
            progress(step, steps, f"{pano.name} capture")
        t0 = time.perf_counter()
        # min_coverage 0: a sweep that registers little still gives its room (mostly the
        # prior's fill), scored as it is, rather than ending the evaluation
        room = capture_room(list(sweep.codes), sweep.camera, rows=rows, prior=prior,
                            min_coverage=0.0, highlights=False)
        capture_s = time.perf_counter() - t0
        est = [f.get("rotation") for f in room.info["per_frame"]]
        errs = [math.degrees(angle_between_rad(np.asarray(r), t))
                for r, t in zip(est, sweep.world_from_camera) if r is not None]
        true_room = _true_rotation_room(sweep, rows, prior)
        truth = _latlong(pano.small, rows) * np.float32(sweep.exposure[0])
        samples += highlight_samples(pano.name, truth, true_room.radiance, true_room.clipped)
        captured.append(_Captured(file, pano.name, room, true_room, capture_s, errs))
        step += 1
        del sweep
    loo = highlights is None and len(panoramas) >= HIGHLIGHT_LOO_MIN
    shipped = HighlightModel.shipped() if highlights is None else highlights
    for cap in captured:  # pass 2: the clipped lights raised, the home view scored
        pano = PanoramaTruth.load(cap.file, truth_rows)
        if progress:
            progress(step, steps, f"{pano.name} score")
        model = fit_highlight_model([s for s in samples if s.panorama != cap.name]) if loo \
            else shipped
        room, true_room = cap.room.raised(model), cap.true_room.raised(model)
        errs = cap.errors_deg
        result.rotation_errors_deg[pano.name] = np.asarray(errs)
        frame = simulate_webcam(pano.full, camera)
        k = frame.exposure
        true_d, true_g = exact_lobe_maps(pano.small, settings.output_size,
                                         settings.glossy_exponent)
        true_d, true_g = true_d * k, true_g * k
        exts, prior_loo = _extrapolations([cfg], cap.file, prior, settings)
        # the public pipeline's steps, as convert and live run them: one projection and one
        # filter call, then each fill's estimate
        pipe = runner.pipeline(camera, exts[cfg])
        projected = pipe.project(frame.linear)
        filtered = pipe.filter_projected(projected)
        est = pipe.estimate(projected, filtered, fill=exts[cfg].fill(), maps_only=True)
        estimates = {"prior": (est.diffuse, est.glossy, est.alpha)}
        scales = {}
        for label, r in (("room", room), ("room-true-rotations", true_room)):
            r.check_camera(camera)
            fill = RoomMapFill(r)
            est = pipe.estimate(projected, filtered, fill=fill, maps_only=True)
            pre = fill.precomputed(pipe.geometry)
            scales[label] = pre.scale(projected.seen.radiance)
            estimates[label] = (est.diffuse, est.glossy, pre.unmeasured)  # what the prior fills
        for label, (d, g, _) in estimates.items():
            row = {"panorama": pano.name, "config": label, "prior_loo": prior_loo}
            if label != "prior":
                row["highlight_loo"] = loo
            row.update(metrics(d, g, true_d, true_g))
            result.rows.append(row)
        info = room.info
        result.sweeps.append({
            "panorama": pano.name, "frames": info["frames"],
            "frames_used": info["frames_used"], "frames_skipped": info["frames_skipped"],
            "keyframes": info["keyframes"], "loop_closures": info["loop_closures"],
            "photometric_frames": info.get("photometric_frames", 0),
            "vignetting": info.get("vignetting", 0.0),
            "coverage_sphere": info["coverage_sphere"],
            "coverage_view_diffuse": info["coverage_view_diffuse"],
            "rotation_median_deg": float(np.median(errs)) if errs else None,
            "rotation_p95_deg": float(np.percentile(errs, 95)) if errs else None,
            "rotation_max_deg": float(np.max(errs)) if errs else None,
            "rotation_errors_deg": [round(e, 4) for e in errs],
            "capture_fps": info["frames"] / max(cap.capture_s, 1e-9),
            "room_scale": scales["room"].tolist(),
            "clipped_lights": info.get("clipped_lights", []),
            "highlight_model": info.get("highlight_model"),
        })
        if keep_maps:
            result.maps[pano.name] = {"truth": (true_d, true_g), **estimates}
            truth_ll = pano.small.data * np.float32(k)
            result.rooms[pano.name] = (truth_ll, room)
        step += 1
    if progress:
        progress(steps, steps, "done")
    return result


def sweep_highlight_samples(panoramas: Sequence[str | Path], *, path: SweepPath | None = None,
                            sweep_camera: Camera | None = None, rows: int = 128,
                            truth_rows: int = TRUTH_ROWS,
                            progress: Callable[[int, int, str], None] | None = None
                            ) -> list[HighlightSample]:
    """The clipped lights of every panorama's simulated sweep, accumulated at the true
    rotations (registration left out of the fit), against the truth: what
    `fit_highlight_model` fits (``camlight eval --sweep --fit-highlights``).

    Parameters
    ----------
    panoramas : paths of the truth panoramas.
    path : the sweep (default `SweepPath()`).
    sweep_camera : the sweep's webcam (default `default_sweep_camera`).
    rows : rows of the accumulated map.
    truth_rows : rows of the reduced truth panorama.
    progress : called (done, total, panorama name) before each panorama and at the end.

    Returns
    -------
    list of HighlightSample : every panorama's lights, in input order.
    """
    path = path or SweepPath()
    sweep_camera = sweep_camera or default_sweep_camera()
    out: list[HighlightSample] = []
    for i, file in enumerate(panoramas):
        pano = PanoramaTruth.load(file, truth_rows)
        if progress:
            progress(i, len(panoramas), pano.name)
        sweep = _sweep_of(pano, sweep_camera, path)
        merged = _true_rotation_merge(sweep, rows)
        truth = _latlong(pano.small, rows) * np.float32(sweep.exposure[0])
        out += highlight_samples(pano.name, truth, merged.radiance, merged.clipped_channels)
    if progress:
        progress(len(panoramas), len(panoramas), "done")
    return out


def _latlong(env, rows: int) -> np.ndarray:
    """The panorama as a rows x 2 rows lat-long map (H, W, 3) float32, the room map's grid."""
    small = env if env.projection == "latlong" and env.shape[0] == rows else \
        env.convert("latlong", rows)
    return np.asarray(small.data, np.float32)


def _sweep_of(pano: PanoramaTruth, sweep_camera: Camera, path: SweepPath,
              effects: CameraEffects | None = None):
    """The evaluation's simulated sweep of a panorama (its noise seeded by the name)."""
    return simulate_sweep(pano.full, sweep_camera, path,
                          rng=np.random.default_rng(zlib.crc32(pano.name.encode())),
                          effects=effects)


def _true_rotation_merge(sweep, rows: int):
    """The sweep accumulated at its true rotations (gains still estimated from the overlap):
    the accumulator's RadianceAccumulator."""
    acc = RoomAccumulator(sweep.camera, rows)
    for codes, r in zip(sweep.codes, sweep.world_from_camera):
        acc.add(acc.reduce(codes), r)
    return acc.merge


def _true_rotation_room(sweep, rows: int, prior) -> RoomMap:
    """`_true_rotation_merge` as a room map, the prior filling what was never seen."""
    m = _true_rotation_merge(sweep, rows)
    coverage = m.seen.astype(np.float32)
    fill = prior_fill(sweep.codes[0], sweep.camera, m.shape, prior)
    radiance = coverage[..., None] * m.radiance + (1 - coverage[..., None]) * fill
    return RoomMap(radiance, coverage, sweep.camera, {}, clipped=m.clipped_channels)
