"""The command line as a user runs it: a real subprocess, real files, exit codes, and nothing
written to --out when the input is bad."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from camlight import io

from conftest import write_unchecked_exr

ROOT = Path(__file__).resolve().parents[1]


def camlight(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run([sys.executable, "-m", "camlight", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, env=env, timeout=300)


EXPECTED = {"angular.exr", "known.png", "diffuse.exr", "glossy.exr", "alpha.exr",
            "estimate.json", "sheet.png", "angular.png", "diffuse.png", "glossy.png",
            "alpha.png", "frame.png"}


def test_demo_writes_every_output(tmp_path):
    out = tmp_path / "demo"
    r = camlight("demo", "--out", out, "--seed", "4")
    assert r.returncode == 0, r.stderr
    assert EXPECTED <= {p.name for p in out.iterdir()}
    assert io.read_hdr_image(out / "angular.exr").shape == (600, 600, 3)
    diffuse = io.read_hdr_image(out / "diffuse.exr")
    assert diffuse.shape == (64, 64, 3) and diffuse.max() > 0
    meta = json.loads((out / "estimate.json").read_text())
    assert meta["extrapolation"] == "prior" and meta["filter"] == "fast"  # the defaults
    assert len(meta["sh_radiance"]) == 9
    assert meta["camera"]["fov_x_deg"] == pytest.approx(62)
    assert str(out / "sheet.png") in r.stdout


def test_convert_a_png_frame(tmp_path):
    frame = np.full((48, 64, 3), 40, np.uint8)
    frame[10:30, :10] = 250  # a lamp at the left of a raw frame
    io.write_png(tmp_path / "f.png", frame)
    out = tmp_path / "out"
    r = camlight("convert", tmp_path / "f.png", "--fov", "62x48", "--out", out, "--seed", "1",
                 "--extrapolation", "constant:0.01,0.01,0.01", "--size", "32")
    assert r.returncode == 0, r.stderr
    angular = io.read_hdr_image(out / "angular.exr")
    assert angular[:, 300:].sum() > 3 * angular[:, :300].sum()   # the lamp lands at +x
    known = io.read_frame(out / "known.png")
    assert 0 < known.mean() < 0.1
    meta = json.loads((out / "estimate.json").read_text())
    assert meta["settings"]["output_size"] == 32
    r = camlight("convert", tmp_path / "f.png", "--mirrored", "--out", f"{tmp_path / 'm'}/",
                 "--seed", "1", "--extrapolation", "constant:0.01")
    assert f"files to {tmp_path / 'm'}/ (see sheet.png)" in r.stderr   # the folder once, one /
    angular = io.read_hdr_image(tmp_path / "m" / "angular.exr")
    assert angular[:, :300].sum() > 3 * angular[:, 300:].sum()   # mirrored: at -x


def _bad_inputs(tmp_path):
    (tmp_path / "junk.png").write_text("this is not an image")
    io.write_png(tmp_path / "one.png", np.zeros((1, 1, 3), np.uint8))
    nan = np.ones((30, 40, 3), np.float32)
    nan[3, 4, 0] = np.nan
    write_unchecked_exr(tmp_path / "nan.exr", nan)
    io.write_png(tmp_path / "ok.png", np.full((30, 40, 3), 90, np.uint8))
    return [
        (["missing.png"], "no such file", 1),
        (["junk.png"], "not an image", 1),
        (["one.png"], "too small", 1),
        (["nan.exr"], "NaN", 1),
        (["ok.png", "--fov", "0x40"], "field of view", 2),
        (["ok.png", "--fov", "180x40"], "field of view", 2),
        (["ok.png", "--fov", "wide"], "62x48", 2),
        (["ok.png", "--widen", "3"], "pinhole", 2),
        (["ok.png", "--extrapolation", "guess"], "average", 2),
        (["ok.png", "--samples", "0"], ">= 1", 2),
    ]


def test_bad_input_one_clear_line_and_nothing_written(tmp_path):
    for args, message, code in _bad_inputs(tmp_path):
        out = tmp_path / "out"
        r = camlight("convert", *[tmp_path / a if a.endswith((".png", ".exr")) else a
                                  for a in args], "--out", out, cwd=tmp_path)
        assert r.returncode == code, (args, r.returncode, r.stderr)
        assert message in r.stderr, (args, r.stderr)
        assert "Traceback" not in r.stderr
        assert len(r.stderr.strip().splitlines()) <= 2, r.stderr
        assert not out.exists(), args
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]


def test_convert_map_round_trip(tmp_path, test_data):
    src = test_data / "envmaps" / "pmndrs_lobby.exr"
    r = camlight("convert-map", src, tmp_path / "cube.exr", "--to", "cube", "--size", "64")
    assert r.returncode == 0, r.stderr
    assert io.read_hdr_image(tmp_path / "cube.exr").shape == (384, 64, 3)
    r = camlight("convert-map", tmp_path / "cube.exr", tmp_path / "back.hdr", "--to", "latlong",
                 "--size", "128")
    assert r.returncode == 0, r.stderr
    assert io.read_hdr_image(tmp_path / "back.hdr").shape == (128, 256, 3)
    r = camlight("convert-map", src, tmp_path / "ball.png", "--to", "mirrorball", "--size", "128")
    assert r.returncode == 0 and (tmp_path / "ball.png").exists()


def test_convert_map_errors(tmp_path):
    io.write_hdr_image(tmp_path / "odd.exr", np.ones((30, 47, 3), np.float32))
    r = camlight("convert-map", tmp_path / "odd.exr", tmp_path / "o.exr", "--to", "angular")
    assert r.returncode == 1 and "cannot tell the projection" in r.stderr
    assert not (tmp_path / "o.exr").exists()
    r = camlight("convert-map", tmp_path / "odd.exr", tmp_path / "o.txt", "--to", "angular")
    assert r.returncode == 2 and ".exr" in r.stderr
    r = camlight("convert-map", tmp_path / "odd.exr", tmp_path / "o.exr", "--to", "sphere")
    assert r.returncode == 2 and "invalid choice" in r.stderr


def test_help_everywhere():
    for cmd in ([], ["demo"], ["convert"], ["convert-map"]):
        r = camlight(*cmd, "--help")
        assert r.returncode == 0 and "usage" in r.stdout
    r = camlight("convert")
    assert r.returncode == 2 and "Traceback" not in r.stderr


def test_bad_output_paths_are_one_line_before_any_work(tmp_path, test_data):
    """Every command checks its output paths first: a file where a folder is needed, a folder
    that cannot exist. Nothing is written, not even the outputs that could have been."""
    lobby = test_data / "envmaps" / "pmndrs_lobby.exr"
    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    bad = a_file / "sub"
    cases = [
        ["demo", "--out", a_file],
        ["convert-map", lobby, bad / "o.exr", "--to", "angular"],
        ["lights", lobby, "--json", tmp_path / "l.json", "--gltf", bad / "l.gltf"],
        ["combine", lobby, lobby, "--out", tmp_path / "c.exr", "--preview", bad / "p.png"],
        ["export", lobby, "--format", "sh-json", "--out", tmp_path / "s.json",
         "--preview", bad / "p.png"],
        ["eval", "--envmaps", test_data / "envmaps", "--json", bad / "e.json"],
        ["bench", "--json", bad / "b.json"],
    ]
    for args in cases:
        r = camlight(*args)
        assert r.returncode == 1, (args, r.stderr)
        assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert "file.txt" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


def test_negative_values_in_lists(tmp_path, test_data):
    lobby = test_data / "envmaps" / "pmndrs_lobby.exr"
    r = camlight("combine", lobby, lobby, "--yaws", "-90,90", "--weights", "-1,2", "--size", "32",
                 "--out", tmp_path / "c.exr")
    assert r.returncode == 0, r.stderr
    one = io.read_hdr_image(lobby)
    both = io.read_hdr_image(tmp_path / "c.exr")
    assert both.shape == (32, 64, 3) and np.isfinite(both).all() and both.max() > 0
    assert one.mean() > 0
