"""The --for blender preset in real Blender (Debian's blender, headless, Cycles on the CPU):
a white sphere lit by the exported lat-long as the world's Environment Texture is brightest
where camlight's own render of it is (within 2 degrees). Skips when Blender is not installed
(CI installs it: .ci/run)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from browser_support import angle_deg, bright_direction
from camlight.cli import main
from camlight.io import read_hdr_image, write_hdr_image
from test_engines_browser import SUN, camlight_sphere, sun_latlong

SCRIPT = Path(__file__).with_name("blender") / "sphere_world.py"


def _blender(map_path: Path, out: Path, size: int) -> np.ndarray:
    exe = shutil.which("blender")
    if exe is None:
        pytest.skip("the Blender test needs Debian's blender: apt-get install blender")
    proc = subprocess.run([exe, "-b", "--factory-startup", "-noaudio", "--python", str(SCRIPT),
                           "--", str(map_path), str(out), str(size)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and out.exists(), proc.stdout[-2000:] + proc.stderr[-2000:]
    return read_hdr_image(out, clamp_negative=True)


def test_blender_world_from_the_preset_lights_the_sphere_where_camlight_does(tmp_path):
    env = sun_latlong()
    write_hdr_image(tmp_path / "sun.exr", env)
    assert main(["export", str(tmp_path / "sun.exr"), "--for", "blender", "--format", "latlong",
                 "--out", str(tmp_path / "blender.hdr")]) == 0
    n = 64
    image = _blender(tmp_path / "blender.hdr", tmp_path / "render.exr", n)
    plain = _blender(tmp_path / "sun.exr", tmp_path / "plain.exr", n)
    ours, normals, valid = camlight_sphere(env, n)
    expected = bright_direction(ours, normals, valid)
    error = angle_deg(bright_direction(image, normals, valid), expected)
    unpreset = angle_deg(bright_direction(plain, normals, valid), expected)
    print(f"Blender: preset {error:.2f} deg off camlight's render; camlight's own lat-long "
          f"{unpreset:.1f} deg off")
    assert angle_deg(expected, SUN) < 3
    assert error < 2.0
    assert unpreset > 20
    assert image[valid].mean() > 4 * max(image[~valid].mean(), 1e-6)  # lit sphere, no sky
