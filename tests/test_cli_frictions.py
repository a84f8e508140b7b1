"""What a new user trips over first, each pinned by a test: `camlight render` without the `gl`
extra, `-V`, a subcommand's unknown flag, `lights -q`, progress in log files, saving a map
from the library, and the command line importing only what a command needs."""

from __future__ import annotations

import io
import os
import subprocess
import sys

import numpy as np
import pytest

from camlight import EnvMap
from camlight.cli import main
from camlight.cli._progress import ProgressLine
from camlight.projections import get_projection
from conftest import APARTMENT, ROOT

ENV = dict(os.environ, PYTHONPATH=str(ROOT / "src"))


def _python(code: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code, *args], env=ENV, capture_output=True,
                          text=True, timeout=300)


def test_render_without_the_gl_extra_says_what_to_install_in_one_line(tmp_path):
    """moderngl made unimportable (as in an install without the extra): one line naming the
    install command, exit 1, no traceback, no file."""
    maps = tmp_path / "maps"
    assert main(["demo", "-o", str(maps), "--angular-size", "150", "--size", "16", "-q"]) == 0
    out = tmp_path / "knot.png"
    run = _python("import sys; sys.modules['moderngl'] = None\n"
                  "from camlight.cli import main; raise SystemExit(main(sys.argv[1:]))",
                  "render", "--mesh", "builtin:knot", "--maps", str(maps), "-o", str(out))
    assert run.returncode == 1, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in run.stderr, run.stderr
    assert lines[0].startswith("camlight render: error:") and "pip install 'camlight[gl]'" \
        in lines[0]
    assert not out.exists()


@pytest.mark.parametrize("flag", ["-V", "--version"])
def test_version_flags(flag, capsys):
    import camlight

    with pytest.raises(SystemExit) as exit_:
        main([flag])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"camlight {camlight.__version__}"


def test_version_loads_no_numpy():
    """`camlight --version` pays for no subcommand and no numpy (the lazy package and CLI)."""
    run = _python("import sys\nfrom camlight.cli import main\n"
                  "try:\n    main(['--version'])\nexcept SystemExit:\n    pass\n"
                  "print(sorted(m for m in sys.modules if m in ('numpy', 'cv2') or "
                  "m.startswith('camlight.cli.') or m == 'camlight.pipeline'))")
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip().splitlines()[-1] == "[]"


def test_a_command_imports_only_its_own_subcommand():
    run = _python("import sys\nfrom camlight.cli import build_parser\n"
                  "build_parser(['convert', 'x.png'])\n"
                  "print(sorted(m for m in sys.modules if m.startswith('camlight.cli.') and "
                  "not m.startswith('camlight.cli._')))")
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip().splitlines()[-1] == "['camlight.cli.convert']"


@pytest.mark.parametrize("command", [["capture", "-o", "room"], ["convert", "x.png", "-o", "d"],
                                     ["lights", "x.exr"],
                                     ["merge-hdr", "a.png", "--ev", "0", "-o", "m.exr"]])
def test_an_unknown_flag_is_named_by_its_subcommand(command, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([*command, "--bogus"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"camlight {command[0]}: error: unrecognized arguments: --bogus"), err


def test_the_parser_lists_every_command_when_none_is_named(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for name in ("convert", "render", "serve", "calibrate-response"):
        assert name in out


def test_lights_quiet_prints_nothing(tmp_path, capsys):
    out = tmp_path / "lights.json"
    assert main(["lights", str(APARTMENT), "-q", "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    assert out.is_file()
    # without -q the summary is there
    assert main(["lights", str(APARTMENT), "-o", str(out)]) == 0
    assert "dominant light" in capsys.readouterr().out


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_into_a_log_is_whole_lines_and_on_a_terminal_one_line(monkeypatch):
    from camlight.cli import _progress

    clock = [100.0]
    monkeypatch.setattr(_progress.time, "monotonic", lambda: clock[0])
    for stream, tty in ((io.StringIO(), False), (_Tty(), True)):
        line = ProgressLine(stream)
        line.show("quick")  # within the first period: nothing
        for k in range(1, 6):
            clock[0] += 3.0
            line.show(f"step {k}/5", final=k == 5)
        text = stream.getvalue()
        if tty:
            assert text.count("\r") == 5 and text.endswith("step 5/5\x1b[K\n")
        else:
            assert "\r" not in text and "\x1b" not in text
            assert text.splitlines() == [f"step {k}/5" for k in range(1, 6)]
    # work that ends within the period shows nothing at all
    quiet = io.StringIO()
    line = ProgressLine(quiet)
    line.show("1/2")
    line.show("2/2", final=True)
    assert quiet.getvalue() == ""


def test_export_cube_faces_reports_progress_in_whole_lines(tmp_path):
    """The resampling of large faces says how far it is: into a pipe, whole lines (every step,
    the period set to 0 here)."""
    run = subprocess.run([sys.executable, "-c",
                          "import sys\nfrom camlight.cli import _progress, main\n"
                          "_progress.LOG_PERIOD_S = 0.0\nraise SystemExit(main(sys.argv[1:]))",
                          "export", str(APARTMENT), "--format", "cube-faces", "--size", "160",
                          "-o", str(tmp_path / "cube")], env=ENV, capture_output=True,
                         text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert "\r" not in run.stderr
    steps = [line for line in run.stderr.splitlines() if "resampling" in line]
    assert len(steps) > 1, run.stderr
    done, total = steps[-1].rsplit(" ", 1)[-1].split("/")
    assert done == total and int(total) > 1


@pytest.mark.parametrize("ext, rtol", [(".exr", 0.0), (".hdr", 1 / 128)])
@pytest.mark.parametrize("projection", ["latlong", "angular"])
def test_envmap_write_round_trips(tmp_path, rng, ext, rtol, projection):
    h, w = get_projection(projection).shape_for(16)
    data = rng.uniform(0.01, 40.0, (h, w, 3)).astype(np.float32)
    if projection == "angular":
        _, valid = get_projection("angular").pixel_directions(h, w)
        data[~valid] = 0
    m = EnvMap(data, projection)
    path = m.write(tmp_path / f"map{ext}")
    assert path == tmp_path / f"map{ext}" and path.is_file()
    back = EnvMap.read(path, projection)
    assert back.projection == projection and back.data.dtype == np.float32
    if rtol == 0:
        assert np.array_equal(back.data, m.data)
    else:  # RGBE: 8 mantissa bits under the exponent of the pixel's largest channel
        err = np.abs(back.data - m.data)
        assert np.all(err <= rtol * m.data.max(axis=-1, keepdims=True) + 1e-12)
    assert not list(tmp_path.glob(".camlight-tmp-*"))


def test_envmap_write_refuses_other_formats(tmp_path):
    from camlight.errors import UsageError

    with pytest.raises(UsageError, match="expected an .exr or .hdr"):
        EnvMap(np.ones((4, 8, 3), np.float32)).write(tmp_path / "map.png")
    assert not (tmp_path / "map.png").exists()


def test_help_of_a_command_is_its_own_parser(capsys):
    """`camlight help convert` builds convert's parser (the command line parsed for `help`
    holds only help's own)."""
    assert main(["help", "convert"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: camlight convert") and "--fov" in out


def test_plain_markdown_for_a_terminal():
    from camlight.cli.help import plain_markdown

    page = ("# Title\n\nSee [live](live.md) and ![a sheet](images/s.png).\n<!-- figures:x -->\n"
            "## Part\n\n```bash\ncamlight demo\n```\n**Bold** `code`.\n")
    assert plain_markdown(page).splitlines() == [
        "Title", "=====", "", "See live (live.md) and [picture: a sheet].", "", "Part", "----",
        "", "    camlight demo", "Bold code."]


def test_help_on_a_terminal_pages_plain_text(tmp_path):
    """stdout a terminal: the page goes through $PAGER as plain text; into a pipe it stays
    markdown."""
    import pty

    paged = tmp_path / "paged.txt"
    env = dict(ENV, PAGER=f"cat > {paged}", TERM="xterm")
    env.pop("MANPAGER", None)
    leader, follower = pty.openpty()
    try:
        run = subprocess.run([sys.executable, "-m", "camlight", "help", "layout"], env=env,
                             stdin=follower, stdout=follower, stderr=subprocess.PIPE,
                             timeout=120)
    finally:
        os.close(follower)
        os.close(leader)
    assert run.returncode == 0, run.stderr
    text = paged.read_text()
    assert text.startswith("Code layout\n===========\n")
    assert "`" not in text and "\n## " not in text
    piped = subprocess.run([sys.executable, "-m", "camlight", "help", "layout"], env=env,
                           capture_output=True, text=True, timeout=120)
    assert piped.stdout.startswith("# Code layout")
