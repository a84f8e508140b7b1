"""The docs stand alone: their commands run as written, their links resolve, their numbers are
the ones the figures script makes, and they point at nothing outside the repository."""

from __future__ import annotations

import os
import re
import stat
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
         ROOT / "benchmarks" / "README.md"]

#: a shell block the test runs: a ```sh fence right after this comment line
RUNNABLE = "<!-- runnable -->"
_BLOCK = re.compile(r"^<!-- runnable -->\n```(?:sh|bash|console)\n(.*?)^```", re.M | re.S)


def runnable_blocks(page: Path) -> list[str]:
    """The shell blocks of `page` marked runnable, in order."""
    return _BLOCK.findall(page.read_text(encoding="utf-8"))


def test_marked_blocks_are_shell_fences():
    marks = sum(p.read_text(encoding="utf-8").count(RUNNABLE) for p in PAGES)
    found = sum(len(runnable_blocks(p)) for p in PAGES)
    assert found == marks, "a <!-- runnable --> line not followed by a ```sh fence"
    assert found >= 4


@pytest.mark.parametrize("page", [p for p in PAGES if runnable_blocks(p)],
                         ids=lambda p: p.relative_to(ROOT).as_posix())
def test_runnable_blocks_run_as_written(page, tmp_path):
    """Each page's runnable blocks, in order, in one fresh folder, with `camlight` on PATH:
    every command exits 0 (bash -e -o pipefail)."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    shim = bin_dir / "camlight"
    shim.write_text(f"#!/bin/sh\nexec {sys.executable} -m camlight \"$@\"\n")
    shim.chmod(shim.stat().st_mode | stat.S_IEXEC)
    work = tmp_path / "work"
    work.mkdir()
    env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
               PYTHONPATH=str(ROOT / "src"), CAMLIGHT_REPO=str(ROOT),
               XDG_CONFIG_HOME=str(tmp_path / "config"))
    env.pop("CAMLIGHT_CONFIG", None)
    for i, block in enumerate(runnable_blocks(page)):
        r = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", block], cwd=work, env=env,
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, f"block {i} of {page.name}:\n{block}\n{r.stderr[-2000:]}"


_LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def test_relative_links_resolve_inside_the_repository():
    for page in PAGES:
        for target in _LINK.findall(page.read_text(encoding="utf-8")):
            if re.match(r"^[a-z]+:", target):
                continue  # a URL
            path = (page.parent / target).resolve()
            assert path.exists(), f"{page.name}: link to {target} that does not exist"
            assert ROOT in path.parents, f"{page.name}: link outside the repository: {target}"


#: what a user of the package does not have: the project's working files and internal work
_OUTSIDE = re.compile(r"\.\./shared|\bshared/(?:data|paper)|(?<![\w-])DESIGN\.md|"
                      r"\b[Tt]he issue\b|\b[Ii]ssue \d+\b|\[issue")


def _shipped_text_files():
    yield from PAGES
    for folder in ("src", "benchmarks"):
        for path in (ROOT / folder).rglob("*"):
            if path.suffix in (".py", ".md", ".toml") and "egg-info" not in str(path) \
                    and "docs" not in path.relative_to(ROOT).parts[:3]:
                yield path
    yield ROOT / "pyproject.toml"


def test_no_reference_to_files_or_work_outside_the_repository():
    bad = []
    for path in set(_shipped_text_files()):
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if _OUTSIDE.search(line):
                bad.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()[:100]}")
    assert not bad, "\n".join(bad)


#: what the README's paper section must say of the paper (its copy has no title page: the
#: section cites the abstract and the patent of the same method, never a path)
PAPER_CITATION = ("Realistic lighting of virtual scenes", "US patent 9,449,428")


def test_the_paper_is_cited_by_what_identifies_it_not_a_path():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## The paper", 1)
    assert len(section) == 2, "README: no '## The paper' section"
    text = " ".join(section[1].split("\n## ")[0].split())
    assert all(c in text for c in PAPER_CITATION)
    assert "shared/" not in text and "paper/" not in text


def test_help_topics_are_the_docs_pages(capsys):
    from camlight.cli import main

    assert main(["help"]) == 0
    listed = capsys.readouterr().out
    for page in (ROOT / "docs").glob("*.md"):
        assert page.stem in listed
    assert main(["help", "conventions"]) == 0
    assert capsys.readouterr().out == (ROOT / "docs" / "conventions.md").read_text()
    assert main(["help", "nope"]) == 2
    assert "topics:" in capsys.readouterr().err


def test_docs_numbers_are_what_the_figures_script_makes():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import figures
    finally:
        sys.path.pop(0)
    for name, (doc, _, _) in figures.BLOCKS.items():
        blocks = figures.blocks_in((ROOT / doc).read_text(encoding="utf-8"))
        assert name in blocks, f"{doc}: no <!-- figures:{name} --> block"
        assert blocks[name] == figures.render_block(name), \
            f"{doc}: the {name} block differs from the tracked JSON; run benchmarks/figures.py"
    text = "intro\n<!-- figures:t -->\nold\n<!-- /figures:t -->\nend"
    assert figures.replace_block(text, "t", "new\nrows") == \
        "intro\n<!-- figures:t -->\nnew\nrows\n<!-- /figures:t -->\nend"
