"""The Dask side of a batch run: a cluster to run on, items submitted, records kept as they end.

``connect`` gives a local cluster of worker processes (one thread each: the work is numpy,
which holds the GIL between calls) or a client of an existing cluster (``dask scheduler`` /
``dask worker``). ``run_items`` submits every item not already done, writes each record the
moment its item finishes (so a killed worker, a lost client or Ctrl-C loses no finished item),
records failures with their one-line reason while the rest go on, and stops with a clear
message when the cluster has had no worker for `stall_s` seconds.

Memory per worker stays bounded because a task is given a path, not data: the worker reads the
panorama, computes its truth, returns a small result (rows, statistics, a manifest entry) and
drops the rest before the next item. Each worker keeps only its per-geometry caches (the truth
operator, the evaluation's filter), whose size does not grow with the number of panoramas.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import socket
import time
import traceback
import uuid
from dataclasses import dataclass, field
from typing import Callable

from ..errors import CamlightError, InputError, UsageError
from .address import check_scheduler_address
from .store import Item, ResultStore
from .tasks import TASKS

__all__ = ["BatchReport", "BatchStopped", "Cluster", "check_scheduler_address", "connect",
           "require_distributed", "run_items", "run_task"]

INSTALL_HINT = "pip install 'camlight[batch]'"

#: Dask settings for the local cluster's worker processes. Dask's nanny starts every worker
#: with MALLOC_TRIM_THRESHOLD_=65536 (to hand freed memory back to the system at once). Setting
#: it also turns off glibc's sliding mmap threshold, so each of an item's large temporaries
#: (the truth operator's and the exact filter's lobe weights, hundreds of MB) is a fresh
#: mapping whose pages fault in again: measured on `batch eval`, ten times the page faults and
#: about twice the system time of the same work in one process. None unsets it (a value the
#: user exported is still passed on); a worker's memory stays bounded by one item at a time.
WORKER_ENVIRON = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}


def require_distributed():
    """The `distributed` module, or a UsageError that says what to install.

    Returns
    -------
    module : ``distributed``, imported.

    Raises
    ------
    UsageError
        Without dask's distributed installed (the message gives the pip command).
    """
    try:
        import distributed
    except ImportError:
        raise UsageError(f"camlight batch runs on Dask: {INSTALL_HINT} (the dask and "
                         f"distributed packages)") from None
    return distributed


class BatchStopped(CamlightError):
    """The run could not go on (no workers left); finished items are kept."""

    exit_code = 1


@dataclass
class Cluster:
    """A client and, for a local cluster, the cluster it owns. Use as a context manager.

    Attributes
    ----------
    client : the ``distributed.Client``.
    local : the ``distributed.LocalCluster`` it owns (closed with it), or None for a client
        of an existing cluster.
    address : the scheduler's address.
    dashboard : whether to report a dashboard link (bokeh installed, the user did not turn it
        off).
    """

    client: object
    local: object | None = None
    address: str = ""
    dashboard: bool = True

    @property
    def dashboard_link(self) -> str | None:
        """The dashboard's address where the scheduler serves one (bokeh installed), else None."""
        if not self.dashboard:
            return None
        try:
            services = self.client.scheduler_info().get("services", {})
        except Exception:  # noqa: BLE001 - an informational lookup only
            return None
        return self.client.dashboard_link if "dashboard" in services else None

    def worker_count(self) -> int:
        """The workers the scheduler knows now.

        Returns
        -------
        int
        """
        return len(self.client.nthreads())

    def close(self) -> None:
        """Close the client, then the local cluster if this owns one. A client whose
        scheduler is gone is dropped without waiting on it (its error is the run's, already
        reported)."""
        try:
            if getattr(self.client, "status", "running") == "running":
                self.client.close()
            else:
                with contextlib.suppress(Exception):
                    self.client.close(timeout=2)
        finally:
            if self.local is not None:
                self.local.close()

    def __enter__(self) -> "Cluster":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def default_workers() -> int:
    """Workers for a local cluster: one per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def connect(scheduler: str | None = None, workers: int | None = None,
            memory_limit: str = "auto", dashboard: bool = True,
            timeout_s: float = 4.0) -> Cluster:
    """A local cluster of `workers` processes (default: one per core), or the cluster whose
    scheduler listens at `scheduler` ("tcp://HOST:PORT"). An unreachable scheduler raises
    InputError within `timeout_s` seconds. `memory_limit` is per worker (Dask's "auto": the
    machine's memory shared out).

    Parameters
    ----------
    scheduler : "tcp://HOST:PORT" (or "HOST:PORT") of a running scheduler, or None for a
        local cluster.
    workers : local worker processes, one thread each (default `default_workers`).
    memory_limit : per local worker, as Dask takes it ("auto", "4GB").
    dashboard : report the dashboard link of a local cluster (where bokeh is installed).
    timeout_s : how long to try to reach `scheduler`, seconds.

    Returns
    -------
    Cluster

    Raises
    ------
    UsageError
        For a malformed scheduler address, or without distributed installed.
    InputError
        If the scheduler cannot be reached in time.
    """
    distributed = require_distributed()
    for name in ("distributed", "distributed.nanny", "distributed.scheduler",
                 "distributed.worker", "distributed.core", "distributed.http.proxy",
                 "bokeh", "tornado"):
        logging.getLogger(name).setLevel(logging.ERROR)
    if scheduler is not None:
        scheduler = check_scheduler_address(scheduler)
        # the handshake first, with a deadline: distributed's own connect waits for the
        # server's handshake without one (a TCP server that is not Dask held it for ever)
        _probe_scheduler(scheduler, timeout_s)
        try:
            client = distributed.Client(scheduler, timeout=f"{timeout_s}s",
                                        set_as_default=False)
        except (OSError, TimeoutError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise InputError(f"cannot reach the Dask scheduler at {scheduler} ({reason[:160]}); "
                             f"is 'dask scheduler' running there?") from None
        return Cluster(client, None, scheduler)
    n = int(workers) if workers else default_workers()
    # a free port, always: the scheduler's HTTP server starts even without the dashboard;
    # the workers without Dask's MALLOC_TRIM_THRESHOLD_ (see WORKER_ENVIRON)
    import dask.config  # installed with distributed

    with dask.config.set(WORKER_ENVIRON):
        local = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                         host="127.0.0.1", dashboard_address=":0",
                                         memory_limit=memory_limit, silence_logs=logging.ERROR)
    client = distributed.Client(local, set_as_default=False)
    return Cluster(client, local, local.scheduler_address, dashboard and _has_bokeh())


def _probe_scheduler(address: str, timeout_s: float) -> None:
    """Connect to `address` and ask for its identity, all within `timeout_s` (plus a second
    for the reply); an InputError unless a Dask scheduler answers."""
    import asyncio

    from distributed.comm import connect as comm_connect

    async def identity():
        comm = await comm_connect(address, timeout=f"{timeout_s}s")
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    try:
        reply = asyncio.run(asyncio.wait_for(identity(), timeout_s + 1.0))
    except asyncio.TimeoutError:  # connected (its own connect has a shorter deadline), mute
        raise InputError(f"no Dask handshake from {address} within {timeout_s + 1.0:g} s (a "
                         "server that is not Dask?); is 'dask scheduler' running there?"
                         ) from None
    except (OSError, TimeoutError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"cannot reach the Dask scheduler at {address} ({reason[:160]}); "
                         "is 'dask scheduler' running there?") from None
    except Exception as exc:  # noqa: BLE001 - what a server that is not Dask makes it raise
        raise InputError(f"{address} does not answer as a Dask scheduler "
                         f"({type(exc).__name__}: {_one_line(str(exc))[:120]}); is "
                         "'dask scheduler' running there?") from None
    if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
        raise InputError(f"{address} answers, but not as a Dask scheduler (it says it is "
                         f"{reply.get('type') if isinstance(reply, dict) else 'nothing Dask knows'}"
                         "); is 'dask scheduler' running there?")


def _has_bokeh() -> bool:
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return False
    return True


# ----------------------------------------------------------------------------------------------
# the worker side


def run_task(task: str, path: str, name: str, options: dict) -> dict:
    """Run one item on a worker; never raises for the item's own failure.

    Returns {"status": "ok", "result", "arrays", "outputs", "seconds", "worker"} or
    {"status": "failed", "reason": one line, ...}. The reason is camlight's own message for a
    bad input (CamlightError), else the exception's type and first line.

    Parameters
    ----------
    task : a name in camlight.batch.tasks.TASKS.
    path : the input file.
    name : the item's name (unique in the run).
    options : the task's options (JSON-ready).

    Returns
    -------
    dict : as above; "seconds" is the task's wall time, "worker" "HOST:PID".
    """
    _single_threaded()
    start = time.perf_counter()
    where = f"{socket.gethostname()}:{os.getpid()}"
    try:
        result, arrays, outputs = TASKS[task](path, name, options)
    except CamlightError as exc:
        return {"status": "failed", "reason": _one_line(str(exc)), "worker": where}
    except MemoryError:
        return {"status": "failed", "reason": "out of memory on the worker", "worker": where}
    except Exception as exc:  # noqa: BLE001 - one item's bug must not stop the others
        tb = traceback.extract_tb(exc.__traceback__)
        at = f" at {os.path.basename(tb[-1].filename)}:{tb[-1].lineno}" if tb else ""
        return {"status": "failed", "reason": _one_line(f"{type(exc).__name__}: {exc}{at}"),
                "worker": where}
    return {"status": "ok", "result": result, "arrays": arrays, "outputs": outputs,
            "seconds": round(time.perf_counter() - start, 3), "worker": where}


def _one_line(text: str) -> str:
    line = " ".join(text.split())
    return line if len(line) <= 300 else line[:297] + "..."


_PINNED = False


def _single_threaded() -> None:
    """One OpenCV thread per worker process: the workers are the parallelism (Dask's nanny
    already sets OMP/MKL/OpenBLAS to one thread before a worker starts)."""
    global _PINNED
    if not _PINNED:
        import cv2
        try:
            from distributed import get_worker
            get_worker()
        except (ImportError, ValueError):
            return  # not on a Dask worker: leave the process as it is
        cv2.setNumThreads(1)
        _PINNED = True


# ----------------------------------------------------------------------------------------------
# the client side


@dataclass
class BatchReport:
    """What a run did: records of every finished item (this run's and earlier), failures.

    Attributes
    ----------
    items : every item of the run, in input order.
    records : item index -> record, for the items done (this run or an earlier one).
    failures : item index -> one-line reason.
    skipped : items done by an earlier run.
    computed : items finished by this run.
    seconds : the run's wall time.
    workers : the most workers seen during the run.
    """

    items: list[Item]
    records: dict[int, dict] = field(default_factory=dict)   # item index -> record
    failures: dict[int, str] = field(default_factory=dict)   # item index -> one-line reason
    skipped: int = 0            # items done by an earlier run
    computed: int = 0           # items finished by this run
    seconds: float = 0.0
    workers: int = 0

    @property
    def ok(self) -> list[Item]:
        """The items with a record, in input order."""
        return [it for it in self.items if it.index in self.records]

    def summary(self) -> dict:
        """The counts and failures, JSON-ready.

        Returns
        -------
        dict : inputs, done, skipped, computed, failed, seconds, workers, and failures (one
            {"input", "reason"} per failed item, in input order).
        """
        return {"inputs": len(self.items), "done": len(self.records), "skipped": self.skipped,
                "computed": self.computed, "failed": len(self.failures),
                "seconds": round(self.seconds, 3), "workers": self.workers,
                "failures": [{"input": str(self.items[i].path), "reason": r}
                             for i, r in sorted(self.failures.items())]}


def run_items(cluster: Cluster | None, store: ResultStore, items: list[Item], task: str,
              options: dict, progress: Callable[[int, int, str], None] | None = None,
              stall_s: float = 60.0, fetch_s: float = 5.0) -> BatchReport:
    """Run `task` on every item not already done in `store`.

    `cluster` None runs the items one after another in this process (the single-process
    commands: the same task functions, the same records). Records are written as each item
    ends; the returned report lists every done item's record in input order.

    Parameters
    ----------
    cluster : where to run, or None for this process.
    store : the run's output folder (records, the done check).
    items : the run's items (`ResultStore.items`); one with an ``error`` fails at once.
    task : a name in camlight.batch.tasks.TASKS.
    options : the task's options.
    progress : called (finished, total, what) as items end, or None.
    stall_s : give up after this many seconds without any worker.
    fetch_s : how long to wait for a finished item's result from its worker before asking
        the scheduler again, seconds.

    Returns
    -------
    BatchReport

    Raises
    ------
    BatchStopped
        When the cluster has had no worker for `stall_s` seconds (finished items are kept).
    """
    report = BatchReport(items)
    start = time.monotonic()
    pending = _pending_items(store, items, report)
    tally = _Tally(store, report, len(items), progress)
    tally.step(f"{report.skipped} done before" if report.skipped else "starting")
    if cluster is None:
        report.workers = 1
        for it in pending:
            tally.accept(it, run_task(task, str(it.path), it.name, options))
        report.seconds = time.monotonic() - start
        return report
    try:
        _run_on_cluster(cluster, store, report, pending, task, options, tally.accept, stall_s,
                        fetch_s)
    finally:
        report.seconds = time.monotonic() - start
    return report


def _pending_items(store: ResultStore, items: list[Item], report: BatchReport) -> list[Item]:
    """The items `run_items` still has to run, in input order; the others go into `report`
    (an item with an ``error`` as a failure, one done before as a record and a skip)."""
    pending = []
    for it in items:
        if it.error:
            report.failures[it.index] = it.error
            continue
        record = store.done(it)
        if record is not None:
            report.records[it.index] = record
            report.skipped += 1
        else:
            pending.append(it)
    return pending


class _Tally:
    """`run_items`' count of finished items: each result as it ends kept (a record written to
    the store, or a failure with its reason) and told to `progress`."""

    def __init__(self, store: ResultStore, report: BatchReport, total: int,
                 progress: Callable[[int, int, str], None] | None):
        self.store, self.report, self.total, self.progress = store, report, total, progress
        self.finished = len(report.records) + len(report.failures)

    def step(self, text: str) -> None:
        if self.progress:
            self.progress(self.finished, self.total, text)

    def accept(self, it: Item, out: dict) -> None:
        """One item's task result: its record written, or its failure kept."""
        self.finished += 1
        if out.get("status") == "ok":
            record = {"status": "ok", "result": out["result"], "outputs": out["outputs"],
                      "seconds": out["seconds"], "worker": out["worker"]}
            self.store.record(it, record, out.get("arrays"))
            self.report.records[it.index] = record
            self.report.computed += 1
            self.step(it.name)
        else:
            self.report.failures[it.index] = out.get("reason", "failed")
            self.step(f"{it.name} FAILED")


def _run_on_cluster(cluster, store, report, pending, task, options, accept, stall_s,
                    fetch_s) -> None:
    """`run_items` on a cluster: the pending items submitted, largest first, and each result
    given to `accept` as it ends; BatchStopped when the workers or the scheduler are gone
    (every item not finished is cancelled)."""
    distributed = require_distributed()
    client = cluster.client
    report.workers = cluster.worker_count()
    run_id = uuid.uuid4().hex[:8]
    # largest inputs first (Dask runs them about in submission order): the last item to end
    # is then a small one, and no worker idles long at the end of the run
    pending.sort(key=lambda it: -_size(it.path))
    futures = {client.submit(run_task, task, str(it.path), it.name, options, pure=False,
                             key=f"camlight-{task}-{it.name}-{run_id}",
                             priority=len(pending) - rank): it
               for rank, it in enumerate(pending)}
    remaining = set(futures)
    queue = distributed.as_completed(list(futures), loop=client.loop)
    try:
        _wait_for_items(cluster, store, report, futures, remaining, queue, accept, stall_s,
                        fetch_s)
    except BatchStopped:
        raise
    except Exception as exc:  # noqa: BLE001 - sorted below: a lost scheduler, or re-raised
        if not _scheduler_lost(client, exc):
            raise
        reason = _one_line(str(exc)) or type(exc).__name__
        raise BatchStopped(
            f"lost the Dask scheduler at {cluster.address} ({reason[:120]}); "
            f"{len(report.records)} finished items are kept in {store.folder}; rerun the same "
            f"command with a running scheduler to complete the {len(remaining)} missing"
        ) from None
    finally:
        for fut in remaining:
            with contextlib.suppress(Exception):  # a scheduler gone takes no cancellation
                fut.cancel()


def _scheduler_lost(client, exc: BaseException) -> bool:
    """Whether `exc`, raised while waiting on a cluster's items, says its scheduler is gone."""
    return isinstance(exc, (OSError, TimeoutError)) or \
        getattr(client, "status", "running") != "running" or \
        "ConnectionPool" in str(exc) or type(exc).__name__ == "CommClosedError"


def _wait_for_items(cluster, store, report, futures, remaining, queue, accept, stall_s,
                    fetch_s) -> None:
    """`run_items`' loop over a cluster: each item's result as it ends (`accept`), until none
    remains; BatchStopped when no worker has been there for `stall_s` seconds."""
    no_workers_since: float | None = None
    while remaining:
        done = queue.next_batch(block=False)
        if not done:
            time.sleep(0.25)
        lost = False
        for fut in done:
            it = futures[fut]
            if fut.status == "finished":
                try:  # the result lives on its worker until fetched: it may die first
                    out = fut.result(timeout=fetch_s)
                except (TimeoutError, OSError):
                    lost = True  # the scheduler recomputes it once a worker is there
                    queue.add(fut)
                    continue
            elif fut.status == "error":
                exc = fut.exception(timeout=fetch_s)
                reason = ("a worker died while running it (Dask KilledWorker: too big "
                          "for a worker's memory?)"
                          if type(exc).__name__ == "KilledWorker"
                          else f"{type(exc).__name__}: {exc}")
                out = {"status": "failed", "reason": _one_line(reason)}
            elif fut.status in ("lost", "pending"):
                # done a moment ago, and its worker died since: asking for its exception
                # would block until a worker recomputes it, maybe never
                lost = True
                queue.add(fut)
                continue
            else:  # cancelled (by the scheduler: this client did not ask)
                out = {"status": "failed", "reason": f"Dask {fut.status} it"}
            remaining.discard(fut)
            fut.release()
            accept(it, out)
        if remaining and (lost or not done):
            count = cluster.worker_count()
            report.workers = max(report.workers, count)
            if count == 0:
                no_workers_since = no_workers_since or time.monotonic()
                if time.monotonic() - no_workers_since > stall_s:
                    raise BatchStopped(
                        f"no Dask worker for {stall_s:g} s; {len(report.records)} finished "
                        f"items are kept in {store.folder}; rerun the same command to "
                        f"complete the {len(remaining)} missing")
            else:
                no_workers_since = None


def _size(path) -> int:
    try:
        return os.path.getsize(path)
    except OSError:
        return 0


def format_seconds(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.1f} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h" if math.isfinite(seconds) else "-"
