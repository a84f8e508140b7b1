"""Progress on stderr, one habit for every command: on a terminal one line redrawn in place
(``\\r``, at most 4 times a second); into a file or a pipe (a log) whole lines, at most one
every `LOG_PERIOD_S` seconds and always the last, so that a log holds readable lines rather
than one huge line of carriage returns."""

from __future__ import annotations

import sys
import time

__all__ = ["LOG_PERIOD_S", "ProgressBar", "ProgressLine"]

#: seconds between progress lines written to a file or a pipe
LOG_PERIOD_S = 2.0
#: seconds between redraws on a terminal
TTY_PERIOD_S = 0.25


class ProgressLine:
    """A progress line on `stream` (default: sys.stderr at the time of each call). Work done
    within one period of its start shows nothing (the final line only follows lines shown)."""

    def __init__(self, stream=None):
        self._stream = stream
        self._last = time.monotonic()
        self._shown = False
        self._open = False  # a terminal line drawn and not yet ended

    @property
    def stream(self):
        return self._stream if self._stream is not None else sys.stderr

    @property
    def tty(self) -> bool:
        return bool(getattr(self.stream, "isatty", lambda: False)())

    def show(self, text: str, *, final: bool = False, force: bool = False) -> None:
        """Show `text` (one line, no newline in it); `final` ends the line (always shown),
        `force` shows it even within the period (a step a person should see)."""
        now = time.monotonic()
        period = TTY_PERIOD_S if self.tty else LOG_PERIOD_S
        if final and not (self._shown or force):
            return
        if not (final or force) and now - self._last < period:
            return
        self._last, self._shown = now, True
        if self.tty:
            self.stream.write(f"\r{text}\033[K" + ("\n" if final else ""))
            self._open = not final
        else:
            self.stream.write(text.rstrip() + "\n")
        self.stream.flush()

    def end(self) -> None:
        """End a terminal line left open (nothing for a log)."""
        if self._open:
            self.stream.write("\n")
            self.stream.flush()
            self._open = False


class ProgressBar:
    """A progress bar on stderr, ``bar(step, total, text)`` (a `ProgressLine`: redrawn on a
    terminal, whole lines in a log): eval's, eval --sweep's and batch's."""

    def __init__(self, what: str):
        self.what, self.start = what, time.monotonic()
        self.line = ProgressLine()

    def __call__(self, step: int, total: int, text: str) -> None:
        width = 30
        done = int(width * step / max(total, 1))
        elapsed = time.monotonic() - self.start
        eta = elapsed / step * (total - step) if step else 0.0
        self.line.show(f"{self.what} [{'#' * done}{'.' * (width - done)}] {step}/{total} "
                       f"{elapsed:4.0f}s (eta {eta:3.0f}s) {text[:28]:<28}",
                       final=step >= total)
