"""The `camlight` command line: a thin layer over the library.

Each subcommand lives in its own module here, with `add_parser(subparsers)` that registers it and
sets `func(args) -> int`. A user's mistake (`CamlightError`) becomes one line on stderr and a
non-zero exit code (2 for bad usage), never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from ..errors import CamlightError

__all__ = ["main"]

#: subcommand modules, in the order `--help` lists them
COMMANDS = ("demo", "convert", "convert_map", "live", "render", "lights", "combine", "export",
            "eval", "bench")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as argparse does, without the usage dump
        self.exit(2, f"{self.prog}: error: {message}\n(see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = _Parser(prog="camlight", description="An ordinary webcam as a live light probe: "
                     "environment maps, filtered for rendering, from every frame.")
    parser.add_argument("--version", action="version", version=f"camlight {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f".{name}", __name__).add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except CamlightError as exc:
        print(f"camlight {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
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
