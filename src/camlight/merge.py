"""The one radiance-merge module: 8-bit codes to linear radiance with a trust weight, and the
weighted merge of several observations of the same pixel or direction taken at different
exposures. HDR bracketing merges the frames of one view at known exposures
(`merge_exposures`); the room capture accumulates many frames per direction at gains it
estimates (`RadianceAccumulator`, `relative_gain`). Both use the same response, weights and
clipping rule, so a lamp is recovered the same way whichever path saw it.

Model (docs/hdr.md). A camera records, per channel, the code z = f(k · L) of the radiance L,
where k is the frame's gain relative to the reference (the EV 0 frame of a bracket, the home
frame of a room capture: k = 2^EV, times a white-balance factor per channel) and f the response
(sRGB unless calibrated). Each observation estimates L by f⁻¹(z) / k, with the trust w(z): 1 for
well-exposed codes, ramping to 0 at the clipped top (z ≥ ``high``) and the near-black bottom
(z ≤ ``low``), where clipping and quantization destroy the information. The merge is the
weighted mean

    L = Σᵢ w(zᵢ) f⁻¹(zᵢ) / kᵢ  /  Σᵢ w(zᵢ)

(Debevec and Malik 1997, "Recovering High Dynamic Range Radiance Maps from Photographs", eq. 6,
taken in linear units). Where no observation is trusted the value is a bound, not a
measurement: if any observation clipped, L is at least the largest f⁻¹(zᵢ)/kᵢ among the clipped
ones (the darkest exposure's value), kept and marked ``clipped``; otherwise (all near black) the
most exposed observation's value is kept.

Also here: EV stops (`parse_ev`, `gains_from_ev`: k = 2^EV, darkest first), the merge that
keeps the newest frame where the exposures disagree (`merge_with_motion`, for live
bracketing), and the response curve from a bracket (`calibrate_response`, Debevec-Malik through
OpenCV; `read_response` / `write_response`). See docs/hdr.md.

Shapes: codes (..., 3) uint8, RGB; linear values float32 (..., 3); weights (..., 3); gains are
scalars or (3,) per channel.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from .colour import SRGB_DECODE_LUT
from .errors import InputError, UsageError
from .io import read_json, write_json

__all__ = [
    "BracketMerge",
    "CLIP_CODE",
    "DARK_CODE",
    "MergedFrame",
    "RadianceAccumulator",
    "Response",
    "calibrate_response",
    "gains_from_ev",
    "merge_exposures",
    "merge_with_motion",
    "parse_ev",
    "read_response",
    "relative_gain",
    "response_document",
    "trust_table",
    "trust_weights",
    "write_response",
]

#: codes at or above this are taken as clipped (weight 0); the trust ramps down over the 20
#: codes below it (a webcam's highlight roll-off and JPEG ringing reach that far)
CLIP_CODE = 250
#: codes at or below this are taken as black (weight 0); the trust ramps up over the 12 above it
DARK_CODE = 3
_RAMP_HIGH = 20
_RAMP_LOW = 12


@dataclass(frozen=True, eq=False)
class Response:
    """A camera's response curve: the relative linear value f⁻¹(z) of each 8-bit code z.

    Attributes
    ----------
    table : (256, 3) float32, per channel, non-decreasing, finite, with table[255] > table[0];
        a (256,) table is used for every channel. The units are the frame's (sRGB: code 255 is
        1.0); a calibrated curve may have any positive scale.
    name : what it is, for messages and JSON (``"srgb"`` for the default).

    Raises
    ------
    InputError
        On construction, for a table of the wrong shape, with negative or non-finite values,
        or falling anywhere as the code rises.
    """

    table: np.ndarray
    name: str = "custom"

    def __post_init__(self) -> None:
        table = np.asarray(self.table, dtype=np.float64)
        if table.ndim == 1:
            table = np.repeat(table[:, None], 3, axis=1)
        if table.shape != (256, 3):
            raise InputError(f"response {self.name!r}: expected 256 values per channel, got "
                             f"an array of shape {np.shape(self.table)}")
        if not np.all(np.isfinite(table)) or np.any(table < 0):
            raise InputError(f"response {self.name!r}: values must be finite and >= 0")
        if np.any(np.diff(table, axis=0) < 0) or np.any(table[-1] <= table[0]):
            raise InputError(f"response {self.name!r} is not monotonic: the linear value must "
                             "not fall as the code rises")
        table = table.astype(np.float32)
        table.flags.writeable = False
        object.__setattr__(self, "table", table)

    @classmethod
    def srgb(cls) -> Response:
        """The sRGB transfer function (IEC 61966-2-1), the default for webcams.

        Returns
        -------
        Response : named ``"srgb"``; code 255 is 1.0.
        """
        return _SRGB

    def linearize(self, codes: np.ndarray) -> np.ndarray:
        """8-bit codes (..., 3) uint8 -> relative linear values (..., 3) float32.

        Parameters
        ----------
        codes : (..., 3) uint8 RGB codes.

        Returns
        -------
        (..., 3) float32 f⁻¹(z) per channel, in the table's units.

        Raises
        ------
        InputError
            If `codes` is not uint8 with three channels last.

        Examples
        --------
        >>> float(Response.srgb().linearize(np.full((1, 1, 3), 255, np.uint8))[0, 0, 0])
        1.0
        """
        return _lookup(_as_codes(codes), self.table)

    def to_dict(self) -> dict:
        """The curve as JSON-ready values.

        Returns
        -------
        dict : {"name": str, "table": 256 lists [r, g, b]}.
        """
        return {"name": self.name, "table": self.table.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> Response:
        """The curve `to_dict` wrote (any mapping with a 256-entry "table").

        Parameters
        ----------
        data : {"table": (256, 3) or (256,) values, "name": optional str}.

        Returns
        -------
        Response

        Raises
        ------
        InputError
            If "table" is missing or not a valid response table.
        """
        try:
            return cls(np.asarray(data["table"], dtype=np.float64), str(data.get("name", "custom")))
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, InputError):
                raise
            raise InputError(f"not a camlight response curve: {exc}") from None


_SRGB = Response(np.repeat(SRGB_DECODE_LUT[:, None], 3, axis=1), "srgb")


def trust_table(low: int = DARK_CODE, high: int = CLIP_CODE) -> np.ndarray:
    """The trust w(z) of each 8-bit code, (256,) float32 in [0, 1]: 0 at z <= low and z >= high,
    1 in the middle, linear ramps of 12 codes above `low` and 20 codes below `high`.

    Parameters
    ----------
    low : the darkest code, and below, taken as black (default DARK_CODE, 3).
    high : the lowest code taken as clipped (default CLIP_CODE, 250).

    Returns
    -------
    (256,) float32 trust per code.

    Raises
    ------
    UsageError
        Unless 0 <= low < high <= 255.

    Examples
    --------
    >>> w = trust_table()
    >>> float(w[3]), float(w[9]), float(w[128]), float(w[240]), float(w[250])
    (0.0, 0.5, 1.0, 0.5, 0.0)
    """
    if not 0 <= low < high <= 255:
        raise UsageError(f"trust codes must satisfy 0 <= low < high <= 255, got {low}, {high}")
    z = np.arange(256, dtype=np.float32)
    up = np.clip((z - low) / _RAMP_LOW, 0.0, 1.0)
    down = np.clip((high - z) / _RAMP_HIGH, 0.0, 1.0)
    return np.minimum(up, down).astype(np.float32)


_TRUST = trust_table()


def trust_weights(codes: np.ndarray) -> np.ndarray:
    """The trust of every code, (..., 3) uint8 -> (..., 3) float32 in [0, 1].

    Parameters
    ----------
    codes : (..., 3) uint8 RGB codes.

    Returns
    -------
    (..., 3) float32 w(z) of the default `trust_table`.
    """
    return _lookup(_as_codes(codes), np.repeat(_TRUST[:, None], 3, axis=1))


@dataclass(frozen=True, eq=False)
class MergedFrame:
    """Exposures of one view merged into linear radiance.

    Attributes
    ----------
    radiance : (H, W, 3) float32, in the units of the reference exposure (gain 1).
    weight : (H, W, 3) float32, the summed trust of the observations (0: a bound, not measured).
    clipped : (H, W) bool, True where some channel clipped in every exposure: the value there is
        a lower bound (the darkest exposure's).
    motion : (H, W) bool where the exposures disagreed (motion) and the newest frame alone was
        kept; None when the merge did not look for motion (`merge_exposures`).
    """

    radiance: np.ndarray
    weight: np.ndarray
    clipped: np.ndarray
    #: (H, W) bool where the exposures disagreed (motion) and the newest frame alone was kept;
    #: None when the merge did not look for motion (`merge_exposures`)
    motion: np.ndarray | None = None

    @property
    def measured(self) -> np.ndarray:
        """(H, W) bool: every channel has a trusted observation (the seen window)."""
        return self.weight.min(axis=-1) > 0


def merge_exposures(frames: Sequence[np.ndarray], gains: Sequence[float] | np.ndarray,
                    response: Response | None = None, *, compiled: bool | None = None
                    ) -> MergedFrame:
    """Merge 8-bit frames of one view taken at the relative gains `gains` (2^EV; per channel
    with shape (n, 3)) into linear radiance in the units of gain 1 (module docstring).

    Parameters
    ----------
    frames : n frames (H, W, 3) uint8 RGB codes of one view, any order.
    gains : (n,) or (n, 3) relative gains k_i > 0 (2^EV_i for EV stops).
    response : the camera's response (default sRGB).
    compiled : False for the OpenCV path; otherwise the compiled pass where numba is
        installed (the same floats either way). Loading numba costs about 0.7 s of CPU once
        per process: a one-off merge is quicker without it.

    Returns
    -------
    MergedFrame with radiance (H, W, 3) float32 in the units of gain 1.

    Notes
    -----
    Every frame contributes w(z) f⁻¹(z) / k to the numerator and w(z) to the denominator, each
    one lookup in a 256-entry table per channel. With numba installed (``camlight[fast]``) the
    lookups, sums, division and the clipped-floor rule run as one pass over the pixels (three
    800 x 600 frames in a few milliseconds, benchmarks/bench_merge.py); without it the same
    arithmetic runs as OpenCV table lookups and additions, in the same order, so both give the
    same floats.
    """
    response = response or _SRGB
    if len(frames) == 0:
        raise UsageError("merge_exposures: no frames")
    codes = [_as_codes(f, f"frame {i + 1}") for i, f in enumerate(frames)]
    if any(c.shape != codes[0].shape for c in codes):
        sizes = ", ".join(f"{c.shape[1]}x{c.shape[0]}" for c in codes)
        raise InputError(f"the frames differ in size ({sizes}); a bracket is one view")
    k = _as_gains(gains, len(codes))
    kernel = _numba_kernel() if compiled is None or compiled else None
    if kernel is not None:
        return _merge_numba(kernel, codes, k, response)
    return _merge_opencv(codes, k, response)


def _merge_tables(k: np.ndarray, response: Response):
    """The per-frame tables of the merge: w f⁻¹ / k (float32, as the sums use it), and f⁻¹ / k
    (float64, for the clipped floor)."""
    trust = np.repeat(_TRUST[:, None], 3, axis=1)
    num = np.stack([(trust * response.table / ki).astype(np.float32) for ki in k])
    lin = np.stack([response.table / ki for ki in k])
    return num, lin


def _merge_opencv(codes: list[np.ndarray], k: np.ndarray, response: Response) -> MergedFrame:
    """The merge as OpenCV table lookups and additions (the reference the kernel matches)."""
    num_tables, lin_tables = _merge_tables(k, response)
    trust = np.repeat(_TRUST[:, None], 3, axis=1)
    num = _lookup(codes[0], num_tables[0])
    den = _lookup(codes[0], trust)
    for c, table in zip(codes[1:], num_tables[1:]):
        cv2.add(num, _lookup(c, table), dst=num)
        cv2.add(den, _lookup(c, trust), dst=den)
    radiance = np.zeros_like(num)
    np.divide(num, den, out=radiance, where=den > 0)
    unknown = den <= 0
    clipped = np.zeros(codes[0].shape[:2], bool)
    if unknown.any():
        at = np.nonzero(unknown.any(axis=-1))
        obs = np.stack([c[at] for c in codes])                        # (n, m, 3)
        lin = lin_tables[np.arange(len(codes))[:, None, None], obs, np.arange(3)]
        hot = obs >= CLIP_CODE
        bound = np.where(hot, lin, 0.0).max(axis=0)
        brightest = lin[int(np.argmax(k.mean(axis=1)))]
        fill = np.where(hot.any(axis=0), bound, brightest)
        sub = radiance[at]
        radiance[at] = np.where(unknown[at], fill, sub)
        clipped[at] = (unknown[at] & hot.any(axis=0)).any(axis=-1)
    return MergedFrame(radiance, den, clipped)


_NO_MASK = np.zeros(0, np.bool_)


def _merge_numba(kernel, codes: list[np.ndarray], k: np.ndarray, response: Response,
                 alone: np.ndarray | None = None, newest: int = -1) -> MergedFrame:
    """The compiled merge; where `alone` (H, W) is True only frame `newest` counts."""
    num_tables, lin_tables = _merge_tables(k, response)
    # (n, 256, 3, 2): w f⁻¹ / k and w side by side, one load for both
    tables = np.ascontiguousarray(np.stack(
        [num_tables, np.broadcast_to(_TRUST[None, :, None], num_tables.shape)], axis=-1),
        dtype=np.float32)
    shape = codes[0].shape
    flat = tuple(np.ascontiguousarray(c).reshape(-1, 3) for c in codes)
    radiance = np.empty(flat[0].shape, np.float32)
    weight = np.empty_like(radiance)
    clipped = np.empty(flat[0].shape[0], np.bool_)
    pending = np.empty(radiance.size, np.int64)
    mask = _NO_MASK if alone is None else np.ascontiguousarray(alone, np.bool_).ravel()
    kernel(flat, tables, lin_tables, int(np.argmax(k.mean(axis=1))), CLIP_CODE, mask,
           int(newest) % len(codes), radiance, weight, clipped, pending)
    return MergedFrame(radiance.reshape(shape), weight.reshape(shape), clipped.reshape(shape[:2]),
                       None if alone is None else np.asarray(alone, bool).reshape(shape[:2]))


_KERNELS: dict = {}
#: passes whose pixels are independent: compiled with numba's parallel loops
_PARALLEL = ("_merge_pass",)

#: range() in plain Python; numba's parallel range once numba is loaded (`_compiled`)
prange = range


def _compiled(name: str):
    """A compiled pass (numba) by name, or None without numba or with CAMLIGHT_NO_NUMBA=1.
    Compiled on first use and cached on disk by numba."""
    if name in _KERNELS:
        return _KERNELS[name]
    import os
    kernel = None
    if os.environ.get("CAMLIGHT_NO_NUMBA", "") in ("", "0"):
        try:
            import numba
        except ImportError:
            numba = None
        if numba is not None:
            globals()["prange"] = numba.prange  # the parallel loops of the _PARALLEL passes
            kernel = numba.njit(cache=True, nogil=True, boundscheck=False, error_model="numpy",
                                parallel=name in _PARALLEL)(globals()[name])
    _KERNELS[name] = kernel
    return kernel


def _numba_kernel():
    """The compiled merge pass, or None (see `_compiled`)."""
    return _compiled("_merge_pass")


def _merge_pass(codes, tables, lin_tables, brightest, clip_code, alone, newest, radiance,
                weight, clipped, pending):  # pragma: no cover - numba; tested against OpenCV
    """The merge over P pixels. codes: a tuple of n (P, 3) uint8 arrays (a tuple, so that numba
    compiles one loop per n with the frames unrolled: 2-3x faster than a loop over a stacked
    array); tables (n, 256, 3, 2) float32, w f⁻¹/k and w; lin_tables (n, 256, 3) float64 f⁻¹/k;
    alone (P,) or (0,) bool, where True only frame `newest` counts; writes radiance and weight
    (P, 3) float32 and clipped (P,) bool; `pending` is unused (kept for the signature). Sums in
    frame order in float32, as _merge_opencv does, so the floats are the same. Every pixel is
    independent of the others, so the loop runs on every core (numba's prange)."""
    n = len(codes)
    moved = alone.size > 0
    for p in prange(codes[0].shape[0]):
        solo = moved and alone[p]
        first, last, best = 0, n, brightest
        if solo:  # a pixel that moved: the newest frame alone
            first, last, best = newest, newest + 1, newest
        clipped[p] = False
        for ch in range(3):
            num = np.float32(0.0)
            den = np.float32(0.0)
            for i in range(n):
                if i >= first and i < last:
                    z = codes[i][p, ch]
                    num += tables[i, z, ch, 0]
                    den += tables[i, z, ch, 1]
            weight[p, ch] = den
            if den > 0:
                radiance[p, ch] = num / den
                continue
            # no trusted observation: the clipped floor, else the most exposed frame's value
            hot = False
            bound = 0.0
            for i in range(first, last):
                z = codes[i][p, ch]
                if z >= clip_code:
                    bound = max(bound, lin_tables[i, z, ch])
                    hot = True
            if hot:
                radiance[p, ch] = bound
                clipped[p] = True
            else:
                radiance[p, ch] = lin_tables[best, codes[best][p, ch], ch]


def _motion_pass(codes, lin32, trust, newest, tolerance, k_newest, clip_low, dark_high,
                 clip_code, motion):  # pragma: no cover - numba; tested against numpy
    """Where an exposure disagrees with the newest one (merge_with_motion): codes a tuple of n
    (P, 3) uint8 arrays, lin32 (n, 256, 3) float32 f⁻¹/k, k_newest, clip_low, dark_high (3,)
    float32; writes motion (P,) bool."""
    n = len(codes)
    for p in range(codes[0].shape[0]):
        moved = False
        for ch in range(3):
            zn = codes[newest][p, ch]
            ln = lin32[newest, zn, ch]
            wn = trust[zn] > 0
            hot = zn >= clip_code
            dark = (not wn) and (not hot)
            for i in range(n):
                if i == newest:
                    continue
                zi = codes[i][p, ch]
                if not trust[zi] > 0:
                    continue
                li = lin32[i, zi, ch]
                if wn and abs(li - ln) > tolerance * max(li, ln):
                    moved = True
                predicted = li * k_newest[ch]
                if hot and predicted < clip_low[ch]:
                    moved = True
                if dark and predicted > dark_high[ch]:
                    moved = True
        motion[p] = moved


#: the scale of a calibrated response: code 128 maps to sRGB's linear value there, so a frame
#: linearized by its own curve comes out in the units the sRGB assumption would have given it
#: at mid grey (docs/hdr.md, "Response curve")
ANCHOR_CODE = 128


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


def merge_with_motion(frames: Sequence[np.ndarray], gains: Sequence[float] | np.ndarray,
                      response: Response | None = None, *, newest: int = -1,
                      tolerance: float = 0.3) -> MergedFrame:
    """`merge_exposures`, but where an older frame disagrees with the newest one (something
    moved between the exposures) the newest frame alone is kept there.

    Parameters
    ----------
    frames, gains, response : as for `merge_exposures`.
    newest : index of the newest frame in `frames` (default the last).
    tolerance : relative disagreement that counts as motion: |L_i - L_new| > tolerance *
        max(L_i, L_new) where both observations are trusted, in any channel. Where the newest
        is clipped (or black), an older trusted value that predicts a code well below clipping
        (above black) in the newest exposure is a disagreement too.

    Returns
    -------
    MergedFrame with `motion` (H, W) bool set.
    """
    response = response or _SRGB
    n = len(frames)
    if n == 0:
        raise UsageError("merge_with_motion: no frames")
    codes = [_as_codes(f, f"frame {i + 1}") for i, f in enumerate(frames)]
    if any(c.shape != codes[0].shape for c in codes):
        sizes = ", ".join(f"{c.shape[1]}x{c.shape[0]}" for c in codes)
        raise InputError(f"the frames differ in size ({sizes}); a bracket is one view")
    k = _as_gains(gains, n)
    newest = int(newest) % n
    table = response.table
    # a value below clip_low (in the newest frame's own linear units) would not have clipped,
    # one above dark_high would not have been black
    clip_low = (np.float32(0.5) * table[CLIP_CODE - _RAMP_HIGH]).astype(np.float32)
    dark_high = (np.float32(2.0) * table[DARK_CODE + _RAMP_LOW]).astype(np.float32)
    k32 = k.astype(np.float32)
    detect, merge = _compiled("_motion_pass"), _numba_kernel()
    if detect is not None and merge is not None:
        flat = tuple(np.ascontiguousarray(c).reshape(-1, 3) for c in codes)
        lin32 = np.stack([table / ki for ki in k32]).astype(np.float32)
        motion = np.empty(flat[0].shape[0], np.bool_)
        detect(flat, lin32, _TRUST, newest, np.float32(tolerance), k32[newest], clip_low,
               dark_high, CLIP_CODE, motion)
        return _merge_numba(merge, codes, k, response, motion.reshape(codes[0].shape[:2]),
                            newest)
    motion = _motion_numpy(codes, k32, response, newest, tolerance, clip_low, dark_high)
    merged = _merge_opencv(codes, k, response)
    if not motion.any():
        return MergedFrame(merged.radiance, merged.weight, merged.clipped, motion)
    alone = _merge_opencv([codes[newest]], k[newest:newest + 1], response)
    m3 = motion[..., None]
    return MergedFrame(np.where(m3, alone.radiance, merged.radiance),
                       np.where(m3, alone.weight, merged.weight),
                       np.where(motion, alone.clipped, merged.clipped), motion)


def _motion_numpy(codes, k32, response, newest, tolerance, clip_low, dark_high) -> np.ndarray:
    """`_motion_pass` in numpy (without numba)."""
    z_new = codes[newest]
    lin_new = response.linearize(z_new) / k32[newest]
    w_new = trust_weights(z_new) > 0
    hot_new = z_new >= CLIP_CODE
    dark_new = (~w_new) & ~hot_new
    motion = np.zeros(z_new.shape[:2], bool)
    for i in range(len(codes)):
        if i == newest:
            continue
        lin_i = response.linearize(codes[i]) / k32[i]
        w_i = trust_weights(codes[i]) > 0
        big = np.maximum(lin_i, lin_new)
        differ = w_i & w_new & (np.abs(lin_i - lin_new) > np.float32(tolerance) * big)
        predicted = lin_i * k32[newest]  # what the newest frame should have seen
        differ |= w_i & hot_new & (predicted < clip_low)
        differ |= w_i & dark_new & (predicted > dark_high)
        motion |= differ.any(axis=-1)
    return motion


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


def calibrate_response(frames: Sequence[np.ndarray], ev: Sequence[float] | np.ndarray, *,
                       samples: int = 256, smoothness: float = 10.0,
                       name: str = "calibrated") -> Response:
    """Recover a camera's response from a bracketed capture of a static scene.

    Debevec and Malik 1997 ("Recovering High Dynamic Range Radiance Maps from Photographs",
    section 2.1) through OpenCV's `CalibrateDebevec`: the log inverse response g(z) = ln f⁻¹(z)
    and the log radiances of `samples` pixels are solved for together by least squares, with
    the smoothness term `smoothness` * g''(z), weighted by a hat function of z.

    Parameters
    ----------
    frames : n >= 2 frames (H, W, 3) uint8 RGB of one static view.
    ev : their EV stops (relative exposure 2^EV), one per frame.
    samples : pixels the least squares solves for (picked to cover the codes of every frame).
    smoothness : the weight lambda of the smoothness term.
    name : the curve's name.

    Returns
    -------
    Response whose table is f⁻¹ per channel, made non-decreasing (least squares can dip where a
    code is rare) and scaled by one factor for all channels so that the mean over channels at
    code 128 (`ANCHOR_CODE`) equals the sRGB decoding's (0.2159): the curve's own scale is
    arbitrary (g is known up to a constant), and this keeps frames in the units the sRGB
    assumption gives them at mid grey and keeps the white balance the channels measured.

    Raises
    ------
    UsageError
        For fewer than two frames, or stops spanning less than 1 EV (or unusable, `parse_ev`).
    InputError
        For frames of different sizes, flat frames, or a curve that cannot be recovered.
    """
    if len(frames) < 2:
        raise UsageError(f"calibrating a response needs at least 2 exposures, got {len(frames)}")
    codes = [_as_codes(f, f"frame {i + 1}") for i, f in enumerate(frames)]
    if any(c.shape != codes[0].shape or c.ndim != 3 for c in codes):
        sizes = ", ".join(f"{c.shape[1]}x{c.shape[0]}" for c in codes)
        raise InputError(f"the frames differ in size ({sizes}); a bracket is one view")
    ev = parse_ev(list(ev), len(codes))
    if np.ptp(ev) < 1.0:
        raise UsageError("calibrating a response needs exposures at least 1 EV apart in all")
    spread = [float(np.std(c[::4, ::4])) for c in codes]
    if max(spread) < 1.0:
        raise InputError("the frames are flat (one value everywhere): nothing to calibrate on")
    times = gains_from_ev(ev).astype(np.float32)
    picked = _stratified_pixels(codes, int(samples))
    side = int(math.ceil(math.sqrt(picked.size)))
    picked = np.resize(picked, side * side)  # repeat a few to fill the square
    # OpenCV samples a regular grid; on a side x side image of the chosen pixels with
    # side^2 samples that grid is every pixel, so the samples cover the codes evenly
    calib = cv2.createCalibrateDebevec(samples=side * side, lambda_=float(smoothness),
                                       random=False)
    bgr = [np.ascontiguousarray(c.reshape(-1, 3)[picked].reshape(side, side, 3)[..., ::-1])
           for c in codes]
    curve = calib.process(bgr, times).reshape(256, 3)[:, ::-1].astype(np.float64)  # RGB
    if not np.all(np.isfinite(curve)) or np.any(curve <= 0):
        raise InputError("the response could not be recovered from these frames (too few "
                         "distinct codes; use a scene with dark and bright parts)")
    curve = np.maximum.accumulate(curve, axis=0)
    scale = float(SRGB_DECODE_LUT[ANCHOR_CODE]) / float(curve[ANCHOR_CODE].mean())
    return Response(curve * scale, name)


def _stratified_pixels(codes: list[np.ndarray], count: int) -> np.ndarray:
    """Flat indices of about `count` pixels whose codes cover the range in every exposure:
    for each frame, an equal share from each of 16 bins of its green code (seeded, so a
    calibration is repeatable). A grid of pixels would mostly sample the common dark and mid
    codes and leave the bright end of the curve to the smoothness term."""
    rng = np.random.default_rng(0)
    bins = 16
    share = max(1, count // (bins * len(codes)))
    chosen = []
    for c in codes:
        g = c[..., 1].ravel()
        for b in range(bins):
            at = np.flatnonzero((g >= 256 * b // bins) & (g < 256 * (b + 1) // bins))
            if at.size:
                chosen.append(rng.choice(at, min(share, at.size), replace=False))
    return np.unique(np.concatenate(chosen))


def response_document(response: Response, extra: dict | None = None) -> dict:
    """A response curve as its JSON file holds it: name, table (256 x [r, g, b]), the anchor
    code, and `extra` (how it was made).

    Parameters
    ----------
    response : the curve.
    extra : more keys (they override the curve's).

    Returns
    -------
    dict : JSON-ready.
    """
    return {**response.to_dict(), "anchor_code": ANCHOR_CODE, **(extra or {})}


def write_response(path, response: Response, extra: dict | None = None):
    """Write a response curve as JSON (atomically; `response_document`).

    Parameters
    ----------
    path : the JSON file to write.
    response : the curve.
    extra : more keys (they override the curve's).

    Returns
    -------
    Path : the file written (camlight.io.write_json).
    """
    return write_json(path, response_document(response, extra))


def read_response(path) -> Response:
    """Read a response curve written by `write_response` (or any JSON with a 256-entry
    "table").

    Parameters
    ----------
    path : the JSON file.

    Returns
    -------
    Response : named by the file's "name", else by the file's stem.

    Raises
    ------
    InputError
        For a missing, unreadable or non-monotonic file.
    """
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such response file")
    data = read_json(path, "a camlight response curve")
    try:
        return Response.from_dict({**data, "name": data.get("name", path.stem)})
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
    except (TypeError, ValueError, KeyError, AttributeError) as exc:
        raise InputError(f"{path}: not a camlight response curve ({exc})") from None


def relative_gain(linear: np.ndarray, weight: np.ndarray, reference: np.ndarray,
                  reference_weight: np.ndarray, min_samples: int = 50) -> np.ndarray | None:
    """The per-channel gain k with linear ≈ k · reference over the samples both trust, (3,)
    float64, or None when fewer than `min_samples` samples overlap in some channel.

    Robust to motion, parallax and misregistration: k is the exponential of the weighted median
    of log(linear / reference). Used to find a frame's exposure and white balance from what is
    already accumulated (room capture) and what a camera really did with a requested exposure
    (live bracketing).

    Parameters
    ----------
    linear, weight : (..., 3) a frame's linear values (before any gain) and their trust.
    reference, reference_weight : (..., 3) the same samples as accumulated so far, and theirs.
    min_samples : the fewest samples trusted in both, per channel, for an answer.

    Returns
    -------
    (3,) float64 or None : k per channel (R, G, B).
    """
    lin = np.asarray(linear, np.float64).reshape(-1, 3)
    ref = np.asarray(reference, np.float64).reshape(-1, 3)
    w = np.asarray(weight, np.float64).reshape(-1, 3) * np.asarray(reference_weight,
                                                                    np.float64).reshape(-1, 3)
    gains = np.empty(3)
    for ch in range(3):
        ok = (w[:, ch] > 0) & (lin[:, ch] > 0) & (ref[:, ch] > 0)
        if np.count_nonzero(ok) < min_samples:
            return None
        gains[ch] = np.exp(_weighted_median(np.log(lin[ok, ch] / ref[ok, ch]), w[ok, ch]))
    return gains


class RadianceAccumulator:
    """Weighted running merge of linear radiance over a fixed set of samples (the pixels of a
    lat-long room map, say), one observation of a sample per `add` (module docstring).

    Parameters
    ----------
    shape : the samples' shape, e.g. (H, W) of a map; values are (*shape, 3).
    """

    def __init__(self, shape: tuple[int, ...]) -> None:
        self.shape = tuple(int(s) for s in shape)
        n = int(np.prod(self.shape))
        self._num = np.zeros((n, 3), np.float64)
        self._den = np.zeros((n, 3), np.float64)
        self._bound = np.zeros((n, 3), np.float64)    # largest clipped value seen (a floor)
        self._dark = np.zeros((n, 3), np.float64)     # value at the largest gain among black ones
        self._dark_gain = np.zeros((n, 3), np.float64)
        self._seen = np.zeros(n, bool)

    def add(self, index: np.ndarray, codes: np.ndarray, gain: float | np.ndarray,
            response: Response | None = None, floor: np.ndarray | None = None,
            weight: float = 1.0) -> None:
        """Add one frame's observations: `codes` (k, 3) uint8 at the flat sample indices
        `index` (k,), each index at most once, taken at the gain `gain` (scalar, (3,), or
        (k, 3) per observation: a frame's gain times its lens's vignetting there).

        `floor` (k, 3), optional: for clipped observations, the lower bound of the linear value
        (before the gain) when it is tighter than the clipped code's own value, e.g. the area
        mean of a reduced pixel only part of which clipped (camlight.room.accumulate); ignored
        where the code did not clip.

        Parameters
        ----------
        index : (k,) flat indices into the samples, distinct.
        codes : (k, 3) uint8 RGB codes observed there.
        gain : the frame's gain relative to the reference, scalar, (3,) per channel or (k, 3)
            per observation.
        response : the camera's response (default sRGB).
        floor : (k, 3) linear lower bounds for clipped codes, or None.
        weight : the frame's weight (> 0) beside the codes' trust (e.g. less for a blurred
            frame).

        Raises
        ------
        UsageError
            If `index` and `codes` differ in length, or the gain is not finite and > 0.
        InputError
            If `codes` are not uint8 RGB.
        """
        response = response or _SRGB
        idx = np.asarray(index, np.intp).ravel()
        c = _as_codes(np.asarray(codes).reshape(-1, 3)[None])[0]
        if c.shape[0] != idx.size:
            raise UsageError(f"{idx.size} indices for {c.shape[0]} observations")
        g = np.asarray(gain, np.float64)
        k = _as_gains(g, idx.size) if g.ndim == 2 else _as_gains(g[None], 1)[0]
        if not (math.isfinite(weight) and weight > 0):
            raise UsageError(f"expected a frame weight > 0, got {weight}", param="weight")
        lin = response.table[c, np.arange(3)].astype(np.float64) / k
        w = _TRUST[c].astype(np.float64) * float(weight)
        self._num[idx] += w * lin
        self._den[idx] += w
        hot = c >= CLIP_CODE
        bound = lin if floor is None else np.asarray(floor, np.float64).reshape(-1, 3) / k
        self._bound[idx] = np.where(hot, np.maximum(self._bound[idx], bound), self._bound[idx])
        black = (w == 0) & ~hot
        better = black & (k > self._dark_gain[idx])
        self._dark[idx] = np.where(better, lin, self._dark[idx])
        self._dark_gain[idx] = np.where(better, k, self._dark_gain[idx])
        self._seen[idx] = True

    @property
    def seen(self) -> np.ndarray:
        """(*shape) bool: observed at least once."""
        return self._seen.reshape(self.shape)

    @property
    def weight(self) -> np.ndarray:
        """(*shape, 3) float32: the summed trust per sample and channel."""
        return self._den.reshape(*self.shape, 3).astype(np.float32)

    @property
    def clipped_channels(self) -> np.ndarray:
        """(*shape, 3) bool: the channels that clipped every time they were seen (their value is
        a floor)."""
        return ((self._den <= 0) & (self._bound > 0)).reshape(*self.shape, 3)

    @property
    def clipped(self) -> np.ndarray:
        """(*shape) bool: seen, and some channel clipped every time (its value is a floor)."""
        return self.clipped_channels.any(axis=-1)

    def radiance_at(self, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(radiance (k, 3) float32, weight (k, 3) float32) at the flat sample indices `index`
        (k,): what `radiance` and `weight` hold there, without building the whole map (a room
        capture compares every frame with the few thousand samples it overlaps).

        Parameters
        ----------
        index : (k,) flat sample indices.

        Returns
        -------
        radiance, weight : (k, 3) float32 each.
        """
        idx = np.asarray(index, np.intp).ravel()
        num, den = self._num[idx], self._den[idx]
        out = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
        none = (den <= 0) & self._seen[idx, None]
        out = np.where(none, np.where(self._bound[idx] > 0, self._bound[idx], self._dark[idx]),
                       out)
        return out.astype(np.float32), den.astype(np.float32)

    @property
    def radiance(self) -> np.ndarray:
        """(*shape, 3) float32 merged radiance in the reference's units; 0 where never seen."""
        out = np.divide(self._num, self._den, out=np.zeros_like(self._num),
                        where=self._den > 0)
        none = (self._den <= 0) & self._seen[:, None]
        out = np.where(none, np.where(self._bound > 0, self._bound, self._dark), out)
        return out.reshape(*self.shape, 3).astype(np.float32)


def _as_codes(codes: np.ndarray, name: str = "frame") -> np.ndarray:
    arr = np.asarray(codes)
    if arr.dtype != np.uint8:
        raise InputError(f"{name}: expected 8-bit codes (uint8), got {arr.dtype}; a linear float "
                         "frame needs no merging")
    if arr.ndim < 2 or arr.shape[-1] != 3:
        raise InputError(f"{name}: expected (..., 3) RGB codes, got shape {arr.shape}")
    return arr


def _as_gains(gains, n: int) -> np.ndarray:
    k = np.asarray(gains, np.float64)
    if k.ndim == 1 and k.size == n:
        k = np.repeat(k[:, None], 3, axis=1)
    if k.shape != (n, 3):
        raise UsageError(f"expected {n} gains (one per frame, or (n, 3) per channel), got "
                         f"shape {np.shape(gains)}")
    if not np.all(np.isfinite(k)) or np.any(k <= 0):
        raise UsageError("gains must be finite and > 0")
    return k


def _lookup(codes: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Per-channel table lookup of uint8 codes (..., 3) in a (256, 3) table -> float32."""
    lut = np.ascontiguousarray(np.asarray(table, np.float32).reshape(1, 256, 3))
    flat = np.ascontiguousarray(codes.reshape(-1, 1, 3))
    return cv2.LUT(flat, lut).reshape(codes.shape)


def _weighted_median(values: np.ndarray, weights: np.ndarray) -> float:
    order = np.argsort(values)
    cum = np.cumsum(weights[order])
    return float(values[order][np.searchsorted(cum, 0.5 * cum[-1])])
