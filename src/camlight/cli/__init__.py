"""The `camlight` command line: a thin layer over the library.

Each subcommand lives in its own module here, with `add_parser(subparsers)` that registers it and
sets `func(args) -> int`. A user's mistake (`CamlightError`) becomes one line on stderr and a
non-zero exit code (2 for bad usage), never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys

from ..errors import CamlightError

__all__ = ["main"]

#: subcommand modules, in the order `--help` lists them
COMMANDS = ("demo", "convert", "convert_map", "live", "render", "lights", "combine", "export",
            "eval", "bench", "merge_hdr", "calibrate_response", "dataset", "batch")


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


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = _Parser(prog="camlight", description="An ordinary webcam as a live light probe: "
                     "environment maps, filtered for rendering, from every frame.")
    parser.add_argument("--version", action="version", version=f"camlight {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f".{name}", __name__).add_parser(subparsers)
    return parser


def _check_outputs(args: argparse.Namespace) -> None:
    """Check every output path a command declared (`set_defaults(outputs={dest: kind})`, kind
    "file", "folder" or "either") before it does any work: a bad path is one line, and nothing is left
    half-written because a second output failed after the first was written."""
    from ..io import check_writable

    for dest, kind in getattr(args, "outputs", {}).items():
        value = getattr(args, dest, None)
        if value and str(value) != "-":
            check_writable(value, kind)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    say = f"camlight {args.command}: error:"
    try:
        _check_outputs(args)
        return int(args.func(args) or 0)
    except CamlightError as exc:
        print(f"{say} {exc}", file=sys.stderr)
        return exc.exit_code
    except OSError as exc:  # an output (or input) path the system refuses: say which and why
        where = exc.filename if exc.filename is not None else ""
        print(f"{say} {where}{': ' if where else ''}{exc.strerror or exc}", file=sys.stderr)
        return 1
    except MemoryError:
        print(f"{say} not enough memory for these sizes; try a smaller --size or --samples",
              file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"camlight {args.command}: interrupted", file=sys.stderr)
        return 130


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, got {value}")
    return value


def size_int(text: str) -> int:
    """argparse type: a map side in pixels, 1 to MAX_SIZE."""
    value = positive_int(text)
    if value > MAX_SIZE:
        raise argparse.ArgumentTypeError(f"expected at most {MAX_SIZE} pixels, got {value}")
    return value


def finite_float(text: str) -> float:
    """argparse type: a finite float."""
    import math
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
