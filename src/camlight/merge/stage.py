"""`BracketMerge`: the bracket merge as a pipeline frame stage (docs/layout.md, "Frame stage")."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InputError
from .curve import _SRGB, Response
from .ev import gains_from_ev, parse_ev
from .exposures import MergedFrame, merge_exposures
from .motion import merge_with_motion

__all__ = ["BracketMerge"]


class BracketMerge:
    """A pipeline frame stage: a bracket of 8-bit frames of one view -> their merged linear
    radiance (H, W, 3) float32 in EV 0 units (docs/layout.md, "Frame stage").

    Parameters
    ----------
    ev : EV stops of the frames, darkest first (e.g. "-4,-2,0"); gains 2^EV.
    response : the camera's response (default sRGB).
    motion : keep the newest (last) frame where the exposures disagree (`merge_with_motion`).
    tolerance : the relative disagreement that counts as motion (`merge_with_motion`).

    The last merge is kept as `last` (a `MergedFrame`: weights, clipped floors, motion).
    """

    def __init__(self, ev: str | Sequence[float], response: Response | None = None, *,
                 motion: bool = False, tolerance: float = 0.3) -> None:
        self.ev = parse_ev(ev) if isinstance(ev, str) else parse_ev(list(ev))
        self.gains = gains_from_ev(self.ev)
        self.response = response or _SRGB
        self.motion = bool(motion)
        self.tolerance = float(tolerance)
        self.last: MergedFrame | None = None

    def __call__(self, bracket: Sequence[np.ndarray]) -> np.ndarray:
        if isinstance(bracket, np.ndarray) and bracket.ndim == 3:
            raise InputError("a bracket merge stage takes a sequence of 8-bit frames, one per "
                             f"EV stop ({len(self.ev)}), not one frame")
        if len(bracket) != len(self.ev):
            raise InputError(f"a bracket of {len(bracket)} frames for {len(self.ev)} EV stops")
        if self.motion:
            self.last = merge_with_motion(bracket, self.gains, self.response,
                                          tolerance=self.tolerance)
        else:
            self.last = merge_exposures(bracket, self.gains, self.response)
        return self.last.radiance
