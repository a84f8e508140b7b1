"""`camlight bench` runs end to end with tiny settings and writes every key the issue lists.
(No timing is asserted: the figures are the bench's to print.)"""

from __future__ import annotations

import json

from camlight.cli import main

KEYS = ("mc_ms", "fast_ms", "fast_maps_only_ms", "speedup_vs_mc", "fast_rel_rmse_diffuse",
        "fast_rel_rmse_glossy", "mc_rel_rmse_diffuse", "mc_rel_rmse_glossy", "convert_ms",
        "skylibs_convert_ms", "default_maps_only_ms", "default_encoded_maps_only_ms",
        "default_yuv420_maps_only_ms", "full_frame_yuv420_decode_ms")


def test_bench_smoke(tmp_path, capsys, apartment):
    out = tmp_path / "bench.json"
    folder = tmp_path / "panos"
    folder.mkdir()
    from camlight.io import write_hdr_image
    write_hdr_image(folder / "apartment.exr", apartment.data[::4, ::4])
    assert main(["bench", "--frames", "2", "--envmaps", str(folder), "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    for key in KEYS:
        assert key in r
    assert r["fast_rel_rmse_diffuse"] < 0.005 and r["fast_rel_rmse_glossy"] < 0.02
    assert r["mc_rel_rmse_diffuse"] > r["fast_rel_rmse_diffuse"]
    assert r["flicker_mc"] > 10 * r["flicker_fast"]
    assert r["fast_identical_frames_bit_identical"] is True
    text = capsys.readouterr().out
    assert "(b) fast, with 600x600 angular" in text and "Monte Carlo" in text


def test_bench_bad_folder(tmp_path, capsys):
    assert main(["bench", "--envmaps", str(tmp_path / "nope")]) == 1
    assert "not a folder" in capsys.readouterr().err
