"""`camlight batch` on real Dask (a LocalCluster of processes; `dask scheduler` / `dask worker`
subprocesses on 127.0.0.1) and `camlight dataset`: results equal to the single-process
commands, resumed by content hash, failures per item, a killed worker losing nothing finished.

Kept small: three tiny panoramas (tests/data, downscaled to 64 x 32), two workers."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("distributed", reason="camlight batch needs pip install 'camlight[batch]'")

from camlight import evaluation as ev  # noqa: E402
from camlight.batch import ResultStore, find_inputs  # noqa: E402
from camlight.cli import main  # noqa: E402
from camlight.dataset import DatasetSpec, TrainingSet, read_shard, write_panorama_shard  # noqa: E402
from camlight.envmap import rotation_y  # noqa: E402
from camlight.io import write_hdr_image  # noqa: E402
from camlight.projections import get_projection  # noqa: E402

from conftest import envmap_path  # noqa: E402
from tolerances import F32_FLOOR_ATOL, F32_LONG_RTOL  # noqa: E402

NAMES = ("blender_studio", "pmndrs_lobby", "blender_courtyard")
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
DATASET_ARGS = ["--views", "3", "--frame", "32x24", "--seed", "7", "--size", "32"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> Path:
    """Three real panoramas at 64 x 32 (the truth grid is the panorama itself)."""
    folder = tmp_path_factory.mktemp("tiny")
    for name in NAMES:
        small = ev.load_panorama(envmap_path(name)).convert("latlong", 32)
        write_hdr_image(folder / f"{name}.exr", small.data)
    return folder


def _cli(*args, env=None, timeout=120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "camlight", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})})


def _records(out: Path) -> dict[str, str]:
    return {p.name: p.read_text() for p in sorted((out / "items").glob("*.json"))}


def test_inputs_from_folder_glob_and_list(tiny, tmp_path):
    listing = tmp_path / "inputs.txt"
    listing.write_text(f"# two of them\n{tiny / 'pmndrs_lobby.exr'}\n\n"
                       f"{os.path.relpath(tiny / 'blender_studio.exr', tmp_path)}\n")
    folder = find_inputs([str(tiny)], (".exr",))
    assert [p.stem for p in folder] == sorted(NAMES)
    assert [p.stem for p in find_inputs([str(tiny / "blender_*.exr")], (".exr",))] == \
        ["blender_courtyard", "blender_studio"]
    listed = find_inputs([str(listing)], (".exr",))
    assert [p.stem for p in listed] == ["pmndrs_lobby", "blender_studio"]
    # the same file named twice is one input; a copy of one is computed once, under one key
    assert len(find_inputs([str(tiny), str(listing)], (".exr",))) == 3
    copy = tmp_path / "copy.exr"
    copy.write_bytes((tiny / "pmndrs_lobby.exr").read_bytes())
    store = ResultStore(tmp_path / "out", "eval", {"x": 1})
    items = store.items([*folder, copy])
    assert [it.name for it in items] == sorted(NAMES)
    assert store.duplicates == [(copy, tiny / "pmndrs_lobby.exr")]
    # the key follows the content and the settings, not the path
    moved = ResultStore(tmp_path / "out2", "eval", {"x": 1}).items([copy])[0]
    other = ResultStore(tmp_path / "out3", "eval", {"x": 2}).items([copy])[0]
    assert moved.key == items[-1].key != other.key


def test_batch_eval_equals_eval_resumes_and_records_a_corrupt_panorama(tiny, tmp_path, capsys):
    good = tmp_path / "good"
    good.mkdir()
    for name in NAMES[:2]:
        (good / f"{name}.exr").write_bytes((tiny / f"{name}.exr").read_bytes())
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    for p in good.iterdir():
        (mixed / p.name).write_bytes(p.read_bytes())
    (mixed / "broken.exr").write_bytes((good / "pmndrs_lobby.exr").read_bytes()[:2000])
    flags = ["--yaws", "0,90", "--modes", "average,prior", "--size", "32"]
    # the single-process command, with one BLAS thread as every Dask worker has
    single = _cli("eval", "--envmaps", good, *flags, "--json", tmp_path / "single.json",
                  env=ONE_THREAD)
    assert single.returncode == 0, single.stderr
    out = tmp_path / "batch"
    code = main(["batch", "eval", str(mixed), *flags, "--out", str(out), "--workers", "2",
                 "--no-dashboard"])
    err = capsys.readouterr().err
    assert code == 1  # one item failed, the others completed
    assert "FAILED" in err and "broken.exr" in err and "2 of 3 done" in err
    report = json.loads((out / "report.json").read_text())
    assert report["failed"] == 1 and report["computed"] == 2
    assert report["failures"][0]["input"].endswith("broken.exr")
    assert "OpenEXR" in report["failures"][0]["reason"] or "read" in report["failures"][0]["reason"]
    expected = json.loads((tmp_path / "single.json").read_text())
    got = json.loads((out / "eval.json").read_text())
    assert got["rows"] == expected["rows"]  # bit for bit: same code, same BLAS threads
    assert got["modes"] == expected["modes"] and got["panoramas"] == expected["panoramas"]
    before = _records(out)
    assert len(before) == 2
    # the rerun takes both finished panoramas from the cache and tries the broken one again
    code = main(["batch", "eval", str(mixed), *flags, "--out", str(out), "--workers", "1",
                 "--no-dashboard"])
    err = capsys.readouterr().err
    assert code == 1 and "2 of 3 done (2 from earlier runs, 0 now)" in err
    assert _records(out) == before
    assert json.loads((out / "eval.json").read_text())["rows"] == expected["rows"]
    # a fully cached rerun computes nothing: no cluster is started for it, same results
    code = main(["batch", "eval", str(good), *flags, "--out", str(out), "--workers", "1",
                 "--no-dashboard"])
    err = capsys.readouterr().err
    assert code == 0 and "no cluster started" in err, err
    assert "2 of 2 done (2 from earlier runs, 0 now)" in err and "local cluster" not in err
    assert json.loads((out / "eval.json").read_text())["rows"] == expected["rows"]


def test_batch_fit_prior_equals_the_single_process_fit(tiny, tmp_path, capsys):
    two = tmp_path / "two"
    two.mkdir()
    for name in NAMES[1:]:
        (two / f"{name}.exr").write_bytes((tiny / f"{name}.exr").read_bytes())
    single = _cli("eval", "--envmaps", two, "--size", "32", "--fit-prior",
                  tmp_path / "single.npz", env=ONE_THREAD)
    assert single.returncode == 0, single.stderr
    out = tmp_path / "batch"
    assert main(["batch", "fit-prior", str(two), "--size", "32", "--out", str(out),
                 "--workers", "2", "--no-dashboard"]) == 0
    from camlight.extrapolation import read_prior
    a, b = read_prior(tmp_path / "single.npz"), read_prior(out / "prior.npz")
    assert a.names == b.names and a.digests == b.digests
    for key in a.stats:
        np.testing.assert_array_equal(a.stats[key], b.stats[key])
    np.testing.assert_array_equal(a.weights, b.weights)
    # leave-one-out refits work on the combined statistics as on the single fit's
    np.testing.assert_array_equal(a.without(0).weights, b.without(0).weights)


def test_dataset_truth_and_conventions(tmp_path):
    """A lamp in a dim room: the sample's maps are the evaluation's exact truth of the turned
    panorama times the exposure, its dominant light points at the turned lamp, and where the
    webcam sees the lamp its brightest pixel looks there."""
    ll = get_projection("latlong")
    dirs, _ = ll.pixel_directions(32, 64)
    lamp = np.array([0.3, 0.2, 1.0]) / np.linalg.norm([0.3, 0.2, 1.0])
    data = np.full((32, 64, 3), 0.05, np.float32)
    data[dirs @ lamp > math.cos(math.radians(12))] = 40.0
    pano = tmp_path / "lamp.exr"
    write_hdr_image(pano, data)
    spec = DatasetSpec(views=12, seed=3, width=48, height=36, fov_x_deg=(80.0, 100.0),
                       pitch_deg=(0.0, 0.0), roll_deg=(0.0, 0.0), noise=(0.0, 0.0),
                       output_size=32)
    entry = write_panorama_shard(pano, "lamp", spec, tmp_path / "set")
    samples = list(read_shard(tmp_path / "set" / entry["path"]))
    assert entry["samples"] == len(samples) == 12
    envmap = ev.load_panorama(pano)
    seen = 0
    for s in samples:
        meta = s["meta"]
        yaw = math.radians(meta["panorama_yaw_deg"])
        d, g = ev.exact_lobe_maps(envmap, 32, 32.0, yaw)
        k = meta["exposure"]
        np.testing.assert_allclose(s["diffuse"], d * k, rtol=F32_LONG_RTOL, atol=F32_FLOOR_ATOL)
        np.testing.assert_allclose(s["glossy"], g * k, rtol=F32_LONG_RTOL, atol=F32_FLOOR_ATOL)
        turned = rotation_y(yaw) @ lamp  # a light at +z turns toward +x
        assert np.degrees(np.arccos(np.clip(np.dot(meta["light"]["direction"], turned), -1, 1))) < 4
        from camlight.camera import Camera
        cam = Camera.from_degrees(48, 36, meta["fov_x_deg"], meta["fov_y_deg"])
        row, col, inside = cam.direction_to_pixel(turned)
        if inside and 3 < row < 33 and 3 < col < 45:
            seen += 1
            lum = s["frame"].astype(float).sum(axis=-1)
            r, c = np.argwhere(lum >= lum.max() - 1).mean(axis=0)  # the lamp's centre
            assert abs(r - row) < 2 and abs(c - col) < 2
            # the unseen fraction: the evaluation's own, from the pipeline's mask at 600 px
            from camlight.pipeline import Pipeline, Settings
            pipe = Pipeline(cam, Settings(output_size=32, filter="montecarlo", samples=1))
            angular, mask = pipe.angular_map(np.zeros((36, 48, 3), np.float32))
            alpha = ev.ExactFilter(32).filter(angular, mask).alpha_diffuse
            np.testing.assert_allclose(s["alpha"], alpha, atol=0.03)
            assert 0.3 < s["alpha"][16, 16] < 0.7 and s["alpha"][16, 0] > 0.9
        assert s["frame"].dtype == np.uint8 and s["frame"].shape == (36, 48, 3)
        assert s["sh"].shape == (9, 3)
    assert seen >= 1
    views = [s["meta"]["panorama_yaw_columns"] for s in samples]
    assert len(set(views)) > 6  # seeded random, not one pose repeated
    # the same seed and content give the same shard, byte for byte
    again = write_panorama_shard(pano, "lamp", spec, tmp_path / "again")
    assert again["sha256"] == entry["sha256"]


def test_dataset_single_process_equals_batch_and_reads_with_webdataset(tiny, tmp_path, capsys):
    one = tmp_path / "one"
    assert main(["dataset", str(tiny), *DATASET_ARGS, "--out", str(one)]) == 0
    many = tmp_path / "many"
    assert main(["batch", "dataset", str(tiny), *DATASET_ARGS, "--out", str(many),
                 "--workers", "2", "--no-dashboard"]) == 0
    a, b = TrainingSet(one), TrainingSet(many)
    assert a.manifest["shards"] == b.manifest["shards"]  # shards equal byte for byte (sha256)
    assert len(b) == 9 and b.panoramas == sorted(NAMES)
    b.verify()
    left_out = list(b.samples(exclude=["pmndrs_lobby"]))
    assert len(left_out) == 6 and all(s["meta"]["panorama"] != "pmndrs_lobby" for s in left_out)
    wds = pytest.importorskip("webdataset")
    first = next(iter(wds.WebDataset(str(b.shard_paths()[0]), shardshuffle=False)
                      .decode("rgb8")))
    mine = next(read_shard(b.shard_paths()[0]))
    np.testing.assert_array_equal(first["frame.png"], mine["frame"])
    np.testing.assert_array_equal(first["diffuse.npy"], mine["diffuse"])
    assert first["json"]["panorama_yaw_deg"] == mine["meta"]["panorama_yaw_deg"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask(*args, log: Path) -> subprocess.Popen:
    exe = Path(sys.executable).with_name("dask")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "dask"]
    return subprocess.Popen([*cmd, *map(str, args)], stdout=log.open("w"),
                            stderr=subprocess.STDOUT, start_new_session=True)


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)


def test_scheduler_killed_worker_and_rerun(tiny, tmp_path):
    """Against `dask scheduler` + `dask worker` on 127.0.0.1: the only worker is killed after
    the first item; the run stops, keeping what finished; with a new worker the rerun computes
    only the missing items, and the shards equal the single-process command's."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [_dask("scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard",
                   log=tmp_path / "scheduler.log")]
    try:
        worker_args = ("worker", address, "--nworkers", "1", "--nthreads", "1",
                       "--no-dashboard", "--host", "127.0.0.1")
        procs.append(_dask(*worker_args, log=tmp_path / "worker1.log"))
        out = tmp_path / "out"
        args = ["batch", "dataset", str(tiny), *DATASET_ARGS, "--views", "12", "--out", out,
                "--scheduler", address, "--stall-timeout", "3"]
        run = subprocess.Popen([sys.executable, "-m", "camlight", *map(str, args)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 90
        while not list((out / "items").glob("*.json")) and time.monotonic() < deadline:
            time.sleep(0.05)
        _stop(procs[1])  # the worker dies mid-run
        _, err = run.communicate(timeout=60)
        kept = _records(out)
        assert 1 <= len(kept) < 3, err
        assert run.returncode == 1 and "no Dask worker" in err and "rerun" in err, err
        for rec in kept.values():  # what finished is whole: its shard is there and intact
            shard = out / json.loads(rec)["outputs"][0]
            assert shard.exists() and len(list(read_shard(shard))) == 12
        procs.append(_dask(*worker_args, log=tmp_path / "worker2.log"))
        rerun = _cli(*args, timeout=120)
        assert rerun.returncode == 0, rerun.stderr
        assert f"({len(kept)} from earlier runs, {3 - len(kept)} now)" in rerun.stderr
        assert {k: v for k, v in _records(out).items() if k in kept} == kept
        single = tmp_path / "single"
        assert main(["dataset", str(tiny), *DATASET_ARGS, "--views", "12",
                     "--out", str(single)]) == 0
        assert TrainingSet(out).manifest["shards"] == TrainingSet(single).manifest["shards"]
    finally:
        for p in reversed(procs):
            _stop(p)


def test_unreachable_scheduler_is_one_line_within_ten_seconds(tiny, tmp_path):
    start = time.monotonic()
    result = _cli("batch", "eval", tiny, "--out", tmp_path / "out", "--scheduler",
                  f"tcp://127.0.0.1:{_free_port()}", timeout=30)
    assert time.monotonic() - start < 10
    assert result.returncode == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot reach the Dask scheduler" in lines[0], result.stderr
    bad = _cli("batch", "eval", tiny, "--out", tmp_path / "out", "--scheduler", "nonsense:x")
    assert bad.returncode == 2 and "tcp://HOST:PORT" in bad.stderr


def test_batch_convert_map_and_export_equal_the_single_commands(tiny, tmp_path, capsys):
    out = tmp_path / "angular"
    assert main(["batch", "convert-map", str(tiny), "--to", "angular", "--size", "24",
                 "--out", str(out), "--workers", "2", "--no-dashboard"]) == 0
    faces = tmp_path / "faces"
    assert main(["batch", "export", str(tiny / "pmndrs_lobby.exr"), str(tiny / "blender_*.exr"),
                 "--format", "sh-json", "--out", str(faces), "--workers", "1",
                 "--no-dashboard"]) == 0
    for name in NAMES:
        single = tmp_path / f"{name}.exr"
        assert main(["convert-map", str(tiny / f"{name}.exr"), str(single), "--to", "angular",
                     "--size", "24"]) == 0
        assert (out / f"{name}.exr").read_bytes() == single.read_bytes()
        sh = tmp_path / f"{name}.json"
        assert main(["export", str(tiny / f"{name}.exr"), "--format", "sh-json",
                     "--out", str(sh)]) == 0
        assert json.loads((faces / f"{name}.json").read_text()) == json.loads(sh.read_text())
    listed = json.loads((out / "outputs.json").read_text())
    assert [e["output"] for e in listed] == [f"{n}.exr" for n in sorted(NAMES)]


def test_a_scheduler_killed_mid_run_is_one_line_and_keeps_what_finished(tiny, tmp_path):
    """The scheduler itself dies mid-run: the run stops with one line (no traceback from
    distributed's threads), exit 1, every finished item kept for the rerun."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [_dask("scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard",
                   log=tmp_path / "scheduler.log")]
    try:
        procs.append(_dask("worker", address, "--nworkers", "1", "--nthreads", "1",
                           "--no-dashboard", "--host", "127.0.0.1",
                           log=tmp_path / "worker.log"))
        out = tmp_path / "out"
        args = ["batch", "dataset", str(tiny), *DATASET_ARGS, "--views", "12", "--out", out,
                "--scheduler", address, "--stall-timeout", "3"]
        run = subprocess.Popen([sys.executable, "-m", "camlight", *map(str, args)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 90
        while not list((out / "items").glob("*.json")) and time.monotonic() < deadline:
            time.sleep(0.05)
        _stop(procs[0])  # the scheduler dies mid-run
        _, err = run.communicate(timeout=90)
    finally:
        for p in reversed(procs):
            _stop(p)
    lines = [line for line in err.splitlines() if line.strip()]
    # the run's own first line (inputs on the scheduler) and progress may come before
    errors = [line for line in lines if "camlight batch" in line and "error" in line]
    assert run.returncode == 1 and "Traceback" not in err, err
    assert len(errors) == 1 and errors == lines[-1:], err
    assert "scheduler" in errors[0] and "rerun" in errors[0], errors
    assert len(lines) <= 4, err  # the start line, a progress line or two, the error
    kept = _records(out)
    assert 1 <= len(kept) <= 3


@pytest.mark.parametrize("address", ["tcp://[::1", "tcp://127.0.0.1:99999", "tcp://[::1]x:5",
                                     "tcp://:8786", "nonsense:x", "tcp://a b:1",
                                     "tcp://127.0.0.1:0"])
def test_malformed_scheduler_addresses_are_usage_errors(tiny, tmp_path, address, capfd):
    code = main(["batch", "eval", str(tiny), "--out", str(tmp_path / "out"), "--scheduler",
                 address])
    err = capfd.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and "--scheduler" in lines[0], err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("server", ["silent", "garbage", "closes"])
def test_a_tcp_server_that_is_not_dask_is_one_line_within_ten_seconds(tiny, tmp_path, server):
    import threading

    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(8)
    held = []

    def serve():
        while True:
            try:
                conn, _ = listener.accept()
            except OSError:
                return
            held.append(conn)
            if server == "garbage":
                try:
                    conn.recv(100)
                    conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 20)
                except OSError:
                    pass
            elif server == "closes":
                conn.close()
    threading.Thread(target=serve, daemon=True).start()
    start = time.monotonic()
    try:
        result = _cli("batch", "eval", tiny, "--out", tmp_path / "out", "--scheduler",
                      f"tcp://127.0.0.1:{listener.getsockname()[1]}", timeout=60)
    finally:
        listener.close()
        for conn in held:
            conn.close()
    assert time.monotonic() - start < 10 + 5  # the stated 10 s, and Python's start-up
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 1 and len(lines) == 1, result.stderr
    assert "Dask" in lines[0] and "Traceback" not in result.stderr


def test_dead_temporaries_in_a_datasets_shards_are_cleaned_on_the_next_run(tiny, tmp_path):
    """A run killed mid-write leaves its shard's temporary in shards/ (named after its
    process); the next run removes those whose process is gone, and nothing else."""
    from camlight.io import TEMP_PREFIX

    out = tmp_path / "set"
    argv = ["dataset", str(tiny), *DATASET_ARGS, "--out", str(out)]
    assert main(argv) == 0
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = out / "shards" / f"{TEMP_PREFIX}{dead.pid}-pmndrs_lobby.abc123.tar"
    stale.write_bytes(b"half a shard")
    stale_record = out / "items" / f"{TEMP_PREFIX}{dead.pid}-x.json"
    stale_record.write_text("{")
    alive = out / "shards" / f"{TEMP_PREFIX}{os.getpid()}-busy.tar"  # a live writer's
    alive.write_bytes(b"being written")
    mine = out / "shards" / "notes.txt"
    mine.write_text("the user's\n")
    assert main(argv) == 0
    assert not stale.exists() and not stale_record.exists()
    assert alive.exists() and mine.read_text() == "the user's\n"
