"""Figures the docs state in prose, recomputed from the code or read from the tracked results,
so that a change that moves them fails here instead of leaving the page stale."""

from __future__ import annotations

import json
import re

import numpy as np

from camlight.cli import COMMANDS, main
from camlight.colour import LUMA_WEIGHTS
from camlight.pipeline import Settings
from conftest import ROOT

DOCS = ROOT / "docs"
WORDS = {10: "ten", 11: "eleven", 12: "twelve", 13: "thirteen", 14: "fourteen", 15: "fifteen",
         16: "sixteen", 17: "seventeen", 18: "eighteen", 19: "nineteen", 20: "twenty"}


def test_layout_counts_the_subcommands():
    text = (DOCS / "layout.md").read_text()
    match = re.search(r"`cli/` is a package\*\*, not one `cli.py`: (\w+) subcommands", text)
    assert match and match.group(1) == WORDS[len(COMMANDS)], (match and match.group(1),
                                                              len(COMMANDS))


def test_evaluation_limits_count_the_panoramas_of_the_tracked_results():
    panoramas = json.loads((DOCS / "eval_shared_envmaps.json").read_text())["panoramas"]
    text = (DOCS / "evaluation.md").read_text()
    limits = text.split("## Known limits", 1)[1]
    match = re.search(r"(\d+) panoramas from two sources \((\d+) of Blender's studio-light "
                      r"worlds, (\d+) pmndrs HDRIs\)", " ".join(limits.split()))
    assert match, "the Known limits' panorama count"
    total, blender, pmndrs = map(int, match.groups())
    assert total == len(panoramas)
    assert blender == sum(p.startswith("blender_") for p in panoramas)
    assert pmndrs == sum(p.startswith("pmndrs_") for p in panoramas)


def test_the_render_caption_names_the_filter_the_figure_is_made_with():
    """benchmarks/figures.py renders the maps of `camlight demo --seed 0`, the default filter."""
    figures = (ROOT / "benchmarks" / "figures.py").read_text()
    demo = re.search(r'_camlight\("demo", ([^)]*)\)', figures).group(1)
    assert "--filter" not in demo
    caption = (DOCS / "rendering.md").read_text().split("images/render.png", 1)[1][:600]
    monte_carlo = "Monte Carlo" in caption or "mottling" in caption
    assert monte_carlo == (Settings().filter == "montecarlo"), caption
    if Settings().filter == "fast":
        assert "fast filter" in caption


def test_outputs_states_the_sh_of_the_radiance_map_of_the_demo(tmp_path):
    out = tmp_path / "demo"
    assert main(["demo", "-o", str(out), "-q"]) == 0
    sh_file = tmp_path / "sh.json"
    assert main(["export", str(out / "radiance.exr"), "--format", "sh-json", "-o",
                 str(sh_file), "-q"]) == 0
    filled = np.array(json.loads(sh_file.read_text())["threejs"]["coefficients"])[0]
    estimate = np.array(json.loads((out / "estimate.json").read_text())["sh_radiance"])[0]
    weights = LUMA_WEIGHTS.astype(np.float64)
    got = (filled @ weights, estimate @ weights)
    text = " ".join((DOCS / "outputs.md").read_text().split())
    match = re.search(r"L00 \(luminance\) ([\d.]+) against the estimate's ([\d.]+) on "
                      r"`camlight demo` \(([\d.]+) %", text)
    assert match, "docs/outputs.md's L00 sentence"
    stated = tuple(map(float, match.groups()))
    # three decimals as stated (a last digit of rounding either way)
    assert abs(stated[0] - got[0]) <= 0.0015 and abs(stated[1] - got[1]) <= 0.0015, (stated, got)
    assert abs(stated[2] - 100 * (got[0] / got[1] - 1)) <= 0.15, (stated, got)
