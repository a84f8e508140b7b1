"""The ground-truth protocol (camlight.evaluation, `camlight eval`): exact truth, exact filter,
metrics, the whole chain on a camera that sees everything, and the command's bad inputs."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest

from camlight import evaluation as ev
from camlight.camera import Camera
from camlight.cli import main
from camlight.envmap import EnvMap
from camlight.io import write_hdr_image
from camlight.pipeline import Settings
from camlight.projections import get_projection

from conftest import APARTMENT, TEST_DATA
from tolerances import F32, F32_CHAIN_RTOL, LIGHT_DIRECTION_DEG

ENVMAPS = TEST_DATA / "envmaps"
SMALL = Settings(output_size=32, angular_size=300)


def _spot_map(direction, rows=64, width_deg=8.0, base=0.05, peak=50.0):
    """A lat-long map: dim constant plus a small bright disk about `direction`."""
    ll = get_projection("latlong")
    dirs, _ = ll.pixel_directions(rows, 2 * rows)
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    near = dirs @ d > math.cos(math.radians(width_deg))
    data = np.full((rows, 2 * rows, 3), base, np.float32)
    data[near] = peak
    return EnvMap(data, "latlong")


def test_truth_white_furnace_and_point_light():
    const = EnvMap(np.full((32, 64, 3), 0.7, np.float32), "latlong")
    d, g = ev.exact_lobe_maps(const, 32, 32.0)
    valid = get_projection("angular").pixel_directions(32, 32)[1]
    assert np.allclose(d[valid], 0.7, rtol=F32_CHAIN_RTOL)
    assert np.allclose(g[valid], 0.7, rtol=F32_CHAIN_RTOL)
    assert np.all(d[~valid] == 0)
    # a light at +x, +y: the dominant direction finds it (within the 64-row map's resolution)
    light = np.array([1.0, 1.0, 0.2]) / np.linalg.norm([1.0, 1.0, 0.2])
    d, _ = ev.exact_lobe_maps(_spot_map(light), 32, 32.0)
    assert math.degrees(math.acos(ev.dominant_direction(d) @ light)) < 3.0


def test_truth_is_the_brute_force_reference_of_the_fully_known_map():
    """One quantity, two arithmetics: the truth's dense float32 matrix (`exact_lobe_maps`) and
    the brute-force reference (`filtering.exact_maps`, float32 within chunks, float64 across)
    give the same D and G to float32 rounding (measured 1.4e-6 relative on the demo panorama);
    they are not the same bits, so neither calls the other (camlight.evaluation.truth)."""
    from camlight.filtering import exact_maps

    pano = _spot_map([0.3, 0.5, 0.8], rows=32)
    pano = EnvMap(pano.data * np.linspace(0.5, 1.5, 64, dtype=np.float32)[None, :, None],
                  "latlong")
    truth = ev.exact_lobe_maps(pano, 32, 32.0)
    reference = exact_maps(pano, 32, 32.0)
    for t, r in zip(truth, reference):
        np.testing.assert_allclose(t, r, **F32)


def test_truth_yaw_turns_like_envmap_rotated():
    """The truth of a turned map by column roll (and by resampling for other yaws) equals the
    truth of EnvMap.rotated: a light at +z turned by +90 degrees lights +x."""
    spot = _spot_map([0.0, 0.0, 1.0])
    for yaw in (math.pi / 2, 0.3):
        d_turned, g_turned = ev.exact_lobe_maps(spot, 32, 32.0, yaw)
        d_ref, g_ref = ev.exact_lobe_maps(spot.rotated(yaw), 32, 32.0)
        assert np.allclose(d_turned, d_ref, atol=1e-4 * d_ref.max())
        assert np.allclose(g_turned, g_ref, atol=2e-3 * g_ref.max())
    d, _ = ev.exact_lobe_maps(spot, 32, 32.0, math.pi / 2)
    assert ev.dominant_direction(d)[0] > 0.99


def test_exact_filter_matches_truth_and_alpha_of_a_hemisphere():
    pano = _spot_map([0.3, 0.5, 0.8], rows=128)
    true_d, true_g = ev.exact_lobe_maps(pano, 32, 32.0)
    ang = pano.convert("angular", 300)
    filt = ev.ExactFilter(32, 32.0, angular_size=300, block=3)
    res = filt.filter(ang.data, np.ones((300, 300), bool))
    valid = get_projection("angular").pixel_directions(32, 32)[1]
    assert np.max(res.alpha_diffuse) < 1e-5
    assert np.max(np.abs(res.p_diffuse - true_d)[valid]) < 0.01 * true_d.max()
    assert np.sqrt(np.mean((res.p_glossy - true_g)[valid] ** 2)) < 0.03 * np.sqrt(
        np.mean(true_g[valid] ** 2))
    # only the +z hemisphere known: alpha is 0 about +z, 1 about -z, 1/2 on the rim n_z = 0
    dirs = get_projection("angular").pixel_directions(300, 300)[0]
    res = filt.filter(ang.data, dirs[..., 2] > 0)
    assert res.centre_alpha < 1e-3
    out_dirs = get_projection("angular").pixel_directions(32, 32)[0]
    side = valid & (np.abs(out_dirs[..., 2]) < 0.05)
    assert np.allclose(res.alpha_diffuse[side], 0.5, atol=0.05)  # the rim band is 0.05 wide
    assert np.all(res.alpha_diffuse[valid & (out_dirs[..., 2] < -0.999)] > 0.99)


def test_metrics_known_values():
    rng = np.random.default_rng(1)
    true = rng.uniform(0.1, 1.0, (32, 32, 3)).astype(np.float32)
    m = ev.metrics(true, true, true, true)
    assert m["si_rmse_diffuse"] < 1e-6 and m["rel_rmse_diffuse"] < 1e-6
    m = ev.metrics(2 * true, 3 * true, true, true)  # scale only: SI 0, rel = factor - 1
    assert m["si_rmse_diffuse"] < 1e-5 and m["si_rmse_glossy"] < 1e-5
    assert m["rel_rmse_diffuse"] == pytest.approx(1.0, rel=F32_CHAIN_RTOL)
    assert m["rel_rmse_glossy"] == pytest.approx(2.0, rel=F32_CHAIN_RTOL)
    assert m["light_angle_deg"] < 1e-3
    # only n_z >= 0 counts: an error on the back half of the map changes nothing
    dirs = get_projection("angular").pixel_directions(32, 32)[0]
    back = true.copy()
    back[dirs[..., 2] < 0] *= 5.0
    assert ev.metrics(back, true, true, true)["si_rmse_diffuse"] < 1e-6


def test_protocol_end_to_end_on_a_camera_that_sees_everything():
    """An equidistant 360 x 360 degree HDR camera sees the whole sphere: the pipeline's maps must
    then equal the exact truth of E k, at every yaw: conventions, yaw, exposure and filter agree.
    (Panoramas without a sun smaller than the frame's pixels: a point-sampled frame would alias
    it; blender_city, with a tiny sun, gives rel-RMSE 0.03-0.07 here.)"""
    files = [ENVMAPS / "blender_courtyard.exr", ENVMAPS / "pmndrs_lobby.exr"]
    cam = Camera.from_degrees(400, 400, 360.0, 360.0, model="equidistant")
    res = ev.evaluate(files, yaws_rad=[0.0, math.radians(90)], camera=cam,
                      configs=[ev.Config("average", hdr=True)], settings=SMALL, truth_rows=64,
                      keep_maps=False)
    assert len(res.rows) == 4
    for row in res.rows:
        assert row["si_rmse_diffuse"] < 0.01, row
        assert row["rel_rmse_diffuse"] < 0.01, row
        assert row["si_rmse_glossy"] < 0.03, row
        # ill-conditioned for a uniform room
        assert row["light_angle_deg"] < LIGHT_DIRECTION_DEG, row


def test_eval_command_table_json_pictures(tmp_path, capsys):
    folder = tmp_path / "maps"
    folder.mkdir()
    for f in (APARTMENT, ENVMAPS / "pmndrs_lobby.exr"):  # the test's own two panoramas
        shutil.copy(f, folder / f.name)
    out, js = tmp_path / "pics", tmp_path / "eval.json"
    rc = main(["eval", "--envmaps", str(folder), "--yaws", "30", "--modes", "average,border",
               "--size", "32", "--truth-rows", "64", "--widen", "2", "--hdr-camera",
               "--out", str(out), "--json", str(js)])
    assert rc == 0
    table = capsys.readouterr().out
    assert "| average" in table and "| border+widen2 |" in table and "| border+hdr |" in table
    data = json.loads(js.read_text())
    assert set(data["modes"]) == {"average", "border", "average+widen2", "border+widen2",
                                  "average+hdr", "border+hdr"}
    for m in data["modes"].values():
        assert set(ev.METRICS) <= set(m) and all(math.isfinite(v) for v in m.values())
    assert data["default_mode"] and len(data["rows"]) == 2 * 6
    pngs = sorted(p.name for p in out.iterdir())
    assert pngs == ["pmndrs_apartment.png", "pmndrs_lobby.png"]


@pytest.mark.parametrize("case", ["missing", "empty", "corrupt", "not-latlong", "file"])
def test_eval_command_bad_folders(tmp_path, capsys, case):
    folder = tmp_path / "maps"
    if case != "missing":
        folder.mkdir()
    if case == "corrupt":
        (folder / "broken.exr").write_bytes(b"not an exr at all")
    if case == "not-latlong":
        write_hdr_image(folder / "square.exr", np.ones((16, 16, 3), np.float32))
    if case == "file":
        folder = tmp_path / "a.exr"
        folder.write_bytes(b"x")
    rc = main(["eval", "--envmaps", str(folder), "--json", str(tmp_path / "e.json")])
    err = capsys.readouterr().err
    assert rc != 0
    assert "Traceback" not in err and "error:" in err
    assert {"missing": "no such folder", "empty": "no .exr or .hdr", "corrupt": "broken.exr",
            "not-latlong": "not a lat-long", "file": "not a folder"}[case] in err
    assert not (tmp_path / "e.json").exists()


def test_eval_command_bad_arguments(tmp_path, capsys):
    folder = str(ENVMAPS)
    assert main(["eval", "--envmaps", folder, "--modes", "nonsense"]) == 2
    assert "unknown extrapolation" in capsys.readouterr().err
    assert main(["eval", "--envmaps", folder, "--yaws", "north"]) == 2
    assert main(["eval", "--envmaps", folder, "--widen", "-1"]) == 2
