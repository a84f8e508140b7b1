"""tests/tolerances.py stays the one place a recurring tolerance is stated: every name there is
used by some test, and no test writes a named value inline as ``rtol=``, ``atol=``, ``rel=``
or ``abs=`` (the same bound for the same comparison, found by its name). A value that equals
a name's but means something else is marked ``# own tolerance: why`` on its line."""

from __future__ import annotations

import re
from pathlib import Path

import tolerances

TESTS = Path(__file__).resolve().parent
#: a keyword tolerance written as a number: rtol=1e-5, abs=0.02, atol=3
LITERAL = re.compile(r"\b(rtol|atol|rel|abs)=(\d[\d.]*(?:e-?\d+)?)(?![\w.])")
OWN = "# own tolerance:"


def _names() -> dict[str, object]:
    return {k: v for k, v in vars(tolerances).items() if k.isupper() and not k.startswith("_")}


def _test_files() -> list[Path]:
    return sorted(p for p in TESTS.glob("*.py") if p.name not in {"tolerances.py",
                                                                   Path(__file__).name})


def _named_values() -> dict[str, dict[float, list[str]]]:
    """The named scalar values by kind: relative (``*_RTOL``) or absolute (the rest)."""
    kinds: dict[str, dict[float, list[str]]] = {"relative": {}, "absolute": {}}
    for name, value in _names().items():
        if isinstance(value, (int, float)):
            kind = "relative" if name.endswith("_RTOL") else "absolute"
            kinds[kind].setdefault(float(value), []).append(name)
    return kinds


def inline_repeats(text: str, named: dict[str, dict[float, list[str]]]) -> list[str]:
    """The lines of `text` that write a named value inline as a keyword tolerance.

    Parameters
    ----------
    text : str
        A test module's source.
    named : dict
        ``{"relative": {value: [names]}, "absolute": {value: [names]}}``, as `_named_values`.

    Returns
    -------
    list of str
        ``"LINE: rtol=1e-5 (F32_CHAIN_RTOL)"`` for each repeat; lines marked with
        ``# own tolerance:`` are left out.
    """
    found = []
    for number, line in enumerate(text.splitlines(), 1):
        if OWN in line:
            continue
        for keyword, literal in LITERAL.findall(line):
            kind = "relative" if keyword in ("rtol", "rel") else "absolute"
            names = named[kind].get(float(literal))
            if names:
                found.append(f"{number}: {keyword}={literal} ({', '.join(names)})")
    return found


def test_every_name_is_used():
    text = "\n".join(p.read_text() for p in _test_files())
    unused = [name for name in _names() if not re.search(rf"\b{name}\b", text)]
    assert not unused, f"tolerances.py names nothing uses: {unused}"


def test_every_name_says_what_it_covers():
    source = (TESTS / "tolerances.py").read_text().splitlines()
    for name in _names():
        line = next(i for i, s in enumerate(source) if s.startswith(f"{name} = "))
        assert source[line - 1].startswith("#:"), f"{name} has no #: comment above it"


def test_no_test_repeats_a_named_value_inline():
    named = _named_values()
    problems = {p.name: found for p in _test_files()
                if (found := inline_repeats(p.read_text(), named))}
    assert not problems, (f"use the name from tests/tolerances.py (or mark a different meaning "
                          f"with '{OWN} why'): {problems}")


def test_the_guard_finds_what_it_should():
    named = {"relative": {1e-5: ["F32_CHAIN_RTOL"]}, "absolute": {3.0: ["CODES"]}}
    text = ("assert_allclose(a, b, rtol=1e-5)\n"
            "assert_allclose(a, b, atol=1e-5)\n"             # a relative name, not an absolute
            "assert x == pytest.approx(y, abs=3)\n"
            "assert_allclose(a, b, rtol=1e-5)  # own tolerance: something else\n"
            "assert_allclose(a, b, rtol=1e-55, atol=3e-1)\n"
            "assert_allclose(a, b, atol=3.0 * b.max())\n")
    assert inline_repeats(text, named) == ["1: rtol=1e-5 (F32_CHAIN_RTOL)",
                                           "3: abs=3 (CODES)", "6: atol=3.0 (CODES)"]
