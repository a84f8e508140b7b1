"""The live loop's capture side and its status line: the one slot between the capture thread
and the loop (`_Handoff`), the capture thread (`_capture`), the status line on stderr
(`_Status`); used by live.py."""

from __future__ import annotations

import collections
import threading
import time
from dataclasses import replace
from typing import IO

from .sources import Frame, Source


class _Handoff:
    """One slot between the capture thread and the loop. `lossless`: the producer waits for
    the slot to empty; otherwise a new frame replaces an untaken one (counted as dropped)."""

    def __init__(self, lossless: bool):
        self.lossless = lossless
        self.cond = threading.Condition()
        self.slot: Frame | None = None
        self.dropped = 0
        self.finished = False
        self.error: BaseException | None = None
        self.closed = False
        self.read_s: dict[int, float] = {}  # frame index -> seconds its read took (lossless)

    def put(self, frame: Frame, read_s: float = 0.0) -> bool:
        with self.cond:
            while self.lossless and self.slot is not None and not self.closed:
                self.cond.wait(0.1)
            if self.closed:
                return False
            if self.slot is not None:
                self.dropped += 1
            if self.lossless:
                self.read_s[frame.index] = read_s
            self.slot = frame
            self.cond.notify_all()
            return True

    def finish(self, error: BaseException | None = None) -> None:
        with self.cond:
            self.finished, self.error = True, error
            self.cond.notify_all()

    def get(self) -> Frame | None:
        """The newest frame, or None when the source has finished (see `error`).

        Lossless (a file as fast as possible): the decoder reads one frame ahead, so the
        frame's latency clock starts when the loop takes it, less the time its reading and
        decoding took; otherwise it starts when the frame was read."""
        with self.cond:
            while self.slot is None and not self.finished:
                self.cond.wait(0.1)
            frame, self.slot = self.slot, None
            self.cond.notify_all()
        if frame is not None and self.lossless:
            read_s = self.read_s.pop(frame.index, 0.0)
            frame = replace(frame, captured_at=time.perf_counter() - read_s)
        return frame

    def close(self) -> None:
        with self.cond:
            self.closed = True
            self.cond.notify_all()


def _capture(source: Source, handoff: _Handoff, realtime: bool, fps: float | None) -> None:
    """The capture thread: read, decode, pace (files in real time), hand over."""
    start = time.perf_counter()
    try:
        while not handoff.closed:
            t0 = time.perf_counter()
            frame = source.read()
            read_s = time.perf_counter() - t0
            if frame is None:
                break
            # a source that waits for its reader would run ahead of its frames' times
            if realtime and source.lossless and fps:
                delay = start + frame.time_s - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
                frame = replace(frame, captured_at=time.perf_counter())
            if not handoff.put(frame, read_s):
                break
    except BaseException as exc:  # handed to the loop, which reports it
        handoff.finish(exc)
        return
    handoff.finish(None)


class _Status:
    """The status line on stderr: fps over the last second, latency, drops."""

    def __init__(self, stream: IO[str] | None):
        self.stream = stream
        self.tty = bool(stream is not None and getattr(stream, "isatty", lambda: False)())
        self.times: collections.deque = collections.deque()
        self.last = 0.0
        self.period = 0.25 if self.tty else 5.0

    def update(self, now: float, frame: int, latency_ms: float, dropped: int) -> None:
        self.times.append(now)
        while self.times and self.times[0] < now - 1.0:
            self.times.popleft()
        if self.stream is None or now - self.last < self.period:
            return
        self.last = now
        span = self.times[-1] - self.times[0]
        fps = (len(self.times) - 1) / span if span > 0 else 0.0
        text = (f"camlight live: frame {frame} | {fps:6.1f} fps | latency {latency_ms:6.1f} ms "
                f"| dropped {dropped}")
        self.stream.write(f"\r{text}\033[K" if self.tty else text + "\n")
        self.stream.flush()

    def end(self) -> None:
        if self.stream is not None and self.tty and self.last:
            self.stream.write("\n")
            self.stream.flush()
