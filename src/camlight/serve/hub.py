"""The live pipeline behind `camlight serve`: one thread runs `camlight.live.run_live`, and the
newest estimate is kept in one slot that every client reads (docs/serve.md).

Nothing queues: a client that is slow, or never reads, is handed the newest estimate whenever
it is ready for one, and the estimates it missed are simply gone.
"""

from __future__ import annotations

import asyncio
import io
import math
import threading
import time
from dataclasses import dataclass

import cv2
import numpy as np

from ..colour import luminance
from ..envmap import EnvMap
from ..errors import InputError
from ..io import decode_8bit
from ..sources import Frame, Source

__all__ = ["BrowserSource", "Hub", "Snapshot"]


@dataclass(frozen=True)
class Snapshot:
    """The newest estimate: its JSON record (smoothed, as `camlight live --jsonl` prints it),
    the estimate itself (its maps unsmoothed), no frame (frames are never kept), and a counter
    that grows by one per estimate."""

    record: dict | None
    estimate: object | None
    frame_linear: np.ndarray | None
    version: int


class BrowserSource(Source):
    """Frames a browser sends over the WebSocket (getUserMedia), decoded and resized to the
    camera's width x height. Only the newest frame is kept; `read` waits for it. Frames are
    never written anywhere: they are decoded, used, and dropped."""

    kind = "camera"
    realtime_default = True
    nominal_fps = None

    def __init__(self, width: int, height: int):
        self.width, self.height = int(width), int(height)
        self.notes: list[str] = []
        self.index = 0
        self.received = 0
        self._cond = threading.Condition()
        self._frame: Frame | None = None
        self._closed = False
        self._start = time.perf_counter()

    def push_jpeg(self, data: bytes) -> None:
        """Decode one JPEG or PNG frame; raise InputError if it is not an image."""
        bgr = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
        if bgr is None:
            raise InputError("frame: not a JPEG or PNG image")
        if bgr.shape[:2] != (self.height, self.width):
            bgr = cv2.resize(bgr, (self.width, self.height), interpolation=cv2.INTER_AREA)
        linear = decode_8bit(np.ascontiguousarray(bgr[..., ::-1]))
        now = time.perf_counter()
        lum = luminance(linear)
        exposure = {"mean_luminance": round(float(lum.mean()), 6),
                    "clipped_fraction": round(float((bgr >= 255).any(axis=-1).mean()), 6),
                    "dark_fraction": round(float((bgr <= 4).all(axis=-1).mean()), 6)}
        with self._cond:
            self._frame = Frame(self.index, now - self._start, now, linear, exposure)
            self.index += 1
            self.received += 1
            self._cond.notify_all()

    def read(self) -> Frame | None:
        with self._cond:
            while self._frame is None and not self._closed:
                self._cond.wait(0.1)
            frame, self._frame = self._frame, None
            return frame

    def close(self) -> None:
        with self._cond:
            self._closed = True
            self._cond.notify_all()

    def describe(self) -> str:
        return f"browser camera {self.width}x{self.height}"


class Hub:
    """Runs the live loop on a thread and keeps the newest estimate for the clients.

    Parameters
    ----------
    source, pipeline : as `camlight.live.run_live` takes them.
    smooth_half_life_s : the live loop's smoothing half-life.
    decorate : called with each record (dict) before it is published; returns the record to
        publish (the server adds its engine's SH form there).
    """

    def __init__(self, source: Source, pipeline, smooth_half_life_s: float = 0.1,
                 decorate=None):
        self.source = source
        self.pipeline = pipeline
        self.smooth_half_life_s = smooth_half_life_s
        self.decorate = decorate or (lambda record: record)
        self.frames = 0
        self.error: str | None = None
        self.finished = threading.Event()
        self._lock = threading.Lock()
        self._snapshot = Snapshot(None, None, None, 0)
        self._pending = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._waiters: set[asyncio.Event] = set()
        self._thread: threading.Thread | None = None
        self._stop = False
        self._next = None

    # -- the live thread ----------------------------------------------------------------
    def start(self, loop: asyncio.AbstractEventLoop) -> None:
        self._loop = loop
        self._thread = threading.Thread(target=self._run, name="camlight-serve-live",
                                        daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 10.0) -> None:
        """End the live loop (at its next frame) and wait for its thread."""
        self._stop = True
        if isinstance(self.source, BrowserSource):
            self.source.close()
        if self._thread is not None:
            self._thread.join(timeout)

    def reconfigure(self, extrapolation: str | None = None,
                    smooth_half_life_s: float | None = None) -> None:
        """Change the extrapolation mode (camlight.extrapolation's names, e.g. "border" or
        "constant:0.2,0.2,0.2") and/or the smoothing half-life. The live loop is restarted
        with them at its next frame (a new mode rebuilds the per-camera operator: a second or
        two). Raises UsageError for a bad value."""
        from dataclasses import replace

        from ..errors import UsageError
        from ..extrapolation import parse_extrapolation
        from ..pipeline import Pipeline

        settings = self.pipeline.settings
        if extrapolation is not None:
            settings = replace(settings, extrapolation=parse_extrapolation(extrapolation))
        if smooth_half_life_s is not None:
            if not (math.isfinite(smooth_half_life_s) and smooth_half_life_s >= 0):
                raise UsageError(f"smoothing: expected a half-life >= 0 s, got "
                                 f"{smooth_half_life_s}")
        pipeline = self.pipeline
        if settings != pipeline.settings:
            pipeline = Pipeline(pipeline.camera, settings)  # built here, not in the live loop
        with self._lock:
            self._next = (pipeline, smooth_half_life_s)

    def _run(self) -> None:
        from ..live import LiveOptions, run_live

        try:
            while not self._stop:
                run_live(self.source, self.pipeline,
                         LiveOptions(smooth_half_life_s=self.smooth_half_life_s, quiet=True,
                                     realtime=True),
                         hook=self._hook, on_record=self._on_record, stdout=io.StringIO())
                with self._lock:
                    change, self._next = self._next, None
                if change is None:
                    break
                self.pipeline, smooth = change
                if smooth is not None:
                    self.smooth_half_life_s = smooth
        except Exception as exc:  # noqa: BLE001 - reported on /healthz, the server stays up
            self.error = str(exc) or type(exc).__name__
        finally:
            self.finished.set()
            self._wake()

    def _hook(self, estimate):
        if self._stop or self._next is not None:  # ends run_live as Ctrl-C does
            raise KeyboardInterrupt
        self._pending = estimate
        return estimate

    @property
    def settings_record(self) -> dict:
        return {"extrapolation": str(self.pipeline.settings.extrapolation),
                "smoothing_half_life_s": self.smooth_half_life_s}

    def _on_record(self, record: dict) -> None:
        record = self.decorate(dict(record))
        estimate = self._pending
        with self._lock:
            self.frames += 1
            self._snapshot = Snapshot(record, estimate, None, self._snapshot.version + 1)
        self._wake()

    def _wake(self) -> None:
        loop = self._loop
        if loop is not None and not loop.is_closed():
            loop.call_soon_threadsafe(self._set_all)

    def _set_all(self) -> None:
        for event in list(self._waiters):
            event.set()

    # -- the clients' side (event loop) -------------------------------------------------
    def snapshot(self) -> Snapshot:
        with self._lock:
            return self._snapshot

    def waiter(self) -> asyncio.Event:
        event = asyncio.Event()
        self._waiters.add(event)
        return event

    def drop(self, event: asyncio.Event) -> None:
        self._waiters.discard(event)

    @property
    def clients(self) -> int:
        return len(self._waiters)


def estimate_maps(estimate, which: str) -> EnvMap:
    """The diffuse or glossy map of an estimate as an angular EnvMap."""
    if which == "diffuse":
        return EnvMap(estimate.diffuse, "angular")
    if which == "glossy":
        return EnvMap(estimate.glossy, "angular")
    raise InputError(f"map {which!r}: expected diffuse or glossy")
