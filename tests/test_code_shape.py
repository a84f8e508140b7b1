"""The size of camlight's functions and files, read from the code (docs/layout.md states the
figures): no function or method of src/camlight longer than MAX_LINES lines, none of cyclomatic
complexity over MAX_COMPLEXITY, no source file longer than MAX_FILE_LINES lines.

Length counts the lines from the ``def`` (decorators not included) to the last line of the
body, docstring included. Complexity is McCabe's, counted as radon counts it (``radon cc``),
by a small counter here so that no radon is needed: 1, plus one for each ``if`` / ``elif``,
conditional expression, loop (and a loop's ``else``), ``except`` (and a ``try``'s ``else``),
``assert``, comprehension ``for`` and its ``if``\\ s, ``case``, and each ``and`` / ``or``
beyond the first operand; a nested function or class is measured on its own, not in the
function around it. (Checked against radon 6 on the whole package: the same number for every
function.)

KNOWN lists the functions still over a limit, each with its figures today: a function of the
list may shrink but not grow, one that gets under the limits must leave the list, and no new
one may join it. So the list can only get shorter.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "camlight"

MAX_LINES = 80
MAX_COMPLEXITY = 15
#: a module longer than this holds more than one concern: split it (docs/layout.md)
MAX_FILE_LINES = 600

#: "file:qualified name" -> (lines, complexity) of the functions still over a limit: none
#: left (the last nine went on 2026-12-24); a function that goes over must be taken apart
KNOWN: dict[str, tuple[int, int]] = {}


def _complexity(node: ast.AST) -> int:
    """McCabe's complexity of a function's body, radon's way (nested defs excluded)."""
    total = 1
    stack = list(ast.iter_child_nodes(node))
    while stack:
        child = stack.pop()
        if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            continue
        if isinstance(child, (ast.If, ast.IfExp, ast.Assert)):
            total += 1
        elif isinstance(child, (ast.For, ast.AsyncFor, ast.While)):
            total += 1 + bool(child.orelse)
        elif isinstance(child, ast.Try) or type(child).__name__ == "TryStar":
            total += len(child.handlers) + bool(child.orelse)
        elif isinstance(child, ast.BoolOp):
            total += len(child.values) - 1
        elif isinstance(child, ast.comprehension):
            total += 1 + len(child.ifs)
        elif isinstance(child, ast.match_case):
            total += 1
        stack.extend(ast.iter_child_nodes(child))
    return total


def function_figures(path: Path) -> dict[str, tuple[int, int]]:
    """(lines, complexity) of every function and method of the file, by qualified name
    (``Class.method``, ``outer.inner``)."""
    figures = {}

    def walk(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = prefix + child.name
                figures[name] = (child.end_lineno - child.lineno + 1, _complexity(child))
                walk(child, name + ".")
            elif isinstance(child, ast.ClassDef):
                walk(child, prefix + child.name + ".")
            else:
                walk(child, prefix)

    walk(ast.parse(path.read_text(encoding="utf-8")), "")
    return figures


def package_figures() -> dict[str, tuple[int, int]]:
    """Every function of src/camlight, "file:name" -> (lines, complexity)."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        for name, fig in function_figures(path).items():
            out[f"{rel}:{name}"] = fig
    return out


def _over(fig: tuple[int, int]) -> bool:
    return fig[0] > MAX_LINES or fig[1] > MAX_COMPLEXITY


def test_the_counter_counts_as_radon():
    source = '''
def f(a, b):
    """Ten: 1 and the counts beside each line."""
    if a and b:          # if +1, and +1
        pass
    elif a:              # +1
        pass
    for x in a:          # +1
        pass
    else:                # +1
        pass
    try:
        pass
    except ValueError:   # +1
        pass
    y = [v for v in a if v]   # +2
    z = 1 if a else 2    # +1

    def inner():         # measured on its own
        if a:
            pass
    return y, z
'''
    tree = ast.parse(source)
    assert _complexity(tree.body[0]) == 10


def test_no_function_over_the_limits():
    figures = package_figures()
    new = {name: fig for name, fig in figures.items() if _over(fig) and name not in KNOWN}
    assert not new, (
        f"functions over {MAX_LINES} lines or complexity {MAX_COMPLEXITY} (lines, complexity): "
        f"{new}; take them apart into named pieces")


def test_the_known_list_only_shrinks():
    figures = package_figures()
    gone = sorted(name for name in KNOWN if name not in figures)
    assert not gone, f"KNOWN names functions that are no more: {gone}; remove them"
    under = sorted(name for name in KNOWN if not _over(figures[name]))
    assert not under, f"now within the limits, remove them from KNOWN: {under}"
    grown = {name: (KNOWN[name], figures[name]) for name in KNOWN
             if figures[name][0] > max(KNOWN[name][0], MAX_LINES)
             or figures[name][1] > max(KNOWN[name][1], MAX_COMPLEXITY)}
    assert not grown, f"grown past their listed figures (listed, now): {grown}"


def test_no_source_file_over_the_limit():
    long = {str(p.relative_to(PACKAGE)): n for p in sorted(PACKAGE.rglob("*.py"))
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_FILE_LINES}
    assert not long, (f"source files over {MAX_FILE_LINES} lines: {long}; split them into "
                      "modules of one concern")
