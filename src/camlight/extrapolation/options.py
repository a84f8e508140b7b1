"""A fill's options: `FillOption` (one option a fill declares: its name, default and check) and
`FillOptions` (the checked values an `Extrapolation` carries, immutable, for the named fill
alone to read).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Callable

from ..errors import UsageError

__all__ = [
    "FillOption",
    "FillOptions",
    "read_options",
]


@dataclass(frozen=True)
class FillOption:
    """One option a fill takes (`Fill.options`).

    Attributes
    ----------
    name : the option's name, a keyword of the fill's constructor.
    default : its value when the spec gives none.
    check : the value given -> the value kept (checked, made hashable), raising `UsageError`
        for a bad one; None keeps the value as given.
    compare : False for a large object (a learned model) kept out of the spec's equality,
        hash and repr.
    """

    name: str
    default: object = None
    check: Callable[[object], object] | None = None
    compare: bool = True


class FillOptions(Mapping):
    """A fill's checked options by name (made by `read_options`), immutable: equal, hashed and
    shown by the options whose `FillOption.compare` is true only.

    Parameters
    ----------
    values : the options by name.
    hidden : the names kept out of equality, hash and repr.

    Examples
    --------
    >>> opts = FillOptions({"rgb": (0.5, 0.5, 0.5), "model": object()}, hidden=("model",))
    >>> opts, opts == FillOptions({"rgb": (0.5, 0.5, 0.5), "model": None}, hidden=("model",))
    (FillOptions(rgb=(0.5, 0.5, 0.5)), True)
    >>> sorted(opts)
    ['model', 'rgb']
    """

    def __init__(self, values: Mapping[str, object] | None = None, hidden=()):
        self._values = dict(values or {})
        self._hidden = frozenset(hidden)

    def __getitem__(self, name: str) -> object:
        return self._values[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def _shown(self, hidden: frozenset = frozenset()) -> dict:
        hidden = hidden | self._hidden
        return {k: v for k, v in self._values.items() if k not in hidden}

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Mapping):
            return NotImplemented
        hidden = self._hidden | getattr(other, "_hidden", frozenset())
        return self._shown(hidden) == {k: v for k, v in other.items() if k not in hidden}

    def __hash__(self) -> int:
        return hash(frozenset(self._shown().items()))

    def __repr__(self) -> str:
        return f"FillOptions({', '.join(f'{k}={v!r}' for k, v in self._shown().items())})"

    def __copy__(self) -> "FillOptions":  # immutable: a copy is the object itself
        return self

    def __deepcopy__(self, memo) -> "FillOptions":  # (dataclasses.asdict deep-copies fields)
        return self


def read_options(fill_name: str, declared: tuple[FillOption, ...], given) -> FillOptions:
    """The options of fill `fill_name` from those `given`: each declared one checked, the rest
    its default; an option it does not declare is refused.

    Parameters
    ----------
    fill_name : the fill's name (for the messages).
    declared : the fill's `FillOption`s.
    given : a mapping of option names to values (a `FillOptions` or a dict), or None.

    Returns
    -------
    FillOptions : every declared option, in the declared order.

    Raises
    ------
    UsageError
        If `given` is not a mapping, names an option the fill does not take, or a check
        refuses a value.
    """
    if given is None:
        given = {}
    if not isinstance(given, Mapping):
        raise UsageError(f"the options of fill {fill_name!r} must be a mapping of option names "
                         f"to values, got {type(given).__name__} {given!r}")
    names = [opt.name for opt in declared]
    unknown = [k for k in given if k not in names]
    if unknown:
        raise UsageError(f"fill {fill_name!r} takes no option {unknown[0]!r}; it takes "
                         f"{', '.join(map(repr, names)) if names else 'none'}")
    values = {}
    for opt in declared:
        value = given.get(opt.name, opt.default)
        values[opt.name] = opt.check(value) if opt.check is not None else value
    return FillOptions(values, hidden=[opt.name for opt in declared if not opt.compare])
