"""The one cache helper: values built by key, the least recently used dropped beyond a size.

camlight keeps per-geometry precomputation (a camera's filter operator, the truth operator of a
panorama size, the seen samples of a mask) so that a frame costs only its own arithmetic; every
such cache is a `KeyedCache`. (Pure functions of hashable arguments use `functools.lru_cache`.)

What a first estimate needs and takes a second to build (the fast filter's camera operator) is
also kept on disk between runs (`persistent`): in the user's cache folder (platformdirs), or
``$CAMLIGHT_CACHE_DIR``; one ``.npz`` a value, keyed by its key text (camera, settings) and
camlight's and numpy's versions, written atomically, proven whole by a digest before it is
trusted, the least recently used dropped beyond `DISK_CACHE_LIMIT`. `use_disk_cache(False)`
(the command line's ``--no-cache``) turns it off.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import Generic, TypeVar

import numpy as np

from . import __version__
from .errors import InputError

__all__ = ["CACHE_DIR_ENV", "DISK_CACHE_LIMIT", "KeyedCache", "disk_cache_folder", "load_arrays",
           "persistent", "store_arrays", "use_disk_cache"]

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


# ----------------------------------------------------------------------------------------------
# the disk cache: what a first estimate needs, built once per camera and kept between runs

#: the environment variable that names the disk cache's folder (instead of the platform's)
CACHE_DIR_ENV = "CAMLIGHT_CACHE_DIR"

#: the most the disk cache keeps, in bytes; beyond it the least recently used files go
DISK_CACHE_LIMIT = 512 * 2**20

#: bumped when the layout of a cached file changes (the key carries it)
_FORMAT = 1

_disk_cache_enabled = True


def use_disk_cache(enabled: bool) -> None:
    """Turn the disk cache on or off for this process (`--no-cache` turns it off).

    Parameters
    ----------
    enabled : False: every value is built and nothing is read from or written to disk.
    """
    global _disk_cache_enabled
    _disk_cache_enabled = bool(enabled)


def disk_cache_folder() -> Path | None:
    """The disk cache's folder: ``$CAMLIGHT_CACHE_DIR``, else the platform's user cache folder
    for camlight (platformdirs: ``~/.cache/camlight`` on Linux); None while it is turned off.

    Returns
    -------
    Path or None
    """
    if not _disk_cache_enabled:
        return None
    named = os.environ.get(CACHE_DIR_ENV)
    if named:
        return Path(named).expanduser()
    import platformdirs  # only where a cache is read: `camlight --version` does not pay for it

    return Path(platformdirs.user_cache_dir("camlight", appauthor=False))


def _digest(arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 of the arrays' names, dtypes, shapes and bytes, in name order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _cache_path(folder: Path, kind: str, key: str) -> Path:
    return folder / f"{kind}-{hashlib.sha256(key.encode()).hexdigest()[:32]}.npz"


def _full_key(kind: str, key: str) -> str:
    return f"{kind}|format {_FORMAT}|camlight {__version__}|numpy {np.__version__}|{key}"


def load_arrays(kind: str, key: str) -> dict[str, np.ndarray] | None:
    """The arrays stored under (`kind`, `key`), or None: not stored, turned off, or a file that
    does not prove itself whole (unreadable, truncated, another key, a wrong digest) — such a
    file is never trusted, only rebuilt over.

    Parameters
    ----------
    kind : what is stored (a file name prefix, e.g. "fast-operator").
    key : the text that fixes the value (camera, settings); camlight's and numpy's versions are
        added to it.

    Returns
    -------
    dict of name -> numpy.ndarray, or None.
    """
    folder = disk_cache_folder()
    if folder is None:
        return None
    full = _full_key(kind, key)
    path = _cache_path(folder, kind, full)
    try:
        with np.load(path, allow_pickle=False) as stored:
            arrays = {name: stored[name] for name in stored.files}
    except FileNotFoundError:
        return None
    except Exception:  # truncated or corrupt (zipfile, numpy's format, OS errors): rebuilt
        return None
    stored_key = arrays.pop("__key__", None)
    stored_digest = arrays.pop("__digest__", None)
    if stored_key is None or stored_digest is None or str(stored_key) != full \
            or str(stored_digest) != _digest(arrays):
        return None
    with contextlib.suppress(OSError):
        os.utime(path)  # its use is its age: the least recently used go first
    return arrays


def store_arrays(kind: str, key: str, arrays: dict[str, np.ndarray]) -> Path | None:
    """Keep `arrays` under (`kind`, `key`), written atomically (another process reading or
    writing the same file at once sees the old file or the new one, whole), then drop the least
    recently used files beyond `DISK_CACHE_LIMIT`. A folder that cannot be written is no error:
    the value is simply built again next time.

    Parameters
    ----------
    kind, key : as for `load_arrays`.
    arrays : name -> numpy array (no object arrays).

    Returns
    -------
    Path or None : the file written; None when the cache is off or could not be written.
    """
    from .io import atomic_write  # local: cycle (io imports the pipeline's modules)

    folder = disk_cache_folder()
    if folder is None:
        return None
    full = _full_key(kind, key)
    path = _cache_path(folder, kind, full)
    payload = dict(arrays, __key__=np.array(full), __digest__=np.array(_digest(arrays)))

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            np.savez(f, **payload)
    try:
        atomic_write(path, write)
    except (InputError, OSError):
        return None
    _evict(folder, keep=path)
    return path


def _evict(folder: Path, keep: Path, limit: int | None = None) -> None:
    """Remove the least recently used cache files until the rest fit `limit` bytes."""
    limit = DISK_CACHE_LIMIT if limit is None else limit
    files = []
    for entry in folder.glob("*.npz"):
        with contextlib.suppress(OSError):
            st = entry.stat()
            files.append((st.st_mtime, st.st_size, entry))
    total = sum(size for _, size, _ in files)
    for _, size, entry in sorted(files, key=lambda f: f[0]):
        if total <= limit:
            break
        if entry == keep:
            continue
        with contextlib.suppress(OSError):
            entry.unlink()  # another process may have removed it first
        total -= size


def persistent(kind: str, key: str, build: Callable[[], V],
               pack: Callable[[V], dict[str, np.ndarray]],
               unpack: Callable[[dict[str, np.ndarray]], V]) -> V:
    """A value kept on disk between runs: `unpack` of the stored arrays, or `build()` (then
    stored as `pack(value)`). A stored file that does not unpack is rebuilt over.

    Parameters
    ----------
    kind, key : as for `load_arrays`.
    build : makes the value.
    pack : the value as named arrays.
    unpack : the value from its arrays (raises KeyError, ValueError or TypeError when they
        are not its layout).

    Returns
    -------
    The value: the same whether it was read or built (arrays are stored bit for bit).
    """
    arrays = load_arrays(kind, key)
    if arrays is not None:
        try:
            return unpack(arrays)
        except (KeyError, ValueError, TypeError, IndexError):
            pass
    value = build()
    store_arrays(kind, key, pack(value))
    return value
