"""Text parsers of options that only the command line has (the library takes the values)."""

from __future__ import annotations

import math

from ..errors import UsageError

__all__ = ["parse_yaws"]


def parse_yaws(text: str) -> list[float]:
    """--yaws '0,90,180,270' (degrees) -> radians, for `evaluation.evaluate(yaws_rad=...)`."""
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"--yaws expects comma-separated degrees, got {text!r}") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise UsageError(f"--yaws expects comma-separated degrees, got {text!r}")
    return [math.radians(v) for v in values]
