"""Shared fixtures: paths to the real test data inside the repository (tests/data), small panoramas."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: the repository's own copy of the real test data (origin and licences: tests/data/README.md)
TEST_DATA = ROOT / "tests" / "data"
#: the demo panorama, shipped inside the package (not repeated in tests/data)
APARTMENT = ROOT / "src" / "camlight" / "data" / "pmndrs_apartment.exr"
#: every test panorama: tests/data/envmaps and the package's demo panorama, sorted by name
ENVMAPS = sorted([*(TEST_DATA / "envmaps").glob("*.exr"), APARTMENT], key=lambda p: p.name)
VIDEOS = sorted((TEST_DATA / "video").glob("*.mp4"))


def envmap_path(name: str) -> Path:
    """The test panorama called NAME (stem, e.g. "pmndrs_lobby")."""
    path = next((p for p in ENVMAPS if p.stem == name), None)
    if path is None:
        raise FileNotFoundError(f"no test panorama {name!r} in {TEST_DATA / 'envmaps'}")
    return path


@pytest.fixture(scope="session", autouse=True)
def private_disk_cache(tmp_path_factory) -> Path:
    """Every test, and every command a test runs, keeps camlight's disk cache (the fast filter's
    operators, camlight._diskcache) in a folder of this session, never in the user's own."""
    import os

    from camlight._diskcache import CACHE_DIR_ENV

    folder = tmp_path_factory.mktemp("camlight-cache")
    old = os.environ.get(CACHE_DIR_ENV)
    os.environ[CACHE_DIR_ENV] = str(folder)
    yield folder
    if old is None:
        os.environ.pop(CACHE_DIR_ENV, None)
    else:
        os.environ[CACHE_DIR_ENV] = old


@pytest.fixture(scope="session")
def test_data() -> Path:
    return TEST_DATA


@pytest.fixture(scope="session")
def apartment():
    """The demo panorama shipped inside the package, as an EnvMap."""
    from camlight.cli.demo import demo_panorama
    return demo_panorama()


def write_unchecked_exr(path, rgb) -> Path:
    """Write float RGB to .exr with the OpenEXR package directly, NaN and Inf included (the
    project's own writer refuses them): for testing how readers handle such files."""
    import OpenEXR

    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
                      {"RGB": np.ascontiguousarray(rgb, dtype=np.float32)}) as f:
        f.write(str(path))
    return Path(path)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20081201)
