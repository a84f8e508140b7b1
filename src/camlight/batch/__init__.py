"""Batch work over thousands of panoramas on Dask (docs/batch.md).

`camlight batch eval|fit-prior|dataset|convert-map|export` runs the single-process commands'
work one input per task, on a local cluster of processes or an existing Dask cluster:
resumable by content hash, failures recorded per item, results identical to the
single-process commands. Dask (`dask`, `distributed`) is an optional dependency:
``pip install 'camlight[batch]'``; nothing here imports it until a cluster is needed.
"""

from __future__ import annotations

from .engine import BatchReport, BatchStopped, Cluster, connect, run_items
from .store import Item, ResultStore, content_digest, find_inputs
from .tasks import solve_prior

__all__ = ["BatchReport", "BatchStopped", "Cluster", "Item", "ResultStore", "connect",
           "content_digest", "find_inputs", "run_items", "solve_prior"]
