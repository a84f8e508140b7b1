"""Finding and reading the ground-truth panoramas: a folder's .exr / .hdr lat-long maps,
each checked, and the truth copy the protocol computes on (`PanoramaTruth`)."""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from pathlib import Path

from ..envmap import EnvMap, read_panorama
from ..errors import InputError
from .truth import TRUTH_ROWS

__all__ = ["PANORAMA_SUFFIXES", "PanoramaTruth", "find_panoramas", "load_panorama"]


PANORAMA_SUFFIXES = (".exr", ".hdr")


def find_panoramas(folder: str | Path) -> list[Path]:
    """The .exr and .hdr files of a folder, sorted; a clear error for a bad folder.

    Parameters
    ----------
    folder : the folder (not searched recursively; the suffix matched in any case).

    Returns
    -------
    list of pathlib.Path : the panorama files, sorted by path.

    Raises
    ------
    InputError : no such folder, not a folder, no .exr/.hdr file in it, or a name with a
        panorama's suffix that is no file (a FIFO, a socket, a device, a symbolic link to
        nothing, a folder): it is named rather than skipped without a word.
    """
    folder = Path(folder)
    if not folder.exists():
        raise InputError(f"{folder}: no such folder")
    if not folder.is_dir():
        raise InputError(f"{folder}: not a folder (expected a folder of .exr/.hdr panoramas)")
    named = sorted(p for p in folder.iterdir() if p.suffix.lower() in PANORAMA_SUFFIXES)
    for p in named:
        if not p.is_file():
            raise InputError(f"{p}: {_what_it_is(p)}, not a panorama file; move it out of the "
                             f"folder")
    files = [p for p in named if p.is_file()]
    if not files:
        raise InputError(f"{folder}: no .exr or .hdr panoramas in this folder")
    return files


def _what_it_is(p: Path) -> str:
    """What a name that is no regular file is, in words (`find_panoramas`' error)."""
    if p.is_symlink() and not p.exists():
        return f"a symbolic link to {os.readlink(p)}, which does not exist"
    mode = p.stat().st_mode
    return ("a FIFO (named pipe)" if stat.S_ISFIFO(mode) else "a folder"
            if stat.S_ISDIR(mode) else "a socket" if stat.S_ISSOCK(mode)
            else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
            else "not a regular file")


def load_panorama(path: str | Path) -> EnvMap:
    """A lat-long panorama from .exr/.hdr, checked: 2:1-ish, finite, not all black
    (`camlight.envmap.read_panorama`).

    Parameters
    ----------
    path : the .exr or .hdr file.

    Returns
    -------
    EnvMap : "latlong", (H, W, 3) float32 linear RGB (centre +z, docs/conventions.md).

    Raises
    ------
    InputError : an unreadable or corrupt file, a shape that is not a panorama, or all black.
    """
    return read_panorama(path)


@dataclass(frozen=True, eq=False)
class PanoramaTruth:
    """A panorama and the downsampled copy its truth is computed on.

    Attributes
    ----------
    name : the file's stem (the panorama's name in rows and pictures).
    full : the panorama as read, lat-long linear RGB: what the simulated webcam sees.
    small : the area-correct lat-long copy of at most `TRUTH_ROWS` rows (`full` itself when it
        is no larger): what the truth is computed on.
    """

    name: str
    full: EnvMap
    small: EnvMap

    @classmethod
    def load(cls, path: str | Path, truth_rows: int = TRUTH_ROWS) -> "PanoramaTruth":
        """Read a panorama and make its truth copy.

        Parameters
        ----------
        path : the .exr or .hdr lat-long file (`load_panorama` checks it).
        truth_rows : rows of the truth copy (`EnvMap.convert` to lat-long, area-correct);
            a panorama with no more rows is kept as it is.

        Returns
        -------
        PanoramaTruth : name, full map and truth copy.
        """
        full = load_panorama(path)
        small = full if full.shape[0] <= truth_rows else full.convert("latlong", truth_rows)
        return cls(Path(path).stem, full, small)
