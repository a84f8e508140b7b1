"""The disk cache: what a first estimate needs and takes a second to build (the fast filter's
camera operator, the mirror ball's solid angles), built once per camera and kept between runs.

One ``.npz`` a value in the user's cache folder (platformdirs' ``user_cache_dir``, e.g.
``~/.cache/camlight``) or ``$CAMLIGHT_CACHE_DIR``, named by a hash of its key: the key text
(camera, settings) plus camlight's and numpy's versions and the file layout's. Written
atomically through `camlight.io` (two processes starting at once both build and the last
rename wins; a reader sees a whole file or none), proven whole by a digest before it is
trusted (a truncated or damaged file is rebuilt over), the least recently used files dropped
beyond `DISK_CACHE_LIMIT`. `use_disk_cache(False)` (the command line's ``--no-cache``) turns it
off. In-process caches are `camlight._cache.KeyedCache`.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import numpy as np

from ._version import __version__
from .errors import InputError
from .io import atomic_write

__all__ = ["CACHE_DIR_ENV", "DISK_CACHE_LIMIT", "disk_cache_folder", "load_arrays", "persistent",
           "store_arrays", "use_disk_cache"]

V = TypeVar("V")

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
    except Exception:  # missing, truncated or corrupt (zipfile, numpy's format, OS errors): rebuilt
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
