"""The filled radiance map: the seen part is the frame's radiance, the rest the fill's, and
filtering it gives back the estimate's diffuse and glossy maps."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from camlight import cli
from camlight.camera import Camera
from camlight.capture import simulate_webcam
from camlight.envmap import EnvMap
from camlight.colour import EncodedFrame
from camlight.errors import UsageError
from camlight.extrapolation import FILLS, Fill, parse_extrapolation
from camlight.filtering.reference import exact_maps
from camlight.io import read_hdr_image
from camlight.outputs import dominant_light_summary
from camlight.pipeline import Pipeline, Settings
from camlight.projections import get_projection
from camlight.radiance import radiance_map
from tolerances import F32_CHAIN_RTOL, F32_FLOOR_ATOL, F32_RTOL

N = 32
CAMERA = Camera.from_degrees(400, 300, 62, 48)

#: rel. RMSE of filtered(radiance) against the estimate's maps, (diffuse, glossy), per fill.
#: The constant fills agree up to quadrature (measured 1e-4..5e-4 at 800x600 / 64 px); border
#: up to its border pixels' bilinear reads (2e-3 / 9e-3); the directional fills' X(d) integrate
#: F over the whole lobe, where the radiance holds F only on the unseen part (2-3% measured).
TOLERANCES = {"average": (2e-3, 4e-3), "constant:0.3,0.2,0.1": (2e-3, 4e-3),
              "border": (1e-2, 3e-2), "elevation": (5e-2, 5e-2), "prior": (6e-2, 5e-2)}


@pytest.fixture(scope="module")
def frame(apartment):
    return simulate_webcam(apartment, CAMERA, yaw_rad=math.radians(40)).linear


def _rel_rmse(a, b, valid):
    return float(np.sqrt(((a[valid] - b[valid]) ** 2).mean() / (b[valid] ** 2).mean()))


@pytest.mark.parametrize("mode", list(TOLERANCES))
def test_filtered_radiance_equals_the_estimates_maps(frame, mode):
    pipe = Pipeline(CAMERA, Settings(angular_size=300, output_size=N,
                                     extrapolation=parse_extrapolation(mode)))
    estimate = pipe.process(frame)
    radiance = radiance_map(estimate)
    assert radiance.projection == "latlong" and radiance.shape == (128, 256)
    assert radiance.data.dtype == np.float32 and np.isfinite(radiance.data).all()
    diffuse, glossy = exact_maps(radiance, N, 32.0)
    _, valid = get_projection("angular").pixel_directions(N, N)
    tol_d, tol_g = TOLERANCES[mode]
    assert _rel_rmse(diffuse, estimate.diffuse, valid) < tol_d
    assert _rel_rmse(glossy, estimate.glossy, valid) < tol_g


def test_every_fill_camlight_names_states_its_radiance(frame):
    """Each registered fill (the room's needs a map: tests/test_room.py) states F itself,
    (K, 3) float32 at K directions, or None exactly when it is a prefill; TOLERANCES above
    covers each of them."""
    names = sorted(set(FILLS) - {"room"})
    assert sorted(m.split(":")[0] for m in TOLERANCES) == names
    dirs = get_projection("latlong").pixel_directions(8, 16)[0].reshape(-1, 3)
    for name in names:
        assert FILLS[name].radiance is not Fill.radiance, name
        estimate = Pipeline(CAMERA, Settings(angular_size=120, output_size=8,
                                             extrapolation=parse_extrapolation(name))
                            ).process(frame, maps_only=True)
        f = estimate.fill.radiance(estimate.seen, estimate.filtered, dirs)
        if FILLS[name].prefill:
            assert f is None, name
        else:
            assert f.shape == (128, 3) and f.dtype == np.float32 and (f >= 0).all(), name


def test_a_fill_without_radiance_and_an_estimate_without_its_frame_are_refused(frame):
    class Flat(Fill):
        name = "flat-test"

        def values(self, seen, filtered):
            return np.ones(3, np.float32), np.ones(3, np.float32)

    pipe = Pipeline(CAMERA, Settings(angular_size=120, output_size=8), fill=Flat())
    estimate = pipe.process(frame, maps_only=True)
    with pytest.raises(UsageError, match="'flat-test' states no radiance.*prior"):
        radiance_map(estimate)
    with pytest.raises(UsageError, match="does not carry its frame"):
        radiance_map(replace(estimate, frame=None))


def test_an_8bit_frames_radiance_is_its_decoded_frames(apartment):
    """The live loop's estimate of an 8-bit frame keeps it encoded; its radiance map decodes
    it and is the very map of the decoded frame's estimate."""
    sim = simulate_webcam(apartment, CAMERA, yaw_rad=math.radians(40))
    encoded = EncodedFrame(sim.encoded, order="rgb")
    pipe = Pipeline(CAMERA, Settings(angular_size=120, output_size=8))
    from_codes = pipe.process(encoded, maps_only=True)
    assert from_codes.frame is encoded
    np.testing.assert_array_equal(radiance_map(from_codes).data,
                                  radiance_map(pipe.process(encoded.linear)).data)


def test_seen_part_is_the_scene_and_the_rest_the_fill(apartment):
    """An HDR (unclipped) frame: where the camera sees a whole pixel the radiance is the
    panorama's own (turned by the yaw, times the exposure); where it sees nothing, the constant
    fill exactly."""
    yaw = math.radians(-30)
    sim = simulate_webcam(apartment, CAMERA, yaw_rad=yaw, hdr=True, supersample=4)
    pipe = Pipeline(CAMERA, Settings(angular_size=300, output_size=N,
                                     extrapolation=parse_extrapolation("constant:0.5,0.25,2")))
    radiance = radiance_map(pipe.process(sim.linear))
    truth = apartment.rotated(yaw).convert("latlong", 128).data * sim.exposure
    dirs, _ = get_projection("latlong").pixel_directions(128, 256)
    # pixels well inside the frame (every sub-direction seen) and well outside it
    inside = np.ones((128, 256), bool)
    outside = np.zeros((128, 256), bool)
    for dy in (-1, 0, 1):  # 0.03 rad: more than a pixel (0.025 rad) each way
        for dx in (-1, 0, 1):
            off = dirs + 0.03 * np.array([dx, dy, 0.0])
            seen = CAMERA.direction_to_pixel(off / np.linalg.norm(off, axis=-1, keepdims=True))[2]
            inside &= seen
            outside |= seen
    outside = ~outside
    assert inside.sum() > 200 and outside.sum() > 20000
    def rel(reference):
        return np.abs(radiance.data[inside] - reference[inside]).mean() / truth[inside].mean()
    # sampling differs (the frame's pixels against the panorama's area mean): a few percent;
    # the mirrored scene (a flipped convention) is several times further off
    assert rel(truth) < 0.06
    assert rel(apartment.rotated(-yaw).convert("latlong", 128).data * sim.exposure) > 3 * rel(truth)
    assert rel(truth[:, ::-1]) > 3 * rel(truth)
    np.testing.assert_allclose(radiance.data[outside], np.broadcast_to([0.5, 0.25, 2.0],
                                                                       (outside.sum(), 3)),
                               rtol=F32_RTOL)


def test_dominant_light_says_whether_the_camera_saw_it():
    """A lamp in front of the camera is seen; one behind the display was invented by a fill."""
    ll = get_projection("latlong")
    dirs, _ = ll.pixel_directions(64, 128)
    for lamp, seen in (([0.0, 0.1, 1.0], True), ([0.0, 0.2, -1.0], False)):
        lamp = np.asarray(lamp) / np.linalg.norm(lamp)
        data = np.full((64, 128, 3), 0.1, np.float32)
        data[dirs @ lamp > math.cos(math.radians(6))] = 50.0
        light = dominant_light_summary(EnvMap(data, "latlong"), CAMERA)
        assert np.degrees(np.arccos(np.clip(np.dot(light["direction"], lamp), -1, 1))) < 5
        assert (light["seen_fraction"] > 0.9) if seen else (light["seen_fraction"] == 0.0)
        assert light["source"] == ("seen" if seen else "fill")


def test_a_light_behind_the_display_comes_from_the_room_where_the_sweep_measured_it():
    """With a captured room, a dominant light the camera cannot see is the room's where the
    sweep covered its cone, and still the fill's where it did not."""
    from camlight.room.roommap import RoomMap

    ll = get_projection("latlong")
    dirs, _ = ll.pixel_directions(64, 128)
    lamp = np.array([0.0, 0.2, -1.0]) / np.linalg.norm([0.0, 0.2, -1.0])
    data = np.full((64, 128, 3), 0.1, np.float32)
    data[dirs @ lamp > math.cos(math.radians(6))] = 50.0
    behind = (dirs[..., 2] < 0).astype(np.float32)
    for coverage, source in ((behind, "room"), (1 - behind, "fill")):
        room = RoomMap(data, coverage, CAMERA)
        light = dominant_light_summary(EnvMap(data, "latlong"), CAMERA, room)
        assert light["seen_fraction"] == 0.0 and light["source"] == source
        assert light["room_measured_fraction"] == pytest.approx(1.0 if source == "room" else 0.0)


def test_estimate_folder_goes_to_an_engine(tmp_path, frame, capsys):
    """convert writes radiance.exr; export, lights and combine read the folder itself."""
    from camlight.io import write_png
    from camlight.colour import to_preview

    write_png(tmp_path / "f.png", to_preview(frame, 1.0))
    out = tmp_path / "est"
    assert cli.main(["convert", str(tmp_path / "f.png"), "--fov", "62x48", "-o", str(out),
                     "--size", "16", "-q"]) == 0
    radiance = read_hdr_image(out / "radiance.exr")
    assert radiance.shape == (128, 256, 3)
    meta = json.loads((out / "estimate.json").read_text())
    assert meta["radiance"]["projection"] == "latlong"
    assert {"direction", "seen_fraction", "source"} <= set(meta["dominant_light"])
    faces = tmp_path / "faces"
    assert cli.main(["export", str(out), "--format", "cube-faces", "-o", str(faces), "-q"]) == 0
    assert sorted(p.name for p in faces.glob("*.exr")) == [
        "nx.exr", "ny.exr", "nz.exr", "px.exr", "py.exr", "pz.exr"]
    assert cli.main(["export", str(out), "--format", "sh-json", "-o",
                     str(tmp_path / "sh.json"), "-q"]) == 0
    sh = json.loads((tmp_path / "sh.json").read_text())["threejs"]["coefficients"]
    # the SH of the filled map, not of the mostly-black mirror ball: within a few % of the
    # estimate's own (the fill's X(d) approximation; 5.4% with the prior fitted on 19)
    np.testing.assert_allclose(sh[0], meta["sh_radiance"][0], rtol=0.07)
    assert cli.main(["lights", str(out), "--count", "4", "-o", "-", "-q"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert 0.0 <= doc["dominant"]["seen_fraction"] <= 1.0
    assert cli.main(["combine", str(out), str(out), "--weights", "0.5,0.5", "-o",
                     str(tmp_path / "c.exr"), "-q"]) == 0
    np.testing.assert_allclose(read_hdr_image(tmp_path / "c.exr"), radiance, rtol=F32_CHAIN_RTOL,
                               atol=F32_FLOOR_ATOL)
    # a folder without radiance.exr: one line, exit 1
    (tmp_path / "empty").mkdir()
    assert cli.main(["export", str(tmp_path / "empty"), "--format", "cube-faces", "-o",
                     str(tmp_path / "f2")]) == 1
    err = capsys.readouterr().err
    assert "no radiance.exr" in err and err.count("\n") == 1
