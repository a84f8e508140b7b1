"""The paper's modes (section 5): ``average`` (its choice), ``constant`` (figure 3b) and
``border`` (figure 3a, "no extrapolation"), each a registered `Fill`.
"""

from __future__ import annotations

import numpy as np

from .base import Fill, register_fill

__all__ = [
    "AverageFill",
    "BorderFill",
    "ConstantFill",
]


class _OneColourFill(Fill):
    """A fill whose X is one colour for every unknown direction (the same for both maps):
    its radiance is that colour everywhere (not registered: `AverageFill`, `ConstantFill`)."""

    def radiance(self, seen, filtered, dirs):
        """F = X everywhere: the one colour of `values`.

        Parameters
        ----------
        seen, filtered, dirs : as in `Fill.radiance`.

        Returns
        -------
        (K, 3) float32 linear RGB (a read-only broadcast of the colour).
        """
        x, _ = self.values(seen, filtered)
        x = np.asarray(x, np.float32).reshape(3)
        return np.broadcast_to(x, (len(dirs), 3))


@register_fill
class AverageFill(_OneColourFill):
    """The paper's choice: X = L_avg, the P of the diffuse lobe about +z; if that lobe saw
    nothing, the mean radiance of the seen directions."""

    name = "average"

    def values(self, seen, filtered):
        """X = L_avg (the diffuse P about +z), or the seen mean when that lobe saw nothing.

        Parameters
        ----------
        seen, filtered : as in `Fill.values`.

        Returns
        -------
        x_diffuse, x_glossy : the same (3,) float32 linear RGB colour.
        """
        if filtered.centre_alpha < 1.0:
            x = np.asarray(filtered.centre_p, dtype=np.float32)
        else:
            x = seen.mean
        return x, x


@register_fill
class ConstantFill(_OneColourFill):
    """Paper figure 3b: X = a given linear RGB colour.

    Parameters
    ----------
    rgb : the colour, linear RGB (3,) (18% grey by default).
    """

    name = "constant"
    parameter = "R,G,B"

    def __init__(self, rgb=(0.18, 0.18, 0.18)):
        self.rgb = np.asarray(rgb, dtype=np.float32)

    @classmethod
    def from_extrapolation(cls, ext):
        """The fill of ``ext.rgb``.

        Parameters
        ----------
        ext : an Extrapolation of mode ``constant``.

        Returns
        -------
        ConstantFill
        """
        return cls(ext.rgb)

    def values(self, seen, filtered):
        """X = the colour, for both lobes.

        Parameters
        ----------
        seen, filtered : as in `Fill.values` (unused).

        Returns
        -------
        x_diffuse, x_glossy : the colour, (3,) float32 linear RGB.
        """
        return self.rgb, self.rgb


@register_fill
class BorderFill(Fill):
    """Paper figure 3a, "no extrapolation": every unknown direction takes the frame's border
    pixel nearest in image space before filtering (`Camera.border_pixel`)."""

    name = "border"
    prefill = True

    def values(self, seen, filtered):
        """X only where rounding leaves alpha above 0 (the frame was completed before
        filtering): the mean of the filled map.

        Parameters
        ----------
        seen, filtered : as in `Fill.values`.

        Returns
        -------
        x_diffuse, x_glossy : the seen mean, (3,) float32 linear RGB.
        """
        return seen.mean, seen.mean

    def radiance(self, seen, filtered, dirs):
        """None: F is the frame's border pixel nearest in image space, which the frame itself
        gives (a prefill; the radiance map reads it there).

        Parameters
        ----------
        seen, filtered, dirs : as in `Fill.radiance` (unused).

        Returns
        -------
        None
        """
        return None
