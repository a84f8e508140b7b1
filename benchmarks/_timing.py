"""What the benchmarks that time whole camlight commands share (bench_batch.py,
bench_batch_one.py, bench_export_cube.py): the command, the load average to report beside
each figure, and one run of a command measured in wall and CPU seconds.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time

#: camlight as a fresh process of this interpreter
CAMLIGHT = [sys.executable, "-m", "camlight"]


def load_average() -> float:
    """The 1-minute load average, rounded to 2 places."""
    return round(os.getloadavg()[0], 2)


def children_cpu_s() -> float:
    """User + system CPU seconds of every child process waited for so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_camlight(args, env: dict | None = None
                 ) -> tuple[float, float, subprocess.CompletedProcess]:
    """Run `camlight ARGS` once: (wall seconds, CPU seconds of it and its children, the
    finished process); a failed command ends the benchmark with its stderr's tail."""
    start, cpu = time.monotonic(), children_cpu_s()
    result = subprocess.run([*CAMLIGHT, *map(str, args)], capture_output=True, text=True,
                            env=env)
    wall = time.monotonic() - start
    if result.returncode != 0:
        raise SystemExit(f"camlight {' '.join(map(str, args))} failed:\n{result.stderr[-2000:]}")
    return wall, children_cpu_s() - cpu, result
