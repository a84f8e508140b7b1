"""The `camlight` command line: a thin layer over the library.

Each subcommand lives in its own module here, with `add_parser(subparsers)` that registers it and
sets `func(args) -> int`. A user's mistake (`CamlightError`) becomes one line on stderr and a
non-zero exit code (2 for bad usage), never a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import re
import sys

from ..errors import CamlightError, UsageError

__all__ = ["main"]

#: subcommand modules, in the order `--help` lists them
COMMANDS = ("demo", "convert", "convert_map", "live", "capture", "render", "lights", "combine",
            "export", "eval", "bench", "merge_hdr", "calibrate_response", "calibrate_camera",
            "serve", "dataset", "batch", "help")


#: the largest count (frames, samples, lights, levels) the commands accept: 2^31 - 1
MAX_COUNT = 2**31 - 1

#: the largest map side the commands accept: a 16384 x 16384 float RGB map is 3 GiB
MAX_SIZE = 16384

#: a value such as "-90,90" or "-1.5" that argparse would take for an option name
_NEGATIVE_VALUE = re.compile(r"^-\.?\d[\d.,eE+-]*$")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as argparse does, without the usage dump
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _join_negative_values(argv: list[str]) -> list[str]:
    """["--yaws", "-90,90"] -> ["--yaws=-90,90"]: argparse reads a value that starts with '-'
    and is not a plain number as an option, so comma lists of negative numbers need '='."""
    out: list[str] = []
    for arg in argv:
        if out and _NEGATIVE_VALUE.match(arg) and out[-1].startswith("--") and "=" not in out[-1]:
            out[-1] = f"{out[-1]}={arg}"
        else:
            out.append(arg)
    return out


def _wanted_commands(argv: list[str] | None) -> set[str] | None:
    """The subcommand modules a command line needs: the one it names, none for a bare
    `--version`, or None (all of them: `--help`, a mistyped name, no argv given)."""
    if argv is None:
        return None
    for arg in argv:
        if arg in ("-h", "--help"):
            return None
        if not arg.startswith("-"):
            name = arg.replace("-", "_")
            return {name} if name in COMMANDS else None
        if arg not in ("-V", "--version"):
            return None
    return set() if argv else None


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The command line's parser. Given the `argv` it will parse, only the named subcommand's
    module is imported (each brings its own machinery): `camlight --version` loads no numpy,
    `camlight convert` no server; the other commands get a bare entry, enough to be named.

    Parameters
    ----------
    argv : the arguments to be parsed, or None for the full parser (every subcommand's help).

    Returns
    -------
    argparse.ArgumentParser
    """
    from .. import __version__

    parser = _Parser(prog="camlight", description="An ordinary webcam as a live light probe: "
                     "environment maps, filtered for rendering, from every frame.")
    parser.add_argument("-V", "--version", action="version", version=f"camlight {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    parser.commands = subparsers  # main names a subcommand's own parser in its errors
    wanted = _wanted_commands(argv)
    for name in COMMANDS:
        if wanted is None or name in wanted:
            importlib.import_module(f".{name}", __name__).add_parser(subparsers)
        else:
            subparsers.add_parser(name.replace("_", "-"))
    for sub in subparsers.choices.values():  # one habit everywhere: -q/--quiet, -o/--out
        options = sub._option_string_actions
        if "--quiet" not in options:
            sub.add_argument("-q", "--quiet", action="store_true",
                             help="no messages on stderr but errors (data still goes to stdout)")
        if "--out" in options and "-o" not in options:
            action = options["--out"]
            action.option_strings.insert(0, "-o")
            options["-o"] = action
    return parser


def _check_outputs(args: argparse.Namespace) -> None:
    """Check every output path a command declared (`set_defaults(outputs={dest: kind})`, kind
    "file", "folder" or "either") before it does any work: a bad path is one line, and nothing is left
    half-written because a second output failed after the first was written.

    '-' means stdout, for the outputs a command lists in `set_defaults(stdout_outputs=...)`;
    everywhere else it is refused (never a file named '-')."""
    from ..io import check_writable

    for dest, kind in getattr(args, "outputs", {}).items():
        value = getattr(args, dest, None)
        if value is not None and str(value) == "":
            raise UsageError(f"--{dest.replace('_', '-')}: an empty path; give a "
                             f"{'folder' if kind == 'folder' else 'file'} name")
        if value is not None and str(value) == "-":
            if dest not in getattr(args, "stdout_outputs", ()):
                flag = "OUT" if dest == "output" else "--" + dest.replace("_", "-")
                raise UsageError(f"{flag}: '-' (stdout) is not possible for this output; give "
                                 "a file or folder name")
        elif value:
            check_writable(value, kind)
    _check_inputs_are_not_outputs(args)


def _check_inputs_are_not_outputs(args: argparse.Namespace) -> None:
    """An input that an output would replace (`convert out/frame.png --out out`: the frame's
    preview is out/frame.png) is refused before any work: the command would destroy its input."""
    from pathlib import Path

    from ..outputs import ESTIMATE_FILES

    inputs = _input_files(args)
    if not inputs:
        return
    for dest, kind in getattr(args, "outputs", {}).items():
        value = getattr(args, dest, None)
        if not value or str(value) == "-":
            continue
        out = Path(value).resolve()
        targets = {out} if kind == "file" else {out} | {out / n for n in ESTIMATE_FILES}
        for path in inputs:
            if path in targets or (kind == "either" and path.parent == out):
                raise UsageError(f"--{dest.replace('_', '-')} {value}: would overwrite the input "
                                 f"{path.name}; write somewhere else")


def _input_files(args: argparse.Namespace) -> list:
    """The command's inputs that are files (sim:PANORAMA's panorama too), resolved."""
    from pathlib import Path

    inputs = []
    for dest in getattr(args, "inputs", ()):
        value = getattr(args, dest, None)
        for item in value if isinstance(value, list) else [value]:
            text = str(item or "")
            if text.startswith("sim:"):
                text = text[4:]
            if text and Path(text).is_file():
                inputs.append(Path(text).resolve())
    return inputs


#: where errors go while a command runs: the stderr `main` was called with, even when --quiet
#: silences everything else
_ERRORS = sys.stderr


def error_stream():
    """The stream for a command's own error and warning lines: stderr, even under --quiet."""
    return _ERRORS


def main(argv: list[str] | None = None) -> int:
    argv = _join_negative_values(sys.argv[1:] if argv is None else list(argv))
    parser = build_parser(argv)
    args, extra = parser.parse_known_args(argv)
    if extra:  # said by the subcommand's parser: "camlight capture: error: ..."
        sub = parser.commands.choices.get((getattr(args, "command", None) or ""), parser)
        sub.error(f"unrecognized arguments: {' '.join(extra)}")
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    say = f"camlight {args.command}: error:"
    global _ERRORS
    stderr = _ERRORS = sys.stderr  # errors go here even with --quiet
    if getattr(args, "no_cache", False):
        from .._diskcache import use_disk_cache
        use_disk_cache(False)
    try:
        _check_outputs(args)
        return _run_command(args)
    except CamlightError as exc:
        from ._flags import named
        print(f"{say} {named(exc, parser, args.command)}", file=stderr)
        return exc.exit_code
    except OSError as exc:  # an output (or input) path the system refuses: say which and why
        where = exc.filename if exc.filename is not None else ""
        print(f"{say} {where}{': ' if where else ''}{exc.strerror or exc}", file=stderr)
        return 1
    except MemoryError:
        print(f"{say} not enough memory for these sizes; try a smaller --size or --samples",
              file=stderr)
        return 1
    except KeyboardInterrupt:
        print(f"camlight {args.command}: interrupted", file=stderr)
        return 130


def _run_command(args: argparse.Namespace) -> int:
    """The subcommand's exit code; under --quiet with stderr silenced (errors still go to
    `error_stream()`)."""
    if getattr(args, "quiet", False):
        with open(os.devnull, "w") as devnull, contextlib.redirect_stderr(devnull):
            return int(args.func(args) or 0)
    return int(args.func(args) or 0)


def write_json_stdout(obj) -> None:
    """Data on stdout: `obj` as indented JSON (the form `io.write_json` writes to files)."""
    import json

    from ..io import _json_default
    sys.stdout.write(json.dumps(obj, indent=2, default=_json_default) + "\n")
    sys.stdout.flush()


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, got {value}")
    if value > MAX_COUNT:
        raise argparse.ArgumentTypeError(f"expected at most {MAX_COUNT}, got {text!r}")
    return value


def size_int(text: str) -> int:
    """argparse type: a map side in pixels, 1 to MAX_SIZE."""
    value = positive_int(text)
    if value > MAX_SIZE:
        raise argparse.ArgumentTypeError(f"expected at most {MAX_SIZE} pixels, got {value}")
    return value


#: the largest magnitude an option value may have: the maps are float32 (max 3.4e38), and a
#: value near that limit overflows to infinity in the first sum
MAX_VALUE = 1e30


def finite_float(text: str) -> float:
    """argparse type: a finite float of magnitude at most MAX_VALUE."""
    import math
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    if abs(value) > MAX_VALUE:
        raise argparse.ArgumentTypeError(f"expected a number of magnitude at most "
                                         f"{MAX_VALUE:g}, got {text!r}")
    return value


def output_path(text: str) -> str:
    """argparse type: a non-empty output path (an empty one would mean the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path; give a file or folder name")
    return text


def seed_int(text: str) -> int:
    """argparse type: a random seed, a whole number >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {value}")
    return value


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
