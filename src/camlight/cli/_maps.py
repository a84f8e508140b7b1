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
    if not all(math.isfinite(v) for v in values):
        raise UsageError(f"{what}: expected finite numbers, got {text!r}")
    return values
