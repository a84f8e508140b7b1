"""Property-based tests (Hypothesis, bounded examples) of the readers and the option parsers:
whatever the bytes or the text, the result is a valid value or a `CamlightError` (an argparse
type error for argparse types), never another exception, never NaN, never a hang."""

from __future__ import annotations

import argparse
import math
import struct
import zlib

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from camlight.errors import CamlightError

SETTINGS = settings(max_examples=150, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])


def _valid_files() -> dict[str, bytes]:
    """One small valid file of every type the readers take."""
    import tempfile
    from pathlib import Path

    from camlight.io import write_hdr_image

    rng = np.random.default_rng(5)
    img = rng.integers(0, 256, (12, 16, 3), np.uint8)
    out = {ext: cv2.imencode(ext, img)[1].tobytes() for ext in (".png", ".jpg")}
    with tempfile.TemporaryDirectory() as d:
        for ext in (".exr", ".hdr"):
            write_hdr_image(Path(d) / f"a{ext}", rng.random((12, 16, 3)).astype(np.float32))
            out[ext] = (Path(d) / f"a{ext}").read_bytes()
    return out


VALID = _valid_files()


def _mutate(data: bytes, cut: int, flips: list[tuple[int, int]]) -> bytes:
    """`data` truncated at `cut` (a fraction in 1/1000) with some bytes replaced."""
    b = bytearray(data[: max(0, len(data) * cut // 1000)])
    for pos, value in flips:
        if b:
            b[pos % len(b)] = value
    return bytes(b)


mutations = st.tuples(st.integers(0, 1000),
                      st.lists(st.tuples(st.integers(0, 1 << 20), st.integers(0, 255)),
                               max_size=6))


def _check_read(read, path):
    try:
        image = read(path)
    except CamlightError as exc:
        assert "\n" not in str(exc)
        return
    assert image.dtype == np.float32 and image.ndim == 3 and image.shape[2] == 3
    assert np.isfinite(image).all() and image.min() >= 0


@SETTINGS
@given(ext=st.sampled_from(sorted(VALID)), mutation=mutations)
def test_read_frame_of_damaged_files_is_an_image_or_one_camlight_error(tmp_path, ext, mutation):
    from camlight.io import read_frame

    path = tmp_path / f"f{ext}"
    path.write_bytes(_mutate(VALID[ext], *mutation))
    _check_read(read_frame, path)


@SETTINGS
@given(ext=st.sampled_from([".exr", ".hdr"]), mutation=mutations)
def test_read_hdr_image_of_damaged_files_is_a_map_or_one_camlight_error(tmp_path, ext,
                                                                        mutation):
    from camlight.io import read_hdr_image

    path = tmp_path / f"m{ext}"
    path.write_bytes(_mutate(VALID[ext], *mutation))
    _check_read(read_hdr_image, path)


@SETTINGS
@given(ext=st.sampled_from([".png", ".jpg", ".exr", ".hdr"]), data=st.binary(max_size=600))
def test_readers_of_arbitrary_bytes(tmp_path, ext, data):
    from camlight.io import read_frame, read_hdr_image

    path = tmp_path / f"x{ext}"
    path.write_bytes(data)
    _check_read(read_frame, path)
    if ext in (".exr", ".hdr"):
        _check_read(read_hdr_image, path)


@SETTINGS
@given(width=st.integers(1, 1 << 31), height=st.integers(1, 1 << 31))
def test_a_png_header_of_any_size_is_read_or_refused_without_allocating_it(tmp_path, width,
                                                                           height):
    """A header that claims more pixels than camlight reads is refused from the header."""
    from camlight.io import MAX_IMAGE_PIXELS, read_frame

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0,
                                                            0, 0))
           + chunk(b"IDAT", zlib.compress(b"\0" * 16)) + chunk(b"IEND", b""))
    path = tmp_path / "h.png"
    path.write_bytes(png)
    if width * height > MAX_IMAGE_PIXELS:
        with pytest.raises(CamlightError, match="more than camlight reads"):
            read_frame(path)
    else:
        _check_read(read_frame, path)


# -- option parsers ---------------------------------------------------------------------------

texts = st.one_of(st.text(max_size=24),
                  st.text(alphabet="0123456789.,xX-+eEinfa ", max_size=24),
                  st.builds(lambda a, b: f"{a}x{b}", st.floats(allow_nan=True),
                            st.floats(allow_nan=True)))


def _argparse_type(func, text):
    try:
        return func(text)
    except argparse.ArgumentTypeError as exc:
        assert "\n" not in str(exc)
        return None


@SETTINGS
@given(text=texts)
def test_numeric_option_types(text):
    from camlight.cli import MAX_COUNT, MAX_SIZE, MAX_VALUE, finite_float, positive_int, \
        seed_int, size_int
    from camlight.cli.render import parse_size

    value = _argparse_type(finite_float, text)
    assert value is None or (math.isfinite(value) and abs(value) <= MAX_VALUE)
    value = _argparse_type(positive_int, text)
    assert value is None or 1 <= value <= MAX_COUNT
    value = _argparse_type(size_int, text)
    assert value is None or 1 <= value <= MAX_SIZE
    value = _argparse_type(seed_int, text)
    assert value is None or value >= 0
    value = _argparse_type(parse_size, text)
    assert value is None or all(1 <= v <= 16384 for v in value)


def _camlight_parse(func, *args):
    try:
        return func(*args)
    except CamlightError as exc:
        assert "\n" not in str(exc)
        return None


@SETTINGS
@given(text=texts)
def test_fov_resolution_list_and_extrapolation_parsers(text):
    from camlight.camera import Camera, parse_fov
    from camlight.cli._maps import parse_list
    from camlight.extrapolation import Extrapolation, parse_extrapolation
    from camlight.sources import parse_resolution

    fov = _camlight_parse(parse_fov, text)
    if fov is not None:  # two numbers: a camera of them is built or refused, cleanly
        assert len(fov) == 2
        camera = _camlight_parse(Camera.from_degrees, 64, 48, *fov)
        assert camera is None or 0 < camera.fov_x_eff < math.pi
    res = _camlight_parse(parse_resolution, text)
    assert res is None or (res[0] >= 2 and res[1] >= 2 and res[0] * res[1] <= 8192 ** 2)
    values = _camlight_parse(parse_list, text, "--weights")
    assert values is None or all(math.isfinite(v) and abs(v) <= 1e30 for v in values)
    ext = _camlight_parse(parse_extrapolation, f"constant:{text}")
    assert ext is None or (isinstance(ext, Extrapolation)
                           and all(0 <= c <= 1e30 for c in ext.options["rgb"]))
    ext = _camlight_parse(parse_extrapolation, text)
    assert ext is None or isinstance(ext, Extrapolation)


toml_values = st.one_of(st.integers(-10**20, 10**20), st.floats(allow_nan=True), st.booleans(),
                        st.text(max_size=12))


@SETTINGS
@given(table=st.dictionaries(st.sampled_from(["source", "fov", "resolution", "fps", "mirrored",
                                              "projection", "widen", "exposure_lock", "yaw",
                                              "pitch", "other"]), toml_values, max_size=4),
       junk=st.binary(max_size=16))
def test_config_files_give_valid_options_or_one_camlight_error(tmp_path, table, junk):
    from camlight.sources import SourceOptions, load_config, options_from_config

    def toml(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            return "nan" if math.isnan(v) else ("inf" if v == math.inf else
                                                "-inf" if v == -math.inf else repr(v))
        if isinstance(v, int):
            return str(v)
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    path = tmp_path / "camera.toml"
    text = "".join(f"{k} = {toml(v)}\n" for k, v in table.items())
    path.write_bytes(text.encode("utf-8", "surrogatepass") + junk)
    config = _camlight_parse(load_config, path)
    if config is None:
        return
    fields = _camlight_parse(options_from_config, config)
    if fields is None:
        return
    options = SourceOptions(**fields)
    camera = _camlight_parse(options.camera, 64, 48)
    if camera is not None:
        assert all(math.isfinite(a) for a in (camera.yaw_rad, camera.pitch_rad, camera.widen))


# -- the server's WebSocket message parser (camlight.serve.app) ---------------------------------

#: any JSON value, a few levels deep, with the field names the parser looks for
_JSON_KEYS = st.sampled_from(["type", "rate", "maps", "map", "layout", "size", "for",
                              "preview", "width", "extrapolation", "smoothing_half_life_s",
                              "room", "added_weight", "added_constant", "x"])
_JSON_LEAVES = (st.none() | st.booleans() | st.integers(-2**70, 2**70)
                | st.floats(allow_nan=True, allow_infinity=True)
                | st.sampled_from(["subscribe", "settings", "diffuse", "glossy", "cube",
                                   "latlong", "angular", "three", "blender", "unreal",
                                   "border", "constant:1,1,1", "", "nonsense"]))
_JSON = st.recursive(_JSON_LEAVES, lambda inner: st.lists(inner, max_size=5)
                     | st.dictionaries(_JSON_KEYS, inner, max_size=6), max_leaves=20)


def _message(kind: str):
    return st.fixed_dictionaries({"type": st.just(kind)},
                                 optional={k: _JSON for k in ("rate", "maps", "preview",
                                                              "extrapolation",
                                                              "smoothing_half_life_s", "room",
                                                              "added_weight",
                                                              "added_constant")})


@SETTINGS
@given(text=st.text(max_size=200) | st.builds(
    lambda n, c: c * n, st.integers(0, 200_000), st.sampled_from(["[", "{\"a\":", "[[{\"b\":"])))
def test_the_message_parser_takes_any_text(text):
    """Any text: a message dict of a known type, or ValueError with a one-line reason (deep
    nesting included, which Python's own decoder answers with RecursionError)."""
    from camlight.serve.app import MAX_MESSAGE_DEPTH, parse_message
    from camlight.io import json_depth

    try:
        message = parse_message(text)
    except ValueError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    assert isinstance(message, dict) and message["type"] in ("subscribe", "settings")
    assert json_depth(message) <= MAX_MESSAGE_DEPTH


@SETTINGS
@given(message=_message("subscribe"))
def test_a_subscription_is_checked_or_refused_never_an_exception(message):
    """Whatever the fields hold: a subscription whose every value is in range, or a
    ValueError that names the field."""
    from camlight.serve.app import MAX_MAP_SIZES, MAX_MAPS, parse_subscription
    from camlight.serve.hub import MAX_PREVIEW_WIDTH

    try:
        sub = parse_subscription(message)
    except ValueError as exc:
        assert str(exc).split(":")[0].split(".")[0] in ("rate", "maps", "preview"), str(exc)
        return
    assert sub["rate"] is None or (isinstance(sub["rate"], float) and 0 < sub["rate"] <= 240)
    for m in sub["maps"] or ():
        assert m["map"] in ("diffuse", "glossy") and m["layout"] in MAX_MAP_SIZES
        assert type(m["size"]) is int and 1 <= m["size"] <= MAX_MAP_SIZES[m["layout"]]
    assert sub["maps"] is None or 1 <= len(sub["maps"]) <= MAX_MAPS
    width = (sub["preview"] or {}).get("width", 8)
    assert type(width) is int and 8 <= width <= MAX_PREVIEW_WIDTH


@SETTINGS
@given(message=_message("settings"))
def test_settings_are_typed_or_refused_never_an_exception(message):
    from camlight.serve.app import parse_settings

    try:
        fields = parse_settings(message)
    except ValueError as exc:
        assert str(exc).startswith("bad settings: ")
        return
    assert fields["room"] in (None, True, False)
    for name in ("smoothing_half_life_s", "added_weight"):
        assert fields[name] is None or type(fields[name]) in (int, float)
    assert fields["extrapolation"] is None or isinstance(fields["extrapolation"], str)
    constant = fields["added_constant"]
    assert constant is None or (len(constant) == 3 and all(type(c) in (int, float)
                                                           for c in constant))
