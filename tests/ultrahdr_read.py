"""A small reader of Ultra HDR files for the tests: the container taken apart by its own
parser (JPEG segments, the MPF entries, the XMP attributes), written from the format's
specification independently of camlight's writer, and the two decoding formulas: the
standard one (Ultra HDR v1 / Adobe's gain map at full display boost) and three.js r187
UltraHDRLoader's (its code-domain variant, ported line by line from the loader)."""

from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass

import cv2
import numpy as np


@dataclass
class UltraHdrFile:
    primary: bytes            # the primary JPEG, as MPF entry 1 delimits it
    gain_map: bytes           # the gain map JPEG, as MPF entry 2 delimits it
    primary_xmp: str
    gain_xmp: str
    mpf: dict                 # {"little_endian", "entries": [(attribute, size, offset)], ...}
    mpf_tiff_offset: int      # the file offset of the MPF's TIFF header

    def hdrgm(self) -> dict[str, str]:
        """The gain map XMP's hdrgm attributes."""
        return dict(re.findall(r'hdrgm:(\w+)="([^"]*)"', self.gain_xmp))


def segments(data: bytes, start: int = 0):
    """(marker, offset, payload) of a JPEG's segments from its SOI up to SOS."""
    assert data[start:start + 2] == b"\xff\xd8", "no SOI"
    at = start + 2
    while at < len(data):
        assert data[at] == 0xFF, f"no marker at {at}"
        marker = data[at + 1]
        length = struct.unpack(">H", data[at + 2:at + 4])[0]
        yield marker, at, data[at + 4:at + 2 + length]
        if marker == 0xDA:
            return
        at += 2 + length


def _xmp(data: bytes, start: int) -> str:
    for marker, _, payload in segments(data, start):
        if marker == 0xE1 and payload.startswith(b"http://ns.adobe.com/xap/1.0/\x00"):
            return payload[29:].decode("utf-8")
    return ""


def parse(data: bytes) -> UltraHdrFile:
    mpf, tiff = None, None
    for marker, at, payload in segments(data):
        if marker == 0xE2 and payload[:4] == b"MPF\x00":
            tiff = at + 8
            body = payload[4:]
            le = body[:4] == b"II*\x00"
            e = "<" if le else ">"
            ifd = struct.unpack(e + "I", body[4:8])[0]
            count = struct.unpack(e + "H", body[ifd:ifd + 2])[0]
            tags = {}
            for k in range(count):
                at = ifd + 2 + 12 * k
                tag, typ, n, value = struct.unpack(e + "HHII", body[at:at + 12])
                tags[tag] = (typ, n, value)
            n_images = tags[0xB001][2]
            entries_at = tags[0xB002][2]
            entries = [struct.unpack(e + "IIIHH", body[at:at + 16])[:3]
                       for at in range(entries_at, entries_at + 16 * n_images, 16)]
            mpf = {"little_endian": le, "version": struct.pack("<I", tags[0xB000][2]),
                   "entries": entries, "tags": tags}
    assert mpf is not None, "no MPF segment"
    (_, p_size, p_off), (_, g_size, g_off) = mpf["entries"]
    primary = data[p_off:p_off + p_size]
    gain = data[tiff + g_off:tiff + g_off + g_size]
    return UltraHdrFile(primary, gain, _xmp(data, 0), _xmp(data, tiff + g_off), mpf, tiff)


def _unjpeg(data: bytes) -> np.ndarray:
    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    assert img is not None, "not a JPEG"
    return img[..., ::-1].astype(np.float64)


def srgb_decode(e):
    return np.where(e <= 0.04045, e / 12.92, ((e + 0.055) / 1.055) ** 2.4)


def decode(data: bytes, reader: str = "standard", sdr_only: bool = False) -> np.ndarray:
    """The HDR rendition (H, W, 3) linear RGB: the standard formula at full boost, or
    three.js r187's; `sdr_only` returns the base's linear values (a reader with no gain map)."""
    f = parse(data)
    m = {k: float(v) for k, v in f.hdrgm().items() if k not in ("Version", "BaseRenditionIsHDR")}
    sdr = _unjpeg(f.primary)
    if sdr_only:
        return srgb_decode(sdr / 255)
    g = _unjpeg(f.gain_map)
    if g.shape != sdr.shape:
        g = cv2.resize(g, sdr.shape[1::-1], interpolation=cv2.INTER_LINEAR)
    recovery = (g / 255) ** (1 / m["Gamma"])
    boost = m["GainMapMin"] + (m["GainMapMax"] - m["GainMapMin"]) * recovery
    if reader == "standard":
        return (srgb_decode(sdr / 255) + m["OffsetSDR"]) * np.exp2(boost) - m["OffsetHDR"]
    cmin, cmax = m["HDRCapacityMin"], m["HDRCapacityMax"]
    w = min(max((math.log2(1.8 ** (cmax * 0.5)) - cmin) / (cmax - cmin), 0), 1)
    code = (sdr + m["OffsetSDR"] * 64) * np.exp2(boost * w) - m["OffsetHDR"] * 64
    lut = (np.floor(code) * 0.003717127 + 0.0521327014) ** 2.4
    high = (code * 0.003717127 + 0.0521327014) ** 2.4
    lin = np.where(code < 10.31475, code * 0.000303527, np.where(code < 1024, lut, high))
    return np.clip(lin, 0, 65504)
