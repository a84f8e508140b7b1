"""Ultra HDR (a JPEG with a gain map) lat-longs: the SDR base, the gain map, its metadata and
the container, in memory (`camlight.export.files.write_ultrahdr` writes the file).

An Ultra HDR file (Google's Ultra HDR Image Format v1, with Adobe's ``hdrgm`` gain-map XMP) is
an ordinary 8-bit JPEG, the SDR base that every viewer shows, followed by a second JPEG, the
gain map, that a gain-map reader applies to recover the HDR rendition:

    HDR = (SDR + offset_sdr) * 2^G - offset_hdr,  G = min + (max - min) * code^(1/gamma)

with SDR the base's linear (sRGB-decoded) value and code the gain map's value in [0, 1], per
channel (the gain map here has three channels, so each colour is recovered on its own).

SDR base
    The map exposed so that its log-average luminance (solid-angle weighted over the sphere) is
    0.18, Reinhard et al.'s "key", sRGB-encoded and clipped at white: what a photographer's
    auto exposure shows, highlights blown. The HDR rendition is the map itself, in camlight's
    radiance units (SDR white = 1): no scale to undo after loading.

Gain map
    Computed from the SDR base as a reader decodes it (the JPEG is encoded, decoded, and the
    gain solved per texel against the decoded codes), so that the SDR's quantization and JPEG
    error are corrected and only the gain map's own 8 bits and JPEG error remain. min and max
    are the smallest and largest gain (log2 ratios; min is negative where the exposure
    brightened the map), gamma 1, offset_sdr 1/64 (the format's default) and offset_hdr
    offset_sdr / exposure (so the gain is the same, -log2 exposure, wherever the SDR did not
    clip). HDRCapacityMin 0, HDRCapacityMax max(max, 1/64). Three channels at the image's
    size (a smaller gain map spreads a small sun's gain over the texels beside it), JPEG
    quality `GAIN_QUALITY` (98; the SDR's is the caller's, 95 by default), 4:4:4.

Readers (``target``)
    "standard": the formula above, for any conforming reader (Chrome, Android, Adobe's,
    @monogrid/gainmap-js at full display boost).
    "three": three.js r187's ``UltraHDRLoader``, which differs from the formula: it applies
    the gain to the 8-bit sRGB codes and decodes after, HDR = srgb((c + 64 offset_sdr) *
    2^(w G) - 64 offset_hdr) with c the code and w = (log2(1.8^(HDRCapacityMax / 2)) -
    HDRCapacityMin) / (HDRCapacityMax - HDRCapacityMin) (0.424 here); its sRGB decoding reads
    a table at the code's integer part below 1024. The gain is solved for that formula (aimed
    half a code high where the table truncates), so three.js returns the map. The two formulas
    differ by 1.8-15% of irradiance on the test panoramas (benchmarks/bench_ultrahdr.py): a file
    is for one kind of reader.

Container (Ultra HDR v1): the primary JPEG is SOI, its JFIF APP0, an APP1 XMP with
``hdrgm:Version`` and the GContainer directory (Primary; GainMap with its length), an APP2 MPF
(CIPA DC-007: little-endian, two MP entries, the gain map's offset counted from the MPF's
TIFF header), then the rest of the base JPEG; the gain map JPEG follows, with its own APP1 XMP
holding the ``hdrgm`` values.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import cv2
import numpy as np

from ..colour import linear_to_srgb, luminance, srgb_to_linear
from ..errors import UsageError

__all__ = [
    "GAIN_QUALITY",
    "THREE_GAIN_WEIGHT",
    "ULTRAHDR_TARGETS",
    "GainMapImage",
    "encode_gain_map",
    "sdr_exposure",
    "ultrahdr_bytes",
]

#: the readers a gain map can be solved for (module docstring)
ULTRAHDR_TARGETS = ("standard", "three")
#: three.js r187 UltraHDRLoader's weight on the gain with HDRCapacityMin 0: log2(1.8^(C/2)) / C
THREE_GAIN_WEIGHT = 0.5 * math.log2(1.8)
#: the largest half float: three.js clamps its decoded texels there
HALF_MAX = 65504.0
#: the SDR's key (log-average luminance after exposure)
SDR_KEY = 0.18
#: hdrgm:OffsetSDR (the format's default, 1/64)
OFFSET_SDR = 1.0 / 64.0
#: the gain map's JPEG quality: it carries the HDR (at 95 the JPEG's smoothing of a small sun
#: lost up to 3% of the irradiance of the test panoramas; at 98, under 0.8%)
GAIN_QUALITY = 98
#: the smallest lat-long height written (one 8 x 8 JPEG block)
MIN_HEIGHT = 8

_XMP_NS = b"http://ns.adobe.com/xap/1.0/\x00"


@dataclass(frozen=True)
class GainMapImage:
    """An SDR base, its gain map and their metadata, ready for the container.

    Attributes
    ----------
    sdr_jpeg : bytes, the base JPEG (no gain-map markers yet).
    gain_jpeg : bytes, the gain map JPEG (3 channels; no XMP yet).
    gain_map_min, gain_map_max : float, log2 of the smallest and largest boost.
    gamma : float, the gain map's gamma.
    offset_sdr, offset_hdr : float, the offsets (linear).
    hdr_capacity_min, hdr_capacity_max : float, log2 display headroom over which it applies.
    exposure : float, the scale the SDR base was exposed by (SDR = clip(exposure * map)).
    target : str, the reader the gain was solved for (`ULTRAHDR_TARGETS`).
    """

    sdr_jpeg: bytes
    gain_jpeg: bytes
    gain_map_min: float
    gain_map_max: float
    gamma: float
    offset_sdr: float
    offset_hdr: float
    hdr_capacity_min: float
    hdr_capacity_max: float
    exposure: float
    target: str


def sdr_exposure(image: np.ndarray) -> float:
    """The SDR base's exposure of a lat-long: 0.18 over its log-average luminance.

    Parameters
    ----------
    image : numpy.ndarray (H, 2H, 3), linear RGB, a lat-long (rows weighted by their solid
        angle, cos of the elevation).

    Returns
    -------
    float : k, SDR = clip(k * image); the log average is over log(Y + 1e-6 max Y).
    """
    y = luminance(image)
    h = image.shape[0]
    elevation = (0.5 - (np.arange(h) + 0.5) / h) * math.pi
    weights = np.broadcast_to(np.cos(elevation)[:, None], y.shape)
    log_avg = math.exp(float(np.average(np.log(y + 1e-6 * float(y.max())), weights=weights)))
    return SDR_KEY / log_avg


def _three_code(linear: np.ndarray) -> np.ndarray:
    """The inverse of three.js r187's sRGB decoding of codes, extended past 255 (its
    ``_srgbToLinear``): c * 0.000303527 below code 10.31475, (c * 0.003717127 +
    0.0521327014)^2.4 above."""
    linear = np.maximum(linear, 0.0)
    low = linear / 0.000303527
    high = (np.power(linear, 1 / 2.4) - 0.0521327014) / 0.003717127
    return np.where(low < 10.31475, low, high)


def _jpeg(image: np.ndarray, quality: int) -> bytes:
    """8-bit RGB (H, W, 3) as a baseline JPEG, 4:4:4 (no chroma subsampling)."""
    ok, buf = cv2.imencode(".jpg", np.ascontiguousarray(image[..., ::-1]),
                           [cv2.IMWRITE_JPEG_QUALITY, int(quality),
                            cv2.IMWRITE_JPEG_SAMPLING_FACTOR, cv2.IMWRITE_JPEG_SAMPLING_FACTOR_444])
    if not ok:  # pragma: no cover - OpenCV's JPEG codec is always built in
        raise RuntimeError("OpenCV could not encode a JPEG")
    return buf.tobytes()


def _unjpeg(data: bytes) -> np.ndarray:
    return cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)[..., ::-1]


def encode_gain_map(image: np.ndarray, quality: int = 95, target: str = "standard",
                    gain_quality: int = GAIN_QUALITY) -> GainMapImage:
    """The SDR base and gain map of a lat-long (module docstring), as JPEGs and metadata.

    Parameters
    ----------
    image : numpy.ndarray (H, 2H, 3), linear RGB radiance, finite, not all black; values
        above the largest half float (65504) are clipped there (three.js' limit).
    quality : int, JPEG quality of the SDR base, 1..100.
    target : str, the reader the gain is solved for (`ULTRAHDR_TARGETS`).
    gain_quality : int, JPEG quality of the gain map (`GAIN_QUALITY`).

    Returns
    -------
    GainMapImage

    Raises
    ------
    UsageError
        A black map (no light to encode), one with non-finite values, a height below 8, a
        quality outside 1..100, an unknown target.
    """
    if target not in ULTRAHDR_TARGETS:
        raise UsageError(f"expected one of {', '.join(ULTRAHDR_TARGETS)}, got {target!r}",
                         param="target")
    if not 1 <= quality <= 100:
        raise UsageError(f"expected a JPEG quality 1..100, got {quality}", param="jpeg_quality")
    h, w = image.shape[:2]
    if image.ndim != 3 or image.shape[2] != 3 or w != 2 * h:
        raise ValueError(f"expected a (H, 2H, 3) lat-long, got {image.shape}")
    check_height(h)
    if not np.isfinite(image).all():
        raise UsageError("the map has non-finite values (inf or NaN): an Ultra HDR holds "
                         "finite radiance only")
    radiance = np.clip(image.astype(np.float32), 0.0, HALF_MAX)
    if not (luminance(radiance) > 0).any():
        raise UsageError("the map is black: there is no light to encode in a gain map")
    exposure = sdr_exposure(radiance)
    sdr_codes = np.round(linear_to_srgb(radiance * exposure) * 255).astype(np.uint8)
    sdr_jpeg = _jpeg(sdr_codes, quality)
    decoded = _unjpeg(sdr_jpeg).astype(np.float32)  # what a reader's JPEG decoder returns
    offset_sdr, offset_hdr = OFFSET_SDR, OFFSET_SDR / exposure
    if target == "standard":
        gain = np.log2((radiance + offset_hdr) / (srgb_to_linear(decoded / 255) + offset_sdr))
    else:
        # three.js floors codes in [10.3, 1024) to its table: aim half a code high there
        code = _three_code(radiance)
        code = np.where((code >= 10.31475) & (code < 1023.5), code + 0.5, code)
        gain = np.log2((code + 64 * offset_hdr) / (decoded + 64 * offset_sdr)) / THREE_GAIN_WEIGHT
    lo, hi = float(gain.min()), float(gain.max())
    if hi - lo < 1e-6:  # a map of one colour: any range holds it
        lo, hi = lo - 0.5, lo + 0.5
    gain_codes = np.round((gain - lo) / (hi - lo) * 255).astype(np.uint8)
    gain_jpeg = _jpeg(gain_codes, gain_quality)
    return GainMapImage(sdr_jpeg, gain_jpeg, lo, hi, 1.0, offset_sdr,
                        offset_hdr, 0.0, max(hi, 1.0 / 64.0), exposure, target)


def check_height(height: int) -> None:
    """Refuse a lat-long height an Ultra HDR export cannot take.

    Parameters
    ----------
    height : int, the lat-long's rows.

    Raises
    ------
    UsageError
        Below 8 rows (one JPEG block).
    """
    if height < MIN_HEIGHT:
        raise UsageError(f"ultrahdr needs a lat-long of at least {MIN_HEIGHT} rows (one JPEG "
                         f"block), got {height}", param="size", value=height)


def _app(marker: int, payload: bytes) -> bytes:
    if len(payload) + 2 > 0xFFFF:
        raise ValueError(f"JPEG segment of {len(payload)} bytes: at most 65533")
    return struct.pack(">BBH", 0xFF, marker, len(payload) + 2) + payload


def _num(value: float) -> str:
    return f"{value:.9g}"


def _primary_xmp(gain_length: int) -> bytes:
    xml = (
        '<x:xmpmeta xmlns:x="adobe:ns:meta/" x:xmptk="camlight">'
        '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
        '<rdf:Description rdf:about=""'
        ' xmlns:Container="http://ns.google.com/photos/1.0/container/"'
        ' xmlns:Item="http://ns.google.com/photos/1.0/container/item/"'
        ' xmlns:hdrgm="http://ns.adobe.com/hdr-gain-map/1.0/"'
        ' hdrgm:Version="1.0">'
        '<Container:Directory><rdf:Seq>'
        '<rdf:li rdf:parseType="Resource"><Container:Item Item:Semantic="Primary"'
        ' Item:Mime="image/jpeg"/></rdf:li>'
        '<rdf:li rdf:parseType="Resource"><Container:Item Item:Semantic="GainMap"'
        f' Item:Mime="image/jpeg" Item:Length="{gain_length}"/></rdf:li>'
        '</rdf:Seq></Container:Directory>'
        '</rdf:Description></rdf:RDF></x:xmpmeta>')
    return _app(0xE1, _XMP_NS + xml.encode("utf-8"))


def _gain_xmp(g: GainMapImage) -> bytes:
    xml = (
        '<x:xmpmeta xmlns:x="adobe:ns:meta/" x:xmptk="camlight">'
        '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
        '<rdf:Description rdf:about=""'
        ' xmlns:hdrgm="http://ns.adobe.com/hdr-gain-map/1.0/"'
        ' hdrgm:Version="1.0"'
        f' hdrgm:GainMapMin="{_num(g.gain_map_min)}"'
        f' hdrgm:GainMapMax="{_num(g.gain_map_max)}"'
        f' hdrgm:Gamma="{_num(g.gamma)}"'
        f' hdrgm:OffsetSDR="{_num(g.offset_sdr)}"'
        f' hdrgm:OffsetHDR="{_num(g.offset_hdr)}"'
        f' hdrgm:HDRCapacityMin="{_num(g.hdr_capacity_min)}"'
        f' hdrgm:HDRCapacityMax="{_num(g.hdr_capacity_max)}"'
        ' hdrgm:BaseRenditionIsHDR="False"/>'
        '</rdf:RDF></x:xmpmeta>')
    return _app(0xE1, _XMP_NS + xml.encode("utf-8"))


#: the MPF APP2 segment's size: marker, length, "MPF\0", TIFF header, an IFD of three entries
#: and the next-IFD offset, two 16-byte MP entries
_MPF_SIZE = 2 + 2 + 4 + 8 + (2 + 3 * 12 + 4) + 2 * 16


def _mpf(primary_size: int, gain_size: int, gain_offset: int) -> bytes:
    """The MPF APP2 segment (CIPA DC-007), little-endian; `gain_offset` from the TIFF header."""
    entries_offset = 8 + 2 + 3 * 12 + 4  # from the TIFF header
    ifd = struct.pack("<H", 3) + b"".join((
        struct.pack("<HHI4s", 0xB000, 7, 4, b"0100"),           # MPFVersion, UNDEFINED
        struct.pack("<HHII", 0xB001, 4, 1, 2),                  # NumberOfImages, LONG
        struct.pack("<HHII", 0xB002, 7, 32, entries_offset),    # MPEntry, UNDEFINED
    )) + struct.pack("<I", 0)
    entries = (struct.pack("<IIIHH", 0x030000, primary_size, 0, 0, 0)   # baseline primary
               + struct.pack("<IIIHH", 0, gain_size, gain_offset, 0, 0))
    segment = _app(0xE2, b"MPF\x00" + b"II*\x00" + struct.pack("<I", 8) + ifd + entries)
    assert len(segment) == _MPF_SIZE
    return segment


def _after_app0(jpeg: bytes) -> int:
    """Where segments go in a JPEG: after SOI and a JFIF APP0 if it has one."""
    if jpeg[:2] != b"\xff\xd8":
        raise ValueError("not a JPEG (no SOI)")
    if jpeg[2:4] == b"\xff\xe0":
        return 4 + struct.unpack(">H", jpeg[4:6])[0]
    return 2


def ultrahdr_bytes(g: GainMapImage) -> bytes:
    """The Ultra HDR v1 file of a `GainMapImage` (module docstring: the container).

    Parameters
    ----------
    g : GainMapImage

    Returns
    -------
    bytes : the file: the primary JPEG (XMP and MPF added) then the gain map JPEG (XMP added).
    """
    at = _after_app0(g.gain_jpeg)
    gain = g.gain_jpeg[:at] + _gain_xmp(g) + g.gain_jpeg[at:]
    at = _after_app0(g.sdr_jpeg)
    head = g.sdr_jpeg[:at] + _primary_xmp(len(gain))
    primary_size = len(head) + _MPF_SIZE + len(g.sdr_jpeg) - at
    tiff_header = len(head) + 8  # the MPF segment's marker, length and "MPF\0"
    mpf = _mpf(primary_size, len(gain), primary_size - tiff_header)
    return head + mpf + g.sdr_jpeg[at:] + gain
