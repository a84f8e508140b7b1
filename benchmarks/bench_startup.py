"""Start-up: how long a new user waits, cold (an empty disk cache) and warm (the cache kept by an
earlier run), medians over fresh processes.

    python benchmarks/bench_startup.py [--repeats N] [--json FILE]

Three figures, each the wall time of a new process (or, for the live estimate, of its first
estimate), with the targets of the start-up issue:

- ``camlight convert camlight-demo/frame.png --fov 62x48 -o DIR`` (the README's second command;
  the frame is made by ``camlight demo`` into a temporary folder first): <= 1.0 s warm, <= 3 s
  cold;
- ``camlight --version``: <= 0.2 s;
- the first live estimate after the first frame: what ``camlight live`` does once its source
  has delivered a frame (the per-camera ``Pipeline`` and ``process`` of that frame, the demo
  frame at 800x600), timed inside a fresh interpreter after its imports: <= 0.5 s warm.

Cold runs each get an empty ``CAMLIGHT_CACHE_DIR``; warm runs share one that a discarded run
filled. Python's bytecode is written once by a discarded run first (a user's installed package
has it), so that neither figure counts compiling camlight's sources. The machine's load counts:
run it on an idle machine for the figures the targets are about (the load average is printed);
on a busy one the CPU time (user + system) of each process is printed beside its wall time,
which is what the wall time would be on an idle core (the work is single-threaded but for BLAS).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: the first live estimate, in a fresh interpreter: imports and the frame's decoding first (the
#: live loop has them before its first frame), then the per-camera pipeline and the estimate
FIRST_ESTIMATE = """
import sys, time
from camlight import Camera, Pipeline, Settings
from camlight.io import read_frame
frame = read_frame(sys.argv[1])
start, cpu = time.perf_counter(), time.process_time()
camera = Camera.from_degrees(frame.shape[1], frame.shape[0], 62, 48)
Pipeline(camera, Settings()).process(frame, maps_only=True)
print(time.perf_counter() - start, time.process_time() - cpu)
"""

TARGETS = {"convert_warm_s": 1.0, "convert_cold_s": 3.0, "version_s": 0.2,
           "first_estimate_warm_s": 0.5}


def _env(cache: Path) -> dict:
    env = dict(os.environ, CAMLIGHT_CACHE_DIR=str(cache))
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # an installed package has its bytecode
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _children_cpu() -> float:
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def _camlight(args: list[str], cache: Path) -> tuple[float, float]:
    """(wall, CPU) seconds of one `camlight ARGS` process."""
    start, cpu = time.perf_counter(), _children_cpu()
    subprocess.run([sys.executable, "-m", "camlight", *args], env=_env(cache), check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start, _children_cpu() - cpu


def _first_estimate(frame: Path, cache: Path) -> tuple[float, float]:
    out = subprocess.run([sys.executable, "-c", FIRST_ESTIMATE, str(frame)], env=_env(cache),
                         check=True, capture_output=True, text=True)
    wall, cpu = out.stdout.strip().splitlines()[-1].split()
    return float(wall), float(cpu)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs per figure (default 5)")
    parser.add_argument("--json", type=Path, help="also write the figures to this file")
    args = parser.parse_args()
    n = max(1, args.repeats)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        warm = tmp / "warm-cache"
        _camlight(["demo", "-o", str(tmp / "camlight-demo")], warm)
        frame = tmp / "camlight-demo" / "frame.png"
        convert = ["convert", str(frame), "--fov", "62x48", "-o", str(tmp / "out")]
        _camlight(convert, warm)  # bytecode written, the warm cache filled
        figures = {
            "convert_cold_s": [_camlight(convert, tmp / f"cold-{i}") for i in range(n)],
            "convert_warm_s": [_camlight(convert, warm) for _ in range(n)],
            "version_s": [_camlight(["--version"], warm) for _ in range(n)],
            "first_estimate_cold_s": [_first_estimate(frame, tmp / f"cold-e{i}")
                                      for i in range(n)],
            "first_estimate_warm_s": [_first_estimate(frame, warm) for _ in range(n)],
        }
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    medians = {name: statistics.median(w for w, _ in runs) for name, runs in figures.items()}
    cpu = {name: statistics.median(c for _, c in runs) for name, runs in figures.items()}
    print(f"camlight start-up, medians of {n} fresh processes (load average {load:.1f}, "
          f"{os.cpu_count()} CPUs); CPU: user + system seconds, what the wall time is on an "
          "idle core (the work is single-threaded but for BLAS)")
    for name, value in medians.items():
        target = TARGETS.get(name)
        verdict = "" if target is None else \
            f"  target <= {target:g} s: wall {'met' if value <= target else 'NOT met'}, " \
            f"CPU {'met' if cpu[name] <= target else 'NOT met'}"
        print(f"  {name:24s} wall {value:6.3f} s  CPU {cpu[name]:6.3f} s{verdict}")
    if args.json:
        args.json.write_text(json.dumps({"medians_s": medians, "cpu_medians_s": cpu,
                                         "runs_s": figures, "load_average": load,
                                         "repeats": n}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
