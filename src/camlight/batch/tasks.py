"""What one batch item does, on a worker: thin adapters over the single-process library calls.

Every function here takes (input path, item name, options) and returns (result, arrays,
outputs): a JSON-able result, a dict of arrays kept beside the record (or None), and the files
it wrote, relative to the run's output folder. They call the same public functions the
single-process commands call, one input at a time, so that a batch run's results are those of
the single-process command (tests/test_batch.py compares them):

- ``eval``: :func:`camlight.evaluation.evaluate` on one panorama -> its rows.
- ``fit-prior``: :func:`camlight.evaluation.fit_prior` on one panorama -> its per-frame
  sufficient statistics (the client concatenates them and solves once:
  :func:`solve_prior`).
- ``dataset``: :func:`camlight.dataset.write_panorama_shard` -> one shard and its entry.
- ``convert-map``, ``export``: the single-process subcommand itself, run in the worker on one
  input with the user's arguments.
"""

from __future__ import annotations

import contextlib
import inspect
import io
from functools import lru_cache
from pathlib import Path

import numpy as np

from .. import evaluation as ev
from ..cli import _check_outputs, build_parser
from ..cli._parsers import parse_yaws  # checked on the client: the text is well-formed
from ..dataset import DatasetSpec, write_panorama_shard
from ..errors import InputError
from ..export.formats import EXPORT_FORMATS
from ..extrapolation import LightingPrior
from ..extrapolation import read_prior
from ..pipeline import Settings
from ..threads import one_thread_per_call

__all__ = ["TASKS", "eval_configs", "eval_settings", "solve_prior"]


# ----------------------------------------------------------------------------------------------
# eval


def eval_settings(options: dict):
    """The pipeline Settings of a batch ``eval`` or ``fit-prior`` run.

    Parameters
    ----------
    options : the run's options: "size" (N of the output maps) and "exponent" (the glossy
        Phong exponent).

    Returns
    -------
    camlight.pipeline.Settings : the defaults otherwise.
    """
    return Settings(output_size=int(options["size"]), glossy_exponent=float(options["exponent"]))


def eval_configs(options: dict) -> list:
    """The evaluation configs of a batch ``eval`` run.

    Parameters
    ----------
    options : the run's options: "configs", a list of {"mode", "hdr", "widen"}.

    Returns
    -------
    list of camlight.evaluation.Config : in the given order.
    """
    return [ev.Config(c["mode"], hdr=bool(c["hdr"]), widen=float(c["widen"]))
            for c in options["configs"]]


@lru_cache(maxsize=4)
def _prior(path: str | None):
    if path is None:
        return None
    return read_prior(path)


def _eval(path: str, name: str, options: dict):
    result = ev.evaluate([path], yaws_rad=parse_yaws(options["yaws"]),
                         configs=eval_configs(options), settings=eval_settings(options),
                         truth_rows=int(options["truth_rows"]), keep_maps=False,
                         prior=_prior(options.get("prior")), filter_name=options.get("filter"))
    return {"rows": result.rows, "panorama_file": Path(path).name}, None, []


# ----------------------------------------------------------------------------------------------
# fit-prior


def _fit_prior(path: str, name: str, options: dict):
    model = ev.fit_prior([path], settings=eval_settings(options),
                         truth_rows=int(options["truth_rows"]))
    return {"name": model.names[0], "digest": model.digests[0],
            "frames": int(len(model.stats["panorama"]))}, dict(model.stats), []


def solve_prior(per_panorama: list[tuple[dict, dict]]):
    """The LightingPrior of several panoramas from their per-panorama statistics (in order):
    the per-frame statistics concatenated, each frame's panorama numbered by its place, and
    the same solve (ridge, iterations) that ``fit_prior`` runs over all of them at once.

    Parameters
    ----------
    per_panorama : one (result, arrays) per panorama, as the ``fit-prior`` task returned
        them: result {"name", "digest", ...}, arrays the per-frame statistics.

    Returns
    -------
    camlight.extrapolation.LightingPrior : trained on all of them, with their names and
        digests (so that an evaluation can leave each out).
    """
    defaults = inspect.signature(ev.fit_prior).parameters
    keys = [k for k in per_panorama[0][1] if k != "panorama"]
    stats = {k: np.concatenate([arrays[k] for _, arrays in per_panorama]) for k in keys}
    stats["panorama"] = np.concatenate(
        [np.full(len(arrays["panorama"]), i, dtype=np.int32)
         for i, (_, arrays) in enumerate(per_panorama)])
    return LightingPrior.solve(stats, defaults["ridge"].default, defaults["iters"].default,
                               [r["name"] for r, _ in per_panorama],
                               [r["digest"] for r, _ in per_panorama])


# ----------------------------------------------------------------------------------------------
# dataset


def _dataset(path: str, name: str, options: dict):
    spec = DatasetSpec.from_dict(options["spec"])
    with one_thread_per_call():  # the same shard in one process as on batch's workers
        entry = write_panorama_shard(path, name, spec, options["out"])
    return entry, None, [entry["path"]]


# ----------------------------------------------------------------------------------------------
# convert-map, export: the subcommand itself on one input


def output_for(command: str, name: str, options: dict) -> str:
    """Where a per-input output goes, relative to the run's folder: ``<name>.<ext>`` for a
    file, what the export format says for an export (`ExportFormat.output_name`: ``<name>``
    for a folder, ``<name>.json`` for sh-json)."""
    fmt = EXPORT_FORMATS.get(_option(options["argv"], "--format"))
    if command == "export" and fmt is not None:
        return fmt.output_name(name, options["ext"])
    return f"{name}.{options['ext']}"


def _option(argv: list[str], flag: str) -> str:
    for i, a in enumerate(argv):
        if a == flag and i + 1 < len(argv):
            return argv[i + 1]
    return ""


def single_command_argv(command: str, path: str, out_path: str, options: dict) -> list[str]:
    """The single-process command line for one input, as a user would type it."""
    if command == "convert-map":
        return ["convert-map", path, out_path, *options["argv"]]
    return ["export", path, *options["argv"], "--out", out_path]


def _subcommand(command: str):
    def run(path: str, name: str, options: dict):
        rel = output_for(command, name, options)
        argv = single_command_argv(command, path, str(Path(options["out"]) / rel), options)
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            try:
                args = build_parser().parse_args(argv)
            except SystemExit:
                lines = err.getvalue().strip().splitlines()
                raise InputError(lines[-1] if lines else "bad arguments") from None
            _check_outputs(args)
            code = int(args.func(args) or 0)
        if code:
            raise InputError(f"camlight {command} exited with {code}")
        lines = err.getvalue().strip().splitlines()
        return {"output": rel, "message": lines[-1] if lines else ""}, None, [rel]
    return run


TASKS = {
    "eval": _eval,
    "fit-prior": _fit_prior,
    "dataset": _dataset,
    "convert-map": _subcommand("convert-map"),
    "export": _subcommand("export"),
}
