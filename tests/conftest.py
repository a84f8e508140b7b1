"""Shared fixtures: paths to the real data beside the project, small panoramas."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = ROOT.parent / "shared" / "data"
ENVMAPS = sorted((SHARED_DATA / "envmaps").glob("*.exr"))
VIDEOS = sorted((SHARED_DATA / "video").glob("*.mp4"))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    if not SHARED_DATA.is_dir():
        pytest.skip(f"the shared data folder {SHARED_DATA} is not beside the project")
    return SHARED_DATA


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
