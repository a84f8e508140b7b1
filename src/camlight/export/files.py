"""The files of camlight's exports: folders of cube faces and GGX levels, and glTF scenes,
written all or nothing on camlight.io's atomic writers (`io.write_folder`, `io.atomic_write`);
what goes into them is computed by `camlight.export.forms`.

A folder of faces (``camlight export --format cube-faces`` or ``ggx-mips``) holds six images
per level, ``<face>.<ext>`` or ``m<level>_<face>.<ext>`` for face in px nx py ny pz nz and ext
exr (float32) or hdr (RGBE), and a ``manifest.json`` marked with `forms.EXPORT_GENERATOR`.
`check_export_folder` admits a new or empty folder or an earlier camlight export only, before
any work; `write_directory` stages the files in a temporary folder inside the target and moves
them in one by one, the manifest last, then removes the earlier export's files that the new
one did not write: a failure leaves the folder as it was, and nothing an export did not write
is ever replaced or deleted.

A glTF scene (`forms.gltf_document`) is written as .gltf (the JSON) or .glb (the binary
container with one JSON chunk) by `write_gltf`.
"""

from __future__ import annotations

import json
import os
import re
import struct
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from .._checks import choose
from ..envmap import EnvMap
from ..errors import UsageError
from ..io import TEMP_PREFIX, atomic_write, json_text, write_folder, write_hdr_image, write_json
from ..projections import FACE_NAMES, strip_to_faces
from .forms import EXPORT_GENERATOR

__all__ = [
    "MANIFEST",
    "check_export_folder",
    "write_cube_folder",
    "write_directory",
    "write_faces",
    "write_ggx_folder",
    "write_gltf",
    "write_manifest",
]

#: the manifest's file name: the marker of a folder of faces, moved in last
MANIFEST = "manifest.json"
#: what an export folder may hold: its faces (m<level>_ for GGX levels), its manifest
_EXPORT_FILE = re.compile(r"^(m\d+_)?(px|nx|py|ny|pz|nz)\.(exr|hdr)$")


def _is_own_manifest(path: Path) -> bool:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):  # RecursionError: nested too deeply
        return False
    return isinstance(doc, dict) and (doc.get("generator") == EXPORT_GENERATOR or (
        doc.get("faces") == list(FACE_NAMES) and "orientation" in doc and "size" in doc))


def check_export_folder(path: str | os.PathLike, marker: str = MANIFEST) -> Path:
    """Raise `UsageError` unless `path` may receive an export folder: it does not exist, is an
    empty folder, or is an earlier camlight export (its `marker` is camlight's and every file
    in it is one an export writes). Called before any work: nothing the export did not write
    is ever replaced or deleted.

    Parameters
    ----------
    path : str or os.PathLike, the export folder to be.
    marker : str, the file name of the manifest that marks a camlight export.

    Returns
    -------
    pathlib.Path : `path`, checked.

    Raises
    ------
    UsageError
        Where `path` is a file, or a folder that holds anything but an earlier export's files.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UsageError(f"{path}: exists and is not a folder")
    if not path.is_dir():
        return path
    entries = [e for e in path.iterdir() if not e.name.startswith(TEMP_PREFIX)]
    if not entries:
        return path
    if not (path / marker).is_file() or not _is_own_manifest(path / marker):
        raise UsageError(f"{path}: a folder that holds other files (not a camlight export); "
                         "give a new or empty folder")
    foreign = [e.name for e in entries if e.name != marker
               and not (e.is_file() and not e.is_symlink() and _EXPORT_FILE.match(e.name))]
    if foreign:
        raise UsageError(f"{path}: an earlier export, but it also holds {foreign[0]!r}"
                         f"{f' and {len(foreign) - 1} more' if len(foreign) > 1 else ''}, "
                         "which an export did not write; give a new or empty folder")
    return path


def write_directory(path: str | os.PathLike, fill: Callable[[Path], None],
                    marker: str = MANIFEST) -> Path:
    """Call `fill(tmpdir)` on a fresh temporary folder, then move its files into `path`.

    `path` must pass `check_export_folder` (new, empty, or an earlier export): a folder of other
    files is never touched. The temporary folder is made inside `path`, so that every move stays
    on its filesystem (a mount point, a symlink to another disk); the files move in one by one
    (each atomic, the marker last), then the earlier export's files that the new one did not
    write are removed. A failure leaves `path` as it was.

    Parameters
    ----------
    path : str or os.PathLike, the export folder.
    fill : callable, fill(tmpdir: pathlib.Path) writes the export's files into the temporary
        folder (the marker among them).
    marker : str, the manifest's file name, moved in last.

    Returns
    -------
    pathlib.Path : `path`.

    Raises
    ------
    UsageError
        Where `path` may not receive an export (`check_export_folder`).
    """
    path = check_export_folder(path, marker)
    write_folder(path, fill, last=marker, shared_permissions=True,
                 stale=lambda name: name == marker or bool(_EXPORT_FILE.match(name)))
    return path


def write_faces(folder: Path, faces: dict[str, np.ndarray], ext: str, prefix: str = "") -> list[Path]:
    """Write six cube faces as images named ``<prefix><face>.<ext>``, px nx py ny pz nz.

    Parameters
    ----------
    folder : pathlib.Path, an existing folder (usually `write_directory`'s temporary one).
    faces : dict of str to numpy.ndarray, {"px", ..., "nz": (N, N, 3)} float linear RGB, each
        written as it is (top row first as stored).
    ext : str, "exr" (float32) or "hdr" (RGBE); a leading dot is dropped.
    prefix : str, put before each face name (``m<level>_`` for GGX levels).

    Returns
    -------
    list of pathlib.Path : the six files written, in `FACE_NAMES` order.

    Raises
    ------
    UsageError
        For another extension.
    """
    ext = choose(ext.lstrip("."), ("exr", "hdr"), "ext")
    return [write_hdr_image(folder / f"{prefix}{name}.{ext}", faces[name]) for name in FACE_NAMES]


def write_manifest(folder: Path, obj: dict) -> Path:
    """Write a folder's manifest, ``<folder>/manifest.json`` (`MANIFEST`), atomically.

    Parameters
    ----------
    folder : pathlib.Path, an existing folder (usually `write_directory`'s temporary one).
    obj : dict, the manifest (`forms.describe_cube_export`, `forms.describe_ggx_export`).

    Returns
    -------
    pathlib.Path : the file written.

    Raises
    ------
    InputError
        For a manifest with NaN or infinite numbers (`camlight.io.write_json`).
    """
    return write_json(folder / MANIFEST, obj)


def write_cube_folder(path: str | os.PathLike, faces: dict[str, np.ndarray], ext: str,
                      manifest: dict) -> Path:
    """Write a folder of six cube faces ``<face>.<ext>`` and its manifest, all or nothing
    (`write_directory`).

    Parameters
    ----------
    path : str or os.PathLike, the export folder: new, empty or an earlier export
        (`check_export_folder`).
    faces : dict of str to numpy.ndarray, {"px", ..., "nz": (N, N, 3)} float linear RGB, each
        written as it is (`write_faces`).
    ext : str, "exr" or "hdr".
    manifest : dict, the folder's manifest (`forms.describe_cube_export`).

    Returns
    -------
    pathlib.Path : `path`.

    Raises
    ------
    UsageError
        Where `path` may not receive an export, or for another extension.
    """
    def fill(tmp: Path) -> None:
        write_faces(tmp, faces, ext)
        write_manifest(tmp, manifest)
    return write_directory(path, fill)


def write_ggx_folder(path: str | os.PathLike, mips: Sequence[EnvMap], ext: str,
                     manifest: dict) -> Path:
    """Write a folder of GGX levels, six faces ``m<level>_<face>.<ext>`` per level, and its
    manifest, all or nothing (`write_directory`).

    Parameters
    ----------
    path : str or os.PathLike, the export folder: new, empty or an earlier export
        (`check_export_folder`).
    mips : sequence of EnvMap, the cube maps of the levels, level 0 first (as
        `forms.ggx_prefilter` gives them).
    ext : str, "exr" or "hdr".
    manifest : dict, the folder's manifest (`forms.describe_ggx_export`).

    Returns
    -------
    pathlib.Path : `path`.

    Raises
    ------
    UsageError
        Where `path` may not receive an export, or for another extension.
    """
    def fill(tmp: Path) -> None:
        for k, level in enumerate(mips):
            write_faces(tmp, strip_to_faces(level.data), ext, prefix=f"m{k}_")
        write_manifest(tmp, manifest)
    return write_directory(path, fill)


# -- glTF 2.0 with KHR_lights_punctual ------------------------------------------------------------

def write_gltf(path: str | os.PathLike, doc: dict, *, atomic: bool = True) -> Path:
    """Write a glTF document as .gltf (JSON) or .glb (binary container, one JSON chunk);
    `atomic=False` writes `path` directly (already a temporary).

    Parameters
    ----------
    path : str or os.PathLike, the file to write, ending in .gltf or .glb.
    doc : dict, a glTF document (as `gltf_document` gives it).
    atomic : bool, write through a temporary file and rename (default), or write `path`
        directly.

    Returns
    -------
    pathlib.Path : `path`.

    Raises
    ------
    UsageError
        For another extension.
    InputError
        For a document with NaN or infinite numbers (`camlight.io.json_text`).
    """

    def put(path: Path, write: Callable[[str], None]) -> Path:
        if atomic:
            return atomic_write(path, write)
        write(str(path))
        return path

    path = Path(path)
    ext = path.suffix.lower()
    text = json_text(doc, path)
    if ext == ".gltf":
        return put(path, lambda tmp: Path(tmp).write_text(text + "\n"))
    if ext == ".glb":
        body = text.encode("utf-8")
        body += b" " * (-len(body) % 4)
        blob = (struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(body))
                + struct.pack("<I4s", len(body), b"JSON") + body)
        return put(path, lambda tmp: Path(tmp).write_bytes(blob))
    raise UsageError(f"{path}: expected a .gltf or .glb file name, got {ext or 'no extension'!r}")
