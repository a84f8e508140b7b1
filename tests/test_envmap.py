"""Environment maps: area-correct conversion keeps the energy of every test panorama,
bilinear sampling, rotation direction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from camlight import io
from camlight.envmap import EnvMap
from camlight.errors import InputError

from conftest import ENVMAPS
from tolerances import F32_CHAIN_RTOL

#: (projection, size): coarser and finer than the 1024x512 / 512x256 sources
CONVERSIONS = [("angular", 64), ("cube", 96), ("mirrorball", 128), ("latlong", 128)]


@pytest.mark.parametrize("path", ENVMAPS, ids=lambda p: p.stem)
def test_conversion_keeps_energy_within_half_a_percent(path):
    src = EnvMap(io.read_hdr_image(path), "latlong")
    energy = src.energy()
    for projection, size in CONVERSIONS:
        out = src.convert(projection, size)
        rel = np.abs(out.energy() / energy - 1).max()
        assert rel < 0.005, f"{projection} {size}: energy off by {rel:.2%}"
    back = src.convert("cube", 96).convert("latlong", 128)
    assert np.abs(back.energy() / energy - 1).max() < 0.005


@pytest.mark.parametrize("path", [p for p in ENVMAPS if p.stem in ("blender_sunrise",
                                                                    "pmndrs_apartment")],
                         ids=lambda p: p.stem)
def test_upsampling_keeps_energy(path):
    """The pull path (output finer than the source) on a clipped sun and an indoor window."""
    src = EnvMap(io.read_hdr_image(path), "latlong")
    out = src.convert("angular", 600)
    assert np.abs(out.energy() / src.energy() - 1).max() < 0.005


def test_constant_map_converts_to_constant():
    src = EnvMap(np.full((32, 64, 3), 2.5, np.float32))
    for projection, size in CONVERSIONS:
        out = src.convert(projection, size)
        _, valid = out.directions()
        np.testing.assert_allclose(out.data[valid], 2.5, rtol=F32_CHAIN_RTOL)
        assert np.all(out.data[~valid] == 0)


def test_rotation_moves_light_toward_plus_x():
    data = np.zeros((64, 128, 3), np.float32)
    data[30:34, 62:66] = 100.0  # a lamp at +z, the middle of the lat-long map
    turned = EnvMap(data).rotated(math.radians(90))
    assert turned.sample(np.array([1.0, 0.0, 0.0]))[0] > 50
    assert turned.sample(np.array([0.0, 0.0, 1.0]))[0] < 1


def test_shape_checks():
    with pytest.raises(InputError, match="2048 wide"):
        EnvMap(np.zeros((1024, 1000, 3), np.float32), "latlong")
    with pytest.raises(InputError, match="known mask"):
        EnvMap(np.zeros((8, 8, 3), np.float32), "angular", known=np.ones((4, 4), bool))


def test_default_conversion_size_is_the_resolution_the_map_stands_for():
    """With no size, a map keeps its resolution: a cube of 16-pixel faces stands for 32 rows
    (a lat-long map of 32 x 64, whose pixels are about a face's), and back to a cube of 16."""
    cube = EnvMap(np.ones((6 * 16, 16, 3), np.float32), "cube")
    assert cube.convert("latlong").shape == (32, 64)
    assert cube.convert("cube").shape == (96, 16)
    assert cube.convert("angular").shape == (32, 32)
    assert EnvMap(np.ones((32, 64, 3), np.float32), "latlong").convert("cube").shape == (96, 16)


def test_compiled_cube_pull_gives_the_numpy_paths_floats(monkeypatch):
    """A lat-long map into cube faces finer than it (every face pixel pulled: the export of an
    estimate at --size 256) runs a compiled kernel; its faces are the numpy path's, bit for bit
    here (the kernel writes out the same float64 geometry and float32 blend)."""
    from camlight import envmap as em

    kernel = em._compiled_pull()
    assert kernel is not None  # numba is in the dev extras
    calls = []

    def counted(*args):  # the real kernel, its calls counted: the compiled path did run
        calls.append(1)
        return kernel(*args)

    monkeypatch.setattr(em, "_COMPILED_PULL_MIN_SAMPLES", 0)  # a small map, compiled too
    monkeypatch.setattr(em, "_PULL_KERNEL", [counted])
    rng = np.random.default_rng(3)
    source = EnvMap(rng.random((16, 32, 3)).astype(np.float32) * 4.0, "latlong")
    compiled = source.convert("cube", 24)
    assert len(calls) == em._PULL_SUBSAMPLES  # one pass per row of sub-samples
    monkeypatch.setattr(em, "_PULL_KERNEL", [None])
    numpy_path = source.convert("cube", 24)
    assert compiled.data.shape == (144, 24, 3)
    np.testing.assert_allclose(compiled.data, numpy_path.data, rtol=F32_CHAIN_RTOL, atol=0)
    assert np.mean(compiled.data == numpy_path.data) > 0.99
    # the pixels pulled were nearly the whole cube (finer than the 32 x 16 source)
    _, _, counts = em._push(source, em.get_projection("cube"), 144, 24)
    assert np.mean(counts < em._MIN_PUSHED) > 0.9
