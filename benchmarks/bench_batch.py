"""`camlight batch` on Dask: speed-up of 2 local workers over 1, the same run against a
`dask scheduler` + 2 `dask worker` processes, dataset throughput per worker, and a killed
worker during a run (docs/batch.md).

    python benchmarks/bench_batch.py [--envmaps DIR] [--yaws 0,90,180,270]
                                     [--parts eval,scheduler,dataset,kill] [--json FILE]

Every figure comes from the real command lines (`camlight batch ...` subprocesses), wall-clock,
fresh output folders (nothing cached), on 127.0.0.1. The load average is recorded beside each
figure: on a shared machine, speed-ups are bounded by the cores the others leave free.
Default panoramas: the repo's own tests/data/envmaps (5); the figures in docs/batch.md are of
a folder of 19 (--envmaps).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _timing import CAMLIGHT, load_average, run_camlight

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_ENVMAPS = ROOT / "tests" / "data" / "envmaps"
_load = load_average

#: CPU seconds of the last _run's processes (the command and its local workers)
LAST_CPU = [0.0]


def _run(args) -> tuple[float, subprocess.CompletedProcess]:
    seconds, LAST_CPU[0], result = run_camlight(args)
    return seconds, result


def _rows(out: Path) -> list:
    return json.loads((out / "eval.json").read_text())["rows"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask(*args, log: Path) -> subprocess.Popen:
    exe = Path(sys.executable).with_name("dask")
    return subprocess.Popen([str(exe), *map(str, args)], stdout=log.open("w"),
                            stderr=subprocess.STDOUT, start_new_session=True)


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)


class DaskCluster:
    """`dask scheduler` and N `dask worker` processes (one thread each) on 127.0.0.1."""

    def __init__(self, workers: int, tmp: Path):
        self.port = _free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        self.tmp = tmp
        self.procs = [_dask("scheduler", "--host", "127.0.0.1", "--port", self.port,
                            "--no-dashboard", log=tmp / "scheduler.log")]
        self.workers = [self.add_worker(i) for i in range(workers)]
        self._wait(workers)

    def add_worker(self, i: int) -> subprocess.Popen:
        p = _dask("worker", self.address, "--nworkers", "1", "--nthreads", "1",
                  "--no-dashboard", "--host", "127.0.0.1", log=self.tmp / f"worker{i}.log")
        self.procs.append(p)
        return p

    def _wait(self, n: int) -> None:
        from distributed import Client
        with Client(self.address, timeout="30s") as c:
            c.wait_for_workers(n, timeout=60)

    def peak_rss_gb(self) -> list[float]:
        """Each worker process's peak resident memory so far, GB."""
        from distributed import Client

        def peak() -> float:
            import resource
            return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6  # kB -> GB
        with Client(self.address, timeout="30s") as c:
            return [round(v, 2) for v in c.run(peak).values()]

    def close(self) -> None:
        for p in reversed(self.procs):
            _stop(p)


def bench_eval(envmaps: Path, yaws: str, tmp: Path, out: dict) -> None:
    figures = {}
    for workers in (1, 2):
        folder = tmp / f"eval{workers}"
        load = _load()
        seconds, _ = _run(["batch", "eval", envmaps, "--yaws", yaws, "--out", folder,
                           "--workers", workers, "--no-dashboard"])
        report = json.loads((folder / "report.json").read_text())
        figures[workers] = {"wall_s": round(seconds, 1), "run_s": report["seconds"],
                            "cpu_s": round(LAST_CPU[0], 1),
                            "cores_obtained": round(LAST_CPU[0] / seconds, 2),
                            "load_before": load, "load_after": _load()}
        print(f"batch eval, {workers} local worker(s): {seconds:.1f} s wall "
              f"({report['seconds']:.1f} s running items), {LAST_CPU[0]:.0f} CPU s "
              f"({LAST_CPU[0] / seconds:.2f} cores obtained), load {load} -> {_load()}",
              flush=True)
    same = _rows(tmp / "eval1") == _rows(tmp / "eval2")
    speedup = figures[1]["wall_s"] / figures[2]["wall_s"]
    print(f"  speed-up 2 vs 1 workers: {speedup:.2f}x (target >= 1.7x); rows identical: {same}")
    out["eval"] = {"panoramas": len(list(envmaps.glob('*.exr'))), "yaws": yaws,
                   "workers": figures, "speedup_2_vs_1": round(speedup, 3),
                   "rows_identical": same}


def bench_scheduler(envmaps: Path, yaws: str, tmp: Path, out: dict) -> None:
    cluster = DaskCluster(2, tmp)
    try:
        folder = tmp / "eval_sched"
        load = _load()
        seconds, _ = _run(["batch", "eval", envmaps, "--yaws", yaws, "--out", folder,
                           "--scheduler", cluster.address])
        rss = cluster.peak_rss_gb()
    finally:
        cluster.close()
    same = (tmp / "eval2").exists() and _rows(folder) == _rows(tmp / "eval2")
    report = json.loads((folder / "report.json").read_text())
    print(f"batch eval, dask scheduler + 2 dask workers: {seconds:.1f} s wall "
          f"({report['seconds']:.1f} s running items), load {load} -> {_load()}; "
          f"rows identical to the local run: {same}", flush=True)
    print(f"  peak memory of each worker after the whole run: "
          f"{', '.join(f'{v:.2f}' for v in rss)} GB (bounded: one panorama at a time)")
    out["scheduler"] = {"wall_s": round(seconds, 1), "run_s": report["seconds"],
                        "worker_peak_rss_gb": rss,
                        "load_before": load, "load_after": _load(), "rows_identical": same}
    if "eval" in out:
        out["scheduler"]["speedup_vs_1_local"] = round(out["eval"]["workers"][1]["wall_s"]
                                                        / seconds, 3)
        print(f"  speed-up vs 1 local worker: {out['scheduler']['speedup_vs_1_local']:.2f}x")


def bench_dataset(envmaps: Path, tmp: Path, out: dict, panoramas: int = 4,
                  views: int = 25) -> None:
    subset = tmp / "subset"
    subset.mkdir(exist_ok=True)
    for p in sorted(envmaps.glob("*.exr"))[:panoramas]:
        shutil.copy(p, subset / p.name)
    folder = tmp / "dataset"
    load = _load()
    seconds, _ = _run(["batch", "dataset", subset, "--views", views, "--out", folder,
                       "--workers", 2, "--no-dashboard"])
    records = [json.loads(p.read_text()) for p in (folder / "items").glob("*.json")]
    pairs = sum(r["result"]["samples"] for r in records)
    busy = sum(r["seconds"] for r in records)
    per_worker = pairs / busy  # pairs per second of one worker's time (its setup included)
    first = min(r["seconds"] for r in records)
    projected = 2000 * 100 / (10 * per_worker)
    mb = sum(r["result"]["bytes"] for r in records) / pairs / 1e6
    print(f"batch dataset: {pairs} pairs (320x240 frames, 64x64 maps) in {seconds:.1f} s wall "
          f"on 2 workers, load {load} -> {_load()}", flush=True)
    print(f"  {per_worker:.2f} pairs/s per worker (items' own time, the per-worker truth "
          f"operator build included; shortest item {first:.1f} s); {mb:.3f} MB a pair")
    print(f"  projected: 2,000 panoramas x 100 views on 10 such workers: "
          f"{projected / 3600:.2f} h, {2000 * 100 * mb / 1e3:.0f} GB")
    out["dataset"] = {"pairs": pairs, "wall_s": round(seconds, 1), "workers": 2,
                      "pairs_per_s_per_worker": round(per_worker, 3),
                      "mb_per_pair": round(mb, 4), "load_before": load, "load_after": _load(),
                      "projected_2000x100_on_10_workers_h": round(projected / 3600, 2)}


def bench_kill(envmaps: Path, tmp: Path, out: dict, yaws: str = "0") -> None:
    """Kill one of two workers after 3 items, then the client after 6; rerun."""
    cluster = DaskCluster(2, tmp)
    folder = tmp / "eval_kill"
    args = ["batch", "eval", envmaps, "--yaws", yaws, "--modes", "average,prior",
            "--out", folder, "--scheduler", cluster.address]
    items = folder / "items"
    try:
        run = subprocess.Popen([*CAMLIGHT, *map(str, args)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)

        def wait_for(n):
            while len(list(items.glob("*.json"))) < n and run.poll() is None:
                time.sleep(0.05)
        wait_for(3)
        _stop(cluster.workers[0])
        at_kill = {p.name: p.read_text() for p in items.glob("*.json")}
        wait_for(len(at_kill) + 3)
        run.send_signal(signal.SIGINT)
        run.communicate(timeout=120)
        kept = {p.name: p.read_text() for p in items.glob("*.json")}
        lost = [k for k, v in at_kill.items() if kept.get(k) != v]
        seconds, result = _run(args)
        rerun_line = [ln for ln in result.stderr.splitlines() if " done (" in ln][-1]
        final = {p.name: p.read_text() for p in items.glob("*.json")}
        untouched = all(final[k] == v for k, v in kept.items())
    finally:
        cluster.close()
    ref = tmp / "eval_ref"
    _run(["batch", "eval", envmaps, "--yaws", yaws, "--modes", "average,prior",
          "--out", ref, "--workers", 2, "--no-dashboard"])
    same = _rows(folder) == _rows(ref)
    print(f"killed worker: {len(at_kill)} items done when one of 2 workers was killed, "
          f"{len(kept)} when the client was stopped; finished items lost: {len(lost)}", flush=True)
    print(f"  rerun: {rerun_line.split(': ', 1)[1]}; earlier records untouched: {untouched}; "
          f"rows identical to an uninterrupted run: {same}")
    out["kill"] = {"done_at_worker_kill": len(at_kill), "done_at_client_stop": len(kept),
                   "lost": len(lost), "rerun": rerun_line.split(": ", 1)[1],
                   "records_untouched": untouched, "rows_identical": same}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envmaps", type=Path, default=DEFAULT_ENVMAPS)
    ap.add_argument("--yaws", default="0,90,180,270")
    ap.add_argument("--parts", default="eval,scheduler,dataset,kill")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    parts = args.parts.split(",")
    out = {"envmaps": args.envmaps.name, "cpus": os.cpu_count(), "load_start": _load(),
           "started": time.strftime("%Y-%m-%d %H:%M:%S")}
    print(f"{len(list(args.envmaps.glob('*.exr')))} panoramas in {args.envmaps}; "
          f"{os.cpu_count()} cores; load {out['load_start']}", flush=True)
    with tempfile.TemporaryDirectory(prefix="camlight-bench-batch-") as tmp:
        tmp = Path(tmp)
        if "eval" in parts:
            bench_eval(args.envmaps, args.yaws, tmp, out)
        if "scheduler" in parts:
            bench_scheduler(args.envmaps, args.yaws, tmp, out)
        if "dataset" in parts:
            bench_dataset(args.envmaps, tmp, out)
        if "kill" in parts:
            bench_kill(args.envmaps, tmp, out)
    out["load_end"] = _load()
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
