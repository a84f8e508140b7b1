"""The paper's modes (section 5): ``average`` (its choice), ``constant`` (figure 3b) and
``border`` (figure 3a, "no extrapolation"), each a registered `Fill`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .._checks import MAX_RADIANCE
from ..errors import UsageError
from .base import Fill, register_fill
from .options import FillOption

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


#: the ``constant`` fill's colour when none is given: 18% grey, linear RGB
DEFAULT_RGB = (0.18, 0.18, 0.18)


def _check_rgb(rgb) -> tuple[float, float, float]:
    """The constant colour as three floats, each finite in [0, MAX_RADIANCE]; a `UsageError`
    otherwise."""
    try:
        values = tuple(float(c) for c in rgb)
    except (TypeError, ValueError):
        values = ()
    if len(values) != 3 or not all(math.isfinite(c) and 0 <= c <= MAX_RADIANCE
                                   for c in values):
        shown = tuple(rgb) if isinstance(rgb, Iterable) else rgb
        raise UsageError(f"constant colour must be three values from 0 to {MAX_RADIANCE:g}, "
                         f"got {shown}")
    return values  # type: ignore[return-value]


@register_fill
class ConstantFill(_OneColourFill):
    """Paper figure 3b: X = a given linear RGB colour.

    Parameters
    ----------
    rgb : the colour, linear RGB (3,), each in [0, MAX_RADIANCE] (18% grey by default): the
        fill's one option, ``constant:R,G,B`` (``constant:V`` a grey).

    Raises
    ------
    UsageError
        If the colour is not three finite values in range.
    """

    name = "constant"
    parameter = "R,G,B"
    options = (FillOption("rgb", DEFAULT_RGB, _check_rgb),)

    def __init__(self, rgb=DEFAULT_RGB):
        self.rgb = np.asarray(_check_rgb(rgb), dtype=np.float32)

    @classmethod
    def parse_parameter(cls, text):
        """``{"rgb": (R, G, B)}`` from ``R,G,B`` or ``V`` (a grey).

        Parameters
        ----------
        text : what follows ``constant:``.

        Returns
        -------
        dict : the colour, checked later by the option's check.

        Raises
        ------
        UsageError
            If `text` is not 1 or 3 comma-separated numbers.
        """
        try:
            values = tuple(float(v) for v in text.split(","))
        except ValueError:
            raise UsageError(f"constant:R,G,B expects numbers, got {text!r}",
                             param="extrapolation") from None
        if len(values) == 1:
            values = values * 3
        if len(values) != 3:
            raise UsageError(f"constant:R,G,B expects 1 or 3 values, got {text!r}",
                             param="extrapolation")
        return {"rgb": values}

    @classmethod
    def format_parameter(cls, options):
        """``R,G,B``, each channel as ``%g``.

        Parameters
        ----------
        options : the fill's checked options.

        Returns
        -------
        str
        """
        return ",".join(f"{c:g}" for c in options["rgb"])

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
