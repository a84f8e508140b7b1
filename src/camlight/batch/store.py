"""Inputs and results of a batch run: which files, their content hashes, what is done.

A batch run's output folder is also its cache: every finished item leaves a record
``items/<key>.json`` (and, for some commands, ``items/<key>.npz``), written atomically when the
item completes. The key is a hash of the command, its settings and the input file's content, so
that a rerun of the same command skips every item already done (wherever the file now lives),
and a changed setting or a changed file is computed again. Failed items leave no record: they
are tried again on the next run.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io import atomic_write, content_digest, make_out_folder, write_json

__all__ = ["Item", "ResultStore", "content_digest", "find_inputs", "STORE_VERSION"]

#: bumped when the records' meaning changes, so that old records are not taken as done
STORE_VERSION = 1
_GLOB_CHARS = set("*?[")
LIST_SUFFIXES = (".txt", ".lst", ".list")


def find_inputs(specs: list[str], suffixes: tuple[str, ...]) -> list[Path]:
    """The files named by `specs`, in order, each once.

    Each spec is a folder (its files with one of `suffixes`, sorted), a glob pattern (quoted
    on the shell: ``'panos/*.exr'``, ``'**'`` recursive), a list file (.txt/.lst/.list: one
    path a line, relative to the list file; blank lines and ``#`` comments skipped), or a file.

    Parameters
    ----------
    specs : folders, patterns, list files or files, as given on the command line.
    suffixes : lower-case file suffixes a folder or pattern selects (e.g. (".exr", ".hdr")).

    Returns
    -------
    list of Path : in spec order, a file named twice (after resolving) kept the first time.

    Raises
    ------
    InputError
        For a spec that names nothing: a pattern or folder without such files, an empty or
        unreadable list file, a missing path.
    """
    out: list[Path] = []
    for spec in specs:
        out += _spec_paths(spec, suffixes)
    return _first_of_each(out)


def _spec_paths(spec: str, suffixes: tuple[str, ...]) -> list[Path]:
    """The files one spec of `find_inputs` names, in its order."""
    path = Path(spec)
    if any(c in spec for c in _GLOB_CHARS) and not path.exists():
        return _pattern_files(spec, suffixes)
    if path.is_dir():
        return _folder_files(spec, path, suffixes)
    if path.is_file() and path.suffix.lower() in LIST_SUFFIXES:
        return _list_file_paths(spec, path)
    if path.exists():
        return [path]
    raise InputError(f"{spec}: no such file, folder or matching pattern")


def _pattern_files(spec: str, suffixes: tuple[str, ...]) -> list[Path]:
    """The files a glob pattern matches with one of `suffixes`, sorted (``**`` recursive)."""
    found = sorted(Path(p) for p in glob.glob(spec, recursive=True)
                   if Path(p).is_file() and Path(p).suffix.lower() in suffixes)
    if not found:
        raise InputError(f"{spec}: the pattern matches no {'/'.join(suffixes)} file")
    return found


def _folder_files(spec: str, path: Path, suffixes: tuple[str, ...]) -> list[Path]:
    """A folder's files with one of `suffixes`, sorted (not its subfolders')."""
    found = sorted(p for p in path.iterdir() if p.is_file() and p.suffix.lower() in suffixes)
    if not found:
        raise InputError(f"{spec}: no {'/'.join(suffixes)} files in this folder")
    return found


def _list_file_paths(spec: str, path: Path) -> list[Path]:
    """The paths a list file names, one a line, relative to the list file's folder; blank
    lines and ``#`` comments skipped."""
    try:
        lines = path.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{spec}: cannot read this list file ({exc})") from None
    entries = [ln.strip() for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    if not entries:
        raise InputError(f"{spec}: the list file names no input")
    return [p if p.is_absolute() else path.parent / p for p in map(Path, entries)]


def _first_of_each(paths: list[Path]) -> list[Path]:
    """`paths` in order, a file named twice (after resolving) kept the first time."""
    seen: set[Path] = set()
    unique = []
    for p in paths:
        key = p.resolve()
        if key not in seen:
            seen.add(key)
            unique.append(p)
    return unique



@dataclass(frozen=True)
class Item:
    """One input of a batch run.

    Attributes
    ----------
    index : its position among the inputs (results are reported in this order).
    path : the input file.
    name : a short name, unique in the run (the stem, or stem-digest where two inputs share a
        stem).
    digest : SHA-256 of its content ("" if unreadable).
    key : the record key (command, settings, content).
    error : why it cannot be read, if so ("" otherwise).
    """

    index: int
    path: Path
    name: str
    digest: str
    key: str
    error: str = ""


class ResultStore:
    """The output folder of a batch run: item records, the hash cache, the final report.

    Parameters
    ----------
    folder : the output folder (created with its ``items/`` folder).
    command : the batch command's name (part of every record key).
    settings : the command's settings, JSON-ready (part of every record key).

    Raises
    ------
    InputError
        If `folder` exists and is not a folder.
    """

    def __init__(self, folder: str | os.PathLike, command: str, settings: dict):
        self.folder = Path(folder)
        self.items_dir = self.folder / "items"
        self.command = command
        self.settings = settings
        self._settings_text = json.dumps({"command": command, "settings": settings,
                                          "version": STORE_VERSION}, sort_keys=True)
        if self.folder.exists() and not self.folder.is_dir():
            raise InputError(f"{self.folder}: exists and is not a folder")
        self.items_dir.mkdir(parents=True, exist_ok=True)
        self.duplicates: list[tuple[Path, Path]] = []  # (input, the earlier one it repeats)

    # -- inputs ----------------------------------------------------------------------------

    def items(self, paths: list[Path]) -> list[Item]:
        """Items for `paths`: content hashed (a hash cache keyed by path, size and mtime keeps
        reruns from reading every file again), names made unique, keys derived.

        A file whose content repeats an earlier one's is left out and listed in
        ``duplicates`` as (input, the earlier one).

        Parameters
        ----------
        paths : the inputs (`find_inputs`).

        Returns
        -------
        list of Item : in input order, indexed from 0; an unreadable file gets its ``error``.
        """
        digests, errors = self._digests(paths)
        keep = self._first_of_each_content(paths, digests, errors)
        stems = [p.stem for p, _, _ in keep]
        out = []
        for i, (p, d, e) in enumerate(keep):
            name = p.stem if stems.count(p.stem) == 1 else f"{p.stem}-{(d or str(i))[:8]}"
            key = hashlib.sha256((self._settings_text + "|" + (d or str(p))).encode()) \
                .hexdigest()[:32]
            out.append(Item(i, p, name, d, key, e))
        return out

    def _digests(self, paths: list[Path]) -> tuple[list[str], list[str]]:
        """Each path's content digest ("" where it cannot be read) and its error ("" where it
        can), through the hash cache (hashes.json: path, size and mtime -> digest), which is
        written back."""
        cache_path = self.folder / "hashes.json"
        try:
            cache = json.loads(cache_path.read_text()) if cache_path.exists() else {}
        except (OSError, ValueError):
            cache = {}
        digests, errors = [], []
        for p in paths:
            try:
                st = p.stat()
                stamp = f"{p.resolve()}|{st.st_size}|{st.st_mtime_ns}"
                digest = cache.get(stamp) or content_digest(p)
                cache[stamp] = digest
                digests.append(digest)
                errors.append("")
            except (OSError, InputError) as exc:
                digests.append("")
                errors.append(str(exc) if isinstance(exc, InputError)
                              else f"{p}: cannot be read ({exc.strerror or exc})")
        write_json(cache_path, cache)
        return digests, errors

    def _first_of_each_content(self, paths: list[Path], digests: list[str],
                               errors: list[str]) -> list[tuple[Path, str, str]]:
        """(path, digest, error) of each input whose content came no earlier; the others go
        into ``duplicates`` as (input, the earlier one)."""
        # a file whose content came earlier is the same item: computed once, reported once
        first: dict[str, Path] = {}
        self.duplicates = []
        keep = []
        for p, d, e in zip(paths, digests, errors):
            if d and d in first:
                self.duplicates.append((p, first[d]))
                continue
            if d:
                first[d] = p
            keep.append((p, d, e))
        return keep

    # -- records ---------------------------------------------------------------------------

    def _json(self, key: str) -> Path:
        return self.items_dir / f"{key}.json"

    def _npz(self, key: str) -> Path:
        return self.items_dir / f"{key}.npz"

    def done(self, item: Item) -> dict | None:
        """The record of `item` if it finished in an earlier run (its files intact), else None.

        Parameters
        ----------
        item : the item.

        Returns
        -------
        dict or None : the record (status "ok"), or None when it is missing, unreadable, not
            ok, or an output or array file it names is gone.
        """
        path = self._json(item.key)
        if not path.exists():
            return None
        try:
            record = json.loads(path.read_text())
        except (OSError, ValueError):
            return None
        if record.get("status") != "ok":
            return None
        for out in record.get("outputs", []):  # files the task wrote itself must still be there
            if not (self.folder / out).exists():
                return None
        if record.get("has_arrays") and not self._npz(item.key).exists():
            return None
        return record

    def arrays(self, item: Item) -> dict[str, np.ndarray]:
        """The arrays a finished item kept (``items/<key>.npz``).

        Parameters
        ----------
        item : an item whose record says ``has_arrays``.

        Returns
        -------
        dict : name -> array.
        """
        with np.load(self._npz(item.key), allow_pickle=False) as z:
            return {k: z[k] for k in z.files}

    def record(self, item: Item, record: dict, arrays: dict | None = None) -> None:
        """Keep a finished item: its arrays first, then the record that says it is done.

        Both are written atomically; the record gains input, name, digest, index, command and
        has_arrays.

        Parameters
        ----------
        item : the item.
        record : the task's JSON-ready record (with "status": "ok" to count as done).
        arrays : name -> array to keep beside it, or None.
        """
        record = {**record, "input": str(item.path), "name": item.name, "digest": item.digest,
                  "index": item.index, "command": self.command,
                  "has_arrays": bool(arrays)}
        if arrays:
            atomic_write(self._npz(item.key), lambda tmp: _save_npz(tmp, arrays))
        write_json(self._json(item.key), record)


def _save_npz(tmp: str, arrays: dict) -> None:
    with open(tmp, "wb") as f:
        np.savez(f, **arrays)


def check_out_folder(folder: str | os.PathLike) -> Path:
    """The batch output folder, created; a clear error where it cannot be."""
    return make_out_folder(folder)
