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

from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ..camera import Camera
from ..capture import CameraEffects, default_webcam
from ..evaluation import TRUTH_ROWS, PanoramaTruth, _Runner
from ..errors import UsageError
from ..extrapolation import shipped_prior
from ..pipeline import Settings
from .capture import SweepBracket
from .highlights import HighlightModel, HighlightSample, highlight_samples
from .sweep import SweepPath
# the passes and the result, importable from here as before the split
from ._sweep_passes import (RESPONSE_MODES, _capture_one, _Captured, _highlight_methods,
                            _latlong, _score_one, _sweep_of, _SweepJob, _true_rotation_merge)
from .sweep_result import (BRIGHTEST_TOLERANCE, HIGHLIGHT_LOO_MIN, HIGHLIGHT_METHODS,
                           SWEEP_CONFIGS, SweepEvalResult, brightest_light,
                           config_label, panorama_source)

__all__ = ["BRIGHTEST_TOLERANCE", "HIGHLIGHT_LOO_MIN", "HIGHLIGHT_METHODS", "SWEEP_CONFIGS",
           "RESPONSE_MODES", "SweepEvalResult", "brightest_light", "config_label", "default_sweep_camera",
           "evaluate_sweep", "panorama_source", "sweep_highlight_samples"]


def default_sweep_camera() -> Camera:
    """The sweep's webcam: 62 x 48 degrees like the evaluation's, at 320 x 240 pixels (the
    capture tracks at 320 wide and accumulates at about the map's resolution, so a larger
    frame changes nothing but the time to simulate it).

    Returns
    -------
    Camera : pinhole, 320 x 240, 62 x 48 degrees, at the home pose.
    """
    return Camera.from_degrees(320, 240, 62.0, 48.0)


def evaluate_sweep(panoramas: Sequence[str | Path], *, path: SweepPath | None = None,
                   sweep_camera: Camera | None = None, settings: Settings | None = None,
                   truth_rows: int = TRUTH_ROWS, rows: int = 128, prior=None,
                   highlights: Sequence[str | HighlightModel] | str | HighlightModel | None
                   = None, bracket: str | Sequence[float] | None = None,
                   keep_maps: bool = True,
                   progress: Callable[[int, int, str], None] | None = None,
                   effects: CameraEffects | None = None,
                   self_calibrate: bool = False,
                   response: str = "srgb") -> SweepEvalResult:
    """Run the protocol of the module docstring on every panorama.

    `highlights`: how the lights that clipped in every frame are raised, one method or
    several (each gives its rows): names of HIGHLIGHT_METHODS or a HighlightModel (rows
    "room[file]"). None: ("loo",) when at least HIGHLIGHT_LOO_MIN panoramas are evaluated,
    ("shipped",) otherwise. ``loo`` and ``split`` fit the law on the other panoramas' sweeps
    (all of them, or those of the other source) accumulated at the true rotations, and refit
    the prior that fills what the sweep never saw the same way: with ``split`` the prior is
    refitted without every panorama of the scored one's source (a "prior-split" row then
    scores the single frame with it too).

    `bracket`: None, an LDR sweep (the auto exposure only); "auto" or EV stops (of
    camlight.room.capture.parse_bracket): a bracketed sweep (camlight.room.capture.
    SweepBracket) down to the simulated camera's shortest exposure.

    Parameters
    ----------
    panoramas : paths of the truth panoramas.
    path : the sweep (default `SweepPath()`).
    sweep_camera : the sweep's webcam (default `default_sweep_camera`).
    settings : the pipeline's settings for the home view (default `Settings()`).
    truth_rows : rows of the reduced truth panorama.
    rows : rows of the room map (2 rows columns).
    prior : the camlight.extrapolation.LightingPrior of the ``prior`` config and of the
        rooms' fill of what the sweep never saw (None: the shipped one), left out as above.
    highlights : the highlight methods (above).
    bracket : the bracket (above).
    keep_maps : keep the maps and rooms for figures (of the first method's room).
    progress : called (step, steps, what) as it goes, three steps a panorama, and during a
        sweep's capture every 10th frame (the same step, `what` naming the frame).
    effects : the sweep camera's defects (camlight.capture.CameraEffects; default none).
    self_calibrate : capture each sweep with the camera found from it (fx, fy and k1 by
        `camlight.room.selfcal.self_calibrate`, from the sweep camera's apertures), as
        `camlight capture` does when no camera is stated; the room is then scored with the
        sweep camera's live window.
    response : how the capture decodes the sweep's codes (RESPONSE_MODES): "srgb" (as sRGB,
        whatever the simulated camera's curve), "fit" (the curve
        `camlight.room.selfcal.response_from_sweep` finds from the sweep, sRGB where it
        finds none) or "known" (the effects' own curve, as a CAMERA.json would give it).

    Returns
    -------
    SweepEvalResult
    """
    path = path or SweepPath()
    sweep_camera = sweep_camera or default_sweep_camera()
    settings = settings or Settings()
    if response not in RESPONSE_MODES:
        raise UsageError(f"expected one of {', '.join(RESPONSE_MODES)}, got {response!r}",
                         param="response")
    job = _SweepJob(path=path, sweep_camera=sweep_camera, settings=settings,
                    truth_rows=truth_rows, rows=rows, prior=prior,
                    base_prior=prior if prior is not None else shipped_prior(),
                    methods=_highlight_methods(highlights, len(panoramas)), bracket=bracket,
                    effects=effects, self_calibrate=self_calibrate, response=response,
                    keep_maps=keep_maps, progress=progress, steps=len(panoramas) * 3,
                    camera=default_webcam(), runner=_Runner(settings))
    result = SweepEvalResult()
    captured: list[_Captured] = []
    samples: list[HighlightSample] = []
    for i, file in enumerate(panoramas):  # pass 1: sweep and capture, floors kept
        cap, found = _capture_one(job, file, 2 * i)
        captured.append(cap)
        samples += found
    split_priors: dict[str, object] = {}
    for i, cap in enumerate(captured):  # pass 2: the clipped lights raised, the home view scored
        _score_one(job, cap, samples, split_priors, 2 * len(captured) + i, result)
    job.say(job.steps, "done")
    return result


def sweep_highlight_samples(panoramas: Sequence[str | Path], *, path: SweepPath | None = None,
                            sweep_camera: Camera | None = None, rows: int = 128,
                            truth_rows: int = TRUTH_ROWS,
                            bracket: str | Sequence[float] | None = None,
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
    bracket : None (an LDR sweep), or the bracket of `evaluate_sweep`.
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
        sweep = _sweep_of(pano, sweep_camera, path,
                          SweepBracket(bracket) if bracket is not None else None)
        merged = _true_rotation_merge(sweep, rows)
        truth = _latlong(pano.small, rows) * np.float32(sweep.exposure[0])
        out += highlight_samples(pano.name, truth, merged.radiance, merged.clipped_channels)
    if progress:
        progress(len(panoramas), len(panoramas), "done")
    return out
