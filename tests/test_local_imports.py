"""camlight's own modules are imported at the top of a module, not inside functions, unless the
line says why with ``# local: <reason>``: an import cycle, an optional extra (dask, Starlette,
moderngl, ...), or weight that `import camlight` should not carry. A function-local import
hides a module's dependencies and an import cycle; the comment makes each one a decision.

The command line (camlight/cli/) is left out: it imports each subcommand's machinery only
when that subcommand runs, so that `camlight --help` stays fast.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "camlight"
MARK = re.compile(r"#\s*local:\s*\S")

def _imports_camlight(node: ast.Import | ast.ImportFrom) -> bool:
    if isinstance(node, ast.ImportFrom):
        return node.level > 0 or (node.module or "").split(".")[0] == "camlight"
    return any(alias.name.split(".")[0] == "camlight" for alias in node.names)


def local_imports(path: Path) -> list[tuple[int, str, bool]]:
    """(line, text, marked) of every import of camlight's own modules inside a function or
    method body of the file at `path`."""
    source = path.read_text(encoding="utf-8")
    lines = source.splitlines()
    found = []

    def walk(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if in_function and isinstance(child, (ast.Import, ast.ImportFrom)) \
                    and _imports_camlight(child):
                text = lines[child.lineno - 1:child.end_lineno]
                found.append((child.lineno, text[0].strip(),
                              any(MARK.search(line) for line in text)))
            walk(child, in_function or isinstance(child, (ast.FunctionDef,
                                                          ast.AsyncFunctionDef)))
    walk(ast.parse(source, str(path)), False)
    return found


def _modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "cli" not in p.relative_to(PACKAGE).parts)


def test_the_walk_finds_local_imports(tmp_path):
    """The checker sees what it should: a nested function's relative import, a method's
    absolute one, a multi-line one with its mark on the last line; not the module's own top
    nor another package's import."""
    sample = tmp_path / "sample.py"
    sample.write_text("from .io import write_json\nimport numpy\n\n"
                      "def f():\n    import json\n    def g():\n        from . import io\n"
                      "class C:\n    def m(self):\n        import camlight.io\n"
                      "        from ..x import (a,\n                         b)  # local: cycle\n")
    assert local_imports(sample) == [(7, "from . import io", False),
                                      (10, "import camlight.io", False),
                                      (11, "from ..x import (a,", True)]


def test_local_imports_of_camlight_say_why():
    problems = [f"{path.relative_to(PACKAGE.parent)}:{line}: {text}"
                for path in _modules() for line, text, marked in local_imports(path)
                if not marked]
    assert not problems, (
        "imports of camlight's own modules inside functions: move them to the module's top, "
        "or say why not with a trailing '# local: <reason>' (an import cycle, an optional "
        "extra, weight at import camlight time):\n" + "\n".join(problems))
