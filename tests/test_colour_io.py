"""Transfer functions, and real files: .exr and .hdr written and read back, channel order
against OpenCV's own reader, corrupt files, NaN."""

from __future__ import annotations

import re

import numpy as np
import pytest
import cv2

from camlight import io
from camlight.colour import linear_to_srgb, srgb_to_linear, to_preview
from camlight.errors import InputError

from conftest import write_unchecked_exr
from tolerances import F32_ATOL, F32_RTOL, REFERENCE_ATOL


def test_srgb_reference_values():
    # IEC 61966-2-1: 0.5 encoded is 0.21404 linear; the linear segment below 0.04045
    assert float(srgb_to_linear(np.float32(0.5))) == pytest.approx(0.214041, abs=REFERENCE_ATOL)
    assert float(srgb_to_linear(np.float32(0.04))) == pytest.approx(0.04 / 12.92, rel=F32_RTOL)
    x = np.linspace(0, 1, 1001, dtype=np.float32)
    np.testing.assert_allclose(srgb_to_linear(linear_to_srgb(x)), x,
                               atol=2e-6)  # own tolerance: float32 pow, both ways


def test_frame_is_decoded_from_srgb_and_rgb_order(tmp_path):
    img = np.zeros((4, 6, 3), np.uint8)
    img[..., 0] = 255  # red in RGB
    img[..., 2] = 128
    io.write_png(tmp_path / "red.png", img)
    bgr = cv2.imread(str(tmp_path / "red.png"))  # OpenCV's own reader, BGR
    assert bgr[0, 0, 2] == 255 and bgr[0, 0, 0] == 128
    lin = io.read_frame(tmp_path / "red.png")
    assert lin[0, 0, 0] == pytest.approx(1.0)
    assert lin[0, 0, 2] == pytest.approx(float(srgb_to_linear(np.float32(128 / 255))), abs=F32_ATOL)


@pytest.mark.parametrize("ext,tol", [(".exr", 0.0), (".hdr", 0.01)])
def test_hdr_round_trip(tmp_path, ext, tol, rng):
    data = (rng.random((16, 32, 3)) * 100).astype(np.float32)
    data[0, 0] = (100.0, 10.0, 1.0)
    path = io.write_hdr_image(tmp_path / f"map{ext}", data)
    back = io.read_hdr_image(path)
    # RGBE shares one exponent per pixel: error relative to the pixel's largest channel
    scale = data.max(axis=-1, keepdims=True)
    assert np.all(np.abs(back - data) <= tol * scale + 1e-7)
    assert back[0, 0, 0] > back[0, 0, 1] > back[0, 0, 2]  # R stays R


def test_hdr_written_by_opencv_reads_in_rgb(tmp_path):
    bgr = np.zeros((8, 8, 3), np.float32)
    bgr[..., 2] = 5.0  # red, in OpenCV's BGR
    cv2.imwrite(str(tmp_path / "cv.hdr"), bgr)
    rgb = io.read_hdr_image(tmp_path / "cv.hdr")
    # Radiance's RGBE keeps an 8-bit mantissa
    assert rgb[0, 0, 0] == pytest.approx(5.0, rel=0.01)  # own tolerance: RGBE
    assert rgb[0, 0, 2] == 0


def test_shared_exr_reads(test_data):
    data = io.read_hdr_image(test_data / "envmaps" / "blender_studio.exr")
    assert data.shape == (512, 1024, 3) and data.dtype == np.float32
    assert data.min() >= 0 and 100 < data.max() < 130


def test_errors(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        io.read_frame(tmp_path / "missing.png")
    (tmp_path / "junk.png").write_bytes(b"not an image at all")
    with pytest.raises(InputError, match="not an image"):
        io.read_frame(tmp_path / "junk.png")
    (tmp_path / "junk.exr").write_bytes(b"not an exr")
    with pytest.raises(InputError, match="OpenEXR"):
        io.read_hdr_image(tmp_path / "junk.exr")
    nan = np.ones((4, 8, 3), np.float32)
    nan[1, 1, 1] = np.nan
    write_unchecked_exr(tmp_path / "nan.exr", nan)
    with pytest.raises(InputError, match="NaN"):
        io.read_hdr_image(tmp_path / "nan.exr")


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    def boom(tmp):
        open(tmp, "w").write("partial")
        raise RuntimeError("disk full")
    with pytest.raises(InputError, match=r"out.json: cannot be written \(disk full\)"):
        io.atomic_write(tmp_path / "out.json", boom)  # a codec's error, said as one line
    assert list(tmp_path.iterdir()) == []


def test_preview_exposure():
    assert to_preview(np.full((1, 1, 3), 0.09, np.float32), exposure=2.0)[0, 0, 0] == 118  # 0.4614 * 255


def test_atomic_write_gives_ordinary_permissions(tmp_path):
    import os
    mask = os.umask(0o022)
    os.umask(mask)
    path = io.write_json(tmp_path / "x.json", {"a": 1})
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


#: the sRGB transfer's numbers as they would be copied (colour.py's constants are their owner)
_SRGB_LITERALS = re.compile(r"12\.92|0\.04045|0\.0031308|1\.055")


def test_srgb_constants_have_one_owner_and_the_copies_follow_it():
    """camlight.colour states the sRGB constants; the GL renderer's shader is generated from
    them, and the studio page's two JavaScript copies (the panels' encoding, the added
    colour's decoding) are these expressions of them. No other file of the package or the
    clients writes the numbers (three.js, vendored, has its own)."""
    from pathlib import Path

    from camlight import colour
    from camlight.render import gl

    t_enc, t_dec = colour.SRGB_ENCODE_THRESHOLD, colour.SRGB_DECODE_THRESHOLD
    slope, scale = colour.SRGB_LINEAR_SLOPE, colour.SRGB_SCALE
    offset, exponent = colour.SRGB_OFFSET, colour.SRGB_EXPONENT
    # the formulas themselves, against the functions (one code each side of both thresholds)
    e = np.float32([t_dec - 1e-4, t_dec + 1e-4, 0.5])
    np.testing.assert_allclose(colour.srgb_to_linear(e), np.where(
        e <= t_dec, e / slope, ((e + offset) / scale) ** exponent), rtol=F32_RTOL)
    assert abs(scale - offset - 1.0) < 1e-12 and abs(t_dec / slope - t_enc) < 1e-6  # E(1) = 1; the thresholds meet

    assert gl.SRGB_ENCODE_GLSL == (f"mix({slope!r} * x, {scale!r} * pow(x, vec3(1.0 / "
                                   f"{exponent!r})) - {offset!r}, step({t_enc!r}, x))")
    assert "{srgb_encode}" in gl._FRAGMENT

    package = Path(colour.__file__).parent
    page = (package / "serve" / "static" / "studio.html").read_text(encoding="utf-8")
    encode = f"v <= {t_enc!r} ? {slope!r} * v : {scale!r} * v ** (1 / {exponent!r}) - {offset!r}"
    decode = f"c <= {t_dec!r} ? c / {slope!r} : ((c + {offset!r}) / {scale!r}) ** {exponent!r}"
    assert encode in page and decode in page
    left = page.replace(encode, "").replace(decode, "")
    assert not _SRGB_LITERALS.search(left), _SRGB_LITERALS.search(left)

    roots = [package, package.parents[1] / "clients"]
    copies = sorted(str(p.relative_to(package.parents[1])) for root in roots if root.is_dir()
                    for p in root.rglob("*")
                    if p.suffix in (".py", ".js", ".html", ".glsl") and "vendor" not in p.parts
                    and p not in (package / "colour.py", package / "serve/static/studio.html")
                    and _SRGB_LITERALS.search(p.read_text(encoding="utf-8", errors="replace")))
    assert not copies, f"sRGB constants copied outside camlight.colour: {copies}"
