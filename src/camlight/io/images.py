"""Images in and out: .hdr, .exr (through the OpenEXR package), .png and the 8-bit formats
OpenCV decodes; camera frames read as linear RGB.

Arrays in memory are RGB; OpenCV's BGR order is converted here and nowhere else. Every write
goes through `camlight.io.atomic`.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from .._checks import as_image
from ..colour import SRGB_DECODE_LUT, srgb_to_linear, to_preview
from ..errors import InputError, UsageError
from .atomic import atomic_write, check_readable
from .headers import _check_pixels, check_image_data
from .native import _native_note, native_stderr_captured

__all__ = [
    "HDR_EXTENSIONS",
    "read_frame",
    "read_hdr_image",
    "write_exr_file",
    "write_hdr_image",
    "write_png",
]

HDR_EXTENSIONS = (".exr", ".hdr")
LDR_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


def decode_image(path: str | os.PathLike, flags: int = cv2.IMREAD_UNCHANGED) -> np.ndarray:
    """Read an image file with OpenCV (BGR order, its own dtype), refusing bombs and corrupt
    files with one `InputError` and keeping the codecs' chatter off stderr."""
    path = Path(path)
    check_readable(path)
    try:
        data = np.fromfile(str(path), dtype=np.uint8)
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    check_image_data(data, path)
    image, note = None, ""
    if data.size:
        with native_stderr_captured() as chatter:
            try:
                image = cv2.imdecode(data, flags)
            except cv2.error as exc:
                note = f"; {str(exc).strip().splitlines()[-1][:160]}"
            except MemoryError:
                note = "; not enough memory for its size"
        note = note or _native_note(chatter)
    if image is None or image.size == 0:
        raise InputError(f"{path}: not an image OpenCV can decode (empty, truncated or not an "
                         f"image{note})")
    _check_pixels(path, image.shape[1], image.shape[0])
    return image


# -- EXR (the OpenEXR package; OpenCV's wheel has no EXR codec) -----------------------------

def _read_exr(path: Path) -> np.ndarray:
    import OpenEXR

    try:
        with open(path, "rb") as f:
            magic = f.read(4)
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if magic != b"\x76\x2f\x31\x01":
        raise InputError(f"{path}: not an OpenEXR file (its first bytes are not EXR's; a file "
                         "of another type named .exr?)")
    try:
        with native_stderr_captured():
            with OpenEXR.File(str(path), header_only=True) as f:
                (x0, y0), (x1, y1) = f.header()["dataWindow"]
        _check_pixels(path, int(x1) - int(x0) + 1, int(y1) - int(y0) + 1)
        with native_stderr_captured(), OpenEXR.File(str(path)) as f:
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
        text = " ".join(str(exc).split())[:160] or type(exc).__name__
        raise InputError(f"{path}: not a readable OpenEXR file (truncated or corrupt: {text})"
                         ) from None
    return rgb.astype(np.float32)


def write_exr_file(path: str | os.PathLike, rgb: np.ndarray) -> None:
    """Write linear float RGB (H, W, 3) to `path` as .exr (float32, ZIP), directly: for a
    temporary that `atomic_write_all` hands out (write_hdr_image is the atomic one).

    Parameters
    ----------
    path : the file to write (its name need not end in .exr).
    rgb : (H, W, 3) linear RGB, written as float32.
    """
    import OpenEXR

    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    channels = {"RGB": np.ascontiguousarray(rgb, dtype=np.float32)}
    with OpenEXR.File(header, channels) as f:
        f.write(str(path))


# -- public --------------------------------------------------------------------------------

def read_hdr_image(path: str | os.PathLike, clamp_negative: bool = True) -> np.ndarray:
    """Read an .exr or .hdr (Radiance RGBE) file as linear float32 RGB, shape (H, W, 3).

    Lossy EXR compression leaves small negative values: they are clamped to 0 unless
    `clamp_negative` is False. NaN or infinite values are an error.

    An EXR needs R, G, B (or RGB/RGBA) or Y channels; a Y-only file is made grey RGB.

    Parameters
    ----------
    path : an .exr or .hdr file.
    clamp_negative : clamp negative values to 0.

    Returns
    -------
    (H, W, 3) float32 linear RGB.

    Raises
    ------
    InputError
        For a missing, unreadable, corrupt or too large file, another extension, a file whose
        content is not of its extension's type, or NaN or infinite values.
    """
    path = Path(path)
    check_readable(path)
    ext = path.suffix.lower()
    if ext == ".exr":
        rgb = _read_exr(path)
    elif ext == ".hdr":
        with open(path, "rb") as f:
            magic = f.read(2)
        if magic != b"#?":
            raise InputError(f"{path}: not a Radiance .hdr file (no '#?' header; a PNG or JPEG "
                             "named .hdr would be read as 0-255 radiance)")
        try:
            bgr = decode_image(path)
        except InputError as exc:
            raise InputError(str(exc).replace("not an image OpenCV can decode",
                                              "not a readable Radiance .hdr file")) from None
        if bgr.dtype != np.float32 or bgr.ndim != 3:
            raise InputError(f"{path}: not a Radiance .hdr file (decoded as {bgr.dtype})")
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    else:
        raise InputError(f"{path}: expected an .exr or .hdr environment map, got {ext or 'no extension'!r}")
    rgb = as_image(rgb, str(path))
    return np.maximum(rgb, 0.0) if clamp_negative else rgb


def write_hdr_image(path: str | os.PathLike, rgb: np.ndarray) -> Path:
    """Write linear float RGB (H, W, 3) to .exr (float32, ZIP) or .hdr (RGBE), atomically.

    Parameters
    ----------
    path : the file; its extension picks the format.
    rgb : (H, W, 3) linear RGB (grey (H, W) is made RGB), finite.

    Returns
    -------
    Path : `path`.

    Raises
    ------
    UsageError
        For another extension.
    InputError
        For an image of the wrong shape or with NaN or infinite values, or a failed write.
    """
    path = Path(path)
    rgb = np.ascontiguousarray(as_image(rgb, str(path), min_size=1))
    ext = path.suffix.lower()
    if ext == ".exr":
        return atomic_write(path, lambda tmp: write_exr_file(tmp, rgb))
    if ext == ".hdr":
        def write(tmp: str) -> None:
            if not cv2.imwrite(tmp, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
                raise InputError(f"{path}: cannot be written (OpenCV could not write the .hdr "
                                 "file: a full disk?)")
        return atomic_write(path, write)
    raise UsageError(f"{path}: expected an .exr or .hdr file name, got {ext or 'no extension'!r}")


def write_png(path: str | os.PathLike, image: np.ndarray, exposure: float | None = None, *,
              atomic: bool = True) -> Path:
    """Write an RGB image as PNG. uint8 data is written as it is; float data is linear radiance,
    shown with `exposure` (1 if None) and the sRGB encoding. `atomic=False` writes `path`
    directly (it is already a temporary, as `atomic_write_all` hands out).

    Parameters
    ----------
    path : the .png file.
    image : (H, W, 3) RGB or (H, W) grey: uint8 codes, or float linear radiance.
    exposure : the scale of float data before encoding (None: 1).
    atomic : write through a temporary and rename.

    Returns
    -------
    Path : `path`.

    Raises
    ------
    InputError
        If OpenCV cannot write the file.
    """
    image = np.asarray(image)
    if image.dtype != np.uint8:
        image = to_preview(image, 1.0 if exposure is None else exposure)
    if image.ndim == 2:
        bgr = image
    else:
        bgr = cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2BGR)

    def write(tmp: str) -> None:
        if not cv2.imwrite(tmp, bgr):
            raise InputError(f"{path}: cannot be written (OpenCV could not write the PNG "
                             "file: a full disk?)")
    if not atomic:
        write(str(path))
        return Path(path)
    return atomic_write(path, write)


#: the deepest nesting a JSON input may have (camlight's own files are a few levels deep)


def decode_8bit(frame_uint8: np.ndarray) -> np.ndarray:
    """8-bit sRGB RGB -> linear float32 by table lookup."""
    return SRGB_DECODE_LUT[frame_uint8]


def read_frame(path: str | os.PathLike, response=None) -> np.ndarray:
    """Read a camera frame as linear float32 RGB (H, W, 3).

    8-bit and 16-bit images (PNG, JPEG, ...) are decoded here, as sRGB unless `response` says
    otherwise; .exr and .hdr frames are already linear.

    Grey images are made RGB, an alpha channel is dropped, EXIF orientation is applied.

    Parameters
    ----------
    path : an image file.
    response : the camera's response curve (a `camlight.response.ResponseCurve`: its
        ``table()`` decodes 8-bit codes, its ``linear(m)`` 16-bit ones); None or an sRGB
        curve: sRGB.

    Returns
    -------
    (H, W, 3) float32 linear RGB, rows top first.

    Raises
    ------
    InputError
        For a missing, unreadable, corrupt or too large file, or an image of another depth.
    """
    path = Path(path)
    check_readable(path)
    ext = path.suffix.lower()
    if ext in HDR_EXTENSIONS:
        return read_hdr_image(path)
    # ANYDEPTH | ANYCOLOR keeps 16-bit and grey images as they are and, unlike UNCHANGED,
    # turns the picture as its EXIF orientation says (a phone's portrait photo stands upright)
    bgr = decode_image(path, cv2.IMREAD_ANYDEPTH | cv2.IMREAD_ANYCOLOR)
    if bgr.dtype not in (np.uint8, np.uint16):
        raise InputError(f"{path}: a {bgr.dtype} image; expected an 8- or 16-bit picture, or "
                         "an .exr/.hdr file for linear values")
    if bgr.ndim == 2:
        bgr = cv2.cvtColor(bgr, cv2.COLOR_GRAY2BGR)
    elif bgr.shape[2] == 4:
        bgr = cv2.cvtColor(bgr, cv2.COLOR_BGRA2BGR)
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    as_image(rgb, str(path))  # size check
    if response is not None and not response.is_srgb:
        if rgb.dtype == np.uint8:
            return response.table()[rgb]
        return response.linear(rgb / 65535.0).astype(np.float32)
    if rgb.dtype == np.uint8:
        return decode_8bit(rgb)
    if rgb.dtype == np.uint16:
        return srgb_to_linear(rgb.astype(np.float32) / 65535.0)
    return as_image(rgb, str(path))
