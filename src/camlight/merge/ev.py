"""EV stops: a bracket's stops from text (`parse_ev`) and their gains k = 2^EV
(`gains_from_ev`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import UsageError

__all__ = ["gains_from_ev", "parse_ev"]


def parse_ev(text: str | Sequence[float], count: int | None = None, option: str = "ev"
             ) -> np.ndarray:
    """EV stops of a bracket, e.g. ``"-4,-2,0"``, darkest first: (n,) float64.

    The stops are relative exposures (EV 0 is the reference whose units the merge keeps; a
    frame at EV e had 2^e times its exposure). They must be finite and strictly increasing;
    with `count` there must be one per frame.

    Parameters
    ----------
    text : the stops as a comma-separated string or a sequence of numbers.
    count : the number of frames the stops must match, or None.
    option : the command-line option named in messages.

    Returns
    -------
    (n,) float64 EV stops, strictly increasing, each within +-30.

    Raises
    ------
    UsageError
        For an unparsable, empty, non-finite, out-of-range or non-increasing list, or one whose
        length is not `count`.

    Examples
    --------
    >>> parse_ev("-4,-2,0").tolist(), gains_from_ev([-2, 0, 1]).tolist()
    ([-4.0, -2.0, 0.0], [0.25, 1.0, 2.0])
    """
    if isinstance(text, str):
        parts = [p.strip() for p in text.split(",")]
        try:
            values = [float(p) for p in parts if p]
        except ValueError:
            raise UsageError(f"{option}: expected comma-separated EV stops such as -4,-2,0, got "
                             f"{text!r}") from None
        if len(values) != len(parts):
            raise UsageError(f"{option}: an empty value in {text!r}")
    else:
        values = [float(v) for v in text]
    ev = np.asarray(values, np.float64)
    if ev.size == 0:
        raise UsageError(f"{option}: no EV stops given")
    if not np.all(np.isfinite(ev)):
        raise UsageError(f"{option}: EV stops must be finite numbers, got {text!r}")
    if np.any(np.abs(ev) > 30):
        raise UsageError(f"{option}: EV stops must lie within +-30 (2^30 is a billion), got {text!r}")
    if np.any(np.diff(ev) <= 0):
        raise UsageError(f"{option}: EV stops must increase strictly, darkest first (one per frame, "
                         f"in the frames' order), got {text!r}")
    if count is not None and ev.size != count:
        raise UsageError(f"{option}: {ev.size} EV stops for {count} frames; give one per frame")
    return ev


def gains_from_ev(ev: Sequence[float] | np.ndarray) -> np.ndarray:
    """Relative gains k = 2^EV, (n,) float64.

    Parameters
    ----------
    ev : (n,) EV stops.

    Returns
    -------
    (n,) float64 gains.
    """
    return np.exp2(np.asarray(ev, np.float64))
