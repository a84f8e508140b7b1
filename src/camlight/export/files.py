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
container: a JSON chunk, and a BIN chunk for a document with a binary buffer) by
`write_gltf`.

A KTX 2.0 texture (`ktx2_bytes`, `write_ktx2`): a cube (six faces, a mip chain such as the
GGX levels) or a 2D image (a lat-long), uncompressed RGBA16F or RGBA32F, written to the
Khronos KTX 2.0 specification with the container laid out by hand (no libktx binding installs
here); npm's ktx-parse and three.js' KTX2Loader read it back in the tests.

An Ultra HDR JPEG (`write_ultrahdr`): the bytes `camlight.export.ultrahdr.ultrahdr_bytes`
lays out, written atomically.
"""

from __future__ import annotations

import base64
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
from .ultrahdr import GainMapImage, ultrahdr_bytes

__all__ = [
    "MANIFEST",
    "check_export_folder",
    "write_cube_folder",
    "write_directory",
    "write_faces",
    "write_ggx_folder",
    "write_gltf",
    "write_ktx2",
    "write_manifest",
    "write_ultrahdr",
    "KTX2_VK_FORMATS",
    "ktx2_bytes",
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
    foreign = _foreign_names(entries, marker)
    if foreign:
        raise UsageError(f"{path}: an earlier export, but it also holds {foreign[0]!r}"
                         f"{f' and {len(foreign) - 1} more' if len(foreign) > 1 else ''}, "
                         "which an export did not write; give a new or empty folder")
    return path


def _foreign_names(entries: list[Path], marker: str) -> list[str]:
    """The names of an earlier export folder's `entries` that no export writes: all but its
    `marker` and the plain files (no links) whose names an export gives (`_EXPORT_FILE`)."""
    return [e.name for e in entries if e.name != marker
            and not (e.is_file() and not e.is_symlink() and _EXPORT_FILE.match(e.name))]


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


def write_ultrahdr(path: str | os.PathLike, image: GainMapImage) -> Path:
    """Write an Ultra HDR JPEG (`ultrahdr.ultrahdr_bytes`) to `path` atomically.

    Parameters
    ----------
    path : str or os.PathLike, the .jpg file.
    image : GainMapImage, the SDR base, gain map and metadata (`ultrahdr.encode_gain_map`).

    Returns
    -------
    pathlib.Path : `path`.
    """
    blob = ultrahdr_bytes(image)
    return atomic_write(path, lambda tmp: Path(tmp).write_bytes(blob))


# -- glTF 2.0 with KHR_lights_punctual ------------------------------------------------------------

def write_gltf(path: str | os.PathLike, doc: dict, *, binary: bytes | None = None,
               atomic: bool = True) -> Path:
    """Write a glTF document as .gltf (JSON) or .glb (the binary container: a JSON chunk, and a
    BIN chunk when the document has a binary buffer); `atomic=False` writes `path` directly
    (already a temporary).

    Parameters
    ----------
    path : str or os.PathLike, the file to write, ending in .gltf or .glb.
    doc : dict, a glTF document (as `gltf_document` or `gltf_ibl.gltf_ibl_document` give it).
    binary : bytes or None, buffer 0's bytes (its entry in ``doc["buffers"]`` without a uri):
        the .glb's BIN chunk, or a base64 data URI in a .gltf. None: no binary buffer.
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
    if ext == ".gltf":
        if binary is not None:
            doc = {**doc, "buffers": [{**doc["buffers"][0], "uri": (
                "data:application/octet-stream;base64," + base64.b64encode(binary).decode(
                    "ascii"))}, *doc["buffers"][1:]]}
        text = json_text(doc, path)
        return put(path, lambda tmp: Path(tmp).write_text(text + "\n"))
    if ext == ".glb":
        body = json_text(doc, path).encode("utf-8")
        body += b" " * (-len(body) % 4)
        chunks = struct.pack("<I4s", len(body), b"JSON") + body
        if binary is not None:
            padded = binary + b"\0" * (-len(binary) % 4)
            chunks += struct.pack("<I4s", len(padded), b"BIN\0") + padded
        blob = struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks
        return put(path, lambda tmp: Path(tmp).write_bytes(blob))
    raise UsageError(f"{path}: expected a .gltf or .glb file name, got {ext or 'no extension'!r}")


#: the KTX2 pixel formats camlight writes: name -> (VkFormat, bytes per channel, numpy dtype)
KTX2_VK_FORMATS = {"rgba16f": (97, 2, np.float16),    # VK_FORMAT_R16G16B16A16_SFLOAT
                   "rgba32f": (109, 4, np.float32)}   # VK_FORMAT_R32G32B32A32_SFLOAT
_KTX2_IDENTIFIER = b"\xabKTX 20\xbb\r\n\x1a\n"


def _ktx2_dfd(type_size: int) -> bytes:
    """The Data Format Descriptor of linear RGBA floats (KTX 2.0 section 3.10, Khronos Data
    Format 1.3 basic block): RGBSDA model, BT.709 primaries, linear transfer, four signed
    float samples R, G, B, A of `type_size` bytes each, range [-1, 1] as the spec asks for
    floats."""
    bits = 8 * type_size
    block_size = 24 + 16 * 4
    head = struct.pack("<IHH4B4B8B", 0, 2, block_size,
                       1, 1, 1, 0,            # KHR_DF_MODEL_RGBSDA, BT709, LINEAR, straight alpha
                       0, 0, 0, 0,            # texel block 1 x 1 x 1 x 1
                       4 * type_size, 0, 0, 0, 0, 0, 0, 0)
    samples = b"".join(
        struct.pack("<HBB4BII", i * bits, bits - 1, channel | 0xC0,  # FLOAT | SIGNED
                    0, 0, 0, 0, 0xBF800000, 0x3F800000)
        for i, channel in enumerate((0, 1, 2, 15)))
    body = head + samples
    return struct.pack("<I", 4 + len(body)) + body


def _ktx2_kvd(pairs: dict[str, str]) -> bytes:
    out = b""
    for key in sorted(pairs):  # the spec sorts keys by their bytes
        kv = key.encode("utf-8") + b"\0" + pairs[key].encode("utf-8") + b"\0"
        entry = struct.pack("<I", len(kv)) + kv
        out += entry + b"\0" * (-len(entry) % 4)
    return out


def ktx2_bytes(levels: Sequence[np.ndarray], vk_format: str = "rgba16f", cube: bool = True,
               writer: str = "camlight") -> bytes:
    """A KTX 2.0 file of uncompressed linear RGBA floats, as bytes.

    Layout (KTX 2.0 specification, section 3): the identifier, the header (vkFormat,
    typeSize, width, height, depth 0, layers 0, faces 6 or 1, levels, no supercompression),
    the index (DFD, key/value data, no supercompression data), the level index (level 0
    first), the DFD (`_ktx2_dfd`), the key/value data (KTXwriter; KTXorientation "rd" for a
    2D image: rows top first), then the levels' images from the smallest level to the
    largest, each aligned to lcm(texel size, 4) bytes, a cube's faces in the order +X -X +Y
    -Y +Z -Z (px nx py ny pz nz, top row first: the GL/Vulkan cube-map table, as camlight's
    faces are). Alpha is 1.

    Parameters
    ----------
    levels : sequence of numpy.ndarray, level 0 first: for a cube (6, N_k, N_k, 3) (faces in
        px nx py ny pz nz order), for a 2D image (H_k, W_k, 3); linear RGB.
    vk_format : str, a key of `KTX2_VK_FORMATS` ("rgba16f" or "rgba32f").
    cube : bool, whether the levels are cube faces.
    writer : str, the KTXwriter value.

    Returns
    -------
    bytes : the file's content.

    Raises
    ------
    ValueError
        For levels of the wrong shape, or whose sizes do not halve (floor, at least 1).
    """
    vk, type_size, dtype = KTX2_VK_FORMATS[choose(vk_format, KTX2_VK_FORMATS, "KTX2 format")]
    arrays = _ktx2_checked_levels(levels, cube)
    height, width = arrays[0].shape[-3:-1]
    images = [_ktx2_texels(a, type_size, dtype) for a in arrays]
    dfd = _ktx2_dfd(type_size)
    kvd = _ktx2_kvd({"KTXwriter": writer, **({} if cube else {"KTXorientation": "rd"})})
    n = len(images)
    header = _KTX2_IDENTIFIER + struct.pack("<9I", vk, type_size, width, height, 0, 0,
                                            6 if cube else 1, n, 0)
    dfd_offset = len(header) + (4 * 4 + 8 * 2) + 24 * n  # after the index and level index
    kvd_offset = dfd_offset + len(dfd)
    placed, data = _ktx2_place(images, kvd_offset + len(kvd), int(np.lcm(4 * type_size, 4)))
    index = struct.pack("<IIIIQQ", dfd_offset, len(dfd), kvd_offset, len(kvd), 0, 0)
    level_index = b"".join(struct.pack("<QQQ", placed[k], len(images[k]), len(images[k]))
                           for k in range(n))
    return header + index + level_index + dfd + kvd + data


def _ktx2_checked_levels(levels: Sequence[np.ndarray], cube: bool) -> list[np.ndarray]:
    arrays = [np.asarray(a, dtype=np.float32) for a in levels]
    want_ndim = 4 if cube else 3
    if not arrays or any(a.ndim != want_ndim or a.shape[-1] != 3 for a in arrays) or (
            cube and any(a.shape[0] != 6 or a.shape[1] != a.shape[2] for a in arrays)):
        raise ValueError(f"ktx2 levels: expected {'(6, N, N, 3)' if cube else '(H, W, 3)'} "
                         f"arrays, got {[a.shape for a in arrays]}")
    height, width = arrays[0].shape[-3:-1]
    for k, a in enumerate(arrays):
        if a.shape[-3:-1] != (max(1, height >> k), max(1, width >> k)):
            raise ValueError(f"ktx2 level {k}: {a.shape[-3:-1]}, expected half of level {k - 1}")
    return arrays


def _ktx2_texels(rgb: np.ndarray, type_size: int, dtype) -> bytes:
    """RGB (..., 3) as little-endian RGBA texels of `type_size` bytes a channel, alpha 1."""
    if type_size == 2:  # the largest finite half float, not inf, for a very bright texel
        rgb = np.minimum(rgb, float(np.finfo(np.float16).max))
    rgba = np.concatenate([rgb, np.ones(rgb.shape[:-1] + (1,), np.float32)], axis=-1)
    return np.ascontiguousarray(rgba.astype(dtype).astype(f"<f{type_size}")).tobytes()


def _ktx2_place(images: list[bytes], offset: int, align: int) -> tuple[list[int], bytes]:
    """The levels' data from the smallest level to the largest, each aligned to `align`
    bytes, starting at file offset `offset`: (each level's offset, the bytes)."""
    data = b""
    placed = [0] * len(images)
    for k in reversed(range(len(images))):
        pad = -offset % align
        data += b"\0" * pad
        placed[k] = offset + pad
        data += images[k]
        offset += pad + len(images[k])
    return placed, data


def write_ktx2(path: str | os.PathLike, levels: Sequence[np.ndarray], vk_format: str = "rgba16f",
               cube: bool = True) -> Path:
    """Write `ktx2_bytes` to `path` atomically.

    Parameters
    ----------
    path : str or os.PathLike, the .ktx2 file.
    levels : sequence of numpy.ndarray, as `ktx2_bytes` takes them.
    vk_format : str, "rgba16f" or "rgba32f".
    cube : bool, whether the levels are cube faces.

    Returns
    -------
    pathlib.Path : `path`.
    """
    blob = ktx2_bytes(levels, vk_format, cube)
    return atomic_write(path, lambda tmp: Path(tmp).write_bytes(blob))
