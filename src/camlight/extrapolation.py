"""Extrapolation of the directions the camera never sees (paper section 5).

Every mode gives the final filtered maps as final(d) = (1 - alpha(d)) P(d) + alpha(d) X(d),
computed as X + (1 - alpha) (P - X) so that P = X gives X exactly (white furnace). Modes:

- ``average`` (the paper's choice): X = L_avg, the P of the diffuse lobe about +z (the centre of
  the virtual mirror ball). If the camera saw nothing of that lobe, the mean of the known
  directions' radiance.
- ``constant`` (paper figure 3b): X = a user-given colour, ``constant:R,G,B``.
- ``border`` (paper figure 3a, "no extrapolation"): before filtering, every unknown direction
  takes the frame's border pixel nearest in image space (radial clamp from the image centre);
  the filled map is then filtered with nothing unknown (alpha = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .errors import UsageError
from .filtering import FilterResult

__all__ = ["EXTRAPOLATIONS", "Extrapolation", "ExtrapolationName", "parse_extrapolation"]

ExtrapolationName = Literal["average", "constant", "border"]
EXTRAPOLATIONS = ("average", "constant", "border")
#: modes that fill the angular map before filtering rather than blending after it
PREFILL_MODES = ("border",)


@dataclass(frozen=True)
class Extrapolation:
    """An extrapolation mode and, for ``constant``, its linear RGB colour."""

    mode: ExtrapolationName = "average"
    rgb: tuple[float, float, float] = (0.18, 0.18, 0.18)

    def __post_init__(self) -> None:
        if self.mode not in EXTRAPOLATIONS:
            raise UsageError(f"unknown extrapolation {self.mode!r}; expected one of: "
                             f"{', '.join(EXTRAPOLATIONS)}, constant:R,G,B")
        if len(self.rgb) != 3 or not all(math.isfinite(c) and c >= 0 for c in self.rgb):
            raise UsageError(f"constant colour must be three finite values >= 0, got {self.rgb}")

    @property
    def prefill(self) -> bool:
        return self.mode in PREFILL_MODES

    def __str__(self) -> str:
        return f"constant:{','.join(f'{c:g}' for c in self.rgb)}" if self.mode == "constant" \
            else self.mode

    def fill_value(self, result: FilterResult, angular_rgb: np.ndarray, known: np.ndarray
                   ) -> np.ndarray:
        """X, the radiance given to unknown directions: (3,) float32."""
        if self.mode == "constant":
            return np.asarray(self.rgb, dtype=np.float32)
        if self.mode == "average" and result.centre_alpha < 1.0:
            return np.asarray(result.centre_p, dtype=np.float32)
        if np.any(known):
            return angular_rgb[known].mean(axis=0).astype(np.float32)
        return np.zeros(3, dtype=np.float32)

    def apply(self, result: FilterResult, angular_rgb: np.ndarray, known: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
        """Final (diffuse, glossy) maps: X + (1 - alpha) (P - X)."""
        x = self.fill_value(result, angular_rgb, known)
        diffuse = x + (1.0 - result.alpha_diffuse[..., None]) * (result.p_diffuse - x)
        glossy = x + (1.0 - result.alpha_glossy[..., None]) * (result.p_glossy - x)
        valid = result.alpha_diffuse >= 0  # every pixel; invalid ones are zeroed by the caller
        return diffuse.astype(np.float32) * valid[..., None], glossy.astype(np.float32)


def parse_extrapolation(text: str) -> Extrapolation:
    """'average' | 'border' | 'constant' | 'constant:R,G,B' (linear) -> Extrapolation."""
    name, _, arg = text.partition(":")
    if name != "constant":
        if arg:
            raise UsageError(f"extrapolation {name!r} takes no value, got {text!r}")
        return Extrapolation(name)  # type: ignore[arg-type]
    if not arg:
        return Extrapolation("constant")
    try:
        values = tuple(float(v) for v in arg.split(","))
    except ValueError:
        raise UsageError(f"--extrapolation constant:R,G,B expects numbers, got {arg!r}") from None
    if len(values) == 1:
        values = values * 3
    if len(values) != 3:
        raise UsageError(f"--extrapolation constant:R,G,B expects 1 or 3 values, got {arg!r}")
    return Extrapolation("constant", values)  # type: ignore[arg-type]
