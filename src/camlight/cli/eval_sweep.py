"""`camlight eval --sweep`: the room capture's evaluation (camlight.room.evaluation)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..errors import UsageError

__all__ = ["run_sweep", "sweep_table"]

_LABELS = {"prior": "single frame, `prior`", "room": "**room** (sweep + live window)",
           "room-true-rotations": "room, true rotations"}


def sweep_table(summary: dict) -> str:
    """The markdown table of the configs' mean metrics and the capture's own figures."""
    lines = ["| config | diffuse SI-RMSE | diffuse rel-RMSE | glossy SI-RMSE | glossy rel-RMSE "
             "| light angle (deg) |", "|---|---|---|---|---|---|"]
    for label, m in summary["configs"].items():
        lines.append(f"| {_LABELS.get(label, label)} | {m['si_rmse_diffuse']:.3f} "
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
    return "\n".join(lines)


def run_sweep(args: argparse.Namespace, files: list[Path], settings) -> int:
    from ..io import read_prior, write_json, write_png
    from ..render.figures import sweep_figure
    from ..room.evaluation import evaluate_sweep
    from .eval import _Progress

    if args.hdr_camera or args.widen or args.fit_prior or args.filter or \
            getattr(args, "bracket", None):
        raise UsageError("--sweep takes none of --hdr-camera, --widen, --fit-prior, --filter, "
                         "--bracket")
    from ..room.sweep import SweepPath

    if not args.sweep_seconds > 0:
        raise UsageError(f"--sweep-seconds: expected a duration > 0, got {args.sweep_seconds:g}")
    if args.fit_highlights:
        return _fit_highlights(args, files)
    prior = read_prior(args.prior) if args.prior else None
    out_dir = Path(args.out) if args.out else None
    path, camera, effects = _sweep_camera(args)
    result = evaluate_sweep(files, path=path, sweep_camera=camera, effects=effects,
                            settings=settings, truth_rows=args.truth_rows, prior=prior,
                            keep_maps=out_dir is not None, progress=_Progress("sweep"))
    summary = result.summary()
    print(f"{len(files)} panoramas, one simulated {args.sweep_seconds:g} s sweep each; the "
          f"home view scored over the visible hemisphere (n_z >= 0); truth on "
          f"{2 * args.truth_rows}x{args.truth_rows}")
    print(sweep_table(summary))
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        for name, (truth, room) in result.rooms.items():
            write_png(out_dir / f"{name}.sweep.png", sweep_figure(truth, room, result.maps[name]))
        print(f"wrote {len(result.rooms)} pictures to {out_dir}")
    if args.json:
        write_json(args.json, {"summary": summary, "sweeps": result.sweeps, "rows": result.rows,
                               "panoramas": [f.name for f in files]})
    return 0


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
        w, h = camera.width, camera.height
        if size:
            try:
                w, h = (int(v) for v in size.lower().split("x"))
            except ValueError:
                raise UsageError(f"--sweep-size: expected WxH in pixels, got {size!r}") from None
        camera = Camera(w, h, fx, fy)
    return SweepPath(**kw), camera, CameraEffects.parse(getattr(args, "camera_effects", "none"))


def _fit_highlights(args: argparse.Namespace, files: list[Path]) -> int:
    from ..room.evaluation import sweep_highlight_samples
    from ..room.highlights import fit_highlight_model
    from ..room.sweep import SweepPath
    from .eval import _Progress

    out = Path(args.fit_highlights)
    if out.suffix.lower() != ".json":
        raise UsageError(f"--fit-highlights writes a .json file, got {out}")
    samples = sweep_highlight_samples(files, path=SweepPath(seconds=args.sweep_seconds),
                                      truth_rows=args.truth_rows, progress=_Progress("sweep"))
    model = fit_highlight_model(samples)
    model.save(out)
    print(f"fitted on {len(samples)} clipped lights of {len(model.trained_on)} panoramas: "
          f"gain = max(1, exp({model.intercept:.3f} {model.slope:+.3f} ln(solid angle, sr))); "
          f"wrote {out}")
    return 0
