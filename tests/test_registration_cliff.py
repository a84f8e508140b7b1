"""Registration without a cliff (docs/room-capture.md): a sweep whose start turns faster than
the corners can be tracked from no motion, and a camera too small for corners at all, are
registered from their first frames on, never at a wrong angle; the photometric search over
rotation hypotheses finds a turn the motion model does not know and refuses a blank wall.

Each test runs the first frames of a sweep of a bundled panorama (tests/data/envmaps) in a
few seconds. On the code before the search (commit 384cc9f) the 5 s sweep of the lobby
registered 9 of these 40 frames and the 70 x 40 camera 1 of these 60 (its home frame).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from camlight.camera import Camera
from camlight.capture import CameraEffects
from camlight.envmap import EnvMap
from camlight.evaluation import load_panorama
from camlight.projections import get_projection
from camlight.room.registration import (PhotometricAligner, RegistrationOptions,
                                        RotationTracker, angle_between_rad)
from camlight.room.sweep import SweepPath, simulate_sweep

from conftest import envmap_path


def _register(camera: Camera, path: SweepPath, frames: int) -> list[float | None]:
    """The rotation error (degrees) of each of the first `frames` frames of the lobby's
    sweep, None where skipped."""
    sweep = simulate_sweep(load_panorama(envmap_path("pmndrs_lobby")), camera, path)
    tracker = RotationTracker(sweep.camera)
    for codes in sweep.codes[:frames]:
        tracker.add(codes)
    return [None if r is None else math.degrees(angle_between_rad(r, t))
            for r, t in zip(tracker.rotations(), sweep.world_from_camera)]


def test_a_fast_sweeps_start_is_registered_not_lost():
    """A 5 s sweep starts at 7-10 degrees a frame (35-50 pixels of a 200-pixel frame): from
    no motion neither the corners nor a single photometric fit find the first turn."""
    errs = _register(Camera.from_degrees(200, 150, 62.0, 48.0), SweepPath(seconds=5.0), 40)
    placed = [e for e in errs if e is not None]
    assert len(placed) >= 36, errs
    assert max(placed) < 1.0, max(placed)  # a frame pixel is 0.31 degrees


def test_a_tiny_camera_is_registered_from_its_first_frames():
    """A 70 x 40 camera (a pixel is 0.9 degrees) is registered photometrically throughout;
    its start was lost before the search and never relinked."""
    errs = _register(Camera.from_degrees(70, 40, 62.0, 48.0), SweepPath(), 60)
    placed = [e for e in errs if e is not None]
    assert len(placed) >= 48, errs
    assert max(placed) < 2.0, max(placed)  # two of its pixels


def test_search_finds_a_turn_the_prediction_misses_and_refuses_a_blank_wall():
    cam = Camera.from_degrees(200, 150, 62.0, 48.0)
    sweep = simulate_sweep(load_panorama(envmap_path("pmndrs_lobby")), cam,
                           SweepPath(seconds=5.0))
    aligner = PhotometricAligner(sweep.camera)
    a, b = (aligner.images(c) for c in sweep.codes[1:3])
    truth = sweep.world_from_camera[1].T @ sweep.world_from_camera[2]
    turn = math.degrees(angle_between_rad(np.eye(3), truth))
    assert turn > 6.0  # more than two coarsest pixels from no motion
    fit = aligner.align_search(a, b, np.eye(3), math.radians(12.0))
    assert fit.rotation is not None
    assert math.degrees(angle_between_rad(fit.rotation, truth)) < 0.3
    starts = aligner.search(a, b, np.eye(3), math.radians(12.0))
    assert 1 <= len(starts) <= 3
    assert math.degrees(angle_between_rad(starts[0], truth)) < \
        2 * math.degrees(aligner.coarse_pixel_rad)
    blank = aligner.images(np.full_like(sweep.codes[2], 128))
    assert aligner.align_search(a, blank, np.eye(3), math.radians(12.0)).rotation is None


def _register_every_other(steps: int, frames: int = 40) -> list[float | None]:
    """The rotation errors (degrees) of the even frames of the lobby's 5 s sweep registered
    alone (as a bracket registers its reference frames, the darker ones between set aside),
    the tracker told the frames are `steps` intervals apart."""
    cam = Camera.from_degrees(200, 150, 62.0, 48.0)
    sweep = simulate_sweep(load_panorama(envmap_path("pmndrs_lobby")), cam,
                           SweepPath(seconds=5.0))
    tracker = RotationTracker(sweep.camera)
    for i, codes in enumerate(sweep.codes[:frames:2]):
        tracker.add(codes, steps=steps if i else 1)
    return [None if r is None else math.degrees(angle_between_rad(r, t))
            for r, t in zip(tracker.rotations(), sweep.world_from_camera[:frames:2])]


def test_frames_set_aside_between_tracked_ones_widen_the_motion_models_step():
    """A bracketed 5 s sweep registers every other frame: 15-20 degrees between them. Told
    the two intervals, the motion model and the search carry the turn over both; taken as
    one interval (the tracker before `steps`) the prediction misses by a whole turn."""
    told = _register_every_other(2)
    placed = [e for e in told if e is not None]
    assert len(placed) >= 18, told
    assert max(placed) < 1.0, max(placed)
    untold = _register_every_other(1)
    assert sum(e is not None and e < 1.0 for e in untold) < len(placed), (told, untold)


def test_steps_must_be_whole_intervals():
    tracker = RotationTracker(Camera.from_degrees(64, 48, 62.0, 48.0))
    with pytest.raises(ValueError):
        tracker.add(np.zeros((48, 64, 3), np.uint8), steps=0)


def _blobs_panorama(seed: int = 3, count: int = 200) -> EnvMap:
    """A grey room of soft blobs, 4-10 degrees across, on a vertical gradient: structure
    for the photometric alignment, no corner for the tracker (every frame direct)."""
    h, w = 128, 256
    dirs, _ = get_projection("latlong").pixel_directions(h, w)
    rng = np.random.default_rng(seed)
    lum = 0.3 + 0.2 * dirs[..., 1]
    for _ in range(count):
        c = rng.normal(size=3)
        c /= np.linalg.norm(c)
        width = 1.0 - math.cos(math.radians(rng.uniform(4.0, 10.0)))
        lum = lum + rng.uniform(0.1, 0.5) * np.exp((dirs @ c - 1.0) / width)
    return EnvMap(np.repeat(lum[..., None], 3, axis=2).astype(np.float32), "latlong")


def test_a_lenss_vignetting_is_measured_where_no_corner_tracks():
    """Frames registered photometrically before any corner has measured the lens's falloff:
    two frames of one lens share it, so fitted as no falloff it draws every turn toward
    none (with c held at 0 these 40 frames end 11.7 degrees off, in a 62 x 48 degree
    camera losing 30% at its corners). Fitted at several c, the least residual finds the
    lens's c (0.81 for 0.80) and the frames stay within a tenth of a degree."""
    cam = Camera.from_degrees(160, 120, 62.0, 48.0)
    sweep = simulate_sweep(_blobs_panorama(), cam, SweepPath(),
                           effects=CameraEffects(vignetting=0.3))
    tracker = RotationTracker(sweep.camera)
    for codes in sweep.codes[:40]:
        tracker.add(codes)
    assert all(f.status in ("home", "direct") for f in tracker.frames)
    errs = [math.degrees(angle_between_rad(r, t))
            for r, t in zip(tracker.rotations(), sweep.world_from_camera)]
    assert max(errs) < 0.1, errs
    sx, sy = cam.image_scales  # V = (1 + x^2 + y^2)^-c, 0.7 at the corner pixels
    corner = ((1 - 1 / cam.width) * sx) ** 2 + ((1 - 1 / cam.height) * sy) ** 2
    assert tracker.vignetting == pytest.approx(-math.log(0.7) / math.log1p(corner), abs=0.05)
    held = RotationTracker(sweep.camera, RegistrationOptions(vignetting=0.0))
    for codes in sweep.codes[:40]:
        held.add(codes)
    last = held.rotations()[-1]
    assert last is None or math.degrees(angle_between_rad(last, sweep.world_from_camera[39])) > 3
