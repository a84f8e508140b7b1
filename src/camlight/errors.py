"""The one exception type camlight raises for a user's mistake.

`CamlightError` subclasses `ValueError`, so library callers may catch either. The command line
turns it into one line on stderr and a non-zero exit code, never a traceback.

An error about one argument names it in the library's terms (`param`, the parameter or field:
``smooth_half_life_s: expected a half-life >= 0 seconds, got -1``); the command line puts the
flag that sets it in that place (``--smooth: ...``, from the one table in `camlight.cli._flags`),
so neither kind of user reads the other's names.
"""

from __future__ import annotations

__all__ = ["CamlightError", "InputError", "UsageError"]


class CamlightError(ValueError):
    """Base class of every error that camlight raises for bad input.

    Its message is one line that names what is wrong (the file, the option, the value and what
    was expected), ready for stderr as it is.

    Parameters
    ----------
    message : what is wrong, for a reader.
    param : the parameter (or dataclass field) at fault, by its library name, or a tuple of
        them when the fault is their combination; ``str(error)`` is then
        ``"{param}: {message}"`` (``"engine=unity, format=cube: ..."`` with `value`).
    value : the value shown after each name (one per name), or None.

    Attributes
    ----------
    exit_code : the command line's exit status for it (1: unusable input, 2: bad usage).

    Examples
    --------
    >>> str(UsageError("expected a rate >= 0, got -1", param="write_hz"))
    'write_hz: expected a rate >= 0, got -1'
    >>> str(InputError("permission denied", param="out_dir", value="/x"))
    'out_dir=/x: permission denied'
    """

    exit_code = 1

    def __init__(self, message: str = "", *, param: str | tuple[str, ...] | None = None,
                 value: object = None):
        super().__init__(message)
        self.message = message
        self.param = param
        self.value = value

    @property
    def params(self) -> list[tuple[str, object]]:
        """[(name, value or None), ...] of the parameters at fault; [] when none is named."""
        if self.param is None:
            return []
        names = (self.param,) if isinstance(self.param, str) else tuple(self.param)
        if self.value is None:
            values: tuple = (None,) * len(names)
        else:
            values = tuple(self.value) if len(names) > 1 else (self.value,)
        return list(zip(names, values))

    def __str__(self) -> str:
        pairs = self.params
        if not pairs:
            return self.message
        head = ", ".join(n if v is None else f"{n}={v}" for n, v in pairs)
        return f"{head}: {self.message}"


class InputError(CamlightError):
    """A file, frame or map that cannot be used (missing, corrupt, wrong shape, NaN): exit 1."""

    exit_code = 1


class UsageError(CamlightError):
    """An argument that is impossible (a field of view of 0, an unknown mode): exit 2."""

    exit_code = 2
