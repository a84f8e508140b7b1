"""The Blender live link (clients/blender/) in Debian's headless Blender against a running
`camlight serve`: the add-on installs from its zip through Blender's own add-on installer,
updates the World (twice, by its timer's path) and adds the Sun; the World's brightest direction,
as Blender maps its Environment Texture, is camlight's own within 1 degree. Skips when Blender is
not installed (CI installs it: .ci/run)."""

from __future__ import annotations

import json
import runpy
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from browser_support import angle_deg
from camlight import engines
from camlight.colour import LUMA_WEIGHTS
from camlight.envmap import EnvMap
from conftest import ROOT
from serve_support import running_server, wait_for_frames
from tolerances import F32_CHAIN_RTOL

SCRIPT = Path(__file__).with_name("blender") / "live_link.py"
#: the issue's target for the World's brightest direction
WORLD_DIRECTION_DEG = 1.0


def _centroid(envmap: EnvMap, level: float = 0.9) -> np.ndarray:
    """The solid-angle and luminance weighted mean direction of the pixels at least `level`
    of the way from the darkest to the brightest (as the Blender script computes it)."""
    dirs, valid = envmap.directions()
    omega = envmap.solid_angles()
    lum = envmap.data @ LUMA_WEIGHTS
    lo, hi = lum[valid].min(), lum[valid].max()
    sel = valid & (lum >= lo + level * (hi - lo))
    c = (dirs[sel] * (omega[sel] * lum[sel])[:, None]).sum(axis=0)
    return c / np.linalg.norm(c)


def test_the_addon_installs_updates_and_sets_the_world_as_camlight_sees_it(tmp_path):
    exe = shutil.which("blender")
    if exe is None:
        pytest.skip("the Blender test needs Debian's blender: apt-get install blender")
    build = runpy.run_path(str(ROOT / "clients" / "blender" / "build_addon.py"))["build"]
    addon = build(tmp_path / "camlight_live.zip")
    out = tmp_path / "world.json"
    with running_server(sim_turn_deg_s=0.0) as (url, hub):
        wait_for_frames(hub, 3)
        proc = subprocess.run([exe, "-b", "--factory-startup", "-noaudio", "--python",
                               str(SCRIPT), "--", str(addon), url, str(out)],
                              capture_output=True, text=True, timeout=600,
                              env={**__import__("os").environ, "BLENDER_USER_SCRIPTS":
                                   str(tmp_path / "scripts")})
        snap = hub.snapshot()
    assert proc.returncode == 0 and out.exists(), proc.stdout[-3000:] + proc.stderr[-3000:]
    world = json.loads(out.read_text())
    assert world["updates"] >= 2 and world["world_image"] == "camlight_world"
    assert world["size"] == [256, 128]
    matrix = np.asarray(engines.get_engine("blender").matrix)
    seen_by_blender = matrix.T @ np.asarray(world["brightest_blender"])  # camlight's axes
    ours = _centroid(EnvMap(snap.estimate.glossy, "angular").convert("latlong", 128))
    error = angle_deg(seen_by_blender, ours)
    print(f"Blender's World brightest direction {error:.2f} deg off camlight's")
    assert error < WORLD_DIRECTION_DEG
    # the Sun: along the dominant light, its irradiance as strength (the World's units)
    light = snap.record["dominant_light"]
    assert angle_deg(matrix.T @ np.asarray(world["sun_direction"]), light["direction"]) < 0.1
    assert world["sun_energy"] == pytest.approx(max(light["rgb"]), rel=F32_CHAIN_RTOL)
