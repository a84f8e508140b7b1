"""Native code's chatter kept off the terminal: what OpenCV's codecs and the OpenEXR binding print
while they run is captured (per thread) and said as part of one error line instead.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import threading
from collections.abc import Iterator

__all__ = [
    "native_stderr_captured",
]

_FD2_LOCK = threading.RLock()


class _ThreadStdout:
    """sys.stdout while native code runs: writes from the threads in `capturing` (the OpenEXR
    binding prints its warnings through Python's stdout) go to their buffer, every other
    thread's to the real stdout, so that a --jsonl line written meanwhile is not lost."""

    def __init__(self, real):
        self.real = real
        self.capturing: dict[int, list[str]] = {}

    def write(self, text):
        buf = self.capturing.get(threading.get_ident())
        if buf is None:
            return self.real.write(text)
        buf.append(text)
        return len(text)

    def __getattr__(self, name):
        return getattr(self.real, name)


@contextlib.contextmanager
def _python_stdout_captured(into: list[str]) -> Iterator[None]:
    import sys

    with _FD2_LOCK:
        proxy = sys.stdout if isinstance(sys.stdout, _ThreadStdout) else None
        if proxy is None:
            proxy = _ThreadStdout(sys.stdout)
            sys.stdout = proxy
        me = threading.get_ident()
        proxy.capturing[me] = into
    try:
        yield
    finally:
        with _FD2_LOCK:
            proxy.capturing.pop(me, None)
            if not proxy.capturing and sys.stdout is proxy:
                sys.stdout = proxy.real


@contextlib.contextmanager
def native_stderr_captured() -> Iterator[list[str]]:
    """Capture what native libraries (libpng, libjpeg, OpenEXR, FFmpeg) print on file
    descriptor 2, and what the OpenEXR binding prints through Python's stdout, while the block
    runs; the list it yields holds that text afterwards. camlight says what failed in one line
    of its own, so their chatter must not reach the terminal (nor a --jsonl stdout).

    Yields
    ------
    list of str : empty inside the block; the captured text once it ends.
    """
    import sys

    captured: list[str] = []
    printed: list[str] = []
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):
        with _python_stdout_captured(printed):
            yield captured
        captured.extend(printed)
        return
    with _FD2_LOCK, tempfile.TemporaryFile() as sink, _python_stdout_captured(printed):
        os.dup2(sink.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            captured.append(sink.read().decode("utf-8", "replace"))
            captured.extend(printed)


def _native_note(captured: list[str]) -> str:
    """The first line of native chatter, for an error message ("" if none)."""
    text = " ".join(line.strip() for line in "".join(captured).splitlines() if line.strip())
    return f"; {text[:160]}" if text else ""
