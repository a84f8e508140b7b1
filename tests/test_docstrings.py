"""Every public callable of camlight carries a numpydoc docstring that names what it takes and gives.

What is checked, per module (a small parser here, no numpydoc dependency):

- the public callables are the functions and classes named in the module's ``__all__`` and
  defined in it (or in a private ``_``-module it re-exports, whose names have no other public
  home); for each class also its public methods, class/static methods and properties defined in
  camlight (inherited ones from a public module are checked where they are defined);
- each has a docstring;
- a function or method with parameters (besides self/cls) has a "Parameters" (or "Other
  Parameters") section naming every one of them: grouped names ``a, b : ...`` count for each,
  ``*args`` / ``**kwargs`` by their names; a name listed there that the signature lacks is an
  offence too (a stale docstring);
- one that returns something (a return annotation other than None, or, unannotated, a
  ``return value`` / ``yield`` in its body) has a "Returns" (or "Yields") section;
- a class whose constructor takes parameters documents them under "Parameters" (in the class
  docstring or in ``__init__``'s); a dataclass or NamedTuple documents its fields under
  "Parameters" or "Attributes";
- properties need a docstring only (numpydoc documents them as attributes).

Skipped, on purpose: private ``_``-modules (implementation; their public names are checked
where a public module re-exports them; ``PRIVATE_CHECKED`` names the shared helpers other
modules import directly, checked too), ``camlight.__main__`` (importing it runs the CLI) and
``camlight.cli`` with its submodules. The command line's public surface is its commands and
flags, documented by argparse's ``--help``, ``camlight help`` and docs/; the Python functions
in ``cli/`` take argparse namespaces and exist only to serve ``camlight.cli.main``, so they are
not an API anyone calls and numpydoc sections there would restate the ``--help`` text.

Every public module is checked (``DONE``, the same walk as ``public_modules``): a new module
or a new public callable without its sections fails here.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import importlib
import inspect
import pkgutil
import re
import textwrap
import types

import pytest

import camlight

#: the modules held to it: every public module (the list grew module by module; now all)
DONE = tuple(
    ["camlight"] + sorted(info.name for info in pkgutil.walk_packages(camlight.__path__,
                                                                     "camlight.")
                          if not any(p.startswith("_") for p in info.name.split(".")[1:])
                          and info.name.split(".")[1] != "cli"))

#: private modules held to the same standard: shared helpers the other modules import by name
PRIVATE_CHECKED = ("camlight._cache",)

SECTION_ALIASES = {
    "parameters": {"Parameters", "Other Parameters"},
    "returns": {"Returns", "Yields"},
    "fields": {"Parameters", "Attributes"},
}

_ENTRY = re.compile(r"^(\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(?::|$)")


# --- the parser -------------------------------------------------------------------------------

def sections(doc: str | None) -> dict[str, list[str]]:
    """The numpydoc sections of a docstring: {title: its lines, dedented}.

    A section is a title line followed by a line of dashes at least as long (numpydoc's form);
    it runs to the next such title or the end.
    """
    if not doc:
        return {}
    lines = inspect.cleandoc(doc).splitlines()
    found: dict[str, list[str]] = {}
    title = None
    i = 0
    while i < len(lines):
        line = lines[i]
        underline = lines[i + 1].strip() if i + 1 < len(lines) else ""
        if (line.strip() and underline and set(underline) == {"-"}
                and len(underline) >= len(line.strip())):
            title = line.strip()
            found[title] = []
            i += 2
            continue
        if title is not None:
            found[title].append(line)
        i += 1
    return {k: textwrap.dedent("\n".join(v)).splitlines() for k, v in found.items()}


def entry_names(lines: list[str]) -> list[str]:
    """The names a Parameters-like section documents: its unindented ``name : ...`` lines,
    ``a, b : ...`` giving each name, leading ``*`` / ``**`` dropped."""
    names = []
    for line in lines:
        if not line.strip() or line[0].isspace():
            continue
        match = _ENTRY.match(line)
        if match:
            names += [n.strip().lstrip("*") for n in match.group(1).split(",")]
    return names


def _documented(doc: str | None, kind: str) -> list[str] | None:
    """The names under the sections of `kind` ("parameters", "fields"), or None if none."""
    found = sections(doc)
    titles = [t for t in found if t in SECTION_ALIASES[kind]]
    if not titles:
        return None
    return [n for t in titles for n in entry_names(found[t])]


def _has_section(doc: str | None, kind: str) -> bool:
    return any(t in SECTION_ALIASES[kind] for t in sections(doc))


def _parameters(func) -> list[str]:
    try:
        sig = inspect.signature(func)
    except (TypeError, ValueError):
        return []
    names = list(sig.parameters)
    if names and names[0] in ("self", "cls"):
        names = names[1:]
    return names


def _body_returns_value(func) -> bool:
    """Unannotated: does the body (nested functions aside) return a value or yield?"""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    except (OSError, TypeError, SyntaxError):
        return False
    node = tree.body[0]
    stack = list(ast.iter_child_nodes(node))
    while stack:
        child = stack.pop()
        if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        if isinstance(child, (ast.Yield, ast.YieldFrom)):
            return True
        if isinstance(child, ast.Return) and child.value is not None and not (
                isinstance(child.value, ast.Constant) and child.value.value is None):
            return True
        stack.extend(ast.iter_child_nodes(child))
    return False


def _returns_something(func) -> bool:
    try:
        annotation = inspect.signature(func).return_annotation
    except (TypeError, ValueError):
        return False
    if annotation is inspect.Signature.empty:
        return _body_returns_value(func)
    return annotation not in (None, "None", "NoReturn", "Never", type(None))


def check_function(func, where: str, doc: str | None = None) -> list[str]:
    """What `func`'s docstring (or `doc`, when given) lacks, as "where: ..." lines."""
    doc = inspect.getdoc(func) if doc is None else doc
    if not doc or not doc.strip():
        return [f"{where}: no docstring"]
    problems = []
    params = _parameters(func)
    documented = _documented(doc, "parameters")
    if params:
        if documented is None:
            problems.append(f"{where}: no Parameters section (takes {', '.join(params)})")
        else:
            missing = [p for p in params if p not in documented]
            if missing:
                problems.append(f"{where}: Parameters lacks {', '.join(missing)}")
    if documented:
        stale = [n for n in documented if n not in params]
        if stale:
            problems.append(f"{where}: Parameters names {', '.join(stale)}, not in the signature")
    if _returns_something(func) and not _has_section(doc, "returns"):
        problems.append(f"{where}: no Returns section")
    return problems


def _fields(cls) -> list[str] | None:
    if dataclasses.is_dataclass(cls):
        return [f.name for f in dataclasses.fields(cls) if f.init or not f.name.startswith("_")]
    if issubclass(cls, tuple) and hasattr(cls, "_fields"):
        return list(cls._fields)
    return None


def _in_camlight(obj, root: str = "camlight") -> bool:
    return (getattr(obj, "__module__", None) or "").split(".")[0] == root


def _private(module_name: str) -> bool:
    return any(part.startswith("_") for part in module_name.split("."))


def check_class(cls, where: str, owner: str) -> list[str]:
    """What `cls` and its public members defined in `owner` (or a private module) lack."""
    root = owner.split(".")[0]
    doc = inspect.getdoc(cls) if cls.__doc__ else None
    if doc and doc.startswith(f"{cls.__name__}(") and (dataclasses.is_dataclass(cls)
                                                      or hasattr(cls, "_fields")):
        doc = None  # the signature that dataclass / NamedTuple write when there is no docstring
    if not doc or not doc.strip():
        return [f"{where}: no docstring"]
    problems = []
    fields = _fields(cls)
    if fields is not None:
        documented = _documented(doc, "fields")
        missing = [f for f in fields if f not in (documented or [])]
        if missing:
            problems.append(f"{where}: fields not under Parameters/Attributes: {', '.join(missing)}")
    else:
        init = cls.__dict__.get("__init__")
        if init is not None and _in_camlight(init, root) and _parameters(init):
            own = init.__doc__ if init.__doc__ else None
            joined = doc + ("\n\n" + inspect.cleandoc(own) if own else "")
            for problem in check_function(init, where, doc=joined):
                if "Returns" not in problem:
                    problems.append(problem.replace("Parameters", "Parameters (constructor)", 1))
    seen = set()
    for klass in cls.__mro__:
        if klass is object or not _in_camlight(klass, root):
            continue
        if klass.__module__ != owner and not _private(klass.__module__) and klass is not cls:
            continue  # checked where it is defined
        for name, member in vars(klass).items():
            if name.startswith("_") or name in seen:
                continue
            seen.add(name)
            qual = f"{where}.{name}"
            if isinstance(member, (property, functools.cached_property)):
                if not (member.__doc__ or "").strip():
                    problems.append(f"{qual}: no docstring (property)")
                continue
            if isinstance(member, (staticmethod, classmethod)):
                member = member.__func__
            member = _unwrapped(member)
            if isinstance(member, types.FunctionType) and _in_camlight(member, root):
                problems += check_function(member, qual)
    return problems


def _unwrapped(obj):
    """A functools-wrapped function (``lru_cache``, ``wraps``) as the function it wraps."""
    while not inspect.isclass(obj) and callable(obj) and hasattr(obj, "__wrapped__"):
        obj = obj.__wrapped__
    return obj


def public_callables(module) -> list[tuple[str, object]]:
    """(qualified name, object) for the functions and classes a module makes public."""
    out = []
    for name in getattr(module, "__all__", ()):
        obj = _unwrapped(getattr(module, name, None))
        if not (inspect.isfunction(obj) or inspect.isclass(obj)) or not _in_camlight(obj):
            continue
        home = obj.__module__
        if home != module.__name__ and not _private(home):
            continue  # checked in its own module
        out.append((f"{module.__name__}.{obj.__qualname__}", obj))
    return out


def check_module(module) -> list[str]:
    """Every offence in `module`, one line each: "module.qualname: what is missing"."""
    problems = []
    if not hasattr(module, "__all__"):
        problems.append(f"{module.__name__}: no __all__")
    for where, obj in public_callables(module):
        if inspect.isclass(obj):
            problems += check_class(obj, where, module.__name__)
        else:
            problems += check_function(obj, where)
    return problems


def public_modules() -> list[str]:
    """camlight's public modules: private ``_``-modules, ``__main__`` and ``cli`` left out."""
    names = ["camlight"]
    for info in pkgutil.walk_packages(camlight.__path__, "camlight."):
        parts = info.name.split(".")
        if any(p.startswith("_") for p in parts[1:]) or parts[1] == "cli":
            continue
        names.append(info.name)
    return sorted(names)


# --- the tests --------------------------------------------------------------------------------

def test_done_modules_are_real_public_modules():
    public = set(public_modules())
    unknown = [m for m in DONE if m not in public]
    assert not unknown, f"not public camlight modules: {unknown}"


@pytest.mark.parametrize("name", DONE + PRIVATE_CHECKED)
def test_module_docstrings(name):
    module = importlib.import_module(name)
    assert public_callables(module) or hasattr(module, "__path__"), f"{name}: nothing to check"
    problems = check_module(module)
    assert not problems, (f"{len(problems)} docstring problems in {name}:\n  "
                          + "\n  ".join(problems))


def test_public_modules_skip_private_main_and_cli():
    names = public_modules()
    assert "camlight.pipeline" in names and "camlight.room.fill" in names
    assert not any(n.startswith("camlight.cli") for n in names)
    assert not any("._" in n or n.endswith("__main__") for n in names)


# the checker, fed small functions: it must catch each missing piece and pass a complete one

def _complete(a: int, b: float, *rest, flag: bool = False, **extra) -> float:
    """Add.

    Parameters
    ----------
    a, b : numbers.
        Continued description: ``c : not a name`` (indented, ignored).
    *rest : more numbers.
    flag : a switch.
    **extra : ignored.

    Returns
    -------
    float : the sum.
    """
    return a + b


def _no_parameters(a: int, b: int) -> int:
    """Add, undocumented.

    Returns
    -------
    int
    """
    return a + b


def _missing_one(a: int, b: int) -> int:
    """Add.

    Parameters
    ----------
    a : a number.

    Returns
    -------
    int
    """
    return a + b


def _no_returns(a):
    """Twice.

    Parameters
    ----------
    a : a number.
    """
    return 2 * a


def _stale(a) -> None:
    """Nothing.

    Parameters
    ----------
    a : a number.
    old : gone from the signature.
    """


def _bare(a):
    return a


@dataclasses.dataclass
class _Bare:
    x: float


@dataclasses.dataclass(frozen=True)
class _Point:
    """A point.

    Attributes
    ----------
    x : float
    """

    x: float
    y: float

    def norm(self, p: float) -> float:
        """The p-norm."""
        return (abs(self.x) ** p + abs(self.y) ** p) ** (1 / p)


def test_checker_passes_a_complete_docstring():
    assert check_function(_complete, "m._complete") == []


def test_checker_names_each_missing_piece():
    assert check_function(_no_parameters, "m.f") == ["m.f: no Parameters section (takes a, b)"]
    assert check_function(_missing_one, "m.f") == ["m.f: Parameters lacks b"]
    assert check_function(_no_returns, "m.f") == ["m.f: no Returns section"]
    assert check_function(_stale, "m.f") == ["m.f: Parameters names old, not in the signature"]
    assert check_function(_bare, "m.f") == ["m.f: no docstring"]


def test_checker_reads_the_sections():
    doc = _complete.__doc__
    assert list(sections(doc)) == ["Parameters", "Returns"]
    assert entry_names(sections(doc)["Parameters"]) == ["a", "b", "rest", "flag", "extra"]


def test_checker_catches_dataclass_fields_and_methods():
    problems = check_class(_Point, "m._Point", __name__)
    assert problems == ["m._Point: fields not under Parameters/Attributes: y",
                        "m._Point.norm: no Parameters section (takes p)",
                        "m._Point.norm: no Returns section"]


def test_checker_sees_through_the_dataclass_signature():
    assert check_class(_Bare, "m._Bare", __name__) == ["m._Bare: no docstring"]


def test_checker_reports_a_module():
    module = types.ModuleType("camlight.fake")
    module.__all__ = ["f"]
    _bare.__module__, saved = "camlight.fake", _bare.__module__
    try:
        module.f = _bare
        assert check_module(module) == ["camlight.fake._bare: no docstring"]
    finally:
        _bare.__module__ = saved


def test_top_level_exports():
    for name in ("Pipeline", "Settings", "Estimate"):
        assert name in camlight.__all__
    from camlight.pipeline import Estimate, Pipeline, Settings
    assert (camlight.Pipeline, camlight.Settings, camlight.Estimate) == (Pipeline, Settings, Estimate)
