"""`camlight batch eval|fit-prior|dataset|convert-map|export INPUT... --out DIR`: the
single-process commands over thousands of inputs on Dask (docs/batch.md)."""

from __future__ import annotations

import argparse
import importlib
import math
import sys
from pathlib import Path

from ..errors import UsageError
from ..export.formats import EXPORT_FORMATS
from . import finite_float, positive_int, size_int
from ._parsers import parse_yaws

__all__ = ["add_parser", "run", "run_command"]

PANORAMA_SUFFIXES = (".exr", ".hdr")
#: options of a single-process command that the batch command sets itself
_OWN = {"help", "output", "input", "map", "out", "preview", "outputs", "func"}


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("inputs", nargs="+", metavar="INPUT",
                   help="inputs: folders, quoted glob patterns ('panos/**/*.exr'), list files "
                        "(.txt, one path a line) or files")
    p.add_argument("-o", "--out", default=None, metavar="DIR",
                   help="results folder; also the cache: a rerun skips the items done "
                        "(required, here or before the command)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="an existing Dask cluster's scheduler (default: a local cluster)")
    p.add_argument("--workers", type=positive_int, default=None,
                   help="worker processes of the local cluster (default: one per core)")
    p.add_argument("--memory-per-worker", default="auto", metavar="SIZE",
                   help="memory limit of each local worker, e.g. 4GB (default: Dask's auto, "
                        "the machine's memory shared out)")
    p.add_argument("--no-dashboard", action="store_true",
                   help="do not start the local cluster's dashboard")
    p.add_argument("--stall-timeout", type=finite_float, default=60.0, metavar="S",
                   help="give up when the cluster has had no worker for S seconds "
                        "(default 60); finished items are kept")


def _borrow(p: argparse.ArgumentParser, module: str, command: str) -> list[tuple]:
    """Give `p` the options of the single-process `command` (minus its inputs and outputs):
    the same names, defaults, checks and help. Returns (dest, flag, default, is a switch) of
    each, to spell them back for the single-process command."""
    tmp = argparse.ArgumentParser(add_help=False)
    sub = tmp.add_subparsers()
    importlib.import_module(f".{module}", __package__).add_parser(sub)
    dests = []
    for action in sub.choices[command]._actions:
        if action.option_strings and action.dest not in _OWN:
            p._add_action(action)
            dests.append((action.dest, action.option_strings[0], action.default,
                          isinstance(action, argparse._StoreTrueAction)))
    return dests


def add_parser(subparsers) -> None:
    from . import _Parser
    from .eval import DEFAULT_MODES

    p = subparsers.add_parser(
        "batch", help="eval, fit-prior, dataset, convert-map, export over many inputs on Dask",
        description="Run a command over a folder, glob or list of inputs on a local Dask "
                    "cluster of processes or an existing one (--scheduler): results identical "
                    "to the single-process command, resumable (the --out folder is the cache), "
                    "failures recorded per input while the rest go on (exit 1 at the end). "
                    "Needs: pip install 'camlight[batch]'.")
    p.add_argument("-o", "--out", dest="batch_out", default=None, metavar="DIR",
                   help="the results folder, as the command's own --out")
    sub = p.add_subparsers(dest="batch_command", metavar="COMMAND", parser_class=_Parser,
                           required=True)

    e = sub.add_parser("eval", help="camlight eval over many panoramas",
                       description="The evaluation protocol (camlight eval), one panorama a "
                                   "task. Writes OUT/eval.json (as 'camlight eval --json') and "
                                   "prints the same table.")
    _common(e)
    e.add_argument("--yaws", default="0,90,180,270", metavar="DEG,...",
                   help="yaws to turn each panorama by, degrees (default 0,90,180,270)")
    e.add_argument("--modes", default=DEFAULT_MODES, metavar="MODE,...",
                   help=f"extrapolation modes (default {DEFAULT_MODES}; also constant:R,G,B)")
    e.add_argument("--hdr-camera", action="store_true",
                   help="add rows for an unclipped float (HDR) webcam, every mode")
    e.add_argument("--widen", default="", metavar="W,...",
                   help="add rows for the paper's widening (section 6.4), every mode")
    e.add_argument("--prior", default=None, metavar="FILE",
                   help="lighting prior for the 'prior' mode (default: the shipped one)")
    e.add_argument("--filter", default=None, metavar="NAME",
                   help="the pipeline's filter (default: the evaluation's own, exact over pixel "
                        "blocks)")
    _map_options(e)
    e.set_defaults(outputs={"out": "folder"}, func=run)

    f = sub.add_parser("fit-prior", help="fit the 'prior' mode's model (camlight eval "
                                         "--fit-prior) from per-panorama statistics",
                       description="Each task reduces one panorama to its sufficient "
                                   "statistics; the client concatenates them and solves once: "
                                   "the same model as 'camlight eval --fit-prior'. Writes "
                                   "OUT/prior.npz.")
    _common(f)
    _map_options(f)
    f.set_defaults(outputs={"out": "folder"}, func=run)

    d = sub.add_parser("dataset", help="camlight dataset over many panoramas",
                       description="Training pairs as 'camlight dataset' writes them (one "
                                   "WebDataset shard per panorama, OUT/manifest.json). Workers "
                                   "write the shards: OUT must be on storage every worker sees.")
    _common(d)
    from ._dataset_args import add_dataset_arguments
    add_dataset_arguments(d)
    d.set_defaults(outputs={"out": "folder"}, func=run)

    c = sub.add_parser("convert-map", help="camlight convert-map over many maps",
                       description="Each input resampled as 'camlight convert-map' does, into "
                                   "OUT/<name>.<ext>.")
    _common(c)
    c.add_argument("--ext", choices=("exr", "hdr", "png"), default="exr",
                   help="output file type (default exr)")
    c.set_defaults(outputs={"out": "folder"}, func=run,
                   borrowed=_borrow(c, "convert_map", "convert-map"))

    x = sub.add_parser("export", help="camlight export over many maps",
                       description="Each input exported as 'camlight export' does, into "
                                   "OUT/<name>.<ext> (" + "; ".join(
                                       f"{f.output_name('OUT/<name>', '<ext>')}"
                                       + ("/" if f.folder else "") + f" for {f.name}"
                                       for f in EXPORT_FORMATS.values()
                                       if f.output_name("n", "e") != "n.e") + ").")
    _common(x)
    x.set_defaults(outputs={"out": "folder"}, func=run, borrowed=_borrow(x, "export", "export"))


def _map_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--size", type=size_int, default=64,
                   help="side of the filtered angular maps (default 64)")
    p.add_argument("--truth-rows", type=size_int, default=128,
                   help="rows of the lat-long copy the exact truth is computed on (default 128)")
    p.add_argument("--exponent", type=finite_float, default=32.0,
                   help="Phong exponent of the glossy lobe (default 32)")


# ----------------------------------------------------------------------------------------------


def _eval_options(args) -> dict:
    from .eval import parse_configs

    parse_yaws(args.yaws)  # a clear error now, not on every worker
    if args.filter is not None:
        from .._checks import choose
        from ..filtering import FILTERS
        choose(args.filter, FILTERS, "filter")
    configs = parse_configs(args.modes, args.widen, args.hdr_camera)
    prior = None
    if args.prior:
        from ..extrapolation import read_prior
        read_prior(args.prior)
        prior = str(Path(args.prior).resolve())
    return {"yaws": args.yaws, "size": args.size, "exponent": args.exponent,
            "truth_rows": args.truth_rows, "prior": prior, "filter": args.filter,
            "configs": [{"mode": c.mode, "hdr": c.hdr, "widen": c.widen} for c in configs]}


def _passthrough(args) -> list[str]:
    """The borrowed options as the single-process command line would spell them."""
    argv = []
    for dest, flag, default, switch in args.borrowed:
        value = getattr(args, dest)
        if value is None or value == default:
            continue
        argv += [flag] if switch else [flag, str(value)]
    return argv


def _settings(command: str, args, out: Path) -> tuple[dict, dict]:
    """(options the tasks get, settings the cache key depends on)."""
    if command == "eval":
        opts = _eval_options(args)
        return opts, opts
    if command == "fit-prior":
        opts = {"size": args.size, "exponent": args.exponent, "truth_rows": args.truth_rows}
        return opts, opts
    if command == "dataset":
        from ._dataset_args import spec_from_args
        spec = spec_from_args(args).to_dict()
        return {"spec": spec, "out": str(out.resolve())}, {"spec": spec}
    argv = _passthrough(args)
    ext = getattr(args, "ext", "exr")
    return {"argv": argv, "ext": ext, "out": str(out.resolve())}, {"argv": argv, "ext": ext}


def run(args: argparse.Namespace) -> int:
    from ..batch.engine import connect

    command = args.batch_command
    args.out = args.out or getattr(args, "batch_out", None)
    if not args.out:
        raise UsageError("--out DIR is required: the results folder (also the cache)")
    from ..io import check_writable
    check_writable(args.out, "folder")
    if args.scheduler and args.workers:
        raise UsageError("--workers sizes a local cluster; with --scheduler the cluster's own "
                         "workers run the items")

    def start():
        return connect(args.scheduler, args.workers, args.memory_per_worker,
                       dashboard=not args.no_dashboard)

    # a remote scheduler is tried first (an unreachable one fails in seconds, before thousands
    # of inputs are hashed); a local cluster is started only for inputs that check out
    cluster = start() if args.scheduler else None
    try:
        prepared = _prepare(command, args)
    except BaseException:
        if cluster is not None:
            cluster.close()
        raise
    if cluster is None and all(prepared["store"].done(it) is not None
                               for it in prepared["items"]):
        # a fully cached rerun: nothing to compute, so no cluster is started for it
        print(f"camlight batch {command}: all {len(prepared['items'])} inputs done in earlier "
              "runs; no cluster started", file=sys.stderr)
        return run_command(command, args, None, prepared, batch=True)
    with cluster or start() as cluster:
        where = args.scheduler or f"a local cluster of {cluster.worker_count()} workers"
        link = cluster.dashboard_link
        print(f"camlight batch {command}: {len(prepared['items'])} inputs on {where}"
              + (f"; dashboard {link}" if link else ""), file=sys.stderr)
        return run_command(command, args, cluster, prepared)


def _prepare(command: str, args) -> dict:
    from ..batch.store import ResultStore, check_out_folder, find_inputs

    from ..io import clean_stale_temporaries

    paths = find_inputs(args.inputs, PANORAMA_SUFFIXES)
    out = check_out_folder(args.out)
    # what a run killed mid-write left (a worker's shard, a record): its process is gone
    for folder in (out, out / "items", out / "shards"):
        clean_stale_temporaries(folder)
    options, key_settings = _settings(command, args, out)
    store = ResultStore(out, command, key_settings)
    return {"items": store.items(paths), "store": store, "options": options, "out": out}


def run_command(command: str, args, cluster, prepared: dict | None = None,
                batch: bool | None = None) -> int:
    """Run `command` over the inputs (on `cluster`, or in this process when it is None),
    then write its results; 1 if any item failed, else 0. `batch`: say "camlight batch" in
    messages (default: when a cluster runs it)."""
    from ..batch.engine import format_seconds, run_items
    from ..io import write_json
    from .eval import _Progress

    prepared = prepared or _prepare(command, args)
    items, store, options, out = (prepared[k] for k in ("items", "store", "options", "out"))
    batch = cluster is not None if batch is None else batch
    prefix = f"camlight {'batch ' if batch else ''}{command}"
    for dup, orig in store.duplicates:
        print(f"{prefix}: note: {dup} has the same content as {orig}; taken once",
              file=sys.stderr)
    report = run_items(cluster, store, items, command, options,
                       progress=_Progress(command), stall_s=getattr(args, "stall_timeout", 60))
    ok = report.ok
    results = [report.records[it.index]["result"] for it in ok]
    if ok:
        _finish(command, args, store, ok, results, out)
    summary = report.summary()
    write_json(out / "report.json", {"command": command, "settings": store.settings, **summary})
    for i, reason in sorted(report.failures.items()):
        print(f"{prefix}: FAILED {items[i].path}: {reason}", file=sys.stderr)
    print(f"{prefix}: {len(ok)} of {len(items)} done ({report.skipped} from earlier runs, "
          f"{report.computed} now) in {format_seconds(report.seconds)}"
          + (f"; {len(report.failures)} failed (see {out / 'report.json'})"
             if report.failures else ""), file=sys.stderr)
    return 1 if report.failures else 0


def _finish(command, args, store, ok, results, out: Path) -> None:
    """The command's own results from the finished items' records, in input order."""
    from ..io import write_json

    if command == "eval":
        from .. import evaluation as ev
        from ..batch.tasks import eval_configs
        from ..extrapolation import Extrapolation
        from .eval import markdown_table

        configs = eval_configs(store.settings)
        rows = [row for r in results for row in r["rows"]]
        summary = ev.EvalResult(rows=rows, configs=configs).summary()
        default_mode = str(Extrapolation())
        yaws = parse_yaws(args.yaws)
        print(f"{len(ok)} panoramas x {len(yaws)} yaws; mean over all; the visible hemisphere "
              f"(n_z >= 0); truth on {2 * args.truth_rows}x{args.truth_rows} lat-long")
        print(markdown_table(summary, default_mode))
        write_json(out / "eval.json", {
            "modes": summary, "default_mode": default_mode,
            "panoramas": [r["panorama_file"] for r in results],
            "yaws_deg": [round(math.degrees(y), 6) for y in yaws],
            "truth": f"{2 * args.truth_rows}x{args.truth_rows} lat-long", "rows": rows})
        print(f"wrote {out / 'eval.json'}", file=sys.stderr)
    elif command == "fit-prior":
        from ..batch.tasks import solve_prior
        from ..extrapolation import write_prior

        model = solve_prior([(r, store.arrays(it)) for r, it in zip(results, ok)])
        write_prior(model, out / "prior.npz")
        print(f"wrote {out / 'prior.npz'}: fitted on {len(ok)} panoramas")
    elif command == "dataset":
        from ..dataset import DatasetSpec, TrainingSet, write_manifest
        from ..io import write_png
        from ..render.figures import preview_sheet

        write_manifest(out, DatasetSpec.from_dict(store.settings["spec"]), results)
        # a picture to look at: the first view of the first panoramas
        first = [next(iter(TrainingSet(out).samples([p])), None) for p in
                 [r["panorama"] for r in results][:6]]
        write_png(out / "preview.png", preview_sheet([s for s in first if s is not None]))
        print(f"wrote {out / 'manifest.json'}: {sum(r['samples'] for r in results)} samples "
              f"in {len(results)} shards", file=sys.stderr)
    else:
        write_json(out / "outputs.json", [{"input": str(it.path), "output": r["output"]}
                                          for it, r in zip(ok, results)])
