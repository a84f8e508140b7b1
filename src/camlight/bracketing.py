"""Live exposure bracketing: a source whose frames cycle through EV stops, merged into one HDR
frame per cycle (docs/hdr.md).

    camera ──EV -4──EV -2──EV 0──EV -4── ...   (set_exposure_ev before each read)
              └──────┬──────┘
        probe the gains the camera really applied (relative_gain against the EV 0 frame)
        merge_with_motion (the newest frame where the exposures disagree) -> one linear frame

`BracketedSource` wraps any `Source` and is itself one, so the live loop, its smoothing and its
outputs run unchanged on HDR frames in the units of the EV 0 frame. A source that cannot take
exposure control (a file, a stream, a backend without the property), or a camera that accepts
it and changes nothing, gets one warning line and goes on in LDR: its frames pass through.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from .colour import luminance
from .errors import UsageError
from .merge import (Response, gains_from_ev, merge_with_motion, parse_ev, relative_gain,
                    trust_weights)
from .sources import Frame, Source

__all__ = ["BracketedSource", "no_exposure_control", "probe_gains", "white_balance_kept"]

#: a measured gain further than this from the requested one (in EV) is reported, and used
PROBE_TOLERANCE_EV = 0.25
#: a camera whose darkest exposure comes back within this of the reference ignores exposure
IGNORED_EV = 0.3
#: the gains are probed on the first cycles, then on every PROBE_EVERY-th (a camera that
#: follows the requests keeps doing so; a probe costs about as much as the merge)
PROBE_FIRST = 3
PROBE_EVERY = 15


def no_exposure_control(source: Source, then: str) -> str:
    """The one line said of a source that takes no exposure control.

    Parameters
    ----------
    source : the source (its describe() and exposure_control name it).
    then : what goes on instead, e.g. "the sweep goes on in LDR, without bracketing".

    Returns
    -------
    The line, without a trailing newline.
    """
    how = "" if source.exposure_control == "none" else f" ({source.exposure_control})"
    return f"{source.describe()} takes no exposure control{how}; {then}"


def white_balance_kept(source: Source) -> str:
    """The one line said of a bracketed source whose backend refused to turn its automatic white
    balance off (Source.hold_white_balance returned False): the stops must differ in exposure
    alone, and a camera that balances each exposure on itself breaks that.

    Parameters
    ----------
    source : the source whose backend refused (its describe() names it).

    Returns
    -------
    The line, without a trailing newline.
    """
    return (f"{source.describe()} keeps its automatic white balance on (the backend refused to "
            "turn it off): each exposure may be balanced on itself, and the lights' colours "
            "and power drift between them")


def probe_gains(frames: Sequence[np.ndarray], reference: int, response: Response,
                min_samples: int = 200) -> np.ndarray:
    """The per-channel gains (n, 3) of 8-bit frames of one view relative to frame `reference`,
    from their brightness where both are well exposed (merge.relative_gain); NaN for a frame
    that overlaps the reference too little to tell.

    Parameters
    ----------
    frames : n frames (H, W, 3) uint8 RGB codes of one view.
    reference : the index of the frame the gains are relative to (its gain is 1).
    response : the camera's response (linearizes the codes).
    min_samples : the fewest trusted samples in both frames, per channel (on every 4th row
        and column).

    Returns
    -------
    (n, 3) float64 gains per channel; a row of NaN where a frame could not be measured.
    """
    ref = np.asarray(frames[reference])
    ref_lin = response.linearize(ref)
    ref_w = trust_weights(ref)
    out = np.full((len(frames), 3), np.nan)
    for i, f in enumerate(frames):
        if i == reference:
            out[i] = 1.0
            continue
        sub = (slice(None, None, 4), slice(None, None, 4))  # every 16th pixel is plenty
        g = relative_gain(response.linearize(f[sub]), trust_weights(f[sub]), ref_lin[sub],
                          ref_w[sub], min_samples=min_samples)
        if g is not None:
            out[i] = g
    return out


class BracketedSource(Source):
    """Frames of `inner` at the EV stops `ev`, cycled frame by frame, merged into one linear
    frame per cycle.

    Parameters
    ----------
    inner : the source (a camera, the simulated webcam; anything with `set_exposure_ev`).
    ev : EV stops, increasing (e.g. "-4,-2,0"); the merge keeps the units of EV 0 (or of the
        stop nearest to it).
    response : the camera's response curve (default sRGB).
    tolerance : relative disagreement between an exposure and the newest one that counts as
        motion (merge.merge_with_motion).
    warn : called with one line for what the user must know (exposure ignored, gains off).
    """

    def __init__(self, inner: Source, ev: str | Sequence[float], response: Response | None = None,
                 *, tolerance: float = 0.3, warn: Callable[[str], None] | None = None):
        self.inner = inner
        self.ev = parse_ev(ev) if isinstance(ev, str) else parse_ev(list(ev))
        if self.ev.size < 2:
            raise UsageError("expected at least 2 EV stops, e.g. -4,-2,0", param="ev")
        self.response = response or Response.srgb()
        self.tolerance = float(tolerance)
        self.warn = warn or (lambda text: None)
        self.kind = inner.kind  # what the inner source is, it declares (sources.Source)
        self.finite, self.lossless, self.recorded = inner.finite, inner.lossless, inner.recorded
        self.realtime_default = inner.realtime_default
        self.nominal_fps = inner.nominal_fps
        self.width, self.height = inner.width, inner.height
        self.notes = list(inner.notes)
        self.index = 0
        self.reference = int(np.argmin(np.abs(self.ev)))
        self.requested = gains_from_ev(self.ev - self.ev[self.reference])
        self.gains = np.repeat(self.requested[:, None], 3, axis=1)
        self.measured: np.ndarray | None = None
        self.ldr = False
        self.reason = ""
        self.cycle_s: list[float] = []
        #: seconds per cycle spent reading the frames, probing the gains, merging
        self.timings: dict[str, list[float]] = {"read": [], "probe": [], "merge": []}
        self._cycles = 0
        self._warned_gains = False
        self._pending: Frame | None = None
        if not inner.set_exposure_ev(float(self.ev[0])):
            self._fall_back(no_exposure_control(inner, "live goes on in LDR, without bracketing"))
        elif inner.hold_white_balance() is False:
            self.warn(white_balance_kept(inner))

    def _fall_back(self, reason: str) -> None:
        self.ldr, self.reason = True, reason
        self.warn(reason)
        self.inner.set_exposure_ev(float(self.ev[self.reference]))  # back to the EV 0 level

    def describe(self) -> str:
        """The inner source's description and the bracket ("LDR ..." once it fell back).

        Returns
        -------
        str : one line.
        """
        stops = ",".join(f"{e:g}" for e in self.ev)
        return f"{self.inner.describe()}, " + ("LDR (exposure control ignored)" if self.ldr
                                                else f"bracketed at EV {stops}")

    def close(self) -> None:
        """Close the inner source."""
        self.inner.close()

    def read(self) -> Frame | None:
        """The next merged frame: one cycle of the bracket's exposures, read and merged.

        Each cycle reads one frame per EV stop (asking the inner source for each exposure),
        probes the gains the camera applied on the first cycles and every PROBE_EVERY-th,
        and merges with `merge_with_motion` (the newest frame kept where they disagree). In
        LDR (exposure control refused or ignored, or linear frames) the inner source's frames
        pass through.

        Returns
        -------
        Frame or None : its pixels (H, W, 3) float32 linear RGB in the units of the reference
            stop, its time the newest exposure's, its exposure statistics with the bracket's
            stops, gains and motion fraction; None when the inner source ends.
        """
        if self.ldr:
            frame = self.inner.read()
            if frame is not None:
                self.index += 1
            return frame
        started = time.perf_counter()
        frames, early = self._read_cycle()
        if frames is None:
            return early
        codes = [f.codes for f in frames]
        t_read = time.perf_counter()
        if self._cycles < PROBE_FIRST or self._cycles % PROBE_EVERY == 0:
            self._probe(codes)
        self._cycles += 1
        t_probe = time.perf_counter()
        if self.ldr:
            return frames[self.reference]
        newest = frames[-1]
        merged = merge_with_motion(codes, self.gains, self.response, newest=len(codes) - 1,
                                   tolerance=self.tolerance)
        done = time.perf_counter()
        self.cycle_s.append(done - started)
        for key, (a, b) in (("read", (started, t_read)), ("probe", (t_read, t_probe)),
                            ("merge", (t_probe, done))):
            self.timings[key].append(b - a)
        out = Frame(self.index, newest.time_s, newest.captured_at, merged.radiance,
                    self._statistics(merged), None, 0.0)
        self.index += 1
        return out

    def _read_cycle(self) -> tuple[list[Frame] | None, Frame | None]:
        """One frame per EV stop, the inner source asked for each exposure and set back to the
        first (dark) one after: (the frames, None); or (None, what `read` returns instead)
        where the cycle ends early: the inner source ended (None), refused an exposure or
        delivers linear frames (bracketing falls back to LDR: a frame of it)."""
        frames: list[Frame] = []
        for i, ev in enumerate(self.ev):
            if i and not self.inner.set_exposure_ev(float(ev)):
                self._fall_back(f"{self.inner.describe()} refused exposure {ev:g} EV; live goes "
                                f"on in LDR")
                return None, (frames[-1] if frames else self.inner.read())
            frame = self.inner.read()
            if frame is None:
                return None, None
            if frame.codes is None:  # a linear frame: nothing to merge
                self._fall_back(f"{self.inner.describe()} delivers linear frames; no bracketing")
                return None, frame
            frames.append(frame)
        self.inner.set_exposure_ev(float(self.ev[0]))  # the next cycle starts dark
        return frames, None

    def _statistics(self, merged) -> dict:
        """A merged frame's exposure statistics (on every 16th pixel, as sources do) with the
        bracket's stops, gains and motion fraction."""
        sub = merged.radiance[::4, ::4]
        clipped = merged.clipped[::4, ::4]
        unmeasured = merged.weight[::4, ::4].max(axis=-1) <= 0
        return {
            "mean_luminance": float(luminance(sub).mean()),
            "clipped_fraction": float(clipped.mean()),
            "dark_fraction": float((unmeasured & ~clipped).mean()),
            "bracket_ev": [float(e) for e in self.ev],
            "bracket_gains": [round(float(g), 5) for g in self.gains.mean(axis=1)],
            "motion_fraction": float(merged.motion[::4, ::4].mean()),
            "hdr": True,
        }

    def _probe(self, codes: list[np.ndarray]) -> None:
        """Measure the gains the camera applied; fall back to LDR if it ignored them all."""
        measured = probe_gains(codes, self.reference, self.response)
        self.measured = measured
        known = np.isfinite(measured).all(axis=1)
        requested_ev = np.log2(self.requested)
        measured_ev = np.full(len(codes), np.nan)
        measured_ev[known] = np.log2(measured[known].mean(axis=1))
        far = [i for i in range(len(codes)) if i != self.reference and known[i]
               and abs(requested_ev[i]) >= 1.0]
        if far and all(abs(measured_ev[i]) < IGNORED_EV for i in far):
            self._fall_back(f"{self.inner.describe()} ignores exposure control (frames at "
                            f"EV {', '.join(f'{self.ev[i]:g}' for i in far)} came back as bright "
                            f"as EV {self.ev[self.reference]:g}); live goes on in LDR")
            return
        off = [i for i in range(len(codes)) if known[i]
               and abs(measured_ev[i] - requested_ev[i]) > PROBE_TOLERANCE_EV]
        self._use_measured(measured, measured_ev, off)

    def _use_measured(self, measured: np.ndarray, measured_ev: np.ndarray,
                      off: list[int]) -> None:
        """The gains to merge with: those asked for, but the `measured` ones for the stops
        `off` (the camera did otherwise), said once."""
        gains = np.repeat(self.requested[:, None], 3, axis=1)
        for i in off:  # what the camera did, per channel, where it is not what was asked
            gains[i] = measured[i]
        self.gains = gains
        if off and not self._warned_gains:
            self._warned_gains = True
            self.warn("the camera applied other exposures than asked: " + ", ".join(
                f"EV {self.ev[i]:g} -> {measured_ev[i] + self.ev[self.reference]:+.2f}"
                for i in off) + " (merging with the measured gains)")

    @property
    def cycle_ms(self) -> float:
        """Median time of a bracket cycle (reading its frames and merging), ms."""
        return float(np.median(self.cycle_s) * 1e3) if self.cycle_s else math.nan
