"""The export-format registry (camlight.export.formats): one object a format, and every list
of formats or engines elsewhere (the command line's choices, batch's output names, serve's
/capabilities, the studio's buttons) derived from it and from camlight.engines.ENGINES."""

from __future__ import annotations

import json

import pytest

from camlight import engines
from camlight.cli import build_parser, main
from camlight.errors import UsageError
from camlight.export.formats import (EXPORT_FORMATS, ExportFormat, capabilities, get_format,
                                     register_format)

from conftest import APARTMENT


def _choices(command, flag):
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return next(a for a in sub.choices[command]._actions if flag in a.option_strings).choices


def test_the_command_line_offers_the_registered_formats_and_engines():
    assert tuple(_choices("export", "--format")) == tuple(EXPORT_FORMATS)
    assert tuple(_choices("export", "--for")) == tuple(engines.ENGINES)
    assert tuple(_choices("lights", "--for")) == tuple(engines.ENGINES)


def test_every_engine_takes_registered_formats_only():
    for engine in engines.ENGINES.values():
        assert set(engine.formats) <= set(EXPORT_FORMATS), engine.name


def test_each_format_is_one_object_with_its_words():
    for name, fmt in EXPORT_FORMATS.items():
        assert isinstance(fmt, ExportFormat) and fmt.name == name and fmt.summary
        assert fmt.folder == (not fmt.extensions), name  # a folder has no file type
        assert all(e.startswith(".") and e == e.lower() for e in fmt.extensions)


def test_an_unknown_format_lists_the_registered_ones():
    with pytest.raises(UsageError, match="expected one of: " + ", ".join(EXPORT_FORMATS)):
        get_format("ktx3")


def test_a_format_registers_once():
    with pytest.raises(ValueError, match="already registered"):
        register_format(type(EXPORT_FORMATS["latlong"]))


def test_batch_output_names_follow_the_format():
    from camlight.batch.tasks import output_for

    names = {f: output_for("export", "room", {"argv": ["--format", f], "ext": "exr"})
             for f in EXPORT_FORMATS}
    for f, rel in names.items():
        fmt = EXPORT_FORMATS[f]
        if fmt.folder:
            assert rel == "room"
        elif set(fmt.extensions) == {".exr", ".hdr"}:
            assert rel == "room.exr"  # the run's --ext
        else:
            assert rel == "room" + fmt.extensions[0]  # one type, or the first (gltf-ibl: .glb)
    assert names["sh-json"] == "room.json" and names["cube-faces"] == "room"
    assert output_for("convert-map", "room", {"argv": [], "ext": "hdr"}) == "room.hdr"


def test_capabilities_name_every_format_and_engine_once():
    caps = json.loads(json.dumps(capabilities()))  # JSON as it is served
    assert [f["name"] for f in caps["formats"]] == list(EXPORT_FORMATS)
    assert [e["name"] for e in caps["engines"]] == list(engines.ENGINES)
    for f in caps["formats"]:
        assert f["engines"] == [e.name for e in engines.ENGINES.values()
                                if f["name"] in e.formats]


@pytest.mark.parametrize("fmt", sorted(EXPORT_FORMATS))
def test_a_wrong_output_path_is_refused_before_any_work(tmp_path, capsys, fmt):
    """A file where a folder goes, or a file of another type: one line, exit 2, nothing
    written."""
    f = EXPORT_FORMATS[fmt]
    out = tmp_path / "x.txt"
    if f.folder:
        out.write_text("in the way")
    code = main(["export", str(APARTMENT), "--format", fmt, "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--out" in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == (["x.txt"] if f.folder else [])
