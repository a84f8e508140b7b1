"""Decompression bombs are refused from the header, format by format, without camlight touching
the environment (io reads the headers itself instead of setting OPENCV_IO_MAX_IMAGE_PIXELS).

Each bomb is a real file OpenCV wrote (53 x 37 pixels) with its header's size fields patched
to claim far more than `MAX_IMAGE_PIXELS` (128 Mi); a decoder that trusted it would allocate
gigabytes. The message must be io's own (naming the claimed size), which proves the refusal
came before any decoding.
"""

from __future__ import annotations

import os
import struct
import subprocess
import sys

import cv2
import numpy as np
import pytest

from camlight.errors import InputError
from camlight.io import (MAX_IMAGE_PIXELS, check_image_data, decode_image, image_header_size,
                         read_frame)

W, H = 53, 37
IMAGE = (np.random.default_rng(0).random((H, W, 3)) * 255).astype(np.uint8)


def encoded(ext: str, *params) -> bytearray:
    image = IMAGE.astype(np.float32) / 255 if ext in (".pfm", ".hdr") else \
        IMAGE[..., 0] if ext == ".pgm" else IMAGE
    ok, buf = cv2.imencode(ext, image, list(params))
    assert ok, ext
    return bytearray(buf.tobytes())


def _put(data: bytearray, fmt: str, at: int, *values) -> bytearray:
    struct.pack_into(fmt, data, at, *values)
    return data


def _jpeg(progressive: bool = False) -> bytearray:
    data = encoded(".jpg", *((cv2.IMWRITE_JPEG_PROGRESSIVE, 1) if progressive else ()))
    sof = data.find(b"\xff\xc2" if progressive else b"\xff\xc0")
    return _put(data, ">HH", sof + 5, 60000, 60000)


def _webp_lossy() -> bytearray:
    data = encoded(".webp", cv2.IMWRITE_WEBP_QUALITY, 80)
    assert data[12:16] == b"VP8 "
    return _put(data, "<HH", 26, 16383, 16383)  # the format's largest: 268 Mi pixels


def _webp_lossless() -> bytearray:
    data = encoded(".webp", cv2.IMWRITE_WEBP_QUALITY, 101)
    assert data[12:16] == b"VP8L"
    bits = struct.unpack_from("<I", data, 21)[0] & ~((1 << 28) - 1)
    return _put(data, "<I", 21, bits | 16382 | (16382 << 14))


def _webp_extended() -> bytearray:
    lossy = encoded(".webp", cv2.IMWRITE_WEBP_QUALITY, 80)
    vp8x = b"VP8X" + struct.pack("<I", 10) + b"\x00\x00\x00\x00" \
        + (99999).to_bytes(3, "little") + (99999).to_bytes(3, "little")
    body = b"WEBP" + vp8x + bytes(lossy[12:])
    return bytearray(b"RIFF" + struct.pack("<I", len(body)) + body)


def _tiff(big: bool = False) -> bytearray:
    if big:  # BigTIFF: 8-byte offsets and counts, 20-byte entries (LONG8 values)
        entries = b"".join(struct.pack("<HHQQ", tag, 16, 1, 100000) for tag in (256, 257))
        return bytearray(b"II+\x00" + struct.pack("<HHQ", 8, 0, 16) + struct.pack("<Q", 2)
                         + entries + struct.pack("<Q", 0))
    data = encoded(".tif")
    ifd = struct.unpack_from("<I", data, 4)[0]
    for i in range(struct.unpack_from("<H", data, ifd)[0]):
        at = ifd + 2 + 12 * i
        tag, kind = struct.unpack_from("<HH", data, at)
        if tag in (256, 257):
            _put(data, "<H" if kind == 3 else "<I", at + 8, 60000)
    return data


def _bmp() -> bytearray:
    return _put(encoded(".bmp"), "<ii", 18, 100000, -100000)  # negative: top row first


def _gif() -> bytearray:
    return _put(encoded(".gif"), "<HH", 6, 65535, 65535)


def _pnm(ext: str) -> bytearray:
    data = encoded(ext)
    if ext == ".pam":
        return bytearray(data.replace(b"WIDTH 53", b"WIDTH 100000", 1)
                         .replace(b"HEIGHT 37", b"HEIGHT 100000", 1))
    return bytearray(data.replace(b"53 37", b"100000 100000", 1))


def _sun_raster() -> bytearray:
    return _put(encoded(".ras"), ">II", 4, 100000, 100000)


def _jp2() -> bytearray:
    data = encoded(".jp2")
    at = data.find(b"ihdr")
    return _put(data, ">II", at + 4, 100000, 100000)


def _avif() -> bytearray:
    data = encoded(".avif")
    at = data.find(b"ispe")
    return _put(data, ">II", at + 8, 100000, 100000)


BOMBS = {
    "jpeg": (".jpg", _jpeg), "jpeg-progressive": (".jpg", lambda: _jpeg(True)),
    "webp-lossy": (".webp", _webp_lossy), "webp-lossless": (".webp", _webp_lossless),
    "webp-extended": (".webp", _webp_extended),
    "tiff": (".tif", _tiff), "bigtiff": (".tif", lambda: _tiff(True)),
    "bmp": (".bmp", _bmp), "gif": (".gif", _gif),
    "ppm": (".ppm", lambda: _pnm(".ppm")), "pgm": (".pgm", lambda: _pnm(".pgm")),
    "pam": (".pam", lambda: _pnm(".pam")), "pfm": (".pfm", lambda: _pnm(".pfm")),
    "sun-raster": (".ras", _sun_raster), "jpeg2000": (".jp2", _jp2), "avif": (".avif", _avif),
}


@pytest.mark.parametrize("name", sorted(BOMBS))
def test_a_bomb_is_refused_from_its_header(name, tmp_path):
    ext, make = BOMBS[name]
    data = bytes(make())
    w, h = image_header_size(data)
    assert w * h > MAX_IMAGE_PIXELS
    path = tmp_path / f"bomb{ext}"
    path.write_bytes(data)
    want = rf"bomb\{ext}: {w}x{h} pixels is more than camlight reads \(128 Mi pixels\)"
    with pytest.raises(InputError, match=want):
        decode_image(path)
    if ext in (".jpg", ".webp", ".tif", ".bmp"):
        with pytest.raises(InputError, match=want):
            read_frame(path)
    with pytest.raises(InputError, match=r"^frame: .* is more than camlight reads"):
        check_image_data(data, "frame")  # the server's uploads


@pytest.mark.parametrize("ext", [".png", ".jpg", ".webp", ".tif", ".bmp", ".gif", ".ppm", ".pgm",
                                 ".pam", ".pfm", ".ras", ".jp2", ".avif", ".hdr"])
def test_the_header_gives_the_size_of_a_real_file(ext):
    """The header readers agree with OpenCV's encoders (and a good file still decodes)."""
    data = bytes(encoded(ext))
    assert image_header_size(data) == (W, H)
    assert cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED).shape[:2] == (H, W)


def test_truncated_or_foreign_headers_are_left_to_the_decoder():
    for data in (b"", b"\xff\xd8\xff", b"RIFF\x00\x00\x00\x00WEBPVP8 ", b"II*\x00\xff\xff\xff\x7f",
                 b"P6\nwide tall\n", b"Python text", b"BM", bytes(64)):
        assert image_header_size(data) is None, data
    check_image_data(b"not an image")  # nothing to refuse: the decoder says what it is


def test_importing_camlight_leaves_the_environment_alone():
    # OpenCV's own package sets LD_LIBRARY_PATH when it loads: the snapshot is taken after it
    code = ("import os, cv2, numpy; before = dict(os.environ); "
            "import camlight, camlight.io, camlight.sources, camlight.live, camlight.capture, "
            "camlight.cli, camlight.serve.hub; "
            "changed = sorted(set(os.environ.items()) ^ set(before.items())); "
            "assert not changed, changed")
    env = {k: v for k, v in os.environ.items() if k != "OPENCV_IO_MAX_IMAGE_PIXELS"}
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
