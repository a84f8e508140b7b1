"""`camlight help [TOPIC]`: the documentation pages, shipped inside the package.

The pages of the repository's docs/ folder travel in the wheel as `camlight/docs/*.md`, so the
messages that point a user to the documentation say `camlight help TOPIC`, which works wherever
camlight is installed.
"""

from __future__ import annotations

import argparse
import re
import sys
from importlib import resources
from pathlib import Path

from ..errors import UsageError
from . import COMMANDS, build_parser

__all__ = ["add_parser", "doc_text", "plain_markdown", "topics"]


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
        description="Print one of camlight's documentation pages to stdout (on a terminal as "
                    "plain text through $PAGER or less; into a pipe or -o as markdown); without "
                    "a topic, list them. A command's options: camlight COMMAND --help.")
    p.add_argument("topic", nargs="?", metavar="TOPIC", help="a page name; omit to list them")
    p.add_argument("-o", "--out", metavar="FILE", default=None,
                   help="write the page to FILE instead of stdout")
    p.set_defaults(outputs={"out": "file"}, func=run)


_LINK = re.compile(r"(!?)\[([^\]]*)\]\(([^)\s]*)\)")
_CODE = re.compile(r"`([^`]*)`")
_STRONG = re.compile(r"\*\*([^*]+)\*\*")
_COMMENT = re.compile(r"<!--.*?-->", re.S)


def plain_markdown(text: str) -> str:
    """A markdown page as plain text for a terminal: headings underlined, links as
    "text (target)", pictures as "[picture: alt]", code fences indented, no backticks,
    asterisks of emphasis or HTML comments.

    Parameters
    ----------
    text : the page (markdown).

    Returns
    -------
    str : the page, plain.

    Examples
    --------
    >>> print(plain_markdown("# Live\\nRun `camlight live` ([docs](live.md)), **now**."), end="")
    Live
    ====
    Run camlight live (docs (live.md)), now.
    """
    out: list[str] = []
    prose: list[str] = []  # inline markup may run over a line's end: read by paragraph

    def flush() -> None:
        if prose:
            out.extend(_plain_inline("\n".join(prose)).split("\n"))
            prose.clear()
    fence = False
    for line in _COMMENT.sub("", text).splitlines():
        if line.lstrip().startswith("```"):
            flush()
            fence = not fence
            continue
        heading = None if fence else re.match(r"^(#{1,6})\s+(.*)$", line)
        if fence or heading:
            flush()
        if fence:
            out.append("    " + line)
        elif heading:
            title = _plain_inline(heading.group(2))
            out += [title, ("=" if len(heading.group(1)) == 1 else "-") * len(title)]
        else:
            prose.append(line)
    flush()
    return "\n".join(out) + "\n"


def _plain_inline(line: str) -> str:
    line = _LINK.sub(lambda m: f"[picture: {m.group(2)}]" if m.group(1) else
                     f"{m.group(2)} ({m.group(3)})", line)
    return _STRONG.sub(r"\1", _CODE.sub(r"\1", line))


def run(args: argparse.Namespace) -> int:
    if args.topic is None:
        lines = [f"  {name:<16} {title}" for name, title in topics().items()]
        text = "topics (camlight help TOPIC):\n" + "\n".join(lines) + "\n"
    elif args.topic.replace("-", "_") in COMMANDS and args.topic not in topics():
        # the command line parsed here knew only `help`: build that command's own parser
        text = build_parser([args.topic]).commands.choices[args.topic].format_help()
    else:
        text = doc_text(args.topic)
    if args.out:
        from ..io import atomic_write
        atomic_write(args.out, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
        print(f"wrote {args.out}", file=sys.stderr)
    elif sys.stdout.isatty():  # a person reads it: plain text, a page at a time ($PAGER, less)
        import pydoc
        pydoc.pager(plain_markdown(text))
    else:  # a pipe or a file: the markdown as it is
        sys.stdout.write(text)
    return 0
