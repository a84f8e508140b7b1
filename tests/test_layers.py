"""camlight's imports against docs/layout.md's layer table: no module imports one on a higher
floor, and no modules import each other in a circle.

Every import of camlight's own modules counts: at a module's top, inside functions (`# local:`
ones included) and under ``if TYPE_CHECKING:``; what `importlib.import_module` loads by name
(the package's lazy attributes, the command line's subcommands) does not, since no statement
names it. ``from package import name`` is an import of ``package.name`` where that is a module,
else of ``package``; importing a submodule is not counted as importing its parents' faces.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "camlight"
LAYOUT = ROOT / "docs" / "layout.md"

#: the circles the table names as known exceptions (docs/layout.md), each a set of modules:
#: none (cli/batch <-> cli/dataset, the last, was taken apart by cli/_dataset_args.py)
KNOWN_CIRCLES: list[set[str]] = []


def module_name(path: Path) -> str:
    """A file's module name relative to camlight: ``filtering.fast``; the package's own face
    (camlight/__init__.py) is ``camlight``."""
    parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts) or "camlight"


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _absolute(name: str) -> str:
    return "camlight" if name == "camlight" else f"camlight.{name}"


def imports_of(path: Path, known: set[str]) -> set[str]:
    """The camlight modules (relative names, among `known`) that the file at `path` imports."""
    name = module_name(path)
    here = _absolute(name).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    relative = {_absolute(m): m for m in known}

    def resolve(dotted: str) -> str | None:
        while dotted:
            if dotted in relative:
                return relative[dotted]
            dotted = dotted.rpartition(".")[0]
        return None

    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(package[:len(package) - node.level + 1]
                                + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in relative else base
                       for a in node.names]
        for target in targets:
            if target.split(".")[0] == "camlight":
                module = resolve(target)
                if module is not None and module != name:
                    found.add(module)
    return found


def import_graph() -> dict[str, set[str]]:
    """Module -> the camlight modules it imports, for every module of the package."""
    mods = modules()
    return {name: imports_of(path, set(mods)) for name, path in mods.items()}


def layer_table(text: str | None = None) -> dict[str, int]:
    """docs/layout.md's layer table: name -> floor (1 is the ground). The table is the
    indented block under "What each layer may import": the floor in the first eight columns,
    names (comma-separated) in the next 37, the reason after them; a line with no floor
    continues the names of the one above."""
    text = LAYOUT.read_text(encoding="utf-8") if text is None else text
    section = text.split("### What each layer may import", 1)[1].split("\n### ", 1)[0]
    floors: dict[str, int] = {}
    floor = None
    for line in section.splitlines():
        if not line.startswith("    ") or not line.strip():
            continue
        number, names = line[:8].strip(), line[8:45]
        if number:
            floor = int(number)
        for name in re.split(r"[,\s]+", names.strip()):
            if name:
                assert floor is not None, line
                floors[name.replace("/", ".").strip(".")] = floor
    return floors


def floor_of(module: str, floors: dict[str, int]) -> int | None:
    """The floor of the longest table name that is `module` or a package holding it."""
    parts = module.split(".")
    for k in range(len(parts), 0, -1):
        name = ".".join(parts[:k])
        if name in floors:
            return floors[name]
    return None


def circles(graph: dict[str, set[str]]) -> list[set[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = set()
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.add(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(component)
    return found


def test_the_reader_sees_every_kind_of_import(tmp_path, monkeypatch):
    """A relative import at the top, a local one, one under TYPE_CHECKING, ``from package
    import submodule`` and an absolute ``import camlight.x`` each count; another package's
    import and a module's import of itself do not."""
    package = tmp_path / "camlight"
    (package / "sub").mkdir(parents=True)
    for name in ("__init__.py", "io.py", "envmap.py", "sub/__init__.py", "sub/fast.py"):
        (package / name).write_text("")
    (package / "sub" / "fast.py").write_text(
        "from typing import TYPE_CHECKING\nimport numpy\nfrom ..io import read\n"
        "from . import fast\nif TYPE_CHECKING:\n    from ..envmap import EnvMap\n"
        "def f():\n    import camlight.sub\n")
    (package / "io.py").write_text("from .sub import fast\n")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", package)
    graph = import_graph()
    assert graph["sub.fast"] == {"io", "envmap", "sub"}
    assert graph["io"] == {"sub.fast"}
    assert circles(graph) == [{"io", "sub.fast"}]


def test_the_table_reader_and_the_floor_rule():
    table = layer_table("### What each layer may import\n\n"
                        "     2  pipeline, room.fill,                 the reason\n"
                        "        export                               continued\n"
                        "                                             a reason alone\n"
                        "     1  errors, cli/                         the ground\n\n"
                        "### One owner per fact\n")
    assert table == {"pipeline": 2, "room.fill": 2, "export": 2, "errors": 1, "cli": 1}
    assert floor_of("room.fill", table) == 2 and floor_of("room.capture", table) is None
    assert floor_of("export.files", table) == 2 and floor_of("cli.batch", table) == 1


def test_every_module_has_a_floor():
    floors = layer_table()
    missing = sorted(m for m in modules() if floor_of(m, floors) is None)
    assert not missing, f"modules that docs/layout.md's layer table does not place: {missing}"
    unknown = sorted(n for n in floors if not any(m == n or m.startswith(n + ".")
                                                   for m in modules()))
    assert not unknown, f"names in the layer table that are no module of camlight: {unknown}"


def test_no_import_runs_up_a_floor():
    floors = layer_table()
    upward = sorted(f"{a} (floor {floor_of(a, floors)}) imports {b} (floor {floor_of(b, floors)})"
                    for a, targets in import_graph().items() for b in targets
                    if floor_of(b, floors) > floor_of(a, floors))
    assert not upward, ("imports that run up a floor of docs/layout.md's layer table (move the "
                        "code, or the module's floor, and say why there):\n" + "\n".join(upward))


def test_no_import_circles():
    found = circles(import_graph())
    unknown = [sorted(c) for c in found if c not in KNOWN_CIRCLES]
    assert not unknown, f"modules that import each other in a circle: {unknown}"
