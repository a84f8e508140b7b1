"""`camlight batch eval` on one local worker against `camlight eval` on the same panoramas, in
one process, with a fully cached rerun (the targets: within about 1.3x of plain eval plus a
fixed cluster start; a cached rerun starts no cluster).

    python benchmarks/bench_batch_one.py [--envmaps DIR] [--yaws 0,90,180,270] [--repeats 3]
                                         [--baseline-src DIR] [--json FILE]

Each repeat runs, one after another, the real command lines as subprocesses: `camlight eval`
(the baseline), the same with one BLAS thread (as every Dask worker has it), `camlight batch
eval --workers 1` into a fresh folder, the same again into that folder (every item cached), and with `--baseline-src` the batch run of another checkout's
`src/` (put first on PYTHONPATH: the code before a change, measured in the same process). It
prints the medians of the wall times, CPU seconds (the command and its worker) and the ratios
to plain eval of the same repeat, and the load average: on a shared machine the wall times
wait for cores; the CPU seconds say what the work cost.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
from pathlib import Path

from _timing import load_average, run_camlight

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_ENVMAPS = ROOT / "tests" / "data" / "envmaps"
_load = load_average

#: what every Dask worker has (Dask's nanny sets it): one BLAS thread
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def _run(args, src: Path | None = None, extra_env: dict | None = None) -> dict:
    """Run `camlight ARGS` (with `src` first on the path, if given); wall and CPU seconds."""
    env = {**os.environ, **(extra_env or {})}
    if src is not None:
        env["PYTHONPATH"] = os.pathsep.join(
            [str(src), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    wall, cpu, result = run_camlight(args, env)
    return {"wall_s": wall, "cpu_s": cpu, "stderr": result.stderr}


def _batch(envmaps: Path, yaws: str, out: Path, src: Path | None = None) -> dict:
    run = _run(["batch", "eval", envmaps, "--yaws", yaws, "--out", out, "--workers", "1",
                "--no-dashboard"], src)
    report = json.loads((out / "report.json").read_text())
    run["items_s"] = report["seconds"]  # the items' part of the run, cluster started
    run["outside_items_s"] = run["wall_s"] - report["seconds"]
    run["no_cluster"] = "no cluster started" in run["stderr"]
    return run


def _rows(path: Path) -> list:
    return json.loads(path.read_text())["rows"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envmaps", type=Path, default=DEFAULT_ENVMAPS)
    ap.add_argument("--yaws", default="0,90,180,270")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--baseline-src", type=Path, default=None,
                    help="another checkout's src/ folder: its batch eval is measured too")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    runs: dict[str, list[dict]] = {"eval": [], "eval_1thread": [], "batch": [], "cached": []}
    if args.baseline_src:
        runs["batch_baseline"] = []
    loads = [_load()]
    print(f"{len(list(args.envmaps.glob('*.exr')))} panoramas in {args.envmaps}, yaws "
          f"{args.yaws}; {os.cpu_count()} cores; load {loads[0]}", flush=True)
    same = []
    with tempfile.TemporaryDirectory(prefix="camlight-bench-batch-one-") as tmp:
        tmp = Path(tmp)
        for r in range(args.repeats):
            plain = tmp / f"eval{r}.json"
            runs["eval"].append(_run(["eval", "--envmaps", args.envmaps, "--yaws", args.yaws,
                                      "--json", plain, "-q"]))
            runs["eval_1thread"].append(_run(["eval", "--envmaps", args.envmaps, "--yaws",
                                              args.yaws, "--json", tmp / "one.json", "-q"],
                                             extra_env=ONE_THREAD))
            out = tmp / f"batch{r}"
            runs["batch"].append(_batch(args.envmaps, args.yaws, out))
            runs["cached"].append(_batch(args.envmaps, args.yaws, out))
            same.append(_rows(out / "eval.json") == _rows(plain))
            if args.baseline_src:
                runs["batch_baseline"].append(_batch(args.envmaps, args.yaws,
                                                     tmp / f"base{r}", args.baseline_src))
            loads.append(_load())
            print(f"repeat {r + 1}: " + ", ".join(
                f"{k} {v[-1]['wall_s']:.1f} s ({v[-1]['cpu_s']:.1f} CPU s)"
                for k, v in runs.items()) + f"; load {loads[-1]}", flush=True)
    out = {"envmaps": str(args.envmaps.name), "yaws": args.yaws, "repeats": args.repeats,
           "cpus": os.cpu_count(), "loads": loads, "rows_equal_plain_eval": same}
    for name, rs in runs.items():
        med = {k: round(statistics.median(r[k] for r in rs), 2)
               for k in ("wall_s", "cpu_s", "items_s", "outside_items_s") if k in rs[0]}
        if name == "batch":  # against the plain eval a worker's one BLAS thread
            med["wall_ratio_to_eval_1thread"] = round(statistics.median(
                r["wall_s"] / e["wall_s"] for r, e in zip(rs, runs["eval_1thread"])), 3)
        if name != "eval":
            med["wall_ratio_to_eval"] = round(statistics.median(
                r["wall_s"] / e["wall_s"] for r, e in zip(rs, runs["eval"])), 3)
            med["cpu_ratio_to_eval"] = round(statistics.median(
                r["cpu_s"] / e["cpu_s"] for r, e in zip(rs, runs["eval"])), 3)
        if "items_s" in rs[0]:
            med["items_ratio_to_eval"] = round(statistics.median(
                r["items_s"] / e["wall_s"] for r, e in zip(rs, runs["eval"])), 3)
            med["no_cluster_started"] = all(r["no_cluster"] for r in rs)
        out[name] = med
        print(f"{name:>15}: " + ", ".join(f"{k} {v}" for k, v in med.items()))
    print(f"batch rows equal to plain eval's: {same}; load {loads[0]} -> {loads[-1]} "
          f"(median {statistics.median(loads)})")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
