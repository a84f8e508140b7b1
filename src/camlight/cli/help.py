"""`camlight help [TOPIC]`: the documentation pages, shipped inside the package.

The pages of the repository's docs/ folder travel in the wheel as `camlight/docs/*.md`, so the
messages that point a user to the documentation say `camlight help TOPIC`, which works wherever
camlight is installed.
"""

from __future__ import annotations

import argparse
import sys
from importlib import resources
from pathlib import Path

from ..errors import UsageError

__all__ = ["add_parser", "doc_text", "topics"]


def topics() -> dict[str, str]:
    """{topic: the page's first heading} for every page shipped in camlight/docs."""
    found = {}
    folder = resources.files("camlight") / "docs"
    if not folder.is_dir():
        return found
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".md"):
            first = entry.read_text(encoding="utf-8").lstrip().splitlines()[0]
            found[entry.name[:-3]] = first.lstrip("# ").strip()
    return found


def doc_text(topic: str) -> str:
    """The page of `topic` (markdown), or UsageError listing the topics."""
    known = topics()
    if topic not in known:
        raise UsageError(f"no help topic {topic!r}; topics: {', '.join(known) or 'none shipped'}"
                         " (or a command name: camlight COMMAND --help)")
    return (resources.files("camlight") / "docs" / f"{topic}.md").read_text(encoding="utf-8")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "help", help="show a documentation page (camlight help live, camlight help conventions)",
        description="Print one of camlight's documentation pages (markdown) to stdout; without a "
                    "topic, list them. A command's options: camlight COMMAND --help.")
    p.add_argument("topic", nargs="?", metavar="TOPIC", help="a page name; omit to list them")
    p.add_argument("-o", "--out", metavar="FILE", default=None,
                   help="write the page to FILE instead of stdout")
    p.set_defaults(outputs={"out": "file"}, func=run)
    p.set_defaults(parser_choices=subparsers.choices)


def run(args: argparse.Namespace) -> int:
    if args.topic is None:
        lines = [f"  {name:<16} {title}" for name, title in topics().items()]
        text = "topics (camlight help TOPIC):\n" + "\n".join(lines) + "\n"
    elif args.topic in args.parser_choices and args.topic not in topics():
        text = args.parser_choices[args.topic].format_help()
    else:
        text = doc_text(args.topic)
    if args.out:
        from ..io import atomic_write
        atomic_write(args.out, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
        print(f"wrote {args.out}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0
