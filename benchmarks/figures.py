"""Regenerate every figure the docs show, numbers and pictures, from camlight's own commands.

    python benchmarks/figures.py --out figures/                       # everything, into figures/
    python benchmarks/figures.py --out figures/ --skip-eval --frames 50   # a quick run
    python benchmarks/figures.py --out figures/ --envmaps PANORAMAS/ --update-docs

What it runs (each a `camlight` command, so the figures are what a user gets):

- `camlight bench --json` -> bench.json, bench.png: the timing table of docs/filtering.md;
- `camlight eval --json --widen 2 --hdr-camera --out` -> eval.json and a picture per panorama:
  the results table of docs/evaluation.md and its pictures;
- `camlight demo` -> the README's sheet (docs/images/demo-sheet.png);
- `camlight render` with the recipe in docs/rendering.md -> docs/images/render.png;
- `camlight lights --preview` on blender_city -> docs/images/lights-blender-city.png;
- with --sweep: `camlight eval --sweep` of an LDR and a bracketed (auto) sweep, every highlight
  method -> the tables of docs/room-capture.md and docs/images/room-sweep-methods.png (an hour
  for 19 panoramas on two shared cores).

Numbers in the docs live between markers, ``<!-- figures:NAME -->`` and
``<!-- /figures:NAME -->``; this script writes those blocks from the JSON (BLOCKS below), and
tests/test_figures.py checks that the tracked docs hold exactly what the tracked JSON gives, so
no number goes stale. By default everything goes into --out; --update-docs also copies the
JSON, the pictures and the rewritten blocks over the tracked files.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT / "src") not in sys.path:  # run from a checkout, installed or not
    sys.path.insert(0, str(ROOT / "src"))

#: the tracked JSON each generated block is made from
BENCH_JSON = ROOT / "benchmarks" / "results.json"
EVAL_JSON = ROOT / "docs" / "eval_shared_envmaps.json"

#: the render recipe of docs/rendering.md (the picture at its top)
RENDER_ARGS = ["--mesh", "builtin:knot", "--size", "1024x640", "--yaw", "25", "--pitch", "15",
               "--albedo", "0.7,0.42,0.25", "--f0", "0.05"]


def bench_table(results: dict) -> str:
    """The timing table of docs/filtering.md from `camlight bench --json`."""
    def met(value, target, higher=False):
        ok = value >= target if higher else value <= target
        return f"{'>=' if higher else '<='} {target:g} ({'met' if ok else 'MISSED'})"

    rows = [
        "| | ms/frame | target |",
        "|---|---|---|",
        f"| (a) Monte Carlo, 50 samples | {results['mc_ms']:.1f} | |",
        f"| (b) fast, with the 600 x 600 angular map | {results['fast_ms']:.2f} | "
        f"{met(results['fast_ms'], 2.0)} |",
        f"| (c) fast, maps + SH only | {results['fast_maps_only_ms']:.2f} | "
        f"{met(results['fast_maps_only_ms'], 0.5)} |",
    ]
    if "default_maps_only_ms" in results:
        rows.append(f"| (d) maps + SH, default extrapolation | "
                    f"{results['default_maps_only_ms']:.2f} | |")
    rows.append(f"| speed-up (a)/(b), (a)/(c) | {results['speedup_vs_mc']:.0f} x, "
                f"{results['speedup_maps_only_vs_mc']:.0f} x | "
                f"{met(results['speedup_vs_mc'], 20.0, higher=True)} |")
    machine = results.get("machine", {})
    rows += ["", f"{results['frames']} frames per mode, medians; load average "
                 f"{machine.get('load_average_1min', float('nan')):.2f} on "
                 f"{machine.get('cpus', '?')} cores; {results['seconds']:.0f} s in all."]
    return "\n".join(rows)


def eval_table(doc: dict) -> str:
    """The results table of docs/evaluation.md from `camlight eval --json`."""
    from camlight.cli.eval import markdown_table
    from camlight.extrapolation import Extrapolation

    table = markdown_table(doc["modes"], str(Extrapolation()))  # bold: today's default mode
    notes = [f"{len(doc['panoramas'])} panoramas x {len(doc['yaws_deg'])} yaws, truth on "
             f"{doc['truth']}; average is the paper's mode."]
    if any(row.get("prior_loo") for row in doc.get("rows", [])):
        notes.append("prior: the panoramas the shipped prior was fitted on are scored "
                     "leave-one-out.")
    return table + "\n\n" + " ".join(notes)


def sweep_block(doc: dict) -> str:
    """The tables of docs/room-capture.md from `camlight eval --sweep --json`: the configs'
    means, leave-one-out against the by-source split, and every panorama."""
    from camlight.cli.eval_sweep import panorama_table, split_table, sweep_table

    summary = doc["summary"]
    parts = [sweep_table(summary)]
    if "prior-split" in summary["configs"]:
        parts.append(split_table(summary))
    parts.append(panorama_table(doc["sweeps"], doc["rows"]))
    kind = "LDR (auto exposure only)" if doc.get("bracket") is None else \
        f"bracketed ({doc['bracket'] if isinstance(doc['bracket'], str) else doc['bracket']})"
    parts.append(f"{len(doc['panoramas'])} panoramas, one simulated {kind} sweep each.")
    return "\n\n".join(parts)


def sweep_picture(ldr: dict, bracket: dict):
    """docs/images/room-sweep-methods.png: both sweeps' configs as bars (render.figures)."""
    from camlight.cli.eval_sweep import _label
    from camlight.render.figures import sweep_methods_figure

    configs = list(dict.fromkeys(c for doc in (ldr, bracket) for c in doc["summary"]["configs"]
                                 if not c.startswith("room-true-rotations")))
    return sweep_methods_figure({"LDR sweep": ldr["summary"],
                                 "bracketed sweep (auto)": bracket["summary"]},
                                [(c, _label(c).replace("*", "").replace("`", ""))
                                 for c in configs])


SWEEP_LDR_JSON = ROOT / "docs" / "room_sweep_ldr.json"
SWEEP_BRACKET_JSON = ROOT / "docs" / "room_sweep_bracket.json"

#: name -> (the doc holding the block, the JSON it is made from, how)
BLOCKS = {
    "bench": ("docs/filtering.md", BENCH_JSON, bench_table),
    "eval": ("docs/evaluation.md", EVAL_JSON, eval_table),
    "sweep-ldr": ("docs/room-capture.md", SWEEP_LDR_JSON, sweep_block),
    "sweep-bracket": ("docs/room-capture.md", SWEEP_BRACKET_JSON, sweep_block),
}

_BLOCK = re.compile(r"(<!-- figures:(?P<name>[\w-]+) -->\n)(?P<body>.*?)"
                    r"(\n<!-- /figures:(?P=name) -->)", re.S)


def blocks_in(text: str) -> dict[str, str]:
    """{name: body} of every generated block in a page."""
    return {m.group("name"): m.group("body") for m in _BLOCK.finditer(text)}


def replace_block(text: str, name: str, body: str) -> str:
    """`text` with the block NAME's body replaced (ValueError if the page has none)."""
    pattern = re.compile(rf"(<!-- figures:{re.escape(name)} -->\n).*?(\n<!-- /figures:"
                         rf"{re.escape(name)} -->)", re.S)
    if not pattern.search(text):
        raise ValueError(f"no <!-- figures:{name} --> block")
    return pattern.sub(lambda m: m.group(1) + body + m.group(2), text, count=1)


def render_block(name: str, json_path: Path | None = None) -> str:
    doc, default_json, make = BLOCKS[name]
    return make(json.loads(Path(json_path or default_json).read_text()))


def _camlight(*args: str) -> None:
    cmd = [sys.executable, "-m", "camlight", *map(str, args)]
    print("+ camlight " + " ".join(map(str, args)), file=sys.stderr, flush=True)
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    subprocess.run(cmd, check=True, env=env)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", type=Path, required=True, help="folder for every output")
    ap.add_argument("--envmaps", type=Path, default=ROOT / "tests" / "data" / "envmaps",
                    help="panoramas for bench's accuracy and for eval (default tests/data/"
                         "envmaps; the docs' tables used 11 real panoramas)")
    ap.add_argument("--frames", type=int, default=200, help="bench frames per mode")
    ap.add_argument("--skip-bench", action="store_true")
    ap.add_argument("--skip-eval", action="store_true", help="eval takes minutes a panorama")
    ap.add_argument("--sweep", action="store_true",
                    help="also the room sweep's evaluation, LDR and bracketed")
    ap.add_argument("--update-docs", action="store_true",
                    help="also copy the results over the tracked docs, pictures and JSON")
    args = ap.parse_args(argv)
    out = args.out
    images = out / "images"
    images.mkdir(parents=True, exist_ok=True)

    _camlight("demo", "-o", out / "demo", "--seed", "0", "-q")
    shutil.copy(out / "demo" / "sheet.png", images / "demo-sheet.png")
    _camlight("render", *RENDER_ARGS, "--maps", out / "demo", "-o", images / "render.png", "-q")
    city = args.envmaps / "blender_city.exr"
    if city.exists():
        _camlight("lights", city, "--count", "16", "--preview",
                  images / "lights-blender-city.png", "-q")
    jsons = {}
    if not args.skip_bench:
        _camlight("bench", "--frames", args.frames, "--envmaps", args.envmaps,
                  "--json", out / "bench.json", "--picture", out / "bench.png")
        jsons["bench"] = out / "bench.json"
    if not args.skip_eval:
        _camlight("eval", "--envmaps", args.envmaps, "--widen", "2", "--hdr-camera",
                  "--json", out / "eval.json", "--out", images / "eval")
        jsons["eval"] = out / "eval.json"
    if args.sweep:
        from camlight.io import write_png
        methods = "floor,shipped,loo,split,profile,profile-split"
        for name, extra in (("sweep-ldr", []), ("sweep-bracket", ["--bracket", "auto"])):
            _camlight("eval", "--sweep", "--envmaps", args.envmaps, *extra, "--highlights",
                      methods, "--json", out / f"{name}.json")
            jsons[name] = out / f"{name}.json"
        write_png(images / "room-sweep-methods.png", sweep_picture(
            json.loads(jsons["sweep-ldr"].read_text()),
            json.loads(jsons["sweep-bracket"].read_text())))
    tables = [f"## {name}\n\n{render_block(name, path)}\n" for name, path in jsons.items()]
    (out / "tables.md").write_text("\n".join(tables))
    print(f"wrote {out}/ (tables.md: the docs' generated blocks)", file=sys.stderr)

    if args.update_docs:
        for picture in images.glob("*.png"):
            shutil.copy(picture, ROOT / "docs" / "images" / picture.name)
        if (images / "eval").is_dir():
            for picture in (images / "eval").glob("*.png"):
                shutil.copy(picture, ROOT / "docs" / "images" / "eval" / picture.name)
        if "bench" in jsons:
            shutil.copy(jsons["bench"], BENCH_JSON)
            shutil.copy(out / "bench.png", ROOT / "benchmarks" / "bench.png")
        if "eval" in jsons:
            shutil.copy(jsons["eval"], EVAL_JSON)
        for name in ("sweep-ldr", "sweep-bracket"):
            if name in jsons:
                shutil.copy(jsons[name], BLOCKS[name][1])
        for name in jsons:
            page = ROOT / BLOCKS[name][0]
            page.write_text(replace_block(page.read_text(), name, render_block(name)))
        print("updated docs/, docs/images/ and the tracked JSON", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
