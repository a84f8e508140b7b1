"""The one exception type camlight raises for a user's mistake.

`CamlightError` subclasses `ValueError`, so library callers may catch either. The command line
turns it into one line on stderr and a non-zero exit code, never a traceback.
"""

from __future__ import annotations

__all__ = ["CamlightError", "InputError", "UsageError"]


class CamlightError(ValueError):
    """Base class of every error that camlight raises for bad input."""

    exit_code = 1


class InputError(CamlightError):
    """A file, frame or map that cannot be used (missing, corrupt, wrong shape, NaN)."""

    exit_code = 1


class UsageError(CamlightError):
    """An argument that is impossible (a field of view of 0, an unknown mode)."""

    exit_code = 2
