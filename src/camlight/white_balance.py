"""A webcam's lagging grey-world auto white balance, one of capture.CameraEffects' defects
(re-exported by capture.py)."""

from __future__ import annotations

import numpy as np

from .colour import luminance
from .errors import UsageError

__all__ = ["GreyWorldBalance"]


class GreyWorldBalance:
    """A lagging grey-world auto white balance: per-channel gains that steer the frames' mean
    colour toward grey, a few frames late, as a webcam's does.

    The target of a frame with mean linear colour m (3,) is g* = Y(m) / m per channel (it
    makes the mean grey and keeps its luminance). The gains applied to frame i are
    g_i; then log g_(i+1) = log g_i + rate (log g*_i - log g_i), g_0 = g*_0 (settled at the
    first frame): after a change of scene the gains close the gap as 1 - (1 - rate)^n.

    Parameters
    ----------
    rate : in (0, 1]; 1 balances every frame on itself.

    Examples
    --------
    >>> awb = GreyWorldBalance(0.5)
    >>> red = np.ones((2, 2, 3), np.float32) * np.float32([2.0, 1.0, 1.0])
    >>> grey = np.ones((2, 2, 3), np.float32)
    >>> awb.gains(red).round(3).tolist()  # settled on the first frame
    [0.606, 1.213, 1.213]
    >>> awb.gains(grey).round(3).tolist()  # the scene turned grey: the gains are late
    [0.606, 1.213, 1.213]
    >>> awb.gains(grey).round(3).tolist()  # half of the way there, in log
    [0.779, 1.101, 1.101]
    """

    def __init__(self, rate: float):
        if not 0 < rate <= 1:
            raise UsageError(f"expected a rate in (0, 1], got {rate}", param="awb_rate")
        self.rate = float(rate)
        self._log_gains: np.ndarray | None = None

    @staticmethod
    def target(exposed: np.ndarray) -> np.ndarray:
        """g* of a frame: Y(m) / m per channel, m its mean linear colour (1 for a black one).

        Parameters
        ----------
        exposed : (H, W, 3) linear RGB.

        Returns
        -------
        (3,) float64 gains.
        """
        m = np.asarray(exposed, np.float64).reshape(-1, 3).mean(axis=0)
        y = float(luminance(m))
        return np.where(m > 1e-9, y / np.maximum(m, 1e-12), 1.0) if y > 0 else np.ones(3)

    def gains(self, exposed: np.ndarray) -> np.ndarray:
        """The gains this frame is balanced with (set by the frames before it), then the
        controller's step toward this frame's target.

        Parameters
        ----------
        exposed : (H, W, 3) linear RGB of the frame before balancing.

        Returns
        -------
        (3,) float64 gains to multiply the frame by.
        """
        t = np.log(self.target(exposed))
        if self._log_gains is None:
            self._log_gains = t
        g = np.exp(self._log_gains)
        self._log_gains = self._log_gains + self.rate * (t - self._log_gains)
        return g
