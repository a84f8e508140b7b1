"""The decompression-bomb guard: an image's width and height read from its header (PNG, JPEG,
WebP, TIFF, BMP, GIF, PNM, Sun raster, JPEG 2000, AVIF, Radiance) and refused beyond
`MAX_IMAGE_PIXELS` before any decoder allocates them.
"""

from __future__ import annotations

import os
import re
import struct
from pathlib import Path

import numpy as np

from ..errors import InputError

__all__ = [
    "MAX_IMAGE_PIXELS",
    "check_image_data",
    "image_header_size",
]

#: the most pixels an input image may have (128 Mi: a 16384 x 8192 panorama is 1.5 GiB as float)
MAX_IMAGE_PIXELS = 1 << 27


def _check_pixels(path: Path | str, width: int, height: int) -> None:
    if width * height > MAX_IMAGE_PIXELS:
        raise InputError(f"{path}: {width}x{height} pixels is more than camlight reads "
                         f"({MAX_IMAGE_PIXELS // (1 << 20)} Mi pixels): a corrupt or hostile "
                         "header, or scale the image down first")


def check_image_data(data: bytes | np.ndarray, name: str | os.PathLike = "image") -> None:
    """Refuse (`InputError` naming `name`) encoded image bytes whose header claims more than
    MAX_IMAGE_PIXELS, before a decoder allocates them: the decompression-bomb guard that
    `decode_image` applies, for bytes that come from elsewhere (a server's upload).

    Parameters
    ----------
    data : the encoded image (bytes, or a uint8 array of them).
    name : what the messages call it (a path, or ``"frame"``).

    Raises
    ------
    InputError
        If the header claims more than MAX_IMAGE_PIXELS pixels.
    """
    size = image_header_size(data)
    if size is not None:
        _check_pixels(name, *size)


#: the image header formats `image_header_size` reads (OpenCV decodes these and a few more;
#: for the others its own limit, 2^30 pixels, is the guard, and the decoded size is checked)
HEADER_FORMATS = ("PNG", "Radiance HDR", "JPEG", "WebP", "TIFF", "BMP", "GIF", "PNM/PAM/PFM",
                  "Sun raster", "JPEG 2000", "AVIF")


def image_header_size(data: bytes | np.ndarray) -> tuple[int, int] | None:
    """(width, height) that an encoded image's header claims, read without decoding it, for
    the formats of HEADER_FORMATS; None for another format or a header too broken to read
    (the decoder then refuses it or decodes it, and the decoded size is checked).

    Read ourselves rather than by setting OPENCV_IO_MAX_IMAGE_PIXELS, which OpenCV reads once
    when it loads and which would change the environment of every program importing camlight.

    Parameters
    ----------
    data : the encoded image (bytes, or a uint8 array of them); its first 4 KiB are read,
        more only where a format puts its size further in (TIFF's directory).

    Returns
    -------
    tuple[int, int] | None : (width, height) in pixels, or None.
    """
    buf = memoryview(np.ascontiguousarray(data, dtype=np.uint8).reshape(-1)) \
        if isinstance(data, np.ndarray) else memoryview(data)
    head = bytes(buf[:4096])
    try:
        return _header_size(head, buf)
    except (struct.error, IndexError, ValueError):
        return None


def _u(fmt: str, head: bytes | memoryview, at: int) -> int:
    return struct.unpack_from(fmt, head, at)[0]


def _header_size(head: bytes, buf: memoryview) -> tuple[int, int] | None:
    """(width, height) from the header of the first format of `_HEADER_READERS` whose
    signature `head` (the file's first 4 KiB) starts with; None for no such format."""
    for is_format, read in _HEADER_READERS:
        if is_format(head):
            return read(head, buf)
    return None


def _radiance_size(head: bytes) -> tuple[int, int] | None:
    """A Radiance file's resolution line (``-Y 512 +X 1024``; the axis named first is the
    slower one)."""
    match = re.search(rb"\n([-+][YX]) (\d+) ([-+][YX]) (\d+)\s*\n", head)
    if match:
        a, b = int(match.group(2)), int(match.group(4))
        return (b, a) if match.group(1).endswith(b"Y") else (a, b)
    return None


def _webp_size(head: bytes) -> tuple[int, int] | None:
    """A WebP's canvas from its first chunk: lossy (VP8), lossless (VP8L) or extended (VP8X)."""
    chunk = head[12:16]
    if chunk == b"VP8 " and head[23:26] == b"\x9d\x01\x2a":
        return _u("<H", head, 26) & 0x3FFF, _u("<H", head, 28) & 0x3FFF
    if chunk == b"VP8L" and head[20] == 0x2F:
        bits = _u("<I", head, 21)
        return (bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1
    if chunk == b"VP8X":
        return (int.from_bytes(head[24:27], "little") + 1,
                int.from_bytes(head[27:30], "little") + 1)
    return None


def _bmp_size(head: bytes) -> tuple[int, int]:
    """A BMP's width and height from its info header (a bottom-up one's height is negative)."""
    if _u("<I", head, 14) == 12:  # BITMAPCOREHEADER
        return _u("<H", head, 18), _u("<H", head, 20)
    return abs(_u("<i", head, 18)), abs(_u("<i", head, 22))


def _jp2_size(head: bytes) -> tuple[int, int] | None:
    """A JPEG 2000 file's (JP2's) image header box, ihdr (height first)."""
    at = head.find(b"ihdr")
    return (_u(">I", head, at + 8), _u(">I", head, at + 4)) if at >= 0 else None


#: (does `head` start a file of this format, its (width, height) from (head, buf)), in the
#: order tried: the formats of HEADER_FORMATS
_HEADER_READERS = (
    (lambda head: head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR",
     lambda head, buf: struct.unpack(">II", head[16:24])),
    (lambda head: head[:2] == b"#?",  # Radiance
     lambda head, buf: _radiance_size(head)),
    (lambda head: head[:2] == b"\xff\xd8",
     lambda head, buf: _jpeg_size(buf)),
    (lambda head: head[:4] == b"RIFF" and head[8:12] == b"WEBP",
     lambda head, buf: _webp_size(head)),
    (lambda head: head[:4] in (b"II*\x00", b"MM\x00*", b"II+\x00", b"MM\x00+"),
     lambda head, buf: _tiff_size(buf)),
    (lambda head: head[:2] == b"BM",
     lambda head, buf: _bmp_size(head)),
    (lambda head: head[:6] in (b"GIF87a", b"GIF89a"),
     lambda head, buf: (_u("<H", head, 6), _u("<H", head, 8))),
    (lambda head: head[:1] == b"P" and head[1:2] in b"1234567fF" and head[1:2],
     lambda head, buf: _pnm_size(head)),
    (lambda head: head[:4] == b"\x59\xa6\x6a\x95",  # Sun raster
     lambda head, buf: (_u(">I", head, 4), _u(">I", head, 8))),
    (lambda head: head[:12] == b"\x00\x00\x00\x0cjP  \r\n\x87\n",  # JPEG 2000 (JP2)
     lambda head, buf: _jp2_size(head)),
    (lambda head: head[:4] == b"\xff\x4f\xff\x51",  # JPEG 2000 codestream: SIZ
     lambda head, buf: (_u(">I", head, 8) - _u(">I", head, 16),
                        _u(">I", head, 12) - _u(">I", head, 20))),
    (lambda head: head[4:8] == b"ftyp" and head[8:12] in (b"avif", b"avis", b"mif1", b"msf1"),
     lambda head, buf: _avif_size(bytes(buf[:1 << 16]))),
)


def _jpeg_size(buf: memoryview) -> tuple[int, int] | None:
    """The frame header (SOFn) of a JPEG, found by walking its marker segments."""
    at, n = 2, len(buf)
    while at + 4 <= n:
        if buf[at] != 0xFF:
            return None
        marker = buf[at + 1]
        if marker == 0xFF:  # fill byte
            at += 1
            continue
        if marker in (0x01, 0xD8) or 0xD0 <= marker <= 0xD7:  # no length
            at += 2
            continue
        if marker in (0xD9, 0xDA):  # end, or scan data before any frame header
            return None
        length = _u(">H", buf, at + 2)
        if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
            return _u(">H", buf, at + 7), _u(">H", buf, at + 5)
        at += 2 + length
    return None


def _tiff_size(buf: memoryview) -> tuple[int, int] | None:
    """ImageWidth (256) and ImageLength (257) of a TIFF's first page (classic or BigTIFF)."""
    e = "<" if bytes(buf[:2]) == b"II" else ">"
    big = _u(e + "H", buf, 2) == 43
    ifd = _u(e + "Q", buf, 8) if big else _u(e + "I", buf, 4)
    count = _u(e + "Q", buf, ifd) if big else _u(e + "H", buf, ifd)
    entry, first = (20, ifd + 8) if big else (12, ifd + 2)
    kinds = {3: "H", 4: "I", 16: "Q"}
    found: dict[int, int] = {}
    for i in range(min(int(count), 4096)):
        at = first + i * entry
        tag, kind = _u(e + "H", buf, at), _u(e + "H", buf, at + 2)
        if tag in (256, 257) and kind in kinds:
            found[tag] = _u(e + kinds[kind], buf, at + (12 if big else 8))
    return (found[256], found[257]) if len(found) == 2 else None


def _pnm_size(head: bytes) -> tuple[int, int] | None:
    """Width and height of a PBM/PGM/PPM/PFM header (P1-P6, Pf/PF) or a PAM one (P7)."""
    if head[1:2] == b"7":
        w = re.search(rb"\nWIDTH\s+(\d+)", head)
        h = re.search(rb"\nHEIGHT\s+(\d+)", head)
        return (int(w.group(1)), int(h.group(1))) if w and h else None
    text = re.sub(rb"#[^\n]*", b" ", head[2:512])
    tokens = text.split()
    return int(tokens[0]), int(tokens[1])


def _avif_size(head: bytes) -> tuple[int, int] | None:
    """The largest image spatial extent (ispe) an AVIF (ISO BMFF) declares."""
    sizes, at = [], head.find(b"ispe")
    while at >= 0:
        sizes.append((_u(">I", head, at + 8), _u(">I", head, at + 12)))
        at = head.find(b"ispe", at + 4)
    return max(sizes, key=lambda s: s[0] * s[1]) if sizes else None
