"""The one cache helper: values built by key, the least recently used dropped beyond a size.

camlight keeps per-geometry precomputation (a camera's filter operator, the truth operator of a
panorama size, the seen samples of a mask) so that a frame costs only its own arithmetic; every
such cache is a `KeyedCache`. (Pure functions of hashable arguments use `functools.lru_cache`.)

What must outlive the process (the fast filter's camera operators) is kept on disk by
`camlight._diskcache`.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

__all__ = ["KeyedCache"]

V = TypeVar("V")


class KeyedCache(Generic[V]):
    """The last `maxsize` values by key, each built once by `get(key, build)`.

    Thread-safe: a value is built outside the lock (two threads asking at once may both build
    it; the first one stored is kept), so a slow build never blocks other keys. A copy
    pickled to another process starts empty.

    Parameters
    ----------
    maxsize : how many values are kept (>= 1).

    Raises
    ------
    ValueError
        If `maxsize` < 1.

    Examples
    --------
    >>> cache = KeyedCache(maxsize=2)
    >>> cache.get("a", lambda: 1), cache.get("b", lambda: 2), cache.get("a", lambda: 99)
    (1, 2, 1)
    >>> cache.get("c", lambda: 3); "b" in cache, "a" in cache
    3
    (False, True)
    """

    def __init__(self, maxsize: int):
        if maxsize < 1:
            raise ValueError(f"maxsize must be >= 1, got {maxsize}")
        self.maxsize = int(maxsize)
        self._items: OrderedDict[Hashable, V] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Hashable, build: Callable[[], V]) -> V:
        """The value of `key`, built by `build()` if it is not kept; now the most recent.

        Parameters
        ----------
        key : any hashable key.
        build : makes the value (called without the lock held).

        Returns
        -------
        The kept value (another thread's, if it stored one first).
        """
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        value = build()
        with self._lock:
            value = self._items.setdefault(key, value)
            self._items.move_to_end(key)
            while len(self._items) > self.maxsize:
                self._items.popitem(last=False)
        return value

    def __getstate__(self) -> dict:  # a copy sent to another process starts empty
        return {"maxsize": self.maxsize}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["maxsize"])

    def __contains__(self, key: Hashable) -> bool:
        with self._lock:
            return key in self._items

    def __len__(self) -> int:
        return len(self._items)

    def clear(self) -> None:
        """Drop every value."""
        with self._lock:
            self._items.clear()
