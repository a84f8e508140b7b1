"""What every live source is and delivers: the `Source` interface, its `Frame` (linear RGB or an
8-bit frame decoded where read, its times and exposure statistics) and the two faults,
`SourceOpenError` (exit 3) and `SourceLostError` (exit 4).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np

from ..colour import SRGB_LINEAR_SLOPE, EncodedFrame, luminance
from ..errors import CamlightError, InputError

__all__ = [
    "Frame",
    "Source",
    "SourceKind",
    "SourceLostError",
    "SourceOpenError",
]


SourceKind = Literal["camera", "stream", "video", "images", "sim"]

_STATS_STEP = 4  # exposure statistics on every 4th pixel of every 4th row


class SourceOpenError(InputError):
    """A camera (or stream) that cannot be opened. Exit code 3."""

    exit_code = 3


class SourceLostError(CamlightError):
    """A camera or stream that stopped delivering frames mid-run. Exit code 4."""

    exit_code = 4


@dataclass(frozen=True, eq=False)
class Frame:
    """One frame from a source.

    Attributes
    ----------
    index : 0, 1, ... in the source's order (a camera's frames that the live loop dropped
        still count).
    time_s : the frame's time in seconds: position in the video for files, the capture clock
        (seconds since the source opened) for cameras. Temporal smoothing runs on this clock.
    captured_at : `time.perf_counter()` when the frame was read (latency is measured from it).
    pixels : what the pipeline reads (`Pipeline.process(frame.pixels)`): linear RGB float32
        (H, W, 3) for HDR frames, or, for 8-bit ones, the `camlight.colour.EncodedFrame` as
        delivered, which the fast filter decodes only around its sample points.
    exposure : statistics of the frame as delivered: mean linear luminance, the fraction of
        pixels with a channel at full scale (clipped; None for HDR frames), the fraction of
        pixels with every channel at most 4/255 (crushed to black).
    given_codes : 8-bit RGB codes of a linear frame made from them (else None; see `codes`).
    exposure_ev : the exposure asked of the camera for this frame, EV stops relative to the
        level it had when bracketing started; None when nothing was asked.
    """

    index: int
    time_s: float
    captured_at: float
    pixels: "np.ndarray | EncodedFrame"
    exposure: dict
    given_codes: np.ndarray | None = None
    exposure_ev: float | None = None

    @property
    def linear(self) -> np.ndarray:
        """Linear RGB, float32 (H, W, 3); an 8-bit frame is decoded (by table) when first
        asked for."""
        p = self.pixels
        return p.linear if isinstance(p, EncodedFrame) else p

    @property
    def codes(self) -> np.ndarray | None:
        """The 8-bit RGB codes (H, W, 3) uint8 as delivered, before decoding; None for linear
        (HDR) frames. Exposure bracketing merges these (camlight.bracketing)."""
        if self.given_codes is not None:
            return self.given_codes
        p = self.pixels
        return p.rgb8 if isinstance(p, EncodedFrame) else None


def _decode_bgr8_codes(bgr: np.ndarray) -> tuple[np.ndarray, dict, np.ndarray]:
    """An 8-bit BGR (or grey, or BGRA) frame decoded whole: linear RGB float32, its exposure
    statistics, and the RGB codes (H, W, 3) uint8 it decoded."""
    encoded, stats = _encoded_bgr8(bgr)
    return encoded.linear, stats, encoded.rgb8


def _encoded_bgr8(codes: np.ndarray, order: str = "bgr", table: np.ndarray | None = None
                  ) -> tuple[EncodedFrame, dict]:
    """An 8-bit frame (BGR, grey or BGRA; or RGB) kept encoded, decoded by `table` (None:
    sRGB), and its exposure statistics."""
    encoded = EncodedFrame(codes, order, table)
    return encoded, _encoded_stats(encoded)


def _encoded_stats(encoded: EncodedFrame) -> dict:
    """Exposure statistics of an 8-bit frame (an `EncodedFrame` or a `YUV420Frame`), computed
    on every 4th pixel of every 4th row: nothing of the whole frame is decoded (the mean
    luminance through the frame's own decode table)."""
    sub8 = encoded.sample_rgb8(_STATS_STEP)
    # (numpy's max over a last axis of 3 is 20x slower than two elementwise maxima)
    sub_max = np.maximum(np.maximum(sub8[..., 0], sub8[..., 1]), sub8[..., 2])
    return {
        "mean_luminance": float(luminance(cv2.LUT(sub8, encoded.table)).mean()),
        "clipped_fraction": float(np.count_nonzero(sub_max == 255) / sub_max.size),
        "dark_fraction": float(np.count_nonzero(sub_max <= 4) / sub_max.size),
    }


def _linear_stats(linear: np.ndarray) -> dict:
    sub = linear[::_STATS_STEP, ::_STATS_STEP]
    return {
        "mean_luminance": float(luminance(sub).mean()),
        "clipped_fraction": None,
        "dark_fraction": float(np.count_nonzero(sub.max(axis=-1) <= 4 / 255 / SRGB_LINEAR_SLOPE)
                               / (sub.shape[0] * sub.shape[1])),
    }


class Source:
    """A source of frames. `read()` returns the next `Frame`, or None at the normal end (a
    file or sequence exhausted); a camera or stream that fails raises `SourceLostError`.

    A source declares what it is, and the live loop and the commands decide on that alone
    (never on `kind`): every concrete source sets `finite`, `lossless` and `recorded`, and a
    source that wraps another (`camlight.bracketing.BracketedSource`) forwards its inner
    source's. The defaults are a live device's (a camera: none of the three).

    Attributes
    ----------
    kind : a label for messages ("camera", "stream", "video", "images", "sim"); nothing is
        decided on it.
    finite : whether it ends on its own (`read` returns None): a video file that is not
        looped, an image sequence. A capture given neither ``--frames`` nor ``--seconds``
        stops one that does not (a camera, a stream, the simulated webcam) after 30 s.
    lossless : whether it waits for its reader: its frames are made when read (a video file,
        an image sequence, the simulated webcam). Out of real time the live loop then hands
        over every frame (none is dropped); in real time it paces them by their
        `Frame.time_s`. A source that runs at its own pace (a camera, a stream, a browser)
        does not: the frames the pipeline has no time for are dropped.
    recorded : whether its frames were taken before it was opened (a video file, image
        files): no exposure can be asked of it, so a bracketed sweep's stops are the ones it
        was recorded with (``camlight capture --bracket``).
    realtime_default : whether the live loop runs it in real time unless told otherwise:
        cameras and streams run at their own pace, files go as fast as the pipeline.
    nominal_fps : the pace of a file in real-time mode (frames per second), None if unknown.
    width, height : the frame size in pixels.
    notes : what the user should know about how it opened (one line each).
    exposure_control : what `set_exposure_ev` changes, in the backend's own words
        (docs/hdr.md); "none" where nothing.
    """

    kind: SourceKind
    finite: bool = False
    lossless: bool = False
    recorded: bool = False
    realtime_default: bool = False
    nominal_fps: float | None = None
    width: int
    height: int
    notes: list[str]

    def read(self) -> Frame | None:  # pragma: no cover - interface
        """The next frame (linear RGB or 8-bit encoded pixels, its time and statistics).

        Returns
        -------
        Frame or None : None at the normal end (a file or sequence exhausted).

        Raises
        ------
        SourceLostError
            If a camera or stream stops delivering.
        """
        raise NotImplementedError

    exposure_control: str = "none"

    def set_exposure_ev(self, ev: float) -> bool:
        """Ask for an exposure `ev` stops from the level the source had at the first call (auto
        exposure is turned off then), for the frames read after it. Returns False where the
        source cannot (files, streams, a backend without the property); a camera may also
        accept the request and ignore it, which only its frames tell (camlight.bracketing
        probes them).

        Parameters
        ----------
        ev : the exposure in EV stops (a factor of 2^ev) relative to that first level.

        Returns
        -------
        bool : whether the request was made (this base: False).
        """
        return False

    def hold_white_balance(self) -> bool | None:
        """Turn the source's automatic white balance off, keeping the balance it had found,
        for the frames read after it: a bracket's exposures must differ in exposure alone
        (an automatic white balance re-balances each dark frame on what little it shows).

        Returns
        -------
        bool or None : True where held, False where the source refused, None where it has
        no automatic white balance to hold (this base: files, streams, simulations).
        """
        return None

    def close(self) -> None:
        """Release the device or file (also on leaving a ``with`` block; this base: nothing)."""
        pass

    def describe(self) -> str:  # pragma: no cover - interface
        """What the source is, in a few words, for messages and the live status line.

        Returns
        -------
        str
        """
        raise NotImplementedError

    def __enter__(self) -> "Source":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
