"""A camera's response curve as a small parameterized family (docs/camera.md, "The response
curve").

A webcam records the code z = 255 f(I) of the relative linear value I in [0, 1] it received
(exposure and white balance included), f the camera's response. camlight stores and uses the
inverse response g = f^-1: code fraction m = z / 255 in [0, 1] -> I in [0, 1], one curve for
the three channels (white balance is a gain per channel, not a curve), with

    g(0) = 0,  g(1) = 1,  g non-decreasing on [0, 1]  (and increasing somewhere).

The family (`RESPONSE_KINDS`), each a `ResponseCurve(kind, params)`:

- ``srgb`` (no parameters): the sRGB decoding (IEC 61966-2-1), what every 8-bit frame is taken
  to be unless the camera is known. Its table is `camlight.colour.SRGB_DECODE_LUT` exactly.
- ``gamma`` (gamma): g(m) = m^gamma.
- ``gamma-shoulder`` (gamma, shoulder s > 0): g(m) = (s m / (1 + s - m))^gamma, the inverse of
  f(I) = x (1 + s) / (x + s), x = I^(1/gamma): a power law with a rolled-off highlight shoulder
  (the smaller s, the softer the shoulder), as many webcams' tone curves are; the simulator's
  ``response`` effect (`WEBCAM_RESPONSE`).
- ``polynomial`` (c_1 ... c_N): g(m) = sum_n c_n m^n with sum_n c_n = 1 (Mitsunaga and Nayar
  1999, "Radiometric self calibration", section 3): what the sweep's self-calibration fits
  (camlight.room.selfcal.estimate_response).

A curve is checked on construction over 4097 points of [0, 1]: finite, g(1) = 1 within 1e-6,
never falling by more than 1e-9. `to_dict` / `from_dict` are its JSON form, the ``response``
entry of CAMERA.json (`camera_response`: a file without it means sRGB).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .colour import SRGB_DECODE_LUT, linear_to_srgb, srgb_to_linear
from .errors import InputError, UsageError
from .io import read_json

__all__ = ["RESPONSE_KINDS", "ResponseCurve", "WEBCAM_RESPONSE", "camera_response",
           "curve_errors", "parse_response"]

#: the kinds of curve and their parameters' names
RESPONSE_KINDS: dict[str, tuple[str, ...]] = {
    "srgb": (),
    "gamma": ("gamma",),
    "gamma-shoulder": ("gamma", "shoulder"),
    "polynomial": ("coefficients",),
}
#: points of [0, 1] a curve is checked and inverted on
_GRID = np.linspace(0.0, 1.0, 4097)


@dataclass(frozen=True)
class ResponseCurve:
    """A camera's inverse response g: code fraction m in [0, 1] -> relative linear value in
    [0, 1] (module docstring).

    Attributes
    ----------
    kind : one of `RESPONSE_KINDS`.
    params : the kind's parameters: () for srgb, (gamma,), (gamma, shoulder), or the
        polynomial's coefficients (c_1, ..., c_N), N >= 1, summing to 1.

    Raises
    ------
    InputError
        On construction, for an unknown kind, the wrong number of parameters, non-finite
        values, g(1) != 1 or a curve that falls anywhere on [0, 1] (not monotonic).

    Examples
    --------
    >>> ResponseCurve("gamma", (2.2,)).linear(np.array([0.0, 0.5, 1.0])).round(4).tolist()
    [0.0, 0.2176, 1.0]
    >>> bool(ResponseCurve().table()[128] == SRGB_DECODE_LUT[128])
    True
    """

    kind: str = "srgb"
    params: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in RESPONSE_KINDS:
            raise InputError(f"unknown response curve {self.kind!r}; expected one of "
                             f"{', '.join(RESPONSE_KINDS)}")
        object.__setattr__(self, "params", self._numbers())
        self._check_params()
        self._check_curve()

    def _numbers(self) -> tuple[float, ...]:
        try:
            return tuple(float(v) for v in self.params)
        except (TypeError, ValueError):
            raise InputError(f"response curve {self.kind}: parameters must be numbers, got "
                             f"{self.params!r}") from None

    def _check_params(self) -> None:
        params = self.params
        want = {"srgb": 0, "gamma": 1, "gamma-shoulder": 2}.get(self.kind)
        if (want is not None and len(params) != want) or (want is None and not params):
            raise InputError(f"response curve {self.kind}: expected "
                             f"{want if want is not None else 'at least 1'} parameter(s) "
                             f"({', '.join(RESPONSE_KINDS[self.kind]) or 'none'}), got "
                             f"{len(params)}")
        if not all(math.isfinite(v) for v in params):
            raise InputError(f"response curve {self.kind}: parameters must be finite, got "
                             f"{list(params)}")
        if self.kind == "gamma" and not params[0] > 0 or \
                self.kind == "gamma-shoulder" and not (params[0] > 0 and params[1] > 0):
            raise InputError(f"response curve {self.kind}: gamma and shoulder must be > 0, "
                             f"got {list(params)}")

    def _check_curve(self) -> None:
        g = self.linear(_GRID)
        if not np.all(np.isfinite(g)):
            raise InputError(f"response curve {self.kind}: not finite on [0, 1]")
        if abs(g[-1] - 1.0) > 1e-6:
            raise InputError(f"response curve {self.kind}: the brightest code must map to 1 "
                             f"(the coefficients sum to 1), got {g[-1]:.6g}")
        fall = np.diff(g)
        if np.any(fall < -1e-9) or not g[-1] > g[0]:
            at = int(np.argmin(fall))
            raise InputError(f"response curve {self.kind} is not monotonic: the linear value "
                             f"falls between codes {255 * _GRID[at]:.1f} and "
                             f"{255 * _GRID[at + 1]:.1f}")

    @classmethod
    def srgb(cls) -> ResponseCurve:
        """The sRGB decoding, the default.

        Returns
        -------
        ResponseCurve : kind ``srgb``.
        """
        return cls()

    @property
    def is_srgb(self) -> bool:
        """Whether this is the sRGB default (frames decode exactly as without a curve)."""
        return self.kind == "srgb"

    def linear(self, m: np.ndarray) -> np.ndarray:
        """g(m): code fractions -> relative linear values.

        Parameters
        ----------
        m : (...) code fractions z / 255 in [0, 1] (clipped to it).

        Returns
        -------
        (...) float64 in [0, 1].
        """
        m = np.clip(np.asarray(m, np.float64), 0.0, 1.0)
        p = self.params
        if self.kind == "srgb":
            return srgb_to_linear(m).astype(np.float64)
        if self.kind == "gamma":
            return m ** p[0]
        if self.kind == "gamma-shoulder":
            gamma, s = p
            return (s * m / (1.0 + s - m)) ** gamma
        out = np.zeros_like(m)
        for c in reversed(p):  # Horner: m (c1 + m (c2 + ...))
            out = (out + c) * m
        return out

    def table(self) -> np.ndarray:
        """g of every 8-bit code: (256,) float32, what a frame's codes are decoded by (sRGB:
        `camlight.colour.SRGB_DECODE_LUT` itself).

        Returns
        -------
        (256,) float32, table[0] = 0, table[255] = 1.
        """
        if self.is_srgb:
            return SRGB_DECODE_LUT.astype(np.float32)
        return self.linear(np.arange(256) / 255.0).astype(np.float32)

    def encode(self, linear: np.ndarray) -> np.ndarray:
        """f = g^-1: relative linear values -> code fractions (what a camera with this curve
        records; the simulator's encoding).

        Parameters
        ----------
        linear : (...) values in [0, 1] (clipped to it).

        Returns
        -------
        (...) float32 code fractions in [0, 1] (sRGB: `camlight.colour.linear_to_srgb`;
        otherwise g inverted by linear interpolation over 4097 points).
        """
        lin = np.clip(np.asarray(linear, np.float32), 0.0, 1.0)
        if self.is_srgb:
            return linear_to_srgb(lin)
        g = self.linear(_GRID)
        g = np.maximum.accumulate(g)  # flat stretches allowed, np.interp needs them ordered
        return np.interp(lin, g, _GRID).astype(np.float32)

    def to_dict(self) -> dict:
        """The curve as CAMERA.json's ``response`` entry.

        Returns
        -------
        dict : {"kind": str, "params": [float, ...]}.
        """
        return {"kind": self.kind, "params": [float(v) for v in self.params]}

    @classmethod
    def from_dict(cls, data) -> ResponseCurve:
        """The curve `to_dict` wrote.

        Parameters
        ----------
        data : {"kind": str, "params": [numbers]} (params may be left out for srgb).

        Returns
        -------
        ResponseCurve

        Raises
        ------
        InputError
            For anything else, or an impossible curve (the class's checks).
        """
        if not isinstance(data, dict):
            raise InputError(f"response must be an object {{\"kind\", \"params\"}}, got "
                             f"{data!r}"[:200])
        kind, params = data.get("kind"), data.get("params", [])
        if not isinstance(kind, str):
            raise InputError(f"response kind must be one of {', '.join(RESPONSE_KINDS)}, got "
                             f"{kind!r}")
        if not isinstance(params, list) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in params):
            raise InputError(f"response params must be a list of numbers, got {params!r}"[:200])
        return cls(kind, tuple(params))

    def describe(self) -> str:
        """One line for messages: the kind and its parameters.

        Returns
        -------
        str
        """
        if self.is_srgb:
            return "sRGB"
        if self.kind == "polynomial":
            return f"polynomial of degree {len(self.params)}"
        return f"{self.kind} " + ", ".join(f"{n} {v:g}" for n, v in
                                          zip(RESPONSE_KINDS[self.kind], self.params))


#: the simulator's non-sRGB webcam (CameraEffects ``response``): a 1.9 power law with a
#: rolled-off shoulder (s = 0.8): code 128 is 0.11 of the brightest, sRGB's is 0.22
WEBCAM_RESPONSE = ResponseCurve("gamma-shoulder", (1.9, 0.8))


def curve_errors(fitted: ResponseCurve, true: ResponseCurve) -> dict[str, float]:
    """How far a fitted inverse response is from the true one over [0, 1].

    Parameters
    ----------
    fitted, true : the curves.

    Returns
    -------
    dict : {"rms": RMS of g_fitted(m) - g_true(m) over 4097 evenly spaced m, "max": the
        largest |difference|}, in relative linear units (1 = the brightest code).

    Examples
    --------
    >>> curve_errors(ResponseCurve(), ResponseCurve())
    {'rms': 0.0, 'max': 0.0}
    """
    d = fitted.linear(_GRID) - true.linear(_GRID)
    return {"rms": float(np.sqrt(np.mean(d * d))), "max": float(np.abs(d).max())}


def camera_response(path: str | Path) -> ResponseCurve | None:
    """The response curve a CAMERA.json records, or None where it records none (a file
    written before curves were: sRGB).

    Parameters
    ----------
    path : the CAMERA.json (read and checked as a camera by `camlight.io.read_camera` first).

    Returns
    -------
    ResponseCurve or None

    Raises
    ------
    InputError
        For an unreadable file or an impossible curve (one line naming the file).
    """
    data = read_json(Path(path), "a camlight CAMERA.json")
    if "response" not in data or data["response"] is None:
        return None
    try:
        return ResponseCurve.from_dict(data["response"])
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None


def parse_response(text: str) -> ResponseCurve:
    """A curve named on the command line: "srgb", "gamma:G", "gamma-shoulder:G,S" or
    "polynomial:C1,C2,...".

    Parameters
    ----------
    text : the name and parameters.

    Returns
    -------
    ResponseCurve

    Raises
    ------
    UsageError
        For anything else.

    Examples
    --------
    >>> parse_response("gamma:2.2")
    ResponseCurve(kind='gamma', params=(2.2,))
    """
    kind, _, rest = str(text).strip().lower().partition(":")
    try:
        params = tuple(float(v) for v in rest.split(",") if v.strip())
        return ResponseCurve(kind, params)
    except (ValueError, InputError) as exc:
        raise UsageError(f"expected srgb, gamma:G, gamma-shoulder:G,S or polynomial:C1,...; "
                         f"{exc}", param="response") from None
