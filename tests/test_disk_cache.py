"""The disk cache (camlight._diskcache): what a first estimate needs is built once per camera and
kept between runs, and a run that reads it gives bit for bit what a run that builds gives.
A cache file is trusted only when it proves itself whole; the folder stays within its size."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import camlight
from camlight import Camera, Pipeline, Settings
from camlight import _diskcache as _cache
from camlight.filtering import fast
from camlight.projections import angular

from test_filtering_fast import textured_frame

CAMERA = Camera.from_degrees(160, 120, 62, 48)
SETTINGS = Settings(angular_size=150, output_size=32)


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """An empty cache folder of this test, and no operator kept in memory."""
    folder = tmp_path / "cache"
    monkeypatch.setenv(_cache.CACHE_DIR_ENV, str(folder))
    fast._CAMERA_OPERATORS.clear()
    yield folder
    fast._CAMERA_OPERATORS.clear()
    _cache.use_disk_cache(True)


def _estimate(frame):
    fast._CAMERA_OPERATORS.clear()  # the operator comes from the disk (or is built), not memory
    return Pipeline(CAMERA, SETTINGS).process(frame)


def _operator_files(folder):
    return sorted(folder.glob("fast-operator-*.npz"))


def _assert_same_estimate(a, b):
    for name in ("diffuse", "glossy", "alpha", "sh_radiance"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for name in ("p_diffuse", "p_glossy", "alpha_glossy"):
        assert np.array_equal(getattr(a.filtered, name), getattr(b.filtered, name)), name


def test_a_cached_operator_gives_bit_identical_estimates(cache_dir):
    frame = textured_frame(120, 160)
    _cache.use_disk_cache(False)
    built = _estimate(frame)
    assert not cache_dir.exists()  # turned off: nothing written
    _cache.use_disk_cache(True)
    first = _estimate(frame)  # builds and stores
    (path,) = _operator_files(cache_dir)
    stamp = path.stat().st_mtime_ns
    os.utime(path, ns=(stamp - 10**9, stamp - 10**9))
    read = _estimate(frame)  # read back from the disk
    assert path.stat().st_mtime_ns > stamp - 10**9  # a hit counts as a use (LRU)
    _assert_same_estimate(built, first)
    _assert_same_estimate(built, read)
    # every array of the operator survives the round trip, dtype and flags included
    op = fast.camera_operator(CAMERA, 150, 32)
    again = fast.operator_from_arrays(fast.operator_arrays(op))
    for name, value in fast.operator_arrays(op).items():
        other = fast.operator_arrays(again)[name]
        assert other.dtype == value.dtype and np.array_equal(other, value), name
    assert not again.diffuse.alpha_map.flags.writeable


def test_the_key_is_the_camera_and_the_settings(cache_dir):
    frame = textured_frame(120, 160)
    _estimate(frame)
    fast._CAMERA_OPERATORS.clear()
    Pipeline(CAMERA, Settings(angular_size=150, output_size=32, glossy_exponent=16)).process(frame)
    fast._CAMERA_OPERATORS.clear()
    Pipeline(Camera.from_degrees(160, 120, 62, 48, mirrored=True), SETTINGS).process(frame)
    assert len(_operator_files(cache_dir)) == 3
    key = _cache._full_key("fast-operator", "x")
    assert f"camlight {camlight.__version__}" in key and f"numpy {np.__version__}" in key


@pytest.mark.parametrize("damage", ["truncated", "flipped byte", "not a zip", "empty",
                                    "another key"])
def test_a_damaged_cache_file_is_rebuilt_never_trusted(cache_dir, damage):
    frame = textured_frame(120, 160)
    good = _estimate(frame)
    (path,) = _operator_files(cache_dir)
    data = path.read_bytes()
    if damage == "truncated":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "flipped byte":  # inside an array's bytes: the zip's CRC or the digest
        i = len(data) // 3
        path.write_bytes(data[:i] + bytes([data[i] ^ 0x40]) + data[i + 1:])
    elif damage == "not a zip":
        path.write_bytes(b"P6\n" + data[3:])
    elif damage == "empty":
        path.write_bytes(b"")
    else:  # a whole file, but for other arrays than its name promises
        arrays = dict(np.load(path, allow_pickle=False))
        arrays["diffuse.right"] = arrays["diffuse.right"] * 2
        arrays["__digest__"] = np.array(_cache._digest(
            {k: v for k, v in arrays.items() if not k.startswith("__")}))
        arrays["__key__"] = np.array("fast-operator|someone else's")
        with open(path, "wb") as f:
            np.savez(f, **arrays)
    assert _cache.load_arrays("fast-operator", repr(_key())) is None
    rebuilt = _estimate(frame)
    _assert_same_estimate(good, rebuilt)
    # and the file was written again, whole
    assert _cache.load_arrays("fast-operator", repr(_key())) is not None


def _key():
    return (CAMERA, 150, 32, 32.0, False, float(fast.DEFAULT_TOLERANCE))


def test_an_array_of_the_wrong_shape_is_not_used(cache_dir):
    """A file that is whole and carries its key, but whose arrays do not fit together (a
    layout of another version under the same key), is rebuilt over."""
    frame = textured_frame(120, 160)
    good = _estimate(frame)
    arrays = _cache.load_arrays("fast-operator", repr(_key()))
    arrays["glossy.keep"] = arrays["glossy.keep"][:-1]
    _cache.store_arrays("fast-operator", repr(_key()), arrays)
    _assert_same_estimate(good, _estimate(frame))
    stored = _cache.load_arrays("fast-operator", repr(_key()))
    assert stored["glossy.keep"].shape == (stored["glossy.rows"].size, 1)


def test_least_recently_used_files_go_beyond_the_limit(cache_dir, monkeypatch):
    one = {"a": np.zeros(64 * 1024, np.uint8)}  # 64 KiB
    paths = [_cache.store_arrays("test", "0", one)]
    monkeypatch.setattr(_cache, "DISK_CACHE_LIMIT", 3 * paths[0].stat().st_size + 100)
    os.utime(paths[0], (1000, 1000))
    for i in range(1, 3):
        paths.append(_cache.store_arrays("test", str(i), one))
        os.utime(paths[-1], (1000 + i, 1000 + i))  # stored in the order 0, 1, 2
    assert _cache.load_arrays("test", "0") is not None  # 0 is now the most recent
    _cache.store_arrays("test", "3", one)  # over the limit: the least recent (1) goes
    assert _cache.load_arrays("test", "1") is None
    for key in ("0", "2", "3"):
        assert _cache.load_arrays("test", key) is not None, key
    total = sum(p.stat().st_size for p in cache_dir.glob("*.npz"))
    assert total <= _cache.DISK_CACHE_LIMIT


def test_an_unwritable_cache_folder_is_no_error(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(_cache.CACHE_DIR_ENV, str(blocker / "cache"))
    assert _cache.store_arrays("test", "k", {"a": np.ones(3)}) is None
    assert _cache.persistent("test", "k", lambda: 7, lambda v: {"v": np.array(v)},
                             lambda a: int(a["v"])) == 7


def test_the_platform_folder_without_the_variable(monkeypatch):
    import platformdirs

    monkeypatch.delenv(_cache.CACHE_DIR_ENV, raising=False)
    assert _cache.disk_cache_folder() == \
        Path(platformdirs.user_cache_dir("camlight", appauthor=False))
    _cache.use_disk_cache(False)
    try:
        assert _cache.disk_cache_folder() is None
    finally:
        _cache.use_disk_cache(True)


def test_the_solid_angles_of_a_large_mirror_ball_are_cached_bit_for_bit(cache_dir):
    angular._solid_angles.cache_clear()
    built = angular._solid_angles(300, 300).copy()
    assert len(list(cache_dir.glob("angular-solid-angles-*.npz"))) == 1
    angular._solid_angles.cache_clear()
    read = angular._solid_angles(300, 300)
    angular._solid_angles.cache_clear()
    assert np.array_equal(built, read) and not read.flags.writeable


def _convert(frame, out, env, *extra):
    return subprocess.Popen([sys.executable, "-m", "camlight", "convert", str(frame), "--fov",
                             "62x48", "--angular-size", "150", "--size", "32", "-o", str(out),
                             *extra], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def test_two_commands_starting_at_once_share_the_cache(tmp_path, cache_dir):
    """Two processes that build the same operator at once both succeed with the same maps;
    the folder then holds one whole file per value and no temporaries; a third run reads it
    and writes the same maps; --no-cache writes nothing."""
    from camlight.io import write_png

    frame = write_png(tmp_path / "frame.png", textured_frame(120, 160), exposure=1.0)
    env = dict(os.environ, **{_cache.CACHE_DIR_ENV: str(cache_dir)})
    runs = [_convert(frame, tmp_path / f"out{i}", env) for i in range(2)]
    for run in runs:
        _, err = run.communicate(timeout=300)
        assert run.returncode == 0, err
    names = sorted(p.name for p in cache_dir.iterdir())
    assert len([n for n in names if n.startswith("fast-operator-")]) == 1, names
    assert all(n.endswith(".npz") and not n.startswith(".") for n in names), names
    third = _convert(frame, tmp_path / "out2", env)
    assert third.wait(timeout=300) == 0
    off_dir = tmp_path / "off"
    off = _convert(frame, tmp_path / "out3", dict(env, **{_cache.CACHE_DIR_ENV: str(off_dir)}),
                   "--no-cache")
    assert off.wait(timeout=300) == 0
    assert not off_dir.exists()
    maps = [(tmp_path / f"out{i}" / "diffuse.exr").read_bytes() for i in range(4)]
    assert all(m == maps[0] for m in maps[1:])
