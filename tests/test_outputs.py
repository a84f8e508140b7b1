"""An estimate folder round-trips: what `write_estimate` writes, the readers of
`camlight.outputs` give back (the maps bit for bit, the camera, the filled radiance)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from camlight import Pipeline, Settings
from camlight.camera import Camera
from camlight.errors import InputError, UsageError
from camlight.outputs import (
    ESTIMATE_FILES,
    read_estimate_camera,
    read_estimate_maps,
    read_estimate_radiance,
    write_estimate,
)
from camlight.radiance import radiance_map
from tolerances import F64_CHAIN_ATOL, PIXEL_ATOL


def test_estimate_folder_round_trip(tmp_path, rng):
    camera = Camera.from_degrees(64, 48, 70, 52, mirrored=True, yaw_deg=20, pitch_deg=-5)
    pipe = Pipeline(camera, Settings(angular_size=96, output_size=16))
    frame = rng.uniform(0.05, 1.0, (48, 64, 3)).astype(np.float32)
    estimate = pipe.process(frame)
    write_estimate(estimate, frame, tmp_path / "est",
                   radiance=radiance_map(estimate))
    assert sorted(p.name for p in (tmp_path / "est").iterdir()) == sorted(ESTIMATE_FILES)
    diffuse, glossy = read_estimate_maps(tmp_path / "est")
    assert np.array_equal(diffuse, estimate.diffuse) and np.array_equal(glossy, estimate.glossy)
    back = read_estimate_camera(tmp_path / "est")
    assert back is not None
    assert (back.width, back.height, back.mirrored) == (64, 48, True)
    np.testing.assert_allclose(back.world_from_camera, camera.world_from_camera,
                               atol=F64_CHAIN_ATOL)
    dirs = np.array([[0.0, 0.0, -1.0], [0.3, 0.1, -0.9]])
    np.testing.assert_allclose(back.direction_to_pixel(dirs)[:2],
                               camera.direction_to_pixel(dirs)[:2], atol=PIXEL_ATOL)
    radiance = read_estimate_radiance(tmp_path / "est")
    assert radiance.projection == "latlong" and radiance.shape[1] == 2 * radiance.shape[0]


def test_estimate_folder_readers_refuse_what_is_not_one(tmp_path):
    with pytest.raises(InputError, match="no such estimate folder"):
        read_estimate_maps(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="no diffuse.exr"):
        read_estimate_maps(tmp_path / "empty")
    with pytest.raises(InputError, match="no radiance.exr"):
        read_estimate_radiance(tmp_path / "empty")
    assert read_estimate_camera(tmp_path / "empty") is None
    (tmp_path / "empty" / "estimate.json").write_text(json.dumps({"camera": {"width": 3}}))
    assert read_estimate_camera(tmp_path / "empty") is None
    (tmp_path / "empty" / "radiance.exr").write_bytes(b"")
    with pytest.raises(UsageError, match="lat-long"):
        read_estimate_radiance(tmp_path / "empty", "cube")
