"""`camlight dataset INPUT... --out DIR`: training pairs in one process (docs/batch.md).

`camlight batch dataset` runs the same per-panorama work on Dask; both write the same shards."""

from __future__ import annotations

import argparse

from ..errors import UsageError
from ._dataset_args import add_dataset_arguments, spec_from_args

__all__ = ["add_dataset_arguments", "add_parser", "run", "spec_from_args"]


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "dataset", help="training pairs (webcam frame, exact maps, SH, light) from panoramas",
        description="For every panorama (a folder, a quoted glob or a .txt list of files): "
                    "random seeded views (yaw, pitch, roll, field of view, exposure, noise), "
                    "each a simulated 8-bit webcam frame with its exact diffuse and glossy "
                    "maps, unseen fraction, SH9 and dominant light, written as WebDataset tar "
                    "shards (one per panorama) with a manifest. Resumable: a rerun skips the "
                    "panoramas already done. `camlight batch dataset` does the same on Dask.")
    p.add_argument("inputs", nargs="+", metavar="INPUT",
                   help="panoramas: folders, quoted glob patterns, list files (.txt) or files")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output folder")
    add_dataset_arguments(p)
    p.set_defaults(outputs={"out": "folder"}, func=run)


def run(args: argparse.Namespace) -> int:
    from .batch import run_command

    if getattr(args, "scheduler", None):
        raise UsageError("camlight dataset runs in one process; use 'camlight batch dataset'")
    return run_command("dataset", args, cluster=None)
