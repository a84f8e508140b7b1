"""The core's errors name its parameters, the command line's its flags (docs/layout.md).

A library caller who passes a bad value reads the parameter's name (``write_hz: ...``), never a
``--flag`` it did not type; the same value on the command line reads the flag
(``--write-hz: ...``), put there by the one table in `camlight.cli._flags`. A scan of the core
keeps the count of messages that name a flag at 0.
"""

from __future__ import annotations

import ast
import math
import pickle
import re
from pathlib import Path

import cv2
import numpy as np
import pytest

import camlight
from camlight.cli import COMMANDS, build_parser, main
from camlight.cli._flags import COMMAND_FLAGS, FLAGS
from camlight.errors import CamlightError, InputError, UsageError

CORE = Path(camlight.__file__).parent
FLAG = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")
#: a flag in a core string is fine after the command it belongs to: a hint naming a whole
#: command line the reader can run (`camlight eval --fit-prior`, `v4l2-ctl --list-devices`)
COMMAND_HINT = re.compile(r"(?:\bcamlight (?:%s)|\bv4l2-ctl)\s[^'`]*$"
                          % "|".join(c.replace("_", "-") for c in COMMANDS))
#: core strings that are not messages: command lines the batch engine builds and reads, and
#: the cube export's manifest text (a description of the files, written with the flag's name)
NOT_MESSAGES = {
    ("batch/tasks.py", "--out"), ("batch/tasks.py", "--format"),
    ("export/_manifests.py", "; mirrored: L'(x,y,z) = L(-x,y,z) (--flip-x)"),
}


def _core_strings():
    """(file, line, text) of every string constant of the core outside cli/ that is not a
    docstring (f-strings give their literal parts)."""
    for path in sorted(CORE.rglob("*.py")):
        rel = path.relative_to(CORE).as_posix()
        if rel.startswith("cli/"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        docs = {id(node.body[0].value) for node in ast.walk(tree)
                if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef,
                                     ast.AsyncFunctionDef))
                and node.body and isinstance(node.body[0], ast.Expr)
                and isinstance(node.body[0].value, ast.Constant)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                    and id(node) not in docs:
                yield rel, node.lineno, node.value


def flag_mentions() -> list[str]:
    """Core strings that name a command-line flag outside a command hint."""
    found = []
    for rel, line, text in _core_strings():
        if (rel, text) in NOT_MESSAGES:
            continue
        for match in FLAG.finditer(text):
            if not COMMAND_HINT.search(text[:match.start()]):
                found.append(f"{rel}:{line}: {text!r}")
                break
    return found


def test_no_core_message_names_a_flag():
    found = flag_mentions()
    assert found == [], ("core messages naming command-line flags (name the parameter with "
                         "UsageError(..., param=NAME) and map it in cli/_flags.py):\n"
                         + "\n".join(found))


def test_the_scan_finds_a_flag_and_passes_a_hint():
    assert FLAG.search("--smooth: expected") and not FLAG.search("a - b, x--y, 1--2")
    assert COMMAND_HINT.search("regenerate it with 'camlight eval ")
    assert COMMAND_HINT.search("list them with `v4l2-ctl ")
    assert not COMMAND_HINT.search("camlight reads at most 8 ")


# -- the library names the parameter ---------------------------------------------------------

def _live(**kw):
    from camlight.live import LiveOptions
    return LiveOptions(**kw)


def _bracket(ev):
    from camlight.bracketing import BracketedSource
    return BracketedSource(None, ev)


def _engine_format():
    from camlight.engines import check_format, get_engine
    check_format(get_engine("blender"), "sh-json")


def _levels():
    from camlight.envmap import EnvMap
    from camlight.export import ggx_prefilter
    ggx_prefilter(EnvMap(np.ones((8, 16, 3), np.float32), "latlong"), 16, levels=9)


LIBRARY_CASES = [
    ("smooth", lambda: _live(smooth_half_life_s=-1.0), "smooth_half_life_s"),
    ("every", lambda: _live(every=0), "every"),
    ("every-needs-out", lambda: _live(every=2), "every"),
    ("write-hz", lambda: _live(write_hz=math.nan), "write_hz"),
    ("fov", lambda: __import__("camlight.camera").camera.parse_fov("wide"), "fov"),
    ("fov-one", lambda: __import__("camlight.camera").camera.parse_fov("78"), "fov"),
    ("diagonal", lambda: __import__("camlight.camera").camera.apertures_from_diagonal(
        math.radians(200), 640, 480), "diagonal_rad"),
    ("extrapolation", lambda: __import__("camlight.extrapolation").extrapolation
     .parse_extrapolation("constant:a,b,c"), "extrapolation"),
    ("settings", lambda: __import__("camlight.pipeline").pipeline.Settings(
        extrapolation="constant:1,2"), "extrapolation"),
    ("source", lambda: __import__("camlight.sources").sources.open_source(""), "spec"),
    ("fps", lambda: __import__("camlight.sources").sources.check_fps(0.0), "fps"),
    ("engine-format", _engine_format, ("engine", "fmt")),
    ("levels", _levels, "levels"),
    ("bracket", lambda: _bracket([0.0]), "ev"),
    ("ev", lambda: __import__("camlight.merge").merge.parse_ev("0,x"), None),
]


@pytest.mark.parametrize("make,param", [c[1:] for c in LIBRARY_CASES],
                         ids=[c[0] for c in LIBRARY_CASES])
def test_a_library_call_names_the_parameter(make, param):
    with pytest.raises(UsageError) as info:
        make()
    text = str(info.value)
    assert "--" not in text, text
    names = (param,) if isinstance(param, str) else param or ()
    assert info.value.param in (param, None) and all(n in text for n in names), text
    if param is None:  # merge.parse_ev names its own `option` (default "ev")
        assert text.startswith("ev: "), text


def test_the_parameter_survives_pickling_and_reads_as_a_value_error():
    """Batch workers send errors back pickled; the CLI still finds the parameter."""
    exc = InputError("permission denied", param="out_dir", value=Path("/x"))
    back = pickle.loads(pickle.dumps(exc))
    assert (type(back), back.param, back.value, str(back)) == \
        (InputError, "out_dir", Path("/x"), "out_dir=/x: permission denied")
    assert isinstance(back, ValueError) and back.exit_code == 1
    assert str(UsageError("plain")) == "plain" and UsageError("plain").params == []


def test_run_live_names_out_dir(tmp_path):
    from camlight.live import LiveOptions, run_live
    from camlight.sources import SourceOptions, open_source
    (tmp_path / "file").write_text("x")
    source = open_source("sim:demo", SourceOptions(width=32, height=24))
    with pytest.raises(UsageError, match=r"^out_dir=.*file: exists and is not a folder$"):
        run_live(source, None, LiveOptions(out_dir=tmp_path / "file"))


# -- the command line names the flag ---------------------------------------------------------

@pytest.fixture(scope="module")
def frame_png(tmp_path_factory):
    path = tmp_path_factory.mktemp("frame") / "frame.png"
    cv2.imwrite(str(path), np.full((48, 64, 3), 120, np.uint8))
    return str(path)


CLI_CASES = [
    ("smooth", ["live", "--source", "sim:demo", "--smooth", "-1", "--frames", "1"],
     "--smooth: expected a half-life >= 0 seconds, got -1.0"),
    ("write-hz", ["live", "--source", "sim:demo", "--write-hz", "-1", "--frames", "1"],
     "--write-hz: expected a rate >= 0, got -1.0"),
    ("every", ["live", "--source", "sim:demo", "--every", "2", "--frames", "1"],
     "--every needs --out DIR"),
    ("source", ["live", "--source", " ", "--frames", "1"],
     "--source: empty; expected a camera index"),
    ("fps", ["live", "--source", "sim:demo", "--fps", "0", "--frames", "1"],
     "--fps: expected a frame rate from"),
    ("bracket", ["live", "--source", "sim:demo", "--bracket=0", "--frames", "1"],
     "--bracket: expected at least 2 EV stops"),
    ("fov", ["convert", "{FRAME}", "--fov", "wide", "--out", "{OUT}/o"],
     "--fov: expected DEGxDEG such as 62x48, got 'wide'"),
    ("fov-one", ["convert", "{FRAME}", "--fov", "78", "--out", "{OUT}/o"],
     "--fov: give the horizontal and vertical apertures"),
    ("diagonal", ["convert", "{FRAME}", "--fov-diagonal", "200", "--out", "{OUT}/o"],
     "--fov-diagonal: expected degrees in (0, 180) for a pinhole camera, got 200"),
    ("extrapolation", ["convert", "{FRAME}", "--extrapolation", "constant:a", "--out", "{OUT}/o"],
     "--extrapolation: constant:R,G,B expects numbers, got 'a'"),
    ("engine-format", ["export", "{EXR}", "--for", "blender", "--format", "sh-json",
                       "--out", "{OUT}/sh.json"],
     "--for blender --format sh-json: no checked loader of Blender (3.4, Cycles/EEVEE world) "
     "takes it; formats for blender: latlong"),
    ("engine-lights-only", ["export", "{EXR}", "--for", "gltf", "--format", "latlong",
                            "--out", "{OUT}/x.hdr"],
     "--for gltf --format latlong: no checked loader of glTF 2.0 (KHR_lights_punctual) takes "
     "it; formats for gltf: none: it takes lights (camlight lights --for)"),
    ("levels", ["export", "{EXR}", "--format", "ggx-mips", "--size", "16", "--levels", "9",
                "--out", "{OUT}/mips"], "--levels: must be 1..5 for faces of 16, got 9"),
]


@pytest.mark.parametrize("argv,want", [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES])
def test_the_command_line_names_the_flag(argv, want, frame_png, tmp_path, capsys, monkeypatch):
    from camlight.io import write_hdr_image

    monkeypatch.setenv("CAMLIGHT_CONFIG", str(tmp_path / "no-config.toml"))
    exr = tmp_path / "map.exr"
    write_hdr_image(exr, np.ones((8, 16, 3), np.float32))
    (tmp_path / "file").write_text("x")
    fill = {"{FRAME}": frame_png, "{EXR}": str(exr), "{OUT}": str(tmp_path)}

    def put(text):
        for key, value in fill.items():
            text = text.replace(key, value)
        return text
    code = main([put(a) for a in argv])
    err = capsys.readouterr().err.strip()
    assert code in (1, 2) and len(err.splitlines()) == 1, err
    assert put(want) in err, err
    assert not re.search(r"\b(smooth_half_life_s|write_hz|spec|fmt|diagonal_rad)\b", err), err


def test_every_flag_of_the_table_is_a_flag_of_a_command():
    from camlight.cli._flags import command_options

    parser = build_parser()
    options = {name.replace("_", "-"): command_options(parser, name.replace("_", "-"))
               for name in COMMANDS}
    everywhere = set().union(*options.values())
    assert set(FLAGS.values()) <= everywhere
    for command, table in COMMAND_FLAGS.items():
        assert set(table.values()) <= options[command], command


def test_a_name_the_command_has_no_flag_for_keeps_the_library_words():
    from camlight.cli._flags import named

    parser = build_parser()
    exc = UsageError("expected a rate >= 0, got -1", param="write_hz")
    assert named(exc, parser, "live") == "--write-hz: expected a rate >= 0, got -1"
    assert named(exc, parser, "convert") == "write_hz: expected a rate >= 0, got -1"
    size = UsageError("llvmpipe renders at most 8192 pixels a side", param=("width", "height"),
                      value=(9000, 100))
    assert named(size, parser, "render") == "--size 9000x100: llvmpipe renders at most 8192 " \
        "pixels a side"
    assert str(size) == "width=9000, height=100: llvmpipe renders at most 8192 pixels a side"
    assert isinstance(exc, CamlightError)
