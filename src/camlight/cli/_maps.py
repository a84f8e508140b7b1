"""Arguments shared by the map commands (lights, combine, export)."""

from __future__ import annotations

import argparse

from ..combine import INPUT_PROJECTIONS

__all__ = ["add_projection_argument", "parse_list"]


def add_projection_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--projection", "--from", dest="projection", choices=INPUT_PROJECTIONS,
                        default=None,
                        help="input projection (default: from the aspect: 2:1 lat-long, 1:1 "
                             "angular, 1:6 cube strip, 4:3 horizontal cross); mirrorball for "
                             "a 1:1 mirror-ball image")


def parse_list(text: str | None, what: str) -> list[float] | None:
    """'0.5,0.5' -> [0.5, 0.5]; the error names the option."""
    import math

    from ..errors import UsageError

    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"{what}: expected comma-separated numbers, got {text!r}") from None
    from .._checks import MAX_RADIANCE
    if not all(math.isfinite(v) and abs(v) <= MAX_RADIANCE for v in values):
        raise UsageError(f"{what}: expected finite numbers of magnitude at most "
                         f"{MAX_RADIANCE:g}, got {text!r}")
    return values


def weighted_maps(paths: list[str], weights_text: str | None, yaws_text: str | None,
                  projection: str | None = None, what: str = "--weights/--yaws"):
    """Read maps and their optional per-map weights and yaws (degrees on the command line):
    (maps, weights or None, yaws in radians or None). The counts are checked first."""
    import math

    from ..combine import load_envmap
    from ..errors import UsageError

    names = what.split("/")
    weights = parse_list(weights_text, names[0])
    yaws = parse_list(yaws_text, names[-1])
    count = len(paths)
    for values, name in ((weights, names[0]), (yaws, names[-1])):
        if values is not None and len(values) != count:
            raise UsageError(f"{name}: expected {count} values (one per map), got {len(values)}")
    maps = [load_envmap(path, projection) for path in paths]
    return maps, weights, None if yaws is None else [math.radians(y) for y in yaws]
