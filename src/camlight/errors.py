"""The one exception type camlight raises for a user's mistake.

`CamlightError` subclasses `ValueError`, so library callers may catch either. The command line
turns it into one line on stderr and a non-zero exit code, never a traceback.
"""

from __future__ import annotations

__all__ = ["CamlightError", "InputError", "UsageError"]


class CamlightError(ValueError):
    """Base class of every error that camlight raises for bad input.

    Its message is one line that names what is wrong (the file, the option, the value and what
    was expected), ready for stderr as it is.

    Attributes
    ----------
    exit_code : the command line's exit status for it (1: unusable input, 2: bad usage).
    """

    exit_code = 1


class InputError(CamlightError):
    """A file, frame or map that cannot be used (missing, corrupt, wrong shape, NaN): exit 1."""

    exit_code = 1


class UsageError(CamlightError):
    """An argument that is impossible (a field of view of 0, an unknown mode): exit 2."""

    exit_code = 2
