"""Reading and writing images and environment maps: .hdr, .exr, .png, .jpg, .json.

Arrays in memory are RGB; OpenCV's BGR order is converted here and nowhere else. Every write
goes to a temporary file in the same folder and is renamed into place, so a reader never sees a
half-written file.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

from ._checks import as_image
from .colour import SRGB_DECODE_LUT, to_preview
from .errors import InputError, UsageError

__all__ = [
    "HDR_EXTENSIONS",
    "atomic_write",
    "check_writable",
    "read_frame",
    "read_hdr_image",
    "write_hdr_image",
    "write_json",
    "write_png",
]

HDR_EXTENSIONS = (".exr", ".hdr")
LDR_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


def _read_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: the permissions of a new file, as open() would give it (mkstemp alone gives 0600)
_FILE_MODE = 0o666 & ~_read_umask()


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> Path:
    """Call `write(tmp_path)` on a temporary file beside `path`, then rename it onto `path`.

    The file gets the permissions a plain open() would give it, so that readers running as
    other users see it too."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    except OSError as exc:
        raise InputError(f"{path}: cannot be written ({exc.strerror or exc})") from None
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def check_writable(path: str | os.PathLike, kind: str = "file") -> Path:
    """Raise `InputError` unless `path` can be written as a "file", a "folder", or "either":
    checked before any work, so that a long run does not end by failing to write its result."""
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


def _check_readable(path: Path) -> None:
    if not path.exists():
        raise InputError(f"{path}: no such file")
    if not path.is_file():
        raise InputError(f"{path}: not a file")


# -- EXR (the OpenEXR package; OpenCV's wheel has no EXR codec) -----------------------------

def _read_exr(path: Path) -> np.ndarray:
    import OpenEXR

    try:
        with OpenEXR.File(str(path)) as f:
            channels = f.channels()
            if "RGB" in channels:
                rgb = np.asarray(channels["RGB"].pixels)
            elif "RGBA" in channels:
                rgb = np.asarray(channels["RGBA"].pixels)[..., :3]
            elif all(c in channels for c in "RGB"):
                rgb = np.stack([np.asarray(channels[c].pixels) for c in "RGB"], axis=-1)
            elif "Y" in channels:
                y = np.asarray(channels["Y"].pixels)
                rgb = np.stack([y, y, y], axis=-1)
            else:
                raise InputError(f"{path}: an EXR file without R, G, B or Y channels "
                                 f"(has {', '.join(channels)})")
    except InputError:
        raise
    except Exception as exc:  # the binding raises plain exceptions for corrupt files
        raise InputError(f"{path}: not a readable OpenEXR file ({exc})") from None
    return rgb.astype(np.float32)


def _write_exr(path: str, rgb: np.ndarray) -> None:
    import OpenEXR

    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    channels = {"RGB": np.ascontiguousarray(rgb, dtype=np.float32)}
    with OpenEXR.File(header, channels) as f:
        f.write(path)


# -- public --------------------------------------------------------------------------------

def read_hdr_image(path: str | os.PathLike, clamp_negative: bool = True) -> np.ndarray:
    """Read an .exr or .hdr (Radiance RGBE) file as linear float32 RGB, shape (H, W, 3).

    Lossy EXR compression leaves small negative values: they are clamped to 0 unless
    `clamp_negative` is False. NaN or infinite values are an error.
    """
    path = Path(path)
    _check_readable(path)
    ext = path.suffix.lower()
    if ext == ".exr":
        rgb = _read_exr(path)
    elif ext == ".hdr":
        bgr = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        if bgr is None:
            raise InputError(f"{path}: not a readable Radiance .hdr file")
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB).astype(np.float32)
    else:
        raise InputError(f"{path}: expected an .exr or .hdr environment map, got {ext or 'no extension'!r}")
    rgb = as_image(rgb, str(path))
    return np.maximum(rgb, 0.0) if clamp_negative else rgb


def write_hdr_image(path: str | os.PathLike, rgb: np.ndarray) -> Path:
    """Write linear float RGB (H, W, 3) to .exr (float32, ZIP) or .hdr (RGBE), atomically."""
    path = Path(path)
    rgb = np.ascontiguousarray(as_image(rgb, str(path), min_size=1))
    ext = path.suffix.lower()
    if ext == ".exr":
        return atomic_write(path, lambda tmp: _write_exr(tmp, rgb))
    if ext == ".hdr":
        def write(tmp: str) -> None:
            if not cv2.imwrite(tmp, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
                raise InputError(f"{path}: OpenCV could not write the .hdr file")
        return atomic_write(path, write)
    raise UsageError(f"{path}: expected an .exr or .hdr file name, got {ext or 'no extension'!r}")


def write_png(path: str | os.PathLike, image: np.ndarray, exposure: float | None = None) -> Path:
    """Write an RGB image as PNG. uint8 data is written as it is; float data is linear radiance,
    shown with `exposure` (1 if None) and the sRGB encoding."""
    image = np.asarray(image)
    if image.dtype != np.uint8:
        image = to_preview(image, 1.0 if exposure is None else exposure)
    if image.ndim == 2:
        bgr = image
    else:
        bgr = cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2BGR)

    def write(tmp: str) -> None:
        if not cv2.imwrite(tmp, bgr):
            raise InputError(f"{path}: OpenCV could not write the PNG file")
    return atomic_write(path, write)


def write_json(path: str | os.PathLike, obj) -> Path:
    """Write `obj` as indented JSON, atomically."""
    text = json.dumps(obj, indent=2, default=_json_default)
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text + "\n"))


def _json_default(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")


def decode_8bit(frame_uint8: np.ndarray) -> np.ndarray:
    """8-bit sRGB RGB -> linear float32 by table lookup."""
    return SRGB_DECODE_LUT[frame_uint8]


def read_frame(path: str | os.PathLike) -> np.ndarray:
    """Read a camera frame as linear float32 RGB (H, W, 3).

    8-bit and 16-bit images (PNG, JPEG, ...) are sRGB-encoded and decoded here; .exr and .hdr
    frames are already linear.
    """
    path = Path(path)
    _check_readable(path)
    ext = path.suffix.lower()
    if ext in HDR_EXTENSIONS:
        return read_hdr_image(path)
    data = np.fromfile(str(path), dtype=np.uint8)
    bgr = cv2.imdecode(data, cv2.IMREAD_UNCHANGED) if data.size else None
    if bgr is None:
        raise InputError(f"{path}: not an image OpenCV can decode (expected PNG, JPEG, EXR or HDR)")
    if bgr.ndim == 2:
        bgr = cv2.cvtColor(bgr, cv2.COLOR_GRAY2BGR)
    elif bgr.shape[2] == 4:
        bgr = cv2.cvtColor(bgr, cv2.COLOR_BGRA2BGR)
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    as_image(rgb, str(path))  # size check
    if rgb.dtype == np.uint8:
        return decode_8bit(rgb)
    if rgb.dtype == np.uint16:
        from .colour import srgb_to_linear
        return srgb_to_linear(rgb.astype(np.float32) / 65535.0)
    return as_image(rgb, str(path))
