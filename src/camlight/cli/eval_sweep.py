"""`camlight eval --sweep`: the room capture's evaluation (camlight.room.evaluation)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..errors import UsageError

__all__ = ["SPLIT_PAIRS", "panorama_table", "run_sweep", "split_table", "sweep_table"]

_LABELS = {"prior": "single frame, `prior` (leave-one-out)",
           "prior-split": "single frame, `prior` (by-source split)"}
_ROOM = {"room": "room", "room-true-rotations": "room, true rotations"}
_METHOD = {"floor": "floors kept", "shipped": "shipped law", "loo": "law, leave-one-out",
           "split": "law, by-source split", "profile": "measured profile",
           "profile-split": "measured profile, prior by-source split", "file": "law from file",
           "oracle": "truth where every frame clipped (oracle)"}


def _label(config: str) -> str:
    if config in _LABELS:
        return _LABELS[config]
    room, _, method = config.partition("[")
    method = method.rstrip("]")
    text = f"{_ROOM.get(room, room)}: {_METHOD.get(method, method)}"
    return f"**{text}**" if room == "room" else text


def sweep_table(summary: dict) -> str:
    """The markdown table of the configs' mean metrics and the capture's own figures."""
    lines = ["| config | diffuse SI-RMSE | diffuse rel-RMSE | glossy SI-RMSE | glossy rel-RMSE "
             "| light angle (deg) |", "|---|---|---|---|---|---|"]
    for label, m in summary["configs"].items():
        lines.append(f"| {_label(label)} | {m['si_rmse_diffuse']:.3f} "
                     f"| {m['rel_rmse_diffuse']:.3f} | {m['si_rmse_glossy']:.3f} "
                     f"| {m['rel_rmse_glossy']:.3f} | {m['light_angle_deg']:.1f} |")
    if "rotation_median_deg" in summary:
        lines.append("")
        lines.append(f"rotation error over every registered frame: median "
                     f"{summary['rotation_median_deg']:.3f} deg, p95 "
                     f"{summary['rotation_p95_deg']:.3f} deg, max "
                     f"{summary['rotation_max_deg']:.2f} deg; frames skipped "
                     f"{summary['frames_skipped_total']} of {summary['frames_total']}; coverage "
                     f"{100 * summary['mean_coverage_sphere']:.1f}% of the sphere, "
                     f"{100 * summary['mean_coverage_view_diffuse']:.1f}% of the view's "
                     f"diffuse weight; capture {summary['mean_capture_fps']:.0f} frames/s")
    bright = summary.get("brightest")
    if bright:
        n = bright["unclipped_panoramas"]
        within = ", ".join(f"{_METHOD.get(m, m)} {100 * v:.0f}%" for m, v in bright.items()
                           if m != "unclipped_panoramas" and v is not None)
        lines.append(f"brightest light unclipped at the shortest exposure in {n} panoramas"
                     + (f"; its power within 25%: {within}" if within else ""))
    return "\n".join(lines)


def panorama_table(sweeps: list[dict], rows: list[dict]) -> str:
    """Per panorama: frames registered and skipped, coverage, the brightest light's power over
    the truth per method, and the diffuse SI-RMSE with the estimated and the true rotations."""
    methods = list(sweeps[0]["brightest"]["ratio"]) if sweeps else []
    head = ("| panorama | registered | skipped | coverage | shortest EV | brightest light "
            "(share, unclipped) | " + " | ".join(f"power {_METHOD.get(m, m)}" for m in methods)
            + " | " + " | ".join(f"diffuse {m} (true rot.)" for m in methods) + " |")
    lines = [head, "|" + "---|" * (6 + 2 * len(methods))]
    by = {(r["panorama"], r["config"]): r for r in rows}
    for s in sweeps:
        b = s["brightest"]
        shortest = s["bracket"]["shortest_ev"] if s.get("bracket") else 0.0
        cells = [s["panorama"], str(s["frames_used"]), str(s["frames_skipped"]),
                 f"{100 * s['coverage_sphere']:.0f}%", f"{shortest:g}",
                 f"{100 * b['energy_share']:.0f}%, {'yes' if b['unclipped'] else 'no'}"]
        cells += [f"{b['ratio'][m]:.2f}" for m in methods]
        for m in methods:
            est = by.get((s["panorama"], f"room[{m}]"))
            true = by.get((s["panorama"], f"room-true-rotations[{m}]"))
            cells.append(f"{est['si_rmse_diffuse']:.3f} ({true['si_rmse_diffuse']:.3f})"
                         if est and true else "-")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


#: the learned configs and the config that scores them on the by-source split instead
SPLIT_PAIRS = (("prior", "prior-split", "single frame, `prior`"),
               ("room[loo]", "room[split]", "room, highlight law"),
               ("room-true-rotations[loo]", "room-true-rotations[split]",
                "room, highlight law, true rotations"),
               ("room[profile]", "room[profile-split]", "room, measured profile"),
               ("room-true-rotations[profile]", "room-true-rotations[profile-split]",
                "room, measured profile, true rotations"))


def split_table(summary: dict) -> str:
    """Leave-one-out against the by-source split (fit on blender_* score on pmndrs_*, and the
    reverse) for every learned config both ran: each metric and how much worse the split is."""
    configs = summary["configs"]
    lines = ["| config | diffuse SI-RMSE LOO / split | glossy SI-RMSE LOO / split "
             "| light angle LOO / split (deg) |", "|---|---|---|---|"]
    for loo, split, label in SPLIT_PAIRS:
        if loo not in configs or split not in configs:
            continue
        cells = []
        for key, fmt in (("si_rmse_diffuse", ".3f"), ("si_rmse_glossy", ".3f"),
                         ("light_angle_deg", ".1f")):
            a, b = configs[loo][key], configs[split][key]
            cells.append(f"{a:{fmt}} / {b:{fmt}} ({100 * (b / a - 1):+.0f}%)" if a else "-")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _highlights(text: str | None):
    """--highlights: method names and at most one model file."""
    from ..room.evaluation import HIGHLIGHT_METHODS
    from ..room.highlights import HighlightModel

    if text is None:
        return None
    out = []
    for item in (t.strip() for t in text.split(",")):
        if not item:
            continue
        if item in HIGHLIGHT_METHODS:
            out.append(item)
        elif item.lower().endswith(".json"):
            import json
            path = Path(item)
            try:
                data = json.loads(path.read_text())
            except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
                from ..errors import InputError
                raise InputError(f"--highlights {path}: not a highlight model ({exc})") from None
            out.append(HighlightModel.from_dict(data if isinstance(data, dict) else {}))
        else:
            raise UsageError(f"--highlights: expected {', '.join(HIGHLIGHT_METHODS)} or a "
                             f"model .json, got {item!r}")
    if not out:
        raise UsageError("--highlights: expected at least one method")
    return out


def run_sweep(args: argparse.Namespace, files: list[Path], settings) -> int:
    from ..extrapolation import read_prior
    from ..room.evaluation import evaluate_sweep
    from ._progress import ProgressBar

    bracket = _checked_bracket(args)
    highlights = _highlights(getattr(args, "highlights", None))
    if args.fit_highlights:
        return _fit_highlights(args, files, bracket)
    prior = read_prior(args.prior) if args.prior else None
    out_dir = Path(args.out) if args.out else None
    path, camera, effects = _sweep_camera(args)
    result = evaluate_sweep(files, path=path, sweep_camera=camera, effects=effects,
                            settings=settings, truth_rows=args.truth_rows, prior=prior,
                            highlights=highlights, bracket=bracket,
                            self_calibrate=getattr(args, "self_calibrate", False),
                            response=getattr(args, "sweep_response", "srgb"),
                            keep_maps=out_dir is not None, progress=ProgressBar("sweep"))
    summary = result.summary()
    _print_tables(args, files, bracket, summary, result)
    if out_dir is not None:
        _write_figures(out_dir, result)
    if args.json:
        from ..io import write_json
        write_json(args.json, {"summary": summary, "sweeps": result.sweeps, "rows": result.rows,
                               "panoramas": [f.name for f in files],
                               "bracket": bracket if bracket is None or bracket == "auto"
                               else list(bracket)})
    return 0


def _checked_bracket(args: argparse.Namespace):
    """The flags --sweep refuses checked, and its --bracket (None, "auto" or EV stops)."""
    from ..room.capture import parse_bracket

    if args.hdr_camera or args.widen or args.fit_prior or args.filter:
        raise UsageError("--sweep takes none of --hdr-camera, --widen, --fit-prior, --filter")
    brackets = getattr(args, "bracket", None) or []
    if len(brackets) > 1:
        raise UsageError("--sweep takes one --bracket (auto or EV stops)")
    bracket = parse_bracket(brackets[0]) if brackets else None
    if not args.sweep_seconds > 0:
        raise UsageError(f"--sweep-seconds: expected a duration > 0, got {args.sweep_seconds:g}")
    return bracket


def _print_tables(args: argparse.Namespace, files: list[Path], bracket, summary: dict,
                  result) -> None:
    """What was run, the configs' table, the split table (with a by-source split) and the
    per-panorama table, on stdout."""
    what = "LDR (auto exposure only)" if bracket is None else \
        f"bracketed ({'auto' if bracket == 'auto' else ','.join(f'{e:g}' for e in bracket)})"
    print(f"{len(files)} panoramas, one simulated {args.sweep_seconds:g} s {what} sweep each; "
          f"the home view scored over the visible hemisphere (n_z >= 0); truth on "
          f"{2 * args.truth_rows}x{args.truth_rows}")
    print(sweep_table(summary))
    print()
    if "prior-split" in summary["configs"]:
        print(split_table(summary))
        print()
    print(panorama_table(result.sweeps, result.rows))


def _write_figures(out_dir: Path, result) -> None:
    """Each panorama's sweep figure (camlight.render.figures.sweep_figure) into `out_dir`."""
    from ..io import write_png
    from ..render.figures import sweep_figure

    out_dir.mkdir(parents=True, exist_ok=True)
    for name, (truth, room) in result.rooms.items():
        write_png(out_dir / f"{name}.sweep.png", sweep_figure(truth, room, result.maps[name]))
    print(f"wrote {len(result.rooms)} pictures to {out_dir}")


def _sweep_camera(args: argparse.Namespace):
    """(SweepPath, sweep camera, CameraEffects) of --sweep-seconds, --noise, --fov,
    --sweep-size and --camera-effects."""
    from ..camera import Camera, parse_fov
    from ..capture import CameraEffects
    from ..room.evaluation import default_sweep_camera
    from ..room.sweep import SweepPath

    kw = {"seconds": args.sweep_seconds}
    noise = getattr(args, "noise", None)
    if noise is not None:
        if not noise >= 0:
            raise UsageError(f"--noise: expected a noise >= 0 codes, got {noise:g}")
        kw["noise_std"] = noise / 255.0
    camera = default_sweep_camera()
    fov = getattr(args, "fov", None)
    size = getattr(args, "sweep_size", None)
    if fov or size:
        fx, fy = (math.radians(v) for v in parse_fov(fov)) if fov else \
            (camera.fov_x_rad, camera.fov_y_rad)
        w, h = size or (camera.width, camera.height)  # cli.render.parse_size's (W, H)
        camera = Camera(w, h, fx, fy)
    return SweepPath(**kw), camera, CameraEffects.parse(getattr(args, "camera_effects", "none"))


def _fit_highlights(args: argparse.Namespace, files: list[Path], bracket=None) -> int:
    from ..room.evaluation import sweep_highlight_samples
    from ..room.highlights import fit_highlight_model
    from ..room.sweep import SweepPath
    from ._progress import ProgressBar

    out = Path(args.fit_highlights)
    if out.suffix.lower() != ".json":
        raise UsageError(f"--fit-highlights writes a .json file, got {out}")
    samples = sweep_highlight_samples(files, path=SweepPath(seconds=args.sweep_seconds),
                                      truth_rows=args.truth_rows, bracket=bracket,
                                      progress=ProgressBar("sweep"))
    model = fit_highlight_model(samples)
    model.save(out)
    level = f" {model.level_slope:+.3f} ln(clip level / map median)" if model.level_slope else ""
    print(f"fitted on {len(samples)} clipped lights of {len(model.trained_on)} panoramas: "
          f"gain = max(1, exp({model.intercept:.3f} {model.slope:+.3f} ln(solid angle, sr)"
          f"{level})); wrote {out}")
    return 0
