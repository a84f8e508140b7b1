"""Checkerboard calibration (camlight.calibration, `camlight calibrate-camera`) on pictures that
the synthetic board camera renders through a lens of known intrinsics and distortion: the
calibration must give them back."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest

from camlight import cli
from camlight.calibration import (board_corners, calibrate_camera, default_board_poses,
                                  find_board_corners, parse_board, parse_square,
                                  render_board_views)
from camlight.camera import Camera
from camlight.errors import InputError, UsageError
from camlight.io import read_camera
from tolerances import JSON_ATOL

BOARD = (9, 6)
SQUARE_M = 0.025
#: a webcam's lens: 640 x 480, off-centre principal point, barrel distortion, slight decentring
TRUE = Camera.from_intrinsics(640, 480, 520.0, 518.0, 322.5, 236.1,
                              distortion=(-0.18, 0.05, 0.0008, -0.0005, 0.0))


@pytest.fixture(scope="module")
def views():
    poses = default_board_poses(TRUE, BOARD, SQUARE_M, 10)
    return render_board_views(TRUE, BOARD, SQUARE_M, poses, supersample=2, noise_std=1 / 255)


def test_rendered_corners_are_where_the_detector_finds_them(views):
    """The renderer's true corners (forward model) and OpenCV's detections agree to a fraction
    of a pixel with no offset: the synthetic camera's pixel convention is OpenCV's."""
    images, truth = views
    offsets = []
    for img, true in zip(images, truth):
        found = find_board_corners(img, BOARD)
        assert found is not None
        if np.abs(found - true).max() > np.abs(found[::-1] - true).max():
            found = found[::-1]  # OpenCV may number a board from its other end
        err = found - true
        assert np.sqrt(np.mean(np.sum(err ** 2, axis=1))) < 0.15   # sub-pixel corners
        offsets.append(err.mean(axis=0))
    assert np.abs(np.mean(offsets, axis=0)).max() < 0.02   # no half-pixel shift


def test_calibration_recovers_the_known_lens(views):
    """The issue's targets: reprojection error <= 0.3 px, focal length within 0.5%; and k1
    close (the k1-k2-k3 trade-off leaves a little freedom: within 0.02)."""
    images, _ = views
    cal = calibrate_camera(images, BOARD, SQUARE_M)
    cam = cal.camera
    assert cal.rms_px <= 0.3
    assert cam.fx == pytest.approx(TRUE.fx, rel=0.005)
    assert cam.fy == pytest.approx(TRUE.fy, rel=0.005)
    assert abs(cam.cx - TRUE.cx) < 2.0 and abs(cam.cy - TRUE.cy) < 2.0
    assert abs(cam.distortion[0] - TRUE.distortion[0]) < 0.02
    assert len(cal.views) == len(images) and not cal.skipped
    # what matters downstream: the calibrated camera's rays are the true ones up to a small
    # turn (a principal point a pixel off is a turn the board poses absorb), to half a
    # pixel (0.06 degrees) in the middle, within two at the very corners no board reached
    from camlight.room.registration import kabsch_rotation
    rows, cols = np.meshgrid(np.linspace(0, 479, 7), np.linspace(0, 639, 9), indexing="ij")
    ours = cam.pixel_to_direction(rows, cols).reshape(-1, 3)
    true = TRUE.pixel_to_direction(rows, cols).reshape(-1, 3)
    turn = kabsch_rotation(ours, true)
    cos = np.sum((ours @ turn.T) * true, axis=-1).reshape(rows.shape)
    off = np.degrees(np.arccos(np.clip(cos, -1, 1)))
    assert off[2:-2, 2:-2].max() < 0.06 and off.max() < 0.25


def test_fisheye_calibration_recovers_a_fisheye_lens():
    true = Camera.from_intrinsics(640, 480, 260.0, 260.0, 318.0, 242.0, model="fisheye",
                                  distortion=(0.02, -0.01, 0.003, -0.0005))
    poses = default_board_poses(true, BOARD, SQUARE_M, 8)
    images, _ = render_board_views(true, BOARD, SQUARE_M, poses, supersample=2)
    cal = calibrate_camera(images, BOARD, SQUARE_M, model="fisheye")
    assert cal.camera.model == "fisheye"
    assert cal.rms_px <= 0.3
    assert cal.camera.fx == pytest.approx(260.0, rel=0.01)  # own tolerance: 8 views, 1%


def test_too_few_views_and_mixed_sizes_are_refused(views):
    images, _ = views
    blank = np.full_like(images[0], 128)
    with pytest.raises(InputError, match="found in 2 of 4"):
        calibrate_camera([images[0], images[1], blank, blank], BOARD, SQUARE_M)
    with pytest.raises(InputError, match="one resolution"):
        calibrate_camera([images[0], images[1][:400]], BOARD, SQUARE_M)
    with pytest.raises(InputError, match="found in 0"):
        calibrate_camera(images[:3], (8, 6), SQUARE_M)   # the wrong board
    with pytest.raises(UsageError):
        calibrate_camera(images[:3], BOARD, SQUARE_M, model="magic")


def test_board_and_square_parsers():
    assert parse_board("9x6") == (9, 6) and parse_board("7X5") == (7, 5)
    assert parse_square("25mm") == 0.025 and parse_square("2.5cm") == 0.025
    assert parse_square("25") == 0.025 and parse_square("1in") == 0.0254
    for bad in ("9", "9x", "1x6", "6x6", "axb"):
        with pytest.raises(UsageError):
            parse_board(bad)
    for bad in ("0mm", "-3cm", "wide", "nanmm"):
        with pytest.raises(UsageError):
            parse_square(bad)
    pts = board_corners((3, 2), 0.5)
    assert pts.tolist()[:4] == [[0, 0, 0], [0.5, 0, 0], [1.0, 0, 0], [0, 0.5, 0]]


def test_calibrate_camera_command_writes_the_camera_and_its_picture(views, tmp_path, capsys):
    images, _ = views
    folder = tmp_path / "shots"
    folder.mkdir()
    for i, img in enumerate(images[:6]):
        cv2.imwrite(str(folder / f"view{i}.png"), cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
    out = tmp_path / "cam" / "CAMERA.json"
    assert cli.main(["calibrate-camera", str(folder), "--board", "9x6", "--square", "25mm",
                     "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "RMS reprojection error" in err and len(err.strip().splitlines()) == 1
    doc = json.loads(out.read_text())
    assert doc["format"] == "camlight-camera" and doc["version"] == 1
    assert doc["model"] == "opencv" and (doc["width"], doc["height"]) == (640, 480)
    assert doc["distortion_names"] == ["k1", "k2", "p1", "p2", "k3"]
    assert doc["rms_reprojection_px"] <= 0.3
    assert len(doc["views_used"]) == 6
    cam = read_camera(out)
    assert cam.fx == pytest.approx(TRUE.fx, rel=0.01)  # own tolerance: 6 of the views, 1%
    # the fields of view it states are the camera's own, through the distortion
    seen = [math.degrees(a) for a in cam.apertures_seen()]
    assert doc["fov_seen_deg"]["x"] == pytest.approx(seen[0], abs=JSON_ATOL)
    picture = cv2.imread(str(out.with_suffix(".png")))
    assert picture is not None and picture.shape[1] == 1200
    # the picture shows the residual vectors in red over dimmed views
    red = (picture[..., 2] > 180) & (picture[..., 1] < 90)
    assert red.sum() > 20
    # and the camera runs the pipeline on a frame of its size (convert --camera)
    cv2.imwrite(str(tmp_path / "frame.png"), cv2.cvtColor(images[0], cv2.COLOR_RGB2BGR))
    assert cli.main(["convert", str(tmp_path / "frame.png"), "--camera", str(out), "-o",
                     str(tmp_path / "est")]) == 0
    est = json.loads((tmp_path / "est" / "estimate.json").read_text())
    assert est["camera"]["model"] == "opencv" and len(est["camera"]["distortion"]) == 5


def test_calibrate_camera_refusals_write_nothing(views, tmp_path, capsys):
    images, _ = views
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((480, 640, 3), 128, np.uint8))
    good = tmp_path / "good.png"
    cv2.imwrite(str(good), cv2.cvtColor(images[0], cv2.COLOR_RGB2BGR))
    out = tmp_path / "CAMERA.json"
    assert cli.main(["calibrate-camera", str(good), str(good), str(blank), "-o", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert "found in 2 of 3" in err and "blank.png" in err and len(err.splitlines()) == 1
    assert not out.exists() and not out.with_suffix(".png").exists()


def test_charuco_board_calibrates_from_partial_views(tmp_path, capsys):
    """A ChArUco board's markers name its corners: views that show only part of the board
    count, and the known lens comes back (command line, --board charuco:7x5)."""
    from camlight.calibration import Charuco

    board = Charuco((7, 5), 0.03, 0.0225)
    poses = default_board_poses(TRUE, board, 0.03, 8)
    images, truth = render_board_views(TRUE, board, 0.03, poses, supersample=2,
                                       noise_std=1 / 255)
    # one view with half the board hidden (a hand in front): a checkerboard detector needs
    # the whole board, a ChArUco one takes the corners it sees
    images.append(images[0].copy())
    images[-1][:, 320:] = 115
    assert find_board_corners(images[-1], (6, 4)) is None
    for i, img in enumerate(images):
        cv2.imwrite(str(tmp_path / f"c{i}.png"), cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
    out = tmp_path / "CAMERA.json"
    assert cli.main(["calibrate-camera", *(str(tmp_path / f"c{i}.png") for i in
                                           range(len(images))), "--board", "charuco:7x5",
                     "--square", "30mm", "--marker", "22.5mm", "-o", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert len(doc["views_used"]) == len(images)   # the partial view too
    assert doc["board"]["dictionary"] == "DICT_4X4_50"
    assert doc["rms_reprojection_px"] <= 0.3
    assert doc["fx"] == pytest.approx(TRUE.fx, rel=0.005)
    assert doc["fy"] == pytest.approx(TRUE.fy, rel=0.005)
    capsys.readouterr()
    assert cli.main(["calibrate-camera", str(tmp_path / "c0.png"), "--board", "charuco:7x5",
                     "--marker", "40mm", "--square", "30mm", "-o", str(tmp_path / "x.json")]) == 2
    assert "--marker" in capsys.readouterr().err
