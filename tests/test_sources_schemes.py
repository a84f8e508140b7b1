"""`open_source`'s address registry (`SOURCE_SCHEMES`, `register_source_scheme`): a registered
prefix claims its addresses before the stream branch, ``sim:`` goes through it, the stream
branch takes only the schemes FFmpeg reads, and any other ``scheme://`` is one clear line."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from camlight.errors import UsageError
from camlight.sources import (DEMO_PANORAMA, SOURCE_SCHEMES, STREAM_SCHEMES, Frame,
                              SimulatedSource, Source, SourceOpenError, SourceOptions,
                              StreamSource, open_source, register_source_scheme)

SRC = Path(__file__).parents[1] / "src"


class _PhoneSource(Source):
    """What a contributor's WebRTC source would be, in little: opened from its address, it
    sends grey frames at its own pace."""

    kind = "camera"
    finite = lossless = recorded = False
    realtime_default = True

    def __init__(self, spec: str, options: SourceOptions):
        self.spec, self.options = spec, options
        self.width, self.height = options.width or 8, options.height or 6
        self.index, self.notes = 0, []

    def read(self) -> Frame | None:
        self.index += 1
        pixels = np.full((self.height, self.width, 3), 0.5, np.float32)
        return Frame(self.index - 1, time.perf_counter(), time.perf_counter(), pixels, {})

    def describe(self) -> str:
        return f"phone at {self.spec}"


@pytest.fixture
def phone():
    """``webrtc://`` registered for the test, and the registry as it was afterwards."""
    before = dict(SOURCE_SCHEMES)
    register_source_scheme("webrtc://", _PhoneSource)
    yield
    SOURCE_SCHEMES.clear()
    SOURCE_SCHEMES.update(before)


def test_a_registered_scheme_opens_its_own_source(phone):
    options = SourceOptions(width=16, height=12)
    source = open_source("webrtc://phone.local:8443/cam", options)
    assert isinstance(source, _PhoneSource)
    assert source.spec == "webrtc://phone.local:8443/cam" and source.options is options
    assert source.read().linear.shape == (12, 16, 3)


def test_the_registry_is_as_it_was_after_a_test_registered_a_scheme(phone):
    assert "webrtc://" in SOURCE_SCHEMES
    SOURCE_SCHEMES.pop("webrtc://")
    with pytest.raises(UsageError, match="webrtc://"):
        open_source("webrtc://phone")


def test_the_longest_registered_prefix_wins(phone):
    register_source_scheme("webrtc://lan/", lambda spec, options: ("lan", spec))
    try:
        assert open_source("webrtc://lan/cam") == ("lan", "webrtc://lan/cam")
        assert isinstance(open_source("webrtc://far/cam"), _PhoneSource)
    finally:
        SOURCE_SCHEMES.pop("webrtc://lan/")


def test_a_registered_scheme_comes_before_the_stream_branch():
    """Even a scheme the stream reader takes (here http) goes to a source that claims it."""
    before = dict(SOURCE_SCHEMES)
    register_source_scheme("http://phone/", _PhoneSource)
    try:
        assert isinstance(open_source("http://phone/cam"), _PhoneSource)
    finally:
        SOURCE_SCHEMES.clear()
        SOURCE_SCHEMES.update(before)


def test_sim_goes_through_the_registry():
    source = open_source("sim:demo", SourceOptions(width=32, height=24))
    assert isinstance(source, SimulatedSource) and source.path == DEMO_PANORAMA
    assert (source.width, source.height) == (32, 24)
    sim, asked = SOURCE_SCHEMES["sim:"], []
    register_source_scheme("sim:", lambda spec, opts: asked.append(spec) or sim(spec, opts))
    try:
        assert isinstance(open_source("sim:", SourceOptions(width=8, height=6)), SimulatedSource)
    finally:
        register_source_scheme("sim:", sim)
    assert asked == ["sim:"]


@pytest.mark.parametrize("prefix", ["", "0", "12"])
def test_a_prefix_must_be_something_but_a_camera_index(prefix):
    with pytest.raises(ValueError, match="camera index"):
        register_source_scheme(prefix, _PhoneSource)


@pytest.mark.parametrize("spec", ["webrtc://phone", "ndi://studio-cam", "foo://x"])
def test_an_unknown_scheme_is_one_line_naming_the_schemes_read(spec):
    scheme = spec.split("://")[0]
    with pytest.raises(UsageError) as err:
        open_source(spec)
    text = str(err.value)
    assert text.startswith(f"spec={spec}: no source reads {scheme}:// addresses")
    assert all(f"{s}://" in text for s in STREAM_SCHEMES) and "sim:" in text
    assert "\n" not in text and err.value.exit_code == 2


def test_the_command_line_says_so_in_one_line_and_exits_2(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(SRC), "XDG_CONFIG_HOME": "/nonexistent-camlight"}
    env.pop("CAMLIGHT_CONFIG", None)
    run = subprocess.run([sys.executable, "-m", "camlight", "live", "--source", "webrtc://x",
                          "-o", str(tmp_path / "out")], capture_output=True, text=True,
                         timeout=60, env=env)
    assert run.returncode == 2 and run.stdout == ""
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and "--source webrtc://x: no source reads webrtc://" in lines[0]
    assert "Traceback" not in run.stderr and not (tmp_path / "out").exists()


def _refusing_port() -> int:
    """A local port nothing listens on (bound, then closed)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("scheme", ["rtsp", "http", "tcp", "RTSP"])
def test_stream_urls_still_go_to_the_stream_reader(scheme, monkeypatch):
    """A stream scheme (in any case, as before) reaches StreamSource: nothing listens, so it
    fails to open with the stream's own message."""
    opened = []
    real_init = StreamSource.__init__

    def spy(self, url, options):
        opened.append(url)
        real_init(self, url, options)

    monkeypatch.setattr(StreamSource, "__init__", spy)
    url = f"{scheme}://127.0.0.1:{_refusing_port()}/cam"
    with pytest.raises(SourceOpenError, match="the stream could not be opened"):
        open_source(url)
    assert opened == [url]
