"""`camlight eval --envmaps DIR`: plausibility against real ground truth (docs/evaluation.md)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..errors import UsageError
from ..extrapolation import EXTRAPOLATIONS, Extrapolation, parse_extrapolation
from ..filtering import FILTERS
from ._progress import ProgressBar
from . import finite_float, size_int
from ._common import extrapolation_choices
from ._parsers import parse_yaws
from .render import parse_size

#: the name cli/batch.py imports it by
_Progress = ProgressBar

DEFAULT_MODES = "average,constant,border,elevation,prior"


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "eval", help="measure the extrapolation modes against real HDR panoramas",
        description="For every .exr/.hdr lat-long panorama of a folder and every yaw: simulate "
                    "the webcam (800x600, 62x48 deg, 8-bit), run the pipeline in each mode, and "
                    "compare its diffuse and glossy maps with exact ones over the hemisphere of "
                    "normals a viewer sees. Prints a markdown table; --json and --out keep the "
                    "numbers and a picture per panorama.")
    p.add_argument("--envmaps", required=True, metavar="DIR",
                   help="folder of lat-long .exr/.hdr panoramas (any size)")
    p.add_argument("--yaws", default="0,90,180,270", metavar="DEG,...",
                   help="yaws to turn each panorama by, degrees (default 0,90,180,270)")
    p.add_argument("--modes", default=DEFAULT_MODES, metavar="MODE,...",
                   help=f"extrapolation modes, some of {extrapolation_choices()} (default "
                        f"{DEFAULT_MODES})")
    p.add_argument("--hdr-camera", action="store_true",
                   help="add rows for an unclipped float (HDR) webcam, every mode")
    p.add_argument("--widen", default="", metavar="W,...",
                   help="add rows for the paper's widening (section 6.4): the frame read as an "
                        "equidistant camera with apertures x W, every mode (e.g. 1.5,2)")
    p.add_argument("--bracket", action="append", default=[], metavar="E1,E2,...",
                   help="add rows for an exposure bracket at these EV stops (e.g. -4,-2,0; "
                        "repeatable): the webcam looks at each panorama's brightest region and "
                        "delivers 8-bit frames at every stop, merged to HDR (camlight help hdr)")
    p.add_argument("-o", "--out", default=None, metavar="DIR",
                   help="write a picture per panorama (truth against every row) here")
    p.add_argument("--json", default=None, metavar="FILE",
                   help="write every number as JSON ('-': to stdout, the table then goes to "
                        "stderr)")
    p.add_argument("--size", type=size_int, default=64,
                   help="side of the filtered angular maps (default 64)")
    p.add_argument("--truth-rows", type=size_int, default=128,
                   help="rows of the lat-long copy the exact truth is computed on (default 128)")
    p.add_argument("--prior", default=None, metavar="FILE",
                   help="lighting prior for the 'prior' mode (default: the shipped one)")
    p.add_argument("--fit-prior", default=None, metavar="FILE",
                   help="instead of evaluating, fit the 'prior' mode's model on the folder and "
                        "write it (.npz); camlight/data/lighting_prior.npz was made this way")
    p.add_argument("--filter", default=None, metavar="NAME",
                   help="the pipeline's filter (default: the evaluation's own, exact over 5 x 5-pixel "
                        "blocks, "
                        "independent of the filters under test; or one of "
                        f"{', '.join(sorted(FILTERS))})")
    p.add_argument("--exponent", type=finite_float, default=32.0,
                   help="Phong exponent of the glossy lobe (default 32)")
    _add_sweep_arguments(p)
    p.set_defaults(outputs={"out": "folder", "json": "file", "fit_prior": "file",
                            "fit_highlights": "file"},
                   stdout_outputs=("json",), func=run)


def _add_sweep_arguments(p) -> None:
    """--sweep and the flags of the simulated sweep (camlight.cli.eval_sweep)."""
    p.add_argument("--sweep", action="store_true",
                   help="instead, score the room capture: a simulated 10 s sweep of each "
                        "panorama, captured from its frames alone, then the home view lit from "
                        "the room against the single-frame prior (docs/room-capture.md)")
    p.add_argument("--sweep-seconds", type=finite_float, default=10.0, metavar="S",
                   help="length of the simulated sweep at 30 frames/s (default 10)")
    p.add_argument("--highlights", default=None, metavar="METHOD[,METHOD]",
                   help="with --sweep: how the lights clipped in every frame are raised, one "
                        "or several (rows each): shipped (the shipped law), loo (the law "
                        "refitted without the panorama scored), split (fitted on the other "
                        "source's panoramas: blender_* for pmndrs_*, and the reverse), floor "
                        "(kept as floors), profile (the light's measured profile; profile-split: "
                        "with the prior by source too), oracle (the truth put where every "
                        "frame clipped: the bound of any estimate), or a model "
                        "FILE.json (default: loo from 5 panoramas on, shipped below)")
    p.add_argument("--camera-effects", default="none", metavar="NAME,...",
                   help="with --sweep, the simulated webcam's defects: none (default), "
                        "realistic (blur, vignetting, distortion, jpeg, awb) or some of blur "
                        "(1/60 s exposure), rolling-shutter, vignetting (30%% at the corners), "
                        "distortion (k1 -0.06, not told to the capture), jpeg (quality 80), "
                        "awb (lagging grey world), response (a webcam's non-sRGB curve, not "
                        "told to the capture; not in realistic)")
    p.add_argument("--noise", type=finite_float, default=None, metavar="CODES",
                   help="with --sweep, the sweep's sensor noise in 8-bit codes (default 1)")
    p.add_argument("--fov", default=None, metavar="WxH",
                   help="with --sweep, the sweep camera's apertures in degrees (default 62x48)")
    p.add_argument("--self-calibrate", action="store_true",
                   help="with --sweep, capture each sweep with the camera found from the sweep "
                        "itself (fx, fy and k1, as camlight capture does without --fov), "
                        "starting from the sweep camera's apertures")
    p.add_argument("--sweep-response", choices=("srgb", "fit", "known"), default="srgb",
                   help="with --sweep, how the capture decodes the sweep's codes: as sRGB "
                        "(default, whatever the simulated camera's curve), by the response "
                        "curve fitted from the sweep itself (fit, as camlight capture does "
                        "without --camera), or by the simulated camera's own (known)")
    p.add_argument("--sweep-size", type=parse_size, default=None, metavar="WxH",
                   help="with --sweep, the sweep camera's frame size (default 320x240)")
    p.add_argument("--fit-highlights", default=None, metavar="FILE",
                   help="with --sweep, instead of evaluating: fit the model that raises lights "
                        "clipped in every frame of a sweep and write it (.json); "
                        "camlight/data/highlight_model.json was made this way")


def _parse_widen(text: str) -> list[float]:
    if not text.strip():
        return []
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"--widen expects comma-separated factors, got {text!r}") from None
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise UsageError(f"--widen factors must be positive, got {text!r}")
    return values


def parse_configs(modes_text: str, widen_text: str, hdr_camera: bool) -> list:
    """The evaluation's rows from --modes, --widen and --hdr-camera (shared with
    `camlight batch eval`): every mode, then every mode per widening, then the HDR camera's."""
    from .. import evaluation as ev

    modes = [m.strip() for m in modes_text.split(",") if m.strip()]
    # constant:R,G,B contains commas: glue the values back onto their mode
    merged: list[str] = []
    for m in modes:
        if merged and merged[-1].startswith("constant:") and _is_number(m):
            merged[-1] += "," + m
        else:
            merged.append(m)
    if not merged:
        raise UsageError(f"--modes: expected some of {', '.join(EXTRAPOLATIONS)}")
    for m in merged:
        parse_extrapolation(m)  # a clear error for an unknown mode
    widen = _parse_widen(widen_text)
    configs = [ev.Config(m) for m in merged]
    configs += [ev.Config(m, widen=w) for w in widen for m in merged]
    if hdr_camera:
        configs += [ev.Config(m, hdr=True) for m in merged]
    return configs


def markdown_table(summary: dict, default_mode: str, baseline: str = "average") -> str:
    lines = ["| config | diffuse SI-RMSE | vs average | diffuse rel-RMSE | glossy SI-RMSE "
             "| glossy rel-RMSE | light angle (deg) |",
             "|---|---|---|---|---|---|---|"]
    base = summary.get(baseline, {}).get("si_rmse_diffuse")
    for label, m in summary.items():
        rel = f"{100 * (m['si_rmse_diffuse'] / base - 1):+.0f}%" if base else "-"
        name = f"**{label}** (default)" if label == default_mode else label
        lines.append(f"| {name} | {m['si_rmse_diffuse']:.3f} | {rel} | {m['rel_rmse_diffuse']:.3f} "
                     f"| {m['si_rmse_glossy']:.3f} | {m['rel_rmse_glossy']:.3f} "
                     f"| {m['light_angle_deg']:.1f} |")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from .. import evaluation as ev
    from ..pipeline import Settings

    files = ev.find_panoramas(args.envmaps)
    if args.filter is not None:
        from .._checks import choose
        from ..filtering import FILTERS
        choose(args.filter, FILTERS, "filter")
    for f in files:  # every file readable before minutes of work, not after
        ev.load_panorama(f)
    settings = Settings(output_size=args.size, glossy_exponent=args.exponent)
    _check_sweep_flags(args)
    if args.sweep:
        from .eval_sweep import run_sweep
        return run_sweep(args, files, settings)
    if args.fit_prior:
        return _fit_prior(args, files, settings)
    return _evaluate(args, files, settings)


def _check_sweep_flags(args: argparse.Namespace) -> None:
    """The flags of the simulated sweep only with --sweep."""
    if args.fit_highlights and not args.sweep:
        raise UsageError("--fit-highlights fits on simulated sweeps: give it with --sweep")
    if not args.sweep and (args.camera_effects != "none" or args.noise is not None or
                           args.fov or args.sweep_size or args.self_calibrate or
                           args.sweep_response != "srgb"):
        raise UsageError("--camera-effects, --noise, --fov, --sweep-size, --self-calibrate and "
                         "--sweep-response set the simulated sweep's camera and its capture: "
                         "give them with --sweep")


def _fit_prior(args: argparse.Namespace, files: list, settings) -> int:
    """--fit-prior: fit the learned prior on the panoramas and write its .npz."""
    from .. import evaluation as ev
    from ..extrapolation import write_prior

    out = Path(args.fit_prior)
    if out.suffix != ".npz":
        raise UsageError(f"--fit-prior writes a .npz file, got {out}")
    model = ev.fit_prior(files, settings=settings, truth_rows=args.truth_rows,
                         progress=ProgressBar("fitting"))
    write_prior(model, out)
    print(f"wrote {out}: fitted on {len(files)} panoramas", file=sys.stderr)
    return 0


def _evaluate(args: argparse.Namespace, files: list, settings) -> int:
    """The ground-truth evaluation: the table, the pictures (--out), the brackets, --json."""
    from .. import evaluation as ev
    from ..extrapolation import read_prior
    from ..merge import parse_ev

    yaws = parse_yaws(args.yaws)
    configs = parse_configs(args.modes, args.widen, args.hdr_camera)
    prior = read_prior(args.prior) if args.prior else None
    out_dir = Path(args.out) if args.out else None
    brackets = [parse_ev(b, option="--bracket") for b in args.bracket]  # checked before minutes of work
    result = ev.evaluate(files, yaws_rad=yaws, configs=configs, settings=settings,
                         truth_rows=args.truth_rows, keep_maps=out_dir is not None,
                         prior=prior, filter_name=args.filter, progress=ProgressBar("eval"))
    summary = result.summary()
    default_mode = str(Extrapolation())
    table = sys.stderr if args.json == "-" else sys.stdout
    print(f"{len(files)} panoramas x {len(yaws)} yaws; mean over all; the visible hemisphere "
          f"(n_z >= 0); truth on {2 * args.truth_rows}x{args.truth_rows} lat-long", file=table)
    print(markdown_table(summary, default_mode), file=table)
    if any(r["prior_loo"] for r in result.rows):
        print("\nprior: panoramas the shipped prior was fitted on were scored leave-one-out.",
              file=table)
    if out_dir is not None:
        _write_pictures(out_dir, result, configs)
    bracket = None
    if brackets:
        from .eval_bracket import run_bracket
        bracket = run_bracket(files, brackets, settings, args.truth_rows, out_dir, ProgressBar)
    if args.json:
        _write_json(args, {"modes": summary, "default_mode": default_mode,
                           "panoramas": [f.name for f in files],
                           "yaws_deg": [round(math.degrees(y), 6) for y in yaws],
                           "truth": f"{2 * args.truth_rows}x{args.truth_rows} lat-long",
                           "rows": result.rows,
                           **({"bracket": bracket} if bracket is not None else {})})
    return 0


def _write_pictures(out_dir: Path, result, configs: list) -> None:
    from ..io import write_png
    from ..render.figures import panorama_figure

    out_dir.mkdir(parents=True, exist_ok=True)
    labels = [c.label for c in configs]
    for name, maps in result.maps.items():
        write_png(out_dir / f"{name}.png", panorama_figure(maps, labels))
    print(f"wrote {len(result.maps)} pictures to {out_dir}", file=sys.stderr)


def _write_json(args: argparse.Namespace, doc: dict) -> None:
    from ..io import write_json
    from . import write_json_stdout

    if args.json == "-":
        write_json_stdout(doc)
    else:
        write_json(args.json, doc)


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False
