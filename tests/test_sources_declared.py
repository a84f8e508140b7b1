"""What a source is, it declares (`Source.finite`, `lossless`, `recorded`): every concrete source
sets them, wrappers forward them, the live loop and the commands decide on them, and no module
outside sources/ decides on a source's `kind` string (read from the code)."""

from __future__ import annotations

import ast
import time
from pathlib import Path
from typing import get_args

import cv2
import numpy as np
import pytest

from camlight.bracketing import BracketedSource
from camlight.errors import UsageError
from camlight.live import LiveOptions, run_live
from camlight.pipeline import Pipeline, Settings
from camlight.serve.hub import _FrameTap
from camlight.sources import (BrowserSource, Frame, ImageSequenceSource, Source, SourceKind,
                              SourceOptions, StreamSource, VideoSource, open_source)
from camlight.sources.cameras import CameraSource
from camlight.sources.simulated import SimulatedSource

from conftest import TEST_DATA as DATA

SRC = Path(__file__).parents[1] / "src" / "camlight"
DECLARED = ("finite", "lossless", "recorded")
#: the labels a source's `kind` takes (and "browser", which a browser's source could)
SOURCE_KINDS = frozenset(get_args(SourceKind)) | {"browser"}

#: what each shipped source declares: (finite, lossless, recorded)
SHIPPED = {
    CameraSource: (False, False, False),
    StreamSource: (False, False, False),
    VideoSource: (True, True, True),
    ImageSequenceSource: (True, True, True),
    SimulatedSource: (False, True, False),
    BrowserSource: (False, False, False),
}


def _is_kind(node: ast.AST) -> bool:
    """``x.kind`` or ``getattr(x, "kind"...)``."""
    if isinstance(node, ast.Attribute):
        return node.attr == "kind"
    return (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id == "getattr" and len(node.args) >= 2
            and isinstance(node.args[1], ast.Constant) and node.args[1].value == "kind")


def _names_a_source_kind(node: ast.AST) -> bool:
    """A string constant that is a source kind, or a tuple / list / set holding one."""
    if isinstance(node, ast.Constant):
        return node.value in SOURCE_KINDS
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return any(_names_a_source_kind(e) for e in node.elts)
    return False


def kind_decisions(code: str) -> list[int]:
    """The lines where `code` compares a `.kind` with a source kind's string (``==``, ``in``,
    ``match``/``case``)."""
    lines = []
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.Compare):
            operands = [node.left, *node.comparators]
            if any(map(_is_kind, operands)) and any(map(_names_a_source_kind, operands)):
                lines.append(node.lineno)
        elif isinstance(node, ast.Match) and _is_kind(node.subject):
            if any(isinstance(p, ast.MatchValue) and _names_a_source_kind(p.value)
                   for case in node.cases for p in ast.walk(case.pattern)):
                lines.append(node.lineno)
    return sorted(lines)


def test_the_checker_flags_kind_decisions_and_nothing_else():
    flagged = """
if source.kind in ("video", "images", "sim"): pass
if self._source.kind == "camera": pass
if "stream" != src.kind: pass
if getattr(s, "kind", None) in {"images"}: pass
match source.kind:
    case "video": pass
"""
    assert kind_decisions(flagged) == [2, 3, 4, 5, 6]
    unrelated = """
if weights.dtype.kind not in "fiu": pass
if curve.kind == "gamma": pass
if edge.kind == "loop": pass
if kind == "camera": pass
label = source.kind
"""
    assert kind_decisions(unrelated) == []


def test_no_module_outside_sources_decides_on_a_source_kind():
    """Behaviour follows what a source declares, so that a new source (a phone over WebRTC)
    needs no change in live.py, cli/ or the pipeline; `kind` is a label only."""
    found = []
    for path in sorted(SRC.rglob("*.py")):
        if "sources" in path.relative_to(SRC).parts[:1]:
            continue
        for line in kind_decisions(path.read_text(encoding="utf-8")):
            found.append(f"{path.relative_to(SRC.parent)}:{line}")
    assert not found, ("decide on what the source declares (Source.finite, lossless, "
                       f"recorded), not on its kind: {', '.join(found)}")


@pytest.mark.parametrize("cls", list(SHIPPED), ids=lambda c: c.__name__)
def test_every_shipped_source_declares_what_it_is(cls):
    assert all(name in vars(cls) and isinstance(vars(cls)[name], bool) for name in DECLARED)
    assert tuple(getattr(cls, n) for n in DECLARED) == SHIPPED[cls]


@pytest.mark.parametrize("cls", list(SHIPPED), ids=lambda c: c.__name__)
def test_the_declarations_decide_as_the_kind_strings_did(cls):
    """The tests they replace (live.py, _live_threads.py, cli/capture.py), so that nothing
    changes: lossless and paced for video, images, sim; finite for video and images (a
    capture without a limit stops the others after 30 s); recorded for video and images."""
    finite, lossless, recorded = SHIPPED[cls]
    assert lossless == (cls.kind in ("video", "images", "sim"))
    assert finite == (cls.kind not in ("camera", "stream", "sim"))
    assert recorded == (cls.kind in ("video", "images"))


def test_opened_sources_declare_it_too_and_a_looped_video_is_not_finite(tmp_path):
    box = DATA / "video" / "box.mp4"
    with open_source(str(box)) as once, open_source(str(box), loop=True) as looped:
        assert (once.finite, once.lossless, once.recorded) == (True, True, True)
        assert (looped.finite, looped.lossless, looped.recorded) == (False, True, True)
    for i in range(2):
        cv2.imwrite(str(tmp_path / f"{i}.png"), np.full((6, 8, 3), 100 + i, np.uint8))
    with open_source(str(tmp_path / "*.png")) as images:
        assert (images.finite, images.lossless, images.recorded) == (True, True, True)


def test_wrappers_forward_what_their_inner_source_declares():
    sim = open_source("sim:demo", SourceOptions(width=32, height=24))
    bracketed = BracketedSource(sim, "-2,0")
    tap = _FrameTap(bracketed, wanted=lambda: False)
    for wrapper in (bracketed, tap):
        assert tuple(getattr(wrapper, n) for n in DECLARED) == (False, True, False)
    browser = _FrameTap(BrowserSource(32, 24), wanted=lambda: False)
    assert tuple(getattr(browser, n) for n in DECLARED) == (False, False, False)
    sim.close()


class _Frames(Source):
    """A contributor's source that no kind string names: `n` grey frames, read on demand;
    what it declares is set per instance."""

    kind = "webrtc"  # a label the code must not decide on

    def __init__(self, n: int, *, lossless: bool, finite: bool = True, recorded: bool = False):
        self.n, self.index, self.notes = n, 0, []
        self.width, self.height = 32, 24
        self.lossless, self.finite, self.recorded = lossless, finite, recorded
        self.nominal_fps = 30.0

    def read(self) -> Frame | None:
        if self.index >= self.n:
            return None
        pixels = np.full((self.height, self.width, 3), 0.2, np.float32)
        frame = Frame(self.index, self.index / 30.0, time.perf_counter(), pixels,
                      {"mean_luminance": 0.2, "clipped_fraction": None, "dark_fraction": 0.0})
        self.index += 1
        return frame

    def describe(self) -> str:
        return "test frames"


def _run(source: Source):
    pipeline = Pipeline(SourceOptions().camera(source.width, source.height),
                        Settings(angular_size=48, output_size=8, samples=8,
                                 filter="montecarlo"))

    def slow(estimate):
        time.sleep(0.02)
        return estimate

    return run_live(source, pipeline, LiveOptions(quiet=True, realtime=False), hook=slow)


def test_a_lossless_source_loses_no_frame_whatever_its_kind():
    result = _run(_Frames(12, lossless=True))
    assert (result.frames, result.dropped) == (12, 0)


def test_a_source_at_its_own_pace_drops_what_the_loop_has_no_time_for():
    result = _run(_Frames(40, lossless=False))
    assert result.dropped > 0 and result.frames + result.dropped == 40


def test_a_recorded_source_refuses_an_automatic_bracket():
    from camlight.cli.capture import _bracket
    said = []
    with pytest.raises(UsageError, match="is a recording"):
        _bracket(_Frames(3, lossless=True, recorded=True), "auto", said.append)
    bracket, control = _bracket(_Frames(3, lossless=True, recorded=True), [0.0, -3.0],
                                said.append)
    assert bracket is not None and control is False and "bracketed recording" in said[-1]
