"""The bad-input corpus: files, option values and configs that every command must refuse.

`make_corpus(folder)` writes the files (small, generated here rather than stored); `cases()`
lists (command, case id, argv template) for every command registered in `camlight.cli`.
Placeholders in an argv template: {C} the corpus folder, {OUT} a pre-filled output folder.

A case passes (`problems` returns nothing) when the command exits with 1 or 2, prints exactly one
line on stderr, shows no traceback, and leaves the output folder, the working folder and the
folder around them exactly as they were. The categories counted when it does not are those of
the issue: traceback, data loss, silent garbage (exit 0), wrong exit code, multi-line stderr.

A command without an entry in `BASE` is still run with the generic cases (an unknown option, a
missing file, every typed option with impossible values); add its base arguments there to have
its input files and options run through the whole corpus.
"""

from __future__ import annotations

import argparse
import io
import os
import struct
import zlib
from pathlib import Path

import numpy as np

__all__ = ["ALLOWED_CODES", "BASE", "EXTRA", "LOUD", "cases", "make_corpus", "make_output_folder",
           "problems", "run_in_process", "snapshot"]


# -- the files -------------------------------------------------------------------------------

def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def _png_bomb(width: int, height: int) -> bytes:
    """A PNG header that claims width x height RGB pixels, with almost no pixel data."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", ihdr)
            + _png_chunk(b"IDAT", zlib.compress(b"\0" * 64)) + _png_chunk(b"IEND", b""))


def _write_exr(path: Path, rgb: np.ndarray | None = None, channels: dict | None = None) -> None:
    import OpenEXR

    chans = channels if channels is not None else {"RGB": np.ascontiguousarray(rgb, np.float32)}
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
                      chans) as f:
        f.write(str(path))


def _encode(ext: str, image: np.ndarray) -> bytes:
    import cv2

    ok, buf = cv2.imencode(ext, image)
    assert ok
    return buf.tobytes()


def make_corpus(folder: Path) -> Path:
    """Write the bad inputs (and the few good ones the cases need) into `folder`."""
    c = Path(folder)
    c.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(10)
    frame8 = rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
    latlong = (rng.random((16, 32, 3)) + 0.1).astype(np.float32)
    # good inputs, for the cases where only an option is bad
    (c / "good.png").write_bytes(_encode(".png", frame8))
    (c / "frame2.png").write_bytes(_encode(".png", frame8[::-1]))
    _write_exr(c / "good.exr", latlong)
    maps = c / "maps"
    maps.mkdir(exist_ok=True)
    _write_exr(maps / "diffuse.exr", np.full((16, 16, 3), 0.5, np.float32))
    _write_exr(maps / "glossy.exr", np.full((16, 16, 3), 0.5, np.float32))
    good_png, good_exr = (c / "good.png").read_bytes(), (c / "good.exr").read_bytes()
    hdr = _encode(".hdr", latlong[..., ::-1])
    jpg = _encode(".jpg", frame8)

    # empty, truncated, wrong content
    for ext, whole in ((".png", good_png), (".exr", good_exr), (".hdr", hdr), (".jpg", jpg)):
        (c / f"empty{ext}").write_bytes(b"")
        (c / f"truncated{ext}").write_bytes(whole[: len(whole) // 2])
        (c / f"text{ext}").write_bytes(b"this is not an image\n" * 4)
    (c / "png_named.hdr").write_bytes(good_png)            # a PNG with a Radiance name
    (c / "png_named.exr").write_bytes(good_png)
    (c / "exr_named.png").write_bytes(good_exr)
    # decompression bombs: headers that claim 100000 x 100000 pixels
    (c / "bomb.png").write_bytes(_png_bomb(100_000, 100_000))
    (c / "bomb.hdr").write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n"
                                 + b"\x02\x02\x80\x00" * 16)
    # values: NaN, Inf, float32 overflow
    bad = latlong.copy()
    bad[3, 4] = np.nan
    _write_exr(c / "nan.exr", bad)
    bad = latlong.copy()
    bad[5, 6, 1] = np.inf
    _write_exr(c / "inf.exr", bad)
    # odd shapes and channels
    _write_exr(c / "one_px.exr", np.ones((1, 1, 3), np.float32))
    (c / "one_px.png").write_bytes(_encode(".png", np.zeros((1, 1, 3), np.uint8)))
    _write_exr(c / "z_only.exr", channels={"Z": np.ones((8, 16), np.float32)})
    # valid images that are no environment map (the map commands read .exr/.hdr only)
    (c / "grey16.png").write_bytes(_encode(".png", np.full((16, 32), 40000, np.uint16)))
    (c / "grey.png").write_bytes(_encode(".png", np.full((16, 32), 100, np.uint8)))
    (c / "rgba.png").write_bytes(_encode(".png", np.full((16, 32, 4), 100, np.uint8)))
    (c / "grey16_1px.png").write_bytes(_encode(".png", np.full((1, 1), 40000, np.uint16)))
    (c / "folder.exr").mkdir(exist_ok=True)
    # videos
    (c / "empty.mp4").write_bytes(b"")
    (c / "text.mp4").write_bytes(b"not a video\n" * 64)
    # meshes
    (c / "huge.stl").write_bytes(b"\0" * 80 + struct.pack("<I", 2_000_000_000) + b"\0" * 500)
    (c / "text.stl").write_bytes(b"solid x\nfacet nonsense\n")
    (c / "empty.obj").write_bytes(b"")
    (c / "garbage.glb").write_bytes(b"glTF\x02\0\0\0" + b"\xff" * 40)
    # maps folders for render
    for name, d, g in (("maps_nan", bad, None), ("maps_nonsquare", latlong, None),
                       ("maps_missing", None, None)):
        m = c / name
        m.mkdir(exist_ok=True)
        if d is not None:
            _write_exr(m / "diffuse.exr", d)
            _write_exr(m / "glossy.exr", d)
    # panorama folders for eval and bench
    (c / "no_panoramas").mkdir(exist_ok=True)
    (c / "panoramas").mkdir(exist_ok=True)
    _write_exr(c / "panoramas" / "a.exr", latlong)
    one_bad = c / "one_bad_panorama"
    one_bad.mkdir(exist_ok=True)
    _write_exr(one_bad / "a.exr", latlong)
    (one_bad / "b.exr").write_bytes(good_exr[: len(good_exr) // 2])
    nan_dir = c / "nan_panorama"
    nan_dir.mkdir(exist_ok=True)
    (nan_dir / "nan.exr").write_bytes((c / "nan.exr").read_bytes())
    # config files for live
    configs = {
        "config_not_utf8.toml": b"fov = \"62x48\"\n# \xff\xfe caf\xe9\n",
        "config_pitch_inf.toml": b"pitch = inf\n",
        "config_yaw_nan.toml": b"yaw = nan\n",
        "config_widen_neg.toml": b"widen = -1\n",
        "config_fov_zero.toml": b"fov = \"0x0\"\n",
        "config_fov_one.toml": b"fov = 62\n",
        "config_fps_zero.toml": b"fps = 0\n",
        "config_fps_tiny.toml": b"fps = 1e-300\n",
        "config_resolution.toml": b"resolution = \"axb\"\n",
        "config_unknown_key.toml": b"focal = 3\n",
        "config_wrong_type.toml": b"mirrored = \"yes\"\n",
        "config_invalid.toml": b"fov = [\n",
        "config_projection.toml": b"projection = \"magic\"\n",
    }
    for name, text in configs.items():
        (c / name).write_bytes(text)
    (c / "text.npz").write_bytes(b"not a numpy archive")
    # room maps (camlight capture's ROOM.exr + ROOM.json) for --room: one good (the 62x48
    # webcam the commands assume), the others each wrong in one way
    import json

    def room(name: str, rgb: np.ndarray | None, fov=(62.0, 48.0), text: str | None = None):
        if rgb is not None:
            _write_exr(c / f"{name}.exr", rgb)
        cam = {"width": 64, "height": 48, "fov_x_deg": fov[0], "fov_y_deg": fov[1],
               "model": "pinhole", "mirrored": False, "widen": 1.0}
        (c / f"{name}.json").write_text(text if text is not None
                                        else json.dumps({"camera": cam, "frames_used": 3}))
    room("room", latlong)
    room("room_other_camera", latlong, fov=(90.0, 70.0))
    room("room_bad_json", latlong, text="{")
    room("room_nan", bad)
    room("room_square", np.full((16, 16, 3), 0.5, np.float32))
    (c / "room_truncated.exr").write_bytes(good_exr[: len(good_exr) // 2])
    room("room_truncated", None)
    # rooms whose values are no radiance: negative, all zeros, so large the sums overflow
    room("room_negative", latlong - 0.6)
    room("room_zero", np.zeros_like(latlong))
    room("room_huge", np.full_like(latlong, 3e38))
    # ROOM.json as JSON of the wrong type, and nested deeply
    for name, text in _WRONG_JSON.items():
        room(f"room_json_{name}", latlong, text=text)
    room("room_json_camera_text", latlong, text=json.dumps({"camera": "webcam"}))
    room("room_json_camera_list", latlong, text=json.dumps({"camera": [62, 48]}))
    room("room_json_camera_deep", latlong, text=json.dumps({"camera": {"width": [[[64]]]}}))
    # a coverage picture beside the room that is no PNG, and a PNG bomb
    room("room_coverage_text", latlong)
    (c / "room_coverage_text.coverage.png").write_bytes(b"not a png\n" * 8)
    room("room_coverage_bomb", latlong)
    (c / "room_coverage_bomb.coverage.png").write_bytes(_png_bomb(100_000, 100_000))
    # response curves (merge-hdr --response) as JSON of the wrong type and nested deeply
    for name, text in _WRONG_JSON.items():
        (c / f"response_{name}.json").write_text(text)
    (c / "response_table_text.json").write_text(json.dumps({"table": "linear"}))
    (c / "response_table_short.json").write_text(json.dumps({"table": [[0, 0, 0]] * 3}))
    (c / "response_table_deep.json").write_text(json.dumps({"table": [[[[0.5]]]] * 256}))
    # panorama folders for eval: negative radiance, a FIFO and a dangling link named .exr
    neg = c / "negative_panorama"
    neg.mkdir(exist_ok=True)
    _write_exr(neg / "negative.exr", -latlong)
    fifo = c / "fifo_panorama"
    fifo.mkdir(exist_ok=True)
    _write_exr(fifo / "a.exr", latlong)
    if not (fifo / "b.exr").exists():
        os.mkfifo(fifo / "b.exr")
    # an export folder whose manifest is JSON of the wrong type or nested deeply: not an
    # earlier camlight export, so nothing in it may be replaced
    for name, text in _WRONG_JSON.items():
        folder = c / f"export_manifest_{name}"
        folder.mkdir(exist_ok=True)
        (folder / "manifest.json").write_text(text)
        (folder / "px.exr").write_bytes(good_exr)
    dangling = c / "dangling_panorama"
    dangling.mkdir(exist_ok=True)
    _write_exr(dangling / "a.exr", latlong)
    if not os.path.lexists(dangling / "b.exr"):
        os.symlink(c / "no_such_panorama.exr", dangling / "b.exr")
    # CAMERA.json files for --camera (the good frames are 64 x 48)
    cam = {"format": "camlight-camera", "version": 1, "model": "opencv", "width": 64,
           "height": 48, "fx": 50.0, "fy": 50.0, "cx": 31.5, "cy": 23.5,
           "distortion": [-0.1, 0.0, 0.0, 0.0, 0.0]}
    cameras = {
        "camera_ok": cam,
        "camera_other_size": {**cam, "width": 640, "height": 480},
        "camera_fx_text": {**cam, "fx": "wide"},
        "camera_fx_negative": {**cam, "fx": -50.0},
        "camera_two_coeffs": {**cam, "distortion": [0.1, 0.2]},
        "camera_newer": {**cam, "version": 99},
        "camera_model_unknown": {**cam, "model": "magic"},
        "camera_principal_outside": {**cam, "cx": 500.0},
        "camera_not_ours": {"camera": {"width": 64}},
        "camera_response_falling": {**cam, "response": {"kind": "polynomial",
                                                        "params": [3.0, -2.0]}},
        "camera_response_unknown": {**cam, "response": {"kind": "magic"}},
    }
    for name, doc in cameras.items():
        (c / f"{name}.json").write_text(json.dumps(doc))
    (c / "camera_corrupt.json").write_text('{"format": "camlight-camera", ')
    (c / "camera_list.json").write_text("[1, 2, 3]")
    (c / "camera_deep.json").write_text("[" * 100_000 + "]" * 100_000)
    (c / "camera_nan.json").write_text(json.dumps(cam).replace("50.0,", "NaN,", 1))
    return c


#: CAMERA.json files --camera refuses (for the 64 x 48 good frames)
BAD_CAMERAS = ("missing.json", "camera_other_size.json", "camera_fx_text.json",
               "camera_fx_negative.json", "camera_two_coeffs.json", "camera_newer.json",
               "camera_model_unknown.json", "camera_principal_outside.json",
               "camera_not_ours.json", "camera_corrupt.json", "camera_list.json",
               "camera_deep.json", "camera_nan.json", "camera_response_falling.json",
               "camera_response_unknown.json", "good.png", "folder.exr")


#: JSON files of the wrong type (a command takes a JSON object) and nested 100k levels deep
_WRONG_JSON = {"null": "null", "string": '"room"', "number": "3", "array": "[1, 2]",
               "true": "true", "deep_array": "[" * 100_000 + "]" * 100_000,
               "deep_object": '{"a": ' * 100_000 + "1" + "}" * 100_000,
               "deep_unclosed": "[" * 100_000}


#: the bad files an image or map input is given (every command that reads one gets each)
BAD_IMAGES = ("missing.png", "empty.png", "truncated.png", "text.png", "bomb.png", "one_px.png",
              "exr_named.png", "grey16_1px.png", "folder.exr", "empty.jpg", "truncated.jpg",
              "text.jpg")
BAD_HDR = ("missing.exr", "empty.exr", "truncated.exr", "text.exr", "nan.exr", "inf.exr",
           "one_px.exr", "z_only.exr", "png_named.exr", "png_named.hdr", "empty.hdr",
           "truncated.hdr", "text.hdr", "bomb.hdr", "folder.exr")
#: valid pictures that are not environment maps (the map commands read .exr/.hdr)
NOT_MAPS = ("good.png", "grey16.png", "grey.png", "rgba.png")
BAD_MAPS = BAD_HDR + NOT_MAPS + ("bomb.png",)
BAD_FRAMES = BAD_IMAGES + BAD_HDR
#: room maps --room refuses: missing, corrupt, not 2:1, no ROOM.json beside it, a broken
#: ROOM.json, NaN, another camera's room
BAD_ROOMS = ("missing.exr", "room_truncated.exr", "room_square.exr", "good.exr",
             "room_bad_json.exr", "room_nan.exr", "room_other_camera.exr", "text.exr",
             "folder.exr", "room_negative.exr", "room_zero.exr", "room_huge.exr",
             "room_json_null.exr", "room_json_string.exr", "room_json_number.exr",
             "room_json_array.exr", "room_json_true.exr", "room_json_deep_array.exr",
             "room_json_deep_object.exr", "room_json_deep_unclosed.exr",
             "room_json_camera_text.exr", "room_json_camera_list.exr",
             "room_json_camera_deep.exr", "room_coverage_text.exr", "room_coverage_bomb.exr")
#: response curves merge-hdr --response refuses: JSON of the wrong type, nested deeply, a
#: table of the wrong type or shape
BAD_RESPONSES = tuple(f"response_{name}.json" for name in (
    "null", "string", "number", "array", "true", "deep_array", "deep_object", "deep_unclosed",
    "table_text", "table_short", "table_deep")) + ("missing.json", "text.png")
#: panorama folders eval refuses (with --sweep and --bracket too)
BAD_PANORAMA_FOLDERS = ("no_panoramas", "one_bad_panorama", "nan_panorama", "missing_folder",
                        "good.exr", "negative_panorama", "fifo_panorama", "dangling_panorama")


# -- the cases -------------------------------------------------------------------------------

#: per command: a valid command line, and the slot (a word of it) that bad input files replace
#: with the files that slot is given. A run of the base itself is not a case (it may be slow).
BASE: dict[str, tuple[list[str], dict[str, tuple[str, ...]]]] = {
    "demo": (["--out", "{OUT}"], {}),
    "convert": (["{C}/good.png", "--out", "{OUT}"], {"{C}/good.png": BAD_FRAMES}),
    "convert-map": (["{C}/good.exr", "{OUT}/diffuse.exr", "--to", "angular"],
                    {"{C}/good.exr": BAD_MAPS}),
    "live": (["--source", "{C}/good.png", "--frames", "1", "--out", "{OUT}", "--quiet"],
             {"{C}/good.png": BAD_FRAMES + ("empty.mp4", "text.mp4", "nothing*.png")}),
    "render": (["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--out", "{OUT}/sheet.png"],
               {"builtin:sphere": ("huge.stl", "text.stl", "empty.obj", "garbage.glb",
                                   "missing.obj", "good.png"),
                "{C}/maps": ("maps_nan", "maps_nonsquare", "maps_missing", "missing_maps",
                             "good.exr")}),
    "lights": (["{C}/good.exr", "--json", "{OUT}/estimate.json", "--gltf", "{OUT}/scene.gltf"],
               {"{C}/good.exr": BAD_MAPS}),
    "combine": (["{C}/good.exr", "{C}/good.exr", "--out", "{OUT}/diffuse.exr"],
                {"{C}/good.exr": BAD_MAPS}),
    "export": (["{C}/good.exr", "--format", "latlong", "--out", "{OUT}/diffuse.exr"],
               {"{C}/good.exr": BAD_MAPS}),
    "eval": (["--envmaps", "{C}/panoramas", "--yaws", "0", "--modes", "average"],
             {"{C}/panoramas": BAD_PANORAMA_FOLDERS}),
    "bench": (["--frames", "1", "--envmaps", "{C}/no_panoramas"], {}),
    # commands on their way in from other branches (their command lines as of this writing;
    # a table for a command that is not registered is not used)
    "capture": (["--source", "{C}/good.png", "--frames", "1", "--out", "{OUT}/room.exr",
                 "--quiet"], {"{C}/good.png": BAD_FRAMES}),
    "merge-hdr": (["{C}/good.png", "{C}/good.png", "--ev", "0,1", "--out", "{OUT}/diffuse.exr"],
                  {"{C}/good.png": BAD_IMAGES}),
    "calibrate-response": (["{C}/good.png", "{C}/good.png", "{C}/good.png", "--ev", "0,1,2",
                            "--out", "{OUT}/estimate.json"], {"{C}/good.png": BAD_IMAGES}),
    "serve": (["--source", "{C}/good.png", "--port", "0", "--snapshots", "{OUT}"],
              {"{C}/good.png": BAD_FRAMES}),
    # random pixels: no board is found in them, a one-line error like every bad picture
    "calibrate-camera": (["{C}/good.png", "{C}/good.png", "{C}/good.png", "--out",
                          "{OUT}/camera.json"], {"{C}/good.png": BAD_IMAGES}),
    "help": (["conventions"], {}),
    # dataset and batch refuse what they can before any work (no inputs at all, a missing
    # folder); a bad file among the inputs is, by design, one failed item recorded
    # in OUT/report.json while the others complete, exit 1: tests/test_batch.py tests that
    "dataset": (["{C}/panoramas", "--out", "{OUT}"],
                {"{C}/panoramas": ("no_panoramas", "missing_folder")}),
    "batch": (["convert-map", "{C}/good.exr", "--out", "{OUT}", "--to", "angular"],
              {"{C}/good.exr": ("missing_folder",)}),
}

#: explicit cases: the semantic limits no option type states
EXTRA: dict[str, list[tuple[str, list[str]]]] = {
    "convert": [
        ("seed-negative", ["{C}/good.png", "--seed", "-1", "--out", "{OUT}"]),
        ("fov-zero", ["{C}/good.png", "--fov", "0x0", "--out", "{OUT}"]),
        ("fov-one-number", ["{C}/good.png", "--fov", "62", "--out", "{OUT}"]),
        ("fov-180", ["{C}/good.png", "--fov", "180x90", "--out", "{OUT}"]),
        ("fov-nan", ["{C}/good.png", "--fov", "nanx48", "--out", "{OUT}"]),
        ("fov-text", ["{C}/good.png", "--fov", "widex48", "--out", "{OUT}"]),
        ("extrapolation-unknown", ["{C}/good.png", "--extrapolation", "magic", "--out", "{OUT}"]),
        ("extrapolation-overflow", ["{C}/good.png", "--extrapolation", "constant:3e38",
                                    "--out", "{OUT}"]),
        ("extrapolation-negative", ["{C}/good.png", "--extrapolation", "constant:-1,0,0",
                                    "--out", "{OUT}"]),
        ("extrapolation-nan", ["{C}/good.png", "--extrapolation", "constant:nan",
                               "--out", "{OUT}"]),
        ("exponent-huge", ["{C}/good.png", "--exponent", "1e308", "--out", "{OUT}"]),
        ("exponent-zero", ["{C}/good.png", "--exponent", "0", "--out", "{OUT}"]),
        ("widen-zero", ["{C}/good.png", "--widen", "0", "--out", "{OUT}"]),
        ("widen-negative", ["{C}/good.png", "--widen", "-2", "--out", "{OUT}"]),
        ("pitch-huge", ["{C}/good.png", "--pitch", "1e308", "--out", "{OUT}"]),
        ("out-empty", ["{C}/good.png", "--out", ""]),
        ("out-is-file", ["{C}/good.png", "--out", "{OUT}/diffuse.exr"]),
        ("input-is-an-output", ["{OUT}/frame.png", "--out", "{OUT}"]),
        *[(f"camera<-{name}", ["{C}/good.png", "--camera", f"{{C}}/{name}", "--out", "{OUT}"])
          for name in BAD_CAMERAS],
        ("camera-and-fov", ["{C}/good.png", "--camera", "{C}/camera_ok.json", "--fov",
                            "62x48", "--out", "{OUT}"]),
    ],
    "capture": [
        ("bracket-text", ["--source", "{C}/good.png", "--bracket", "bright", "--out",
                          "{OUT}/room.exr", "--quiet"]),
        ("bracket-one-stop", ["--source", "{C}/good.png", "--bracket", "0", "--out",
                              "{OUT}/room.exr", "--quiet"]),
        ("bracket-inf", ["--source", "{C}/good.png", "--bracket", "0,-inf", "--out",
                         "{OUT}/room.exr", "--quiet"]),
        ("bracket-auto-on-a-recording", ["--source", "{C}/good.png", "--bracket", "auto",
                                         "--out", "{OUT}/room.exr", "--quiet"]),
    ],
    "convert-map": [
        ("out-txt", ["{C}/good.exr", "{OUT}/notes.txt", "--to", "angular"]),
        ("out-empty", ["{C}/good.exr", "", "--to", "angular"]),
        ("to-unknown", ["{C}/good.exr", "{OUT}/diffuse.exr", "--to", "sphere"]),
        ("from-wrong-aspect", ["{C}/good.exr", "{OUT}/diffuse.exr", "--to", "angular",
                               "--from", "angular"]),
        ("out-is-input", ["{OUT}/diffuse.exr", "{OUT}/diffuse.exr", "--to", "latlong"]),
    ],
    "live": [
        *[(name.removesuffix(".toml"), ["--source", "{C}/good.png", "--config", f"{{C}}/{name}",
                                        "--frames", "1", "--out", "{OUT}", "--quiet"])
          for name in ("config_not_utf8.toml", "config_pitch_inf.toml", "config_yaw_nan.toml",
                       "config_widen_neg.toml", "config_fov_zero.toml", "config_fov_one.toml",
                       "config_fps_zero.toml", "config_fps_tiny.toml", "config_resolution.toml",
                       "config_unknown_key.toml", "config_wrong_type.toml",
                       "config_invalid.toml", "config_projection.toml", "missing.toml")],
        ("fps-tiny", ["--source", "{C}/good.png", "--fps", "1e-300", "--frames", "1",
                      "--out", "{OUT}"]),
        ("fps-zero", ["--source", "{C}/good.png", "--fps", "0", "--frames", "1", "--out", "{OUT}"]),
        ("resolution-1x1", ["--source", "sim:demo", "--resolution", "1x1", "--frames", "1"]),
        ("resolution-text", ["--source", "sim:demo", "--resolution", "big", "--frames", "1"]),
        ("resolution-huge", ["--source", "sim:demo", "--resolution", "100000x100000",
                             "--frames", "1"]),
        ("sim-bad-panorama", ["--source", "sim:{C}/truncated.exr", "--frames", "1"]),
        ("sim-not-latlong", ["--source", "sim:{C}/maps/diffuse.exr", "--frames", "1"]),
        ("sim-noise-negative", ["--source", "sim:demo", "--sim-noise", "-1", "--frames", "1"]),
        ("smooth-negative", ["--source", "{C}/good.png", "--smooth", "-1", "--frames", "1"]),
        ("write-hz-negative", ["--source", "{C}/good.png", "--write-hz", "-1", "--frames", "1"]),
        ("every-without-out", ["--source", "{C}/good.png", "--every", "2", "--frames", "1"]),
        ("add-weights-alone", ["--source", "{C}/good.png", "--add-weights", "1", "--frames", "1"]),
        ("add-map-bad", ["--source", "{C}/good.png", "--add-map", "{C}/truncated.exr",
                         "--frames", "1", "--out", "{OUT}"]),
        ("add-map-nan", ["--source", "{C}/good.png", "--add-map", "{C}/nan.exr",
                         "--frames", "1", "--out", "{OUT}"]),
        ("add-weights-count", ["--source", "{C}/good.png", "--add-map", "{C}/good.exr",
                               "--add-weights", "1,2", "--frames", "1", "--out", "{OUT}"]),
        ("seed-negative", ["--source", "{C}/good.png", "--seed", "-1", "--frames", "1",
                           "--out", "{OUT}"]),
        ("fov-zero", ["--source", "{C}/good.png", "--fov", "0x0", "--frames", "1",
                      "--out", "{OUT}"]),
        ("extrapolation-overflow", ["--source", "{C}/good.png", "--extrapolation",
                                    "constant:1e39", "--frames", "1", "--out", "{OUT}"]),
        ("out-is-file", ["--source", "{C}/good.png", "--frames", "1",
                         "--out", "{OUT}/diffuse.exr"]),
        ("out-empty", ["--source", "{C}/good.png", "--frames", "1", "--out", ""]),
        ("source-empty", ["--source", "", "--frames", "1"]),
        ("camera-absent", ["--source", "7", "--frames", "1"]),
        ("input-is-an-output", ["--source", "{OUT}/frame.png", "--frames", "1", "--out", "{OUT}"]),
        *[(f"camera<-{name}", ["--source", "{C}/good.png", "--camera", f"{{C}}/{name}",
                               "--frames", "1", "--out", "{OUT}", "--quiet"])
          for name in BAD_CAMERAS],
        ("camera-and-fov-diagonal", ["--source", "{C}/good.png", "--camera",
                                     "{C}/camera_ok.json", "--fov-diagonal", "70", "--frames",
                                     "1"]),
    ],
    "capture": [
        *[(f"camera<-{name}", ["--source", "{C}/good.png", "--camera", f"{{C}}/{name}",
                               "--frames", "1", "--out", "{OUT}/room.exr", "--quiet"])
          for name in BAD_CAMERAS],
        ("fov-diagonal-huge", ["--source", "{C}/good.png", "--fov-diagonal", "200",
                               "--frames", "1", "--out", "{OUT}/room.exr", "--quiet"]),
        ("write-camera-txt", ["--source", "{C}/good.png", "--frames", "1", "--out",
                              "{OUT}/room.exr", "--write-camera", "{OUT}/sub", "--quiet"]),
    ],
    "render": [
        ("out-jpg", ["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--out", "{OUT}/x.jpg"]),
        ("builtin-unknown", ["--mesh", "builtin:teapot", "--maps", "{C}/maps",
                             "--out", "{OUT}/sheet.png"]),
        ("exposure-negative", ["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--exposure",
                               "-1", "--out", "{OUT}/sheet.png"]),
        ("exposure-text", ["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--exposure",
                           "bright", "--out", "{OUT}/sheet.png"]),
        ("f0-two", ["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--f0", "2",
                    "--out", "{OUT}/sheet.png"]),
        ("fov-zero", ["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--fov", "0",
                      "--out", "{OUT}/sheet.png"]),
        ("size-zero", ["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--size", "0x10",
                       "--out", "{OUT}/sheet.png"]),
        ("albedo-negative", ["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--albedo",
                             "-1,0,0", "--out", "{OUT}/sheet.png"]),
        ("samples-3", ["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--samples", "3",
                       "--out", "{OUT}/sheet.png"]),
        # beyond what Mesa's llvmpipe can do (4 MSAA samples; 16384 pixels a side, too much
        # memory for a 16384 x 16384 multisampled framebuffer)
        ("samples-8-llvmpipe", ["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--samples",
                                "8", "--out", "{OUT}/sheet.png"]),
        ("size-16384-llvmpipe", ["--mesh", "builtin:sphere", "--maps", "{C}/maps", "--size",
                                 "16384x16384", "--out", "{OUT}/sheet.png"]),
    ],
    "lights": [
        ("count-zero", ["{C}/good.exr", "--count", "0"]),
        ("cone-90", ["{C}/good.exr", "--cone", "90"]),
        ("cone-zero", ["{C}/good.exr", "--cone", "0"]),
        ("lux-zero", ["{C}/good.exr", "--lux-per-unit", "0"]),
        ("lux-overflow", ["{C}/good.exr", "--lux-per-unit", "1e308", "--json",
                          "{OUT}/estimate.json", "--gltf", "{OUT}/scene.gltf"]),
        ("json-txt", ["{C}/good.exr", "--json", "{OUT}/notes.txt"]),
        ("gltf-txt", ["{C}/good.exr", "--gltf", "{OUT}/notes.txt"]),
        ("preview-jpg", ["{C}/good.exr", "--preview", "{OUT}/x.jpg"]),
        ("json-is-folder", ["{C}/good.exr", "--json", "{OUT}/sub"]),
        ("projection-wrong", ["{C}/good.exr", "--projection", "angular"]),
    ],
    "combine": [
        ("weights-count", ["{C}/good.exr", "{C}/good.exr", "--weights", "1", "--out",
                           "{OUT}/diffuse.exr"]),
        ("weights-nan", ["{C}/good.exr", "{C}/good.exr", "--weights", "nan,1", "--out",
                         "{OUT}/diffuse.exr"]),
        ("weights-text", ["{C}/good.exr", "{C}/good.exr", "--weights", "a,b", "--out",
                          "{OUT}/diffuse.exr"]),
        ("weights-overflow", ["{C}/good.exr", "{C}/good.exr", "--weights", "1e39,1", "--out",
                              "{OUT}/diffuse.exr"]),
        ("yaws-count", ["{C}/good.exr", "{C}/good.exr", "--yaws", "1,2,3", "--out",
                        "{OUT}/diffuse.exr"]),
        ("yaws-inf", ["{C}/good.exr", "{C}/good.exr", "--yaws", "inf,0", "--out",
                      "{OUT}/diffuse.exr"]),
        ("out-png", ["{C}/good.exr", "{C}/good.exr", "--out", "{OUT}/sheet.png"]),
        ("out-empty", ["{C}/good.exr", "{C}/good.exr", "--out", ""]),
        ("preview-jpg", ["{C}/good.exr", "--out", "{OUT}/diffuse.exr", "--preview",
                         "{OUT}/x.jpg"]),
        ("out-is-folder", ["{C}/good.exr", "--out", "{OUT}/sub"]),
    ],
    "export": [
        *[(f"out<-export_manifest_{name}", ["{C}/good.exr", "--format", "cube-faces", "--out",
                                             f"{{C}}/export_manifest_{name}"])
          for name in ("null", "string", "number", "array", "true", "deep_array",
                       "deep_object", "deep_unclosed")],
        ("cube-faces-into-a-project", ["{C}/good.exr", "--format", "cube-faces", "--out",
                                       "{OUT}"]),
        ("ggx-mips-into-a-project", ["{C}/good.exr", "--format", "ggx-mips", "--out", "{OUT}"]),
        ("cube-faces-into-a-file", ["{C}/good.exr", "--format", "cube-faces", "--out",
                                    "{OUT}/diffuse.exr"]),
        ("ggx-size-3", ["{C}/good.exr", "--format", "ggx-mips", "--size", "3", "--out",
                        "{OUT}/mips"]),
        ("sh-json-exr", ["{C}/good.exr", "--format", "sh-json", "--out", "{OUT}/diffuse.exr"]),
        ("cross-json", ["{C}/good.exr", "--format", "cross", "--out", "{OUT}/estimate.json"]),
        ("format-unknown", ["{C}/good.exr", "--format", "ktx3", "--out", "{OUT}/x.ktx3"]),
        ("ktx2-exr", ["{C}/good.exr", "--format", "ktx2", "--out", "{OUT}/diffuse.exr"]),
        ("ktx2-size-3", ["{C}/good.exr", "--format", "ktx2", "--size", "3", "--out",
                         "{OUT}/x.ktx2"]),
        ("ktx2-latlong-hdr", ["{C}/good.exr", "--format", "ktx2-latlong", "--out",
                              "{OUT}/x.hdr"]),
        ("vk-format-unknown", ["{C}/good.exr", "--format", "ktx2", "--vk-format", "bc6h",
                               "--out", "{OUT}/x.ktx2"]),
        ("engine-no-ktx2", ["{C}/good.exr", "--for", "godot", "--format", "ktx2", "--out",
                            "{OUT}/x.ktx2"]),
        ("babylon-env-size-48", ["{C}/good.exr", "--format", "babylon-env", "--size", "48",
                                 "--out", "{OUT}/x.env"]),
        ("babylon-env-hdr", ["{C}/good.exr", "--format", "babylon-env", "--out", "{OUT}/x.hdr"]),
        ("gltf-ibl-size-24", ["{C}/good.exr", "--format", "gltf-ibl", "--size", "24",
                              "--out", "{OUT}/x.glb"]),
        ("gltf-ibl-gltf-json", ["{C}/good.exr", "--format", "gltf-ibl", "--out",
                                "{OUT}/estimate.json"]),
        ("engine-no-babylon-env", ["{C}/good.exr", "--for", "three", "--format", "babylon-env",
                                   "--out", "{OUT}/x.env"]),
        ("engine-lights-only", ["{C}/good.exr", "--for", "gltf", "--format", "latlong",
                                "--out", "{OUT}/x.hdr"]),
        ("preview-jpg", ["{C}/good.exr", "--format", "latlong", "--out", "{OUT}/diffuse.exr",
                         "--preview", "{OUT}/x.jpg"]),
        ("out-empty", ["{C}/good.exr", "--format", "cube-faces", "--out", ""]),
        ("out-is-link", ["{C}/good.exr", "--format", "cube-faces", "--out", "{OUT}/link"]),
    ],
    "eval": [
        ("exponent-huge", ["--envmaps", "{C}/panoramas", "--exponent", "1e308"]),
        ("exponent-zero", ["--envmaps", "{C}/panoramas", "--exponent", "0"]),
        ("yaws-text", ["--envmaps", "{C}/panoramas", "--yaws", "north"]),
        ("modes-unknown", ["--envmaps", "{C}/panoramas", "--modes", "magic"]),
        ("modes-empty", ["--envmaps", "{C}/panoramas", "--modes", ","]),
        ("widen-negative", ["--envmaps", "{C}/panoramas", "--widen", "-1"]),
        ("filter-unknown", ["--envmaps", "{C}/panoramas", "--filter", "magic"]),
        ("prior-corrupt", ["--envmaps", "{C}/panoramas", "--prior", "{C}/text.npz"]),
        ("fit-prior-txt", ["--envmaps", "{C}/panoramas", "--fit-prior", "{OUT}/x.txt"]),
        ("fit-highlights-no-sweep", ["--envmaps", "{C}/panoramas", "--fit-highlights",
                                     "{OUT}/h.json"]),
        ("fit-highlights-txt", ["--envmaps", "{C}/panoramas", "--sweep", "--fit-highlights",
                                "{OUT}/h.txt"]),
        ("sweep-highlights-unknown", ["--envmaps", "{C}/panoramas", "--sweep", "--highlights",
                                      "guess"]),
        ("sweep-highlights-empty", ["--envmaps", "{C}/panoramas", "--sweep", "--highlights",
                                    ","]),
        ("sweep-highlights-corrupt", ["--envmaps", "{C}/panoramas", "--sweep", "--highlights",
                                      "{C}/room_bad_json.json"]),
        ("sweep-highlights-missing", ["--envmaps", "{C}/panoramas", "--sweep", "--highlights",
                                      "{C}/missing.json"]),
        ("sweep-highlights-not-a-model", ["--envmaps", "{C}/panoramas", "--sweep",
                                          "--highlights", "{C}/room.json"]),
        ("sweep-bracket-one-stop", ["--envmaps", "{C}/panoramas", "--sweep", "--bracket", "0"]),
        ("sweep-bracket-nan", ["--envmaps", "{C}/panoramas", "--sweep", "--bracket", "0,nan"]),
        ("sweep-bracket-twice", ["--envmaps", "{C}/panoramas", "--sweep", "--bracket", "0,-3",
                                 "--bracket", "auto"]),
        ("json-is-folder", ["--envmaps", "{C}/panoramas", "--json", "{OUT}/sub"]),
        ("camera-effects-unknown", ["--envmaps", "{C}/panoramas", "--sweep",
                                    "--camera-effects", "blur,fisheye"]),
        ("camera-effects-no-sweep", ["--envmaps", "{C}/panoramas", "--camera-effects",
                                     "realistic"]),
        ("self-calibrate-no-sweep", ["--envmaps", "{C}/panoramas", "--self-calibrate"]),
        ("noise-negative", ["--envmaps", "{C}/panoramas", "--sweep", "--noise", "-1"]),
        ("sweep-fov-impossible", ["--envmaps", "{C}/panoramas", "--sweep", "--fov", "200x48"]),
        ("sweep-size-text", ["--envmaps", "{C}/panoramas", "--sweep", "--sweep-size", "big"]),
    ],
    "bench": [
        ("json-is-folder", ["--frames", "1", "--json", "{OUT}/sub"]),
        ("envmaps-missing", ["--frames", "1", "--envmaps", "{C}/missing_folder"]),
    ],
    "help": [("unknown-topic", ["no-such-topic"])],
    "calibrate-camera": [
        ("board-text", ["{C}/good.png", "--board", "big", "--out", "{OUT}/camera.json"]),
        ("board-square", ["{C}/good.png", "--board", "7x7", "--out", "{OUT}/camera.json"]),
        ("board-one", ["{C}/good.png", "--board", "1x6", "--out", "{OUT}/camera.json"]),
        ("square-zero", ["{C}/good.png", "--square", "0mm", "--out", "{OUT}/camera.json"]),
        ("square-text", ["{C}/good.png", "--square", "wide", "--out", "{OUT}/camera.json"]),
        ("mixed-sizes", ["{C}/good.png", "{C}/grey.png", "{C}/good.png", "--out",
                         "{OUT}/camera.json"]),
        ("out-txt", ["{C}/good.png", "--out", "{OUT}/camera.txt"]),
        ("picture-jpg", ["{C}/good.png", "--out", "{OUT}/camera.json", "--picture",
                         "{OUT}/c.jpg"]),
        ("hdr-picture", ["{C}/good.exr", "--out", "{OUT}/camera.json"]),
        ("no-match", ["{C}/nothing*.png", "--out", "{OUT}/camera.json"]),
        ("empty-folder", ["{C}/no_panoramas", "--out", "{OUT}/camera.json"]),
        ("charuco-text", ["{C}/good.png", "--board", "charuco:big", "--out",
                          "{OUT}/camera.json"]),
        ("charuco-one", ["{C}/good.png", "--board", "charuco:1x5", "--out",
                         "{OUT}/camera.json"]),
        ("charuco-dictionary", ["{C}/good.png", "--board", "charuco:7x5", "--dictionary",
                                "DICT_MAGIC", "--out", "{OUT}/camera.json"]),
        ("charuco-dictionary-small", ["{C}/good.png", "--board", "charuco:30x20",
                                      "--dictionary", "DICT_4X4_50", "--out",
                                      "{OUT}/camera.json"]),
        ("charuco-marker-big", ["{C}/good.png", "--board", "charuco:7x5", "--marker", "30mm",
                                "--out", "{OUT}/camera.json"]),
        ("marker-without-charuco", ["{C}/good.png", "--marker", "10mm", "--out",
                                    "{OUT}/camera.json"]),
        ("charuco-none-found", ["{C}/good.png", "{C}/good.png", "{C}/good.png", "--board",
                                "charuco:7x5", "--out", "{OUT}/camera.json"]),
    ],
    "serve": [("port-negative", ["--source", "{C}/good.png", "--port", "-1"]),
              ("port-huge", ["--source", "{C}/good.png", "--port", "70000"]),
              # a stated webcam (given no field of view, a command takes the room's camera)
              *[(f"room<-{name}", ["--source", "{C}/good.png", "--port", "0", "--fov", "62x48",
                                   "--room", f"{{C}}/{name}"]) for name in BAD_ROOMS],
              ("add-map-bad", ["--source", "{C}/good.png", "--port", "0", "--add-map",
                               "{C}/truncated.exr"]),
              ("add-map-nan", ["--source", "{C}/good.png", "--port", "0", "--add-map",
                               "{C}/nan.exr"]),
              ("add-map-not-a-map", ["--source", "{C}/good.png", "--port", "0", "--add-map",
                                     "{C}/good.png"]),
              ("add-weights-count", ["--source", "{C}/good.png", "--port", "0", "--add-map",
                                     "{C}/good.exr", "--add-weights", "1,2"]),
              ("add-weights-alone", ["--source", "{C}/good.png", "--port", "0",
                                     "--add-weights", "1"]),
              *[(f"camera<-{name}", ["--source", "{C}/good.png", "--port", "0", "--camera",
                                     f"{{C}}/{name}"]) for name in BAD_CAMERAS],
              ("fov-diagonal-zero", ["--source", "{C}/good.png", "--port", "0",
                                     "--fov-diagonal", "0"])],
}
# --room on live and convert too (the same loader), with a stated webcam: given no field of
# view, they take the room's own camera, so another camera's room is refused only against a
# stated one
EXTRA["live"] += [(f"room<-{name}", ["--source", "{C}/good.png", "--frames", "1", "--fov",
                                     "62x48", "--room", f"{{C}}/{name}", "--quiet"])
                  for name in BAD_ROOMS]
EXTRA["convert"] += [(f"room<-{name}", ["{C}/good.png", "--fov", "62x48", "--room",
                                        f"{{C}}/{name}", "--out", "{OUT}"]) for name in BAD_ROOMS]
# eval's simulated sweeps and brackets read the same folders
EXTRA["eval"] += [(f"{flag.strip('-')}:panoramas<-{name}",
                   ["--envmaps", f"{{C}}/{name}", "--yaws", "0", flag, *value])
                  for flag, value in (("--sweep", ()), ("--bracket", ("-2,0",)))
                  for name in BAD_PANORAMA_FOLDERS]
EXTRA["merge-hdr"] = [(f"response<-{name}", ["{C}/good.png", "{C}/good.png", "--ev", "0,1",
                                             "--response", f"{{C}}/{name}",
                                             "--out", "{OUT}/diffuse.exr"])
                      for name in BAD_RESPONSES]
EXTRA["merge-hdr"] += [
    ("preview-is-a-frame", ["{C}/good.png", "{C}/frame2.png", "--ev", "0,1",
                            "--out", "{OUT}/m.exr", "--preview", "{C}/frame2.png"]),
    ("preview-is-a-frame-through-dotdot", ["{C}/good.png", "{C}/frame2.png", "--ev", "0,1",
                                           "--out", "{OUT}/m.exr", "--preview",
                                           "{C}/maps/../frame2.png"]),
    ("out-is-a-frame", ["{C}/good.png", "{C}/frame2.png", "--ev", "0,1", "--out",
                        "{C}/frame2.png"]),
]
EXTRA["calibrate-response"] = [
    ("out-is-a-frame", ["{C}/good.png", "{C}/frame2.png", "{C}/good.png", "--ev", "0,1,2",
                        "--out", "{OUT}/r.json", "--plot", "{C}/frame2.png"]),
]
# scheduler addresses no Dask client can use (a non-Dask server and a dying scheduler need
# servers: tests/test_batch.py)
EXTRA["batch"] = [(f"scheduler={address}", ["convert-map", "{C}/good.exr", "--out", "{OUT}",
                                            "--to", "angular", "--scheduler", address])
                  for address in ("tcp://[::1", "tcp://127.0.0.1:99999", "tcp://127.0.0.1:0",
                                  "nonsense:x", "tcp://:8786", "udp://127.0.0.1:8786",
                                  "tcp://a b:8786", "tcp://[::1]x:8786")]
#: the commands whose base runs with --quiet: every slot case runs without it too (a refused
#: command prints its error line alone, with or without -q)
LOUD = ("live", "capture")

#: impossible values for every option of these argparse types (however a new command uses them)
_BAD_NUMBERS = ("nan", "inf", "-inf", "1e400", "abc", "")
_BAD_INTS = ("0", "-1", "1.5", "abc", "", "99999999999999999999999")


def _typed_option_cases(command: str, parser: argparse.ArgumentParser, base: list[str]):
    from camlight import cli

    for action in parser._actions:
        if not action.option_strings or action.nargs == 0 or action.type is None:
            continue
        if action.type in (cli.positive_int, cli.size_int):
            values = _BAD_INTS
        elif action.type in (cli.finite_float,):
            values = _BAD_NUMBERS
        elif action.type is int and action.choices is None:
            values = ("1.5", "abc", "")
        elif action.type is int and action.choices is not None:
            values = ("-1", "abc")
        elif action.type is float:
            values = _BAD_NUMBERS
        else:
            continue
        flag = action.option_strings[-1]
        for value in values:
            yield f"{flag.lstrip('-')}={value or 'empty'}", [*base, f"{flag}={value}"]


def subparsers() -> dict[str, argparse.ArgumentParser]:
    from camlight.cli import build_parser

    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def cases() -> list[tuple[str, str, list[str]]]:
    """(command, case id, argv template) for every registered command."""
    out = []
    for command, parser in subparsers().items():
        base, slots = BASE.get(command, ([], {}))
        out.append((command, "unknown-option", [*base, "--no-such-option"]))
        out.append((command, "stray-argument", [*base, "{C}/missing.exr", "{C}/missing.png"]))
        for slot, files in slots.items():
            for name in files:
                argv = [f"{{C}}/{name}" if w == slot else w for w in base]
                out.append((command, f"{slot.rsplit('/', 1)[-1]}<-{name}", argv))
                if command in LOUD:  # the same without --quiet: still the error line alone
                    out.append((command, f"{slot.rsplit('/', 1)[-1]}<-{name}:loud",
                                [w for w in argv if w != "--quiet"]))
        for case_id, argv in _typed_option_cases(command, parser, base):
            out.append((command, case_id, argv))
        for case_id, argv in EXTRA.get(command, []):
            out.append((command, case_id, argv))
    return out


# -- the checks ------------------------------------------------------------------------------

def make_output_folder(folder: Path) -> Path:
    """A folder as a user has it: an earlier convert's outputs, a project's manifest and notes,
    a subfolder, a symlink to a folder elsewhere."""
    folder.mkdir(parents=True)
    rng = np.random.default_rng(3)
    for name in ("diffuse.exr", "glossy.exr"):
        _write_exr(folder / name, rng.random((16, 16, 3)).astype(np.float32))
    (folder / "frame.png").write_bytes(_encode(".png", rng.integers(0, 256, (48, 64, 3),
                                                                     dtype=np.uint8)))
    (folder / "sheet.png").write_bytes(_encode(".png", np.zeros((8, 8, 3), np.uint8)))
    (folder / "estimate.json").write_text('{"mine": true}\n')
    (folder / "manifest.json").write_text('{"project": "my game", "assets": 12}\n')
    (folder / "scene.gltf").write_text('{"asset": {"version": "2.0"}}\n')
    (folder / "notes.txt").write_text("do not lose me\n")
    (folder / "sub").mkdir()
    (folder / "sub" / "keep.txt").write_text("nor me\n")
    target = folder.parent / "link_target"
    target.mkdir()
    (target / "kept.txt").write_text("a folder elsewhere\n")
    os.symlink(target, folder / "link")
    return folder


def snapshot(root: Path) -> dict[str, tuple]:
    """Every entry under `root` (symlinks not followed) with its type, size, mtime and bytes."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st = os.lstat(p)
            rel = str(p.relative_to(root))
            if os.path.islink(p):
                out[rel] = ("link", os.readlink(p))
            elif p.is_dir():
                out[rel] = ("dir",)
            else:
                out[rel] = ("file", st.st_size, st.st_mtime_ns, p.read_bytes())
    return out


#: exit codes a command documents for a case beyond 1 and 2 (live: 3, a camera not opened)
ALLOWED_CODES = {("live", "camera-absent"): (3,)}


def problems(code, stderr: str, escaped: BaseException | None, before: dict, after: dict,
             allowed: tuple[int, ...] = (1, 2)) -> list[str]:
    """The issue's categories this run falls in (empty: a clean refusal)."""
    found = []
    if escaped is not None or "Traceback (most recent call last)" in stderr:
        found.append("traceback")
    if before != after:
        changed = sorted(set(before) ^ set(after)
                         | {k for k in set(before) & set(after) if before[k] != after[k]})
        found.append(f"data loss: {', '.join(changed[:6])}")
    if escaped is None:
        if code == 0:
            found.append("silent garbage: exit 0")
        elif code not in allowed:
            found.append(f"wrong exit code {code!r}")
    lines = [line for line in stderr.splitlines() if line.strip()]
    if len(lines) != 1:
        found.append(f"{len(lines)} lines on stderr")
    return found


def run_in_process(argv: list[str]) -> tuple[object, BaseException | None]:
    """camlight.cli.main(argv): (exit code, the exception that escaped it or None)."""
    from camlight.cli import main

    try:
        return main(argv), None
    except SystemExit as exc:
        return exc.code, None
    except BaseException as exc:  # noqa: BLE001 - what the test looks for
        import traceback
        traceback.print_exc(file=io.StringIO())
        return None, exc


def _tally(only: str = "", limit_s: int = 30) -> None:  # pragma: no cover - a script
    """Run every case here, print one line per case and the counts per category (the figures of
    the issue's closing note). Each case runs in a fresh temporary folder, in this process."""
    import collections
    import signal
    import sys
    import tempfile

    class Hang(Exception):
        pass

    def alarm(signum, frame):
        raise Hang(f"still running after {limit_s} s")

    signal.signal(signal.SIGALRM, alarm)
    counts: collections.Counter = collections.Counter()
    all_cases = [c for c in cases() if only in f"{c[0]}:{c[1]}"]
    with tempfile.TemporaryDirectory() as top:
        corpus = make_corpus(Path(top) / "corpus")
        for k, (command, case_id, argv) in enumerate(all_cases):
            tmp = Path(top) / f"case{k}"
            out = make_output_folder(tmp / "out")
            (tmp / "cwd").mkdir()
            (tmp / "cwd" / "mine.txt").write_text("x\n")
            os.chdir(tmp / "cwd")
            os.environ["CAMLIGHT_CONFIG"] = str(tmp / "no-config.toml")
            words = [w.replace("{C}", str(corpus)).replace("{OUT}", str(out)) for w in argv]
            before = snapshot(tmp)
            sys.stdout.flush()
            sys.stderr.flush()
            saved = os.dup(1), os.dup(2)
            with tempfile.TemporaryFile() as sink, tempfile.TemporaryFile() as sink_out:
                os.dup2(sink_out.fileno(), 1)
                os.dup2(sink.fileno(), 2)
                signal.alarm(limit_s)
                try:
                    code, escaped = run_in_process([command, *words])
                except Hang as exc:
                    code, escaped = None, exc
                finally:
                    signal.alarm(0)
                    sys.stdout.flush()
                    sys.stderr.flush()
                    os.dup2(saved[0], 1)
                    os.dup2(saved[1], 2)
                    os.close(saved[0])
                    os.close(saved[1])
                sink.seek(0)
                err = sink.read().decode("utf-8", "replace")
            found = problems(code, err, escaped, before, snapshot(tmp),
                             (1, 2) + ALLOWED_CODES.get((command, case_id), ()))
            if isinstance(escaped, Hang):
                found = ["hang (wrong exit code)"] + [f for f in found if f != "traceback"]
            for f in found:
                counts[f.split(":")[0].split(" lines")[0] if "lines" not in f
                       else "multi-line stderr"] += 1
            print(f"{'FAIL' if found else 'ok  '} {command}:{case_id}: {'; '.join(found)}"
                  + (f" | {err.strip().splitlines()[-1][:150] if err.strip() else ''}"
                     if found else ""), flush=True)
            os.chdir(top)
    print(f"\n{len(all_cases)} cases; "
          + (", ".join(f"{k}: {v}" for k, v in sorted(counts.items())) or "no problems"))


if __name__ == "__main__":  # pragma: no cover
    import sys
    _tally(sys.argv[1] if len(sys.argv) > 1 else "")
