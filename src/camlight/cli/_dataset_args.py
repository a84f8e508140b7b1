"""The options of `camlight dataset` and `camlight batch dataset` (a DatasetSpec), in a module of
their own: both commands read them, and `camlight dataset` runs through `cli.batch`, so that
`cli.batch` taking them from `cli.dataset` made an import circle."""

from __future__ import annotations

import argparse
import math

from . import positive_int, size_int

__all__ = ["add_dataset_arguments", "spec_from_args"]


def _range(text: str) -> tuple[float, float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LO,HI (two numbers), got {text!r}") from None
    if len(values) == 1:
        values = values * 2
    if len(values) != 2 or not all(math.isfinite(v) for v in values) or values[0] > values[1]:
        raise argparse.ArgumentTypeError(f"expected LO,HI with LO <= HI, got {text!r}")
    return values[0], values[1]


def _frame_size(text: str) -> tuple[int, int]:
    w, sep, h = text.lower().partition("x")
    try:
        width, height = int(w), int(h)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH in pixels, got {text!r}") from None
    if not sep or width < 8 or height < 8 or width > 8192 or height > 8192:
        raise argparse.ArgumentTypeError(f"expected WxH between 8 and 8192 pixels, got {text!r}")
    return width, height


def add_dataset_arguments(p: argparse.ArgumentParser) -> None:
    """The options of `camlight dataset` and `camlight batch dataset` (a DatasetSpec)."""
    from ..dataset import DatasetSpec

    d = DatasetSpec()
    p.add_argument("--views", type=positive_int, default=d.views,
                   help=f"random views per panorama (default {d.views})")
    p.add_argument("--seed", type=int, default=d.seed,
                   help=f"seed of the random views (default {d.seed}; each panorama's views "
                        "also depend on its content hash, not on its order)")
    p.add_argument("--frame", type=_frame_size, default=(d.width, d.height), metavar="WxH",
                   help=f"webcam frame size in pixels (default {d.width}x{d.height})")
    for flag, dest, help_ in (
            ("--fov-x", "fov_x_deg", "horizontal field of view range, degrees"),
            ("--pitch", "pitch_deg", "webcam pitch range, degrees (+ up)"),
            ("--roll", "roll_deg", "webcam roll range, degrees"),
            ("--key", "key", "exposure: mean frame luminance range (log-uniform)"),
            ("--noise", "noise", "sensor noise std range, sRGB units (0..1)")):
        lo, hi = getattr(d, dest)
        p.add_argument(flag, dest=dest, type=_range, default=(lo, hi), metavar="LO,HI",
                       help=f"{help_} (default {lo:g},{hi:g})")
    p.add_argument("--size", type=size_int, default=d.output_size,
                   help=f"side of the angular truth maps (default {d.output_size})")
    p.add_argument("--truth-rows", type=size_int, default=d.truth_rows,
                   help=f"rows of the lat-long copy the exact truth is computed on "
                        f"(default {d.truth_rows})")


def spec_from_args(args: argparse.Namespace):
    from ..dataset import DatasetSpec

    return DatasetSpec(views=args.views, seed=args.seed, width=args.frame[0],
                       height=args.frame[1], fov_x_deg=args.fov_x_deg, pitch_deg=args.pitch_deg,
                       roll_deg=args.roll_deg, key=args.key, noise=args.noise,
                       output_size=args.size, truth_rows=args.truth_rows)
