"""The package's data files (the demo panorama, the learned prior's file) and a file's
SHA-256.
"""

from __future__ import annotations

import hashlib
import os
from importlib import resources
from typing import TYPE_CHECKING

from ..errors import InputError

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

__all__ = [
    "DEMO_PANORAMA_FILE",
    "PRIOR_FILE",
    "content_digest",
    "data_file",
]

#: the shipped LightingPrior's file among the package data (how it was made: its README.md)
PRIOR_FILE = "lighting_prior.npz"
#: the demo panorama among the package data (CC0; `camlight demo`, ``sim:demo``)
DEMO_PANORAMA_FILE = "pmndrs_apartment.exr"


def content_digest(path: str | os.PathLike) -> str:
    """SHA-256 (hex) of a file's content, read in 1 MiB blocks.

    Parameters
    ----------
    path : the file.

    Returns
    -------
    str : 64 hex digits.

    Raises
    ------
    InputError
        If the file cannot be read.
    """
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    return h.hexdigest()


def data_file(name: str) -> "Traversable":
    """A file of the package's data folder, camlight/data (what each is: its README.md): the
    one place the package data is looked up.

    Parameters
    ----------
    name : the file's name, e.g. ``pmndrs_apartment.exr``.

    Returns
    -------
    importlib.resources.abc.Traversable : the file (a Path in a source tree or an unpacked
        install; `importlib.resources.as_file` gives a real path in every case).
    """
    return resources.files("camlight") / "data" / name
