"""Exponential smoothing with a half-life on the frame clock: what the live loop smooths its
SH and maps with (re-exported by live.py)."""

from __future__ import annotations

import numpy as np

__all__ = ["ExponentialSmoother"]


class ExponentialSmoother:
    """Exponential smoothing with a half-life on the frame clock.

    For each value x at time t: s <- x at the first frame (or when the clock goes back, as when
    a video loops), else s <- s + w (x - s) with w = 1 - 2^(-(t - t_prev) / h). h = 0 turns
    smoothing off (w = 1). The weight of a frame seen dt seconds ago is proportional to
    2^(-dt/h), independent of the frame rate.

    Parameters
    ----------
    half_life_s : h, the half-life in seconds of the frame clock; 0 (or less): no smoothing.

    Examples
    --------
    One half-life after the first frame, a step from 0 to 1 is half-way:

    >>> import numpy as np
    >>> from camlight.live import ExponentialSmoother
    >>> s = ExponentialSmoother(0.5)
    >>> s.update(0.0, {"x": np.float32([0.0])})["x"]
    array([0.], dtype=float32)
    >>> s.update(0.5, {"x": np.float32([1.0])})["x"]
    array([0.5], dtype=float32)
    """

    def __init__(self, half_life_s: float):
        self.half_life_s = float(half_life_s)
        self._state: dict[str, np.ndarray] | None = None
        self._time: float | None = None

    def weight(self, dt: float) -> float:
        """w = 1 - 2^(-dt / h), the weight of a new value `dt` seconds after the last one.

        Parameters
        ----------
        dt : seconds since the previous value, on the frame clock.

        Returns
        -------
        float : in [0, 1) for dt >= 0; 1 when smoothing is off.
        """
        if self.half_life_s <= 0:
            return 1.0
        return 1.0 - 2.0 ** (-dt / self.half_life_s)

    def update(self, time_s: float, values: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Smoothed copies of `values` (new arrays every call: safe to hand to another
        thread).

        Parameters
        ----------
        time_s : the frame's time in seconds on the frame clock; a time before the last one
            (a video that looped) starts over.
        values : name -> array, the same names and shapes every call (e.g. the (9, 3) SH and
            the (N, N, 3) maps); float32 arrays stay float32, others become float64.

        Returns
        -------
        dict : name -> the smoothed array.
        """
        if self._state is None or self._time is None or time_s < self._time:
            self._state = {k: np.array(v, dtype=np.float32 if v.dtype == np.float32
                                       else np.float64) for k, v in values.items()}
        else:
            w = self.weight(time_s - self._time)
            self._state = {k: s + (np.asarray(values[k], s.dtype) - s) * s.dtype.type(w)
                           for k, s in self._state.items()}
        self._time = time_s
        return self._state
