"""Writing files so that a reader never sees half of one: every write goes to a temporary
beside its target and is renamed into place (one file, several all or nothing, a whole
folder); the temporaries a killed process left; output and input paths checked before any
work.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from ..errors import InputError, UsageError
from .native import _native_note, native_stderr_captured

__all__ = [
    "TEMP_PREFIX",
    "atomic_write",
    "atomic_write_all",
    "check_readable",
    "check_writable",
    "clean_stale_temporaries",
    "make_out_folder",
    "write_folder",
]

#: every temporary file or folder camlight makes starts with this, then its process id
TEMP_PREFIX = ".camlight-tmp-"
_TEMP_NAME = re.compile(re.escape(TEMP_PREFIX) + r"(\d+)-")


def temp_prefix(name: str = "") -> str:
    """The prefix of a temporary of this process: `.camlight-tmp-<pid>-<name>.`"""
    return f"{TEMP_PREFIX}{os.getpid()}-{name}."


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, owned by someone else
        return True
    return True


def clean_stale_temporaries(folder: str | os.PathLike) -> int:
    """Remove the temporaries (files and folders named `.camlight-tmp-<pid>-...`) that a camlight
    process killed mid-write (SIGKILL, power loss) left in `folder`: those whose process is gone.
    Nothing else is touched.

    Parameters
    ----------
    folder : the folder to clean (not recursed into; an unreadable one is left alone).

    Returns
    -------
    int : how many were removed.
    """
    folder = Path(folder)
    removed = 0
    try:
        entries = list(folder.iterdir())
    except OSError:
        return 0
    for entry in entries:
        match = _TEMP_NAME.match(entry.name)
        if not match or _pid_alive(int(match.group(1))):
            continue
        try:
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()
            removed += 1
        except OSError:
            pass
    return removed


def _read_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: the permissions of a new file, as open() would give it (mkstemp alone gives 0600)
_FILE_MODE = 0o666 & ~_read_umask()


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> Path:
    """Call `write(tmp_path)` on a temporary file beside `path`, then rename it onto `path`.

    The file gets the permissions a plain open() would give it, so that readers running as
    other users see it too.

    Parameters
    ----------
    path : the file to write (its folder is created if needed).
    write : writes the content to the temporary path it is given.

    Returns
    -------
    Path : `path`.

    Raises
    ------
    InputError
        If the file cannot be written (`path` is then as it was).
    """
    return atomic_write_all([(path, write)])[0]


def atomic_write_all(items: Sequence[tuple[str | os.PathLike, Callable[[str], None]]]
                     ) -> list[Path]:
    """`atomic_write` for several files, all or nothing: every file is written to its temporary
    first, and only when all are complete are they renamed into place. A failure (a full disk,
    a codec's error) leaves every target as it was and raises `InputError` naming the file.

    Parameters
    ----------
    items : (path, write) pairs, as for `atomic_write`.

    Returns
    -------
    list of Path : the paths, in order.

    Raises
    ------
    InputError
        Naming the file that could not be written.
    """
    staged: list[tuple[Path, str]] = []
    try:
        for path, write in items:
            path = Path(path)
            tmp = _new_temporary(path)
            staged.append((path, tmp))
            _write_temporary(path, tmp, write)
        for path, tmp in staged:
            os.replace(tmp, path)
        done = [path for path, _ in staged]
        staged = []
        return done
    finally:
        for _, tmp in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)


def _new_temporary(path: Path) -> str:
    """A new empty temporary file beside `path` (its folder made first), to write `path` in."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=temp_prefix(path.stem), suffix=path.suffix,
                                   dir=path.parent)
    except OSError as exc:
        raise InputError(f"{path}: cannot be written ({exc.strerror or exc})") from None
    os.close(fd)
    return tmp


def _write_temporary(path: Path, tmp: str, write: Callable[[str], None]) -> None:
    """`write(tmp)`, the file then given open()'s permissions; any failure an InputError that
    names `path`, not its temporary (a full disk said so, a codec's silent error told by what
    the native code printed)."""
    try:
        with native_stderr_captured() as chatter:
            write(tmp)
        os.chmod(tmp, _FILE_MODE)
    except InputError as exc:  # named after the file, not its temporary
        raise InputError(str(exc).replace(tmp, str(path))) from None
    except OSError as exc:
        raise InputError(f"{path}: cannot be written ({exc.strerror or exc})") from None
    except Exception as exc:  # a codec's own error type (OpenEXR raises RuntimeError)
        text = " ".join(str(exc).replace(tmp, str(path)).split())[:160] or \
            type(exc).__name__
        if os.path.exists(tmp) and _disk_full(tmp):
            text = "no space left on the device"
        raise InputError(f"{path}: cannot be written ({text}"
                         f"{_native_note(chatter) if not str(exc).strip() else ''})"
                         ) from None


def _disk_full(tmp: str) -> bool:
    try:
        st = os.statvfs(os.path.dirname(tmp) or ".")
    except OSError:
        return False
    return st.f_bavail * st.f_frsize < (1 << 20)


def write_folder(path: str | os.PathLike, fill: Callable[[Path], None], *,
                 last: str | None = None, stale: Callable[[str], bool] | None = None,
                 shared_permissions: bool = False) -> list[Path]:
    """Write a folder's files all or nothing: the one folder writer (estimates, exports).

    `fill(tmp)` writes the files into a fresh temporary folder made inside `path` (so that
    every move stays on its filesystem); they then move into `path` one by one, each atomic,
    in name order with `last` (a marker file) last. Earlier files `stale(name)` selects that
    the new set did not write are removed after. A failure leaves `path` as it was (a folder
    this call made is removed again if still empty). With `shared_permissions` the files get
    the usual 0666 & ~umask instead of the 0600 of `atomic_write`'s temporaries.

    Parameters
    ----------
    path : the folder (created with its parents if needed).
    fill : writes the files into the temporary folder it is given (sub-folders are not
        moved).
    last : the name of the file to move last (a marker that the set is complete), or None.
    stale : selects the names of earlier files to remove when the new set lacks them, or None
        to remove nothing.
    shared_permissions : give the files 0666 & ~umask.

    Returns
    -------
    list of Path : the files written, in the order they moved.

    Raises
    ------
    InputError
        If `path` is a file or cannot be created, or `fill` fails with an `InputError` (its
        message names the file in `path`, not in the temporary).
    """
    path = Path(path)
    created = _make_folder(path)
    clean_stale_temporaries(path)
    umask = os.umask(0)
    os.umask(umask)
    tmp = None
    done = False
    try:
        tmp = Path(tempfile.mkdtemp(prefix=temp_prefix(), dir=path))
        try:
            fill(tmp)
        except InputError as exc:
            raise InputError(str(exc).replace(str(tmp), str(path))) from None
        written = _move_in(path, tmp, last, stale,
                           0o666 & ~umask if shared_permissions else None)
        done = True
        return written
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        if created and not done:
            try:
                path.rmdir()  # only if still empty
            except OSError:
                pass


def _make_folder(path: Path) -> bool:
    """`write_folder`'s folder made (with its parents) where it is not; whether it was not."""
    if path.exists() and not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder")
    created = not path.exists()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{path}: cannot create the folder ({exc.strerror or exc})") from None
    return created


def _move_in(path: Path, tmp: Path, last: str | None, stale: Callable[[str], bool] | None,
             mode: int | None) -> list[Path]:
    """The files of the filled temporary folder `tmp` moved into `path` (given `mode` unless
    None), in name order with `last` last; then the earlier files `stale` selects that the new
    set lacks removed. The files moved, in order."""
    new = sorted((f for f in tmp.iterdir() if f.is_file()),
                 key=lambda f: (f.name == last, f.name))
    if mode is not None:
        for file in new:
            os.chmod(file, mode)
    old = set() if stale is None else {e.name for e in path.iterdir()
                                        if e.name != tmp.name and stale(e.name)}
    written = []
    for file in new:
        os.replace(file, path / file.name)
        written.append(path / file.name)
    for name in sorted(old - {f.name for f in new}):
        (path / name).unlink(missing_ok=True)
    return written


def make_out_folder(folder: str | os.PathLike, param: str = "folder") -> Path:
    """The output folder `folder`, created with its parents if needed; a path that is a file,
    or a folder the system refuses to make, is one `UsageError` / `InputError` naming `param`
    and the path.

    Parameters
    ----------
    folder : the folder.
    param : the caller's name for the folder in messages (``"out_dir"``; the command line
        shows its flag instead).

    Returns
    -------
    Path : `folder`, existing.

    Raises
    ------
    UsageError
        If `folder` exists and is not a folder.
    InputError
        If it cannot be created.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise UsageError("exists and is not a folder", param=param, value=folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the folder ({exc.strerror or exc})", param=param,
                         value=folder) from None
    return folder


def check_writable(path: str | os.PathLike, kind: str = "file") -> Path:
    """Raise `InputError` unless `path` can be written as a "file", a "folder", or "either":
    checked before any work, so that a long run does not end by failing to write its result.

    Nothing is created: the nearest existing ancestor must be a writable folder.

    Parameters
    ----------
    path : the output path.
    kind : "file", "folder" or "either".

    Returns
    -------
    Path : `path`.

    Raises
    ------
    UsageError
        For an empty path.
    InputError
        If `path` is of the other kind, or its nearest existing ancestor is not a writable
        folder.
    """
    if str(path) == "":
        raise UsageError("an empty output path; give a file or folder name")
    path = Path(path)
    if kind == "folder" and path.exists() and not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder")
    if kind == "file" and path.is_dir():
        raise InputError(f"{path}: is a folder; expected a file name")
    parent = path if kind == "folder" else path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise InputError(f"{path}: cannot be created, {parent} is not a folder")
    if not os.access(parent, os.W_OK):
        raise InputError(f"{path}: no permission to write in {parent}")
    return path


def check_readable(path: Path) -> None:
    """Refuse a path that is not an existing file, before a reader opens it.

    Parameters
    ----------
    path : the file.

    Raises
    ------
    InputError
        If nothing is at `path`, or a folder or other non-file is.
    """
    if not path.exists():
        raise InputError(f"{path}: no such file")
    if not path.is_file():
        raise InputError(f"{path}: not a file")
