"""One command-line style, as ffmpeg and OpenCV users expect: -o/--out and -q/--quiet on every
command, data on stdout and messages on stderr, '-' as stdout where it can be or refused alike,
every choice in --help."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from camlight import cli, io
from camlight.extrapolation import EXTRAPOLATIONS
from camlight.filtering import FILTERS

from conftest import APARTMENT
from tolerances import F64_CHAIN_RTOL, JSON_ATOL


def _subparsers():
    parser = cli.build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return action.choices


def test_every_command_has_out_and_quiet():
    for name, sub in _subparsers().items():
        options = sub._option_string_actions
        assert "-q" in options and "--quiet" in options, name
        assert "-o" in options and "--out" in options, name


def test_help_lists_every_choice():
    subs = _subparsers()
    for name in ("convert", "demo", "live"):
        text = subs[name].format_help()
        for mode in EXTRAPOLATIONS:
            assert mode in text, (name, mode)
        for f in FILTERS:
            assert f in text, (name, f)
    text = subs["eval"].format_help()
    assert all(m in text for m in EXTRAPOLATIONS) and all(f in text for f in FILTERS)


def _frame(tmp_path):
    frame = np.full((48, 64, 3), 60, np.uint8)
    frame[10:30, :10] = 250
    io.write_png(tmp_path / "f.png", frame)
    return tmp_path / "f.png"


def test_quiet_leaves_only_errors_and_data(tmp_path, capsys):
    frame = _frame(tmp_path)
    assert cli.main(["convert", str(frame), "-o", str(tmp_path / "a"), "--size", "16"]) == 0
    assert "wrote" in capsys.readouterr().err
    assert cli.main(["convert", str(frame), "-o", str(tmp_path / "b"), "--size", "16",
                     "-q"]) == 0
    assert capsys.readouterr().err == ""
    assert (tmp_path / "b" / "estimate.json").exists()
    # an error still says so with -q
    assert cli.main(["convert", str(tmp_path / "none.png"), "-o", str(tmp_path / "c"),
                     "-q"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err


def test_dash_is_stdout_or_refused_never_a_file(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    pano = str(APARTMENT)
    assert cli.main(["lights", pano, "--count", "4", "-o", "-"]) == 0
    out = capsys.readouterr()
    assert len(json.loads(out.out)["lights"]) == 4      # data on stdout
    assert "dominant light" in out.err                  # the summary moved to stderr
    for argv in (["convert-map", pano, "-", "--to", "angular"],
                 ["combine", pano, "-o", "-"],
                 ["export", pano, "--format", "sh-json", "-o", "-"],
                 ["convert", pano, "-o", "-"],
                 ["eval", "--envmaps", ".", "--out", "-"]):
        assert cli.main(argv) == 2, argv
        err = capsys.readouterr().err
        assert "'-' (stdout) is not possible" in err and err.count("\n") == 1, argv
    assert not (tmp_path / "-").exists()


def test_fov_diagonal_uses_the_frames_aspect(tmp_path, capsys):
    frame = _frame(tmp_path)                         # 64 x 48: 4:3
    d = 2 * math.degrees(math.atan(math.hypot(math.tan(math.radians(31)),
                                              math.tan(math.radians(31)) * 0.75)))
    assert cli.main(["convert", str(frame), "--fov-diagonal", f"{d:.9f}", "-o",
                     str(tmp_path / "d"), "--size", "16", "-q"]) == 0
    meta = json.loads((tmp_path / "d" / "estimate.json").read_text())
    assert meta["camera"]["fov_x_deg"] == pytest.approx(62, abs=JSON_ATOL)
    assert math.tan(math.radians(meta["camera"]["fov_y_deg"] / 2)) == pytest.approx(
        0.75 * math.tan(math.radians(31)), rel=F64_CHAIN_RTOL)
    # the solid-angle fraction seen, beside the diffuse lobe's at the view axis
    assert 0.05 < meta["known_fraction"] < 0.09
    assert 0.15 < meta["view_axis_diffuse_seen_fraction"] < 0.35
    with pytest.raises(SystemExit) as exc:    # argparse's own refusal: exit 2
        cli.main(["convert", str(frame), "--fov-diagonal", "70", "--fov", "60x45", "-o",
                  str(tmp_path / "e")])
    assert exc.value.code == 2
    assert cli.main(["convert", str(frame), "--fov-diagonal", "190", "-o",
                     str(tmp_path / "e")]) == 2
    assert "--fov-diagonal" in capsys.readouterr().err
    assert not (tmp_path / "e").exists()


def test_every_command_with_fov_takes_the_diagonal_and_a_camera_file(tmp_path, capsys):
    """--fov, --fov-diagonal and --camera are one flag group wherever --fov is (convert,
    live, capture, serve); live's --fov-diagonal and --camera reach its camera."""
    subs = _subparsers()
    for name in ("convert", "live", "capture", "serve"):
        options = subs[name]._option_string_actions
        assert {"--fov", "--fov-diagonal", "--camera"} <= set(options), name
    frame = _frame(tmp_path)
    d = 2 * math.degrees(math.atan(math.tan(math.radians(31)) * math.hypot(64, 48) / 64))
    assert cli.main(["live", "--source", str(frame), "--fov-diagonal", f"{d:.9f}", "--frames",
                     "1", "-q", "-o", str(tmp_path / "a")]) == 0
    meta = json.loads((tmp_path / "a" / "estimate.json").read_text())
    assert meta["camera"]["fov_x_deg"] == pytest.approx(62, abs=JSON_ATOL)
    from camlight.camera import Camera
    io.write_camera(tmp_path / "cam.json", Camera.from_intrinsics(
        64, 48, 50.0, 50.0, 31.5, 23.5, distortion=(-0.1, 0, 0, 0, 0)))
    assert cli.main(["live", "--source", str(frame), "--camera", str(tmp_path / "cam.json"),
                     "--frames", "1", "-q", "-o", str(tmp_path / "b")]) == 0
    meta = json.loads((tmp_path / "b" / "estimate.json").read_text())
    assert meta["camera"]["model"] == "opencv" and meta["camera"]["distortion"][0] == -0.1
