"""`camlight export --format cube-faces --size 256` of an estimate's radiance (256 x 128 lat-long)
with the compiled pull (numba, `camlight[fast]`) against the numpy path (CAMLIGHT_NO_NUMBA=1,
the code before it), in one process, and the largest difference between the faces they write.

    python benchmarks/bench_export_cube.py [--size 256] [--repeats 3] [--json FILE]

Every cube pixel of that export is finer than the source, so `EnvMap.convert` pulls each one
from 8 x 8 bilinear sub-samples: 25 million lookups. Each figure is the wall time of a fresh
`camlight export` process (its imports, numba's import and its cached kernel included), median
of the repeats, interleaved, with its CPU seconds (the compiled loop runs on every core);
the demo estimate is made once by `camlight demo`. The load
average is printed beside the figures: on a shared machine the wall times wait for cores.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import tempfile
from pathlib import Path

import numpy as np
from _timing import CAMLIGHT, load_average, run_camlight

_load = load_average


def _export(capture: Path, out: Path, size: int, numba: bool) -> tuple[float, float]:
    """One export's wall and CPU seconds (user + system, all its threads)."""
    env = {**os.environ, "CAMLIGHT_NO_NUMBA": "0" if numba else "1"}
    wall, cpu, _ = run_camlight(["export", capture, "--format", "cube-faces", "--size", size,
                                 "-o", out, "-q"], env)
    return wall, cpu


def _faces(folder: Path) -> np.ndarray:
    from camlight.io import read_hdr_image
    return np.stack([read_hdr_image(folder / f"{name}.exr")
                     for name in ("px", "nx", "py", "ny", "pz", "nz")])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    loads = [_load()]
    times: dict[str, list[float]] = {"numpy": [], "compiled": []}
    cpu: dict[str, list[float]] = {"numpy": [], "compiled": []}
    with tempfile.TemporaryDirectory(prefix="camlight-bench-export-cube-") as tmp:
        tmp = Path(tmp)
        capture = tmp / "capture"
        subprocess.run([*CAMLIGHT, "demo", "-o", capture, "-q"], check=True,
                       capture_output=True)
        _export(capture, tmp / "warm", args.size, True)  # numba compiles into its cache once
        for r in range(args.repeats):
            for name, numba in (("numpy", False), ("compiled", True)):
                wall, cpu_s = _export(capture, tmp / f"{name}{r}", args.size, numba)
                times[name].append(wall)
                cpu[name].append(cpu_s)
            loads.append(_load())
            print(f"repeat {r + 1}: numpy {times['numpy'][-1]:.1f} s ({cpu['numpy'][-1]:.1f} CPU "
                  f"s), compiled {times['compiled'][-1]:.1f} s ({cpu['compiled'][-1]:.1f} CPU s); "
                  f"load {loads[-1]}", flush=True)
        a, b = _faces(tmp / "numpy0"), _faces(tmp / "compiled0")
    diff = np.abs(a.astype(np.float64) - b)
    out = {"size": args.size, "repeats": args.repeats, "cpus": os.cpu_count(), "loads": loads,
           "numpy_s": round(statistics.median(times["numpy"]), 2),
           "compiled_s": round(statistics.median(times["compiled"]), 2),
           "numpy_cpu_s": round(statistics.median(cpu["numpy"]), 2),
           "compiled_cpu_s": round(statistics.median(cpu["compiled"]), 2),
           "max_abs_diff": float(diff.max()),
           "max_rel_diff": float((diff / np.maximum(np.abs(a), 1e-30)).max()),
           "identical_fraction": float((a == b).mean())}
    out["speedup"] = round(out["numpy_s"] / out["compiled_s"], 2)
    print(f"export cube-faces --size {args.size}: numpy path {out['numpy_s']} s, compiled "
          f"{out['compiled_s']} s (medians of {args.repeats}; {out['speedup']}x; CPU "
          f"{out['numpy_cpu_s']} s against {out['compiled_cpu_s']} s); faces: max "
          f"abs difference {out['max_abs_diff']:.3g}, max relative {out['max_rel_diff']:.3g}, "
          f"{100 * out['identical_fraction']:.2f}% of values bit-identical; load "
          f"{loads[0]} -> {loads[-1]}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
