"""Cameras by index (``0``, ``1``, ...) through the platform's backend (V4L2 on Linux,
AVFoundation on macOS, Media Foundation or DirectShow on Windows), with their exposure
controls, and how to list the devices.
"""

from __future__ import annotations

import glob as _glob
import math
import os
import sys
import time

import cv2

from ._capture import _CAMERA_FIRST_FRAME_S, _CAMERA_LOST_S, _CaptureSource
from .base import Frame, SourceLostError, SourceOpenError
from .options import SourceOptions

__all__ = [
    "camera_backend",
    "list_devices_hint",
]


def camera_backend() -> tuple[int, str]:
    """(OpenCV backend id, name) of the platform's camera API.

    Returns
    -------
    backend : the ``cv2.CAP_*`` id (V4L2, AVFoundation, Media Foundation, else CAP_ANY).
    name : its name, as messages give it.
    """
    if sys.platform.startswith("linux"):
        return cv2.CAP_V4L2, "V4L2"
    if sys.platform == "darwin":
        return cv2.CAP_AVFOUNDATION, "AVFoundation"
    if sys.platform.startswith("win"):
        return cv2.CAP_MSMF, "Media Foundation"
    return cv2.CAP_ANY, "any"


def list_devices_hint() -> str:
    """How to list the cameras on this platform.

    Returns
    -------
    str : one clause for an error message (on Linux, also which /dev/video* are present).
    """
    if sys.platform.startswith("linux"):
        found = sorted(_glob.glob("/dev/video*"))
        present = (f"present here: {', '.join(found)}" if found
                   else "no /dev/video* device is present here")
        return (f"list the cameras with `v4l2-ctl --list-devices` (package v4l-utils) or "
                f"`ls /dev/video*` ({present}); /dev/videoN is index N")
    if sys.platform == "darwin":
        return ("list the cameras with `system_profiler SPCameraDataType`; indices count from 0 "
                "in that order, and the terminal needs camera permission (System Settings > "
                "Privacy & Security > Camera)")
    if sys.platform.startswith("win"):
        return ("list the cameras in Device Manager > Cameras, or with "
                "`ffmpeg -list_devices true -f dshow -i dummy`; indices count from 0")
    return "list the cameras with your system's device tools; indices count from 0"


class CameraSource(_CaptureSource):
    """A camera by index, through the platform's backend (`camera_backend`)."""

    kind = "camera"
    finite = False
    lossless = False
    recorded = False
    realtime_default = True

    def __init__(self, index: int, options: SourceOptions):
        super().__init__(options.decode_table)
        self.device = int(index)
        backend, self.backend_name = camera_backend()
        if sys.platform.startswith("linux") and not os.path.exists(f"/dev/video{index}"):
            raise SourceOpenError(f"camera {index} does not exist (no /dev/video{index}); "
                                  f"{list_devices_hint()}")
        self._open_capture(self.device, backend)
        if not self.cap.isOpened():
            raise SourceOpenError(f"camera {index} could not be opened through "
                                  f"{self.backend_name} (absent, or in use by another "
                                  f"program?); {list_devices_hint()}")
        self._configure(options)
        self._open_first(_CAMERA_FIRST_FRAME_S, SourceOpenError(
            f"camera {index} opened but delivered no frame within {_CAMERA_FIRST_FRAME_S:g} s "
            f"(in use by another program, or an unsupported resolution?); "
            f"{list_devices_hint()}"))
        if options.width and (options.width, options.height) != (self.width, self.height):
            self.notes.append(f"asked camera {index} for {options.width}x{options.height}, it "
                              f"delivers {self.width}x{self.height}")
        fps = self.cap.get(cv2.CAP_PROP_FPS)
        self.nominal_fps = fps if fps and fps > 0 else None
        self._t0 = time.perf_counter()

    def _configure(self, options: SourceOptions) -> None:
        cap = self.cap
        cap.set(cv2.CAP_PROP_BUFFERSIZE, 1)  # the newest frame, not a backlog (where supported)
        if options.width:
            cap.set(cv2.CAP_PROP_FRAME_WIDTH, options.width)
            cap.set(cv2.CAP_PROP_FRAME_HEIGHT, options.height)
        if options.fps:
            if not cap.set(cv2.CAP_PROP_FPS, options.fps):
                self.notes.append(f"{self.backend_name} did not accept {options.fps:g} fps")
        if options.exposure_lock:
            # V4L2: 1 = manual, 3 = aperture priority (auto); DirectShow/MSMF: 0.25 = manual
            manual = 1 if self.backend_name == "V4L2" else 0.25
            exposure = cap.get(cv2.CAP_PROP_EXPOSURE)
            if cap.set(cv2.CAP_PROP_AUTO_EXPOSURE, manual):
                if exposure:
                    cap.set(cv2.CAP_PROP_EXPOSURE, exposure)  # keep the level auto had found
            else:
                self.notes.append(f"exposure lock is not supported by {self.backend_name} for "
                                  f"camera {self.device}; auto exposure stays on")

    @property
    def exposure_control(self) -> str:
        if self.backend_name == "V4L2":
            return "V4L2 exposure_time_absolute, in 100 us steps (ev: base x 2^ev)"
        if self.backend_name in ("Media Foundation", "DirectShow"):
            return f"{self.backend_name} exposure, in log2 seconds (ev: base + ev)"
        return f"{self.backend_name} CAP_PROP_EXPOSURE (units unknown; treated as log2 s)"

    def set_exposure_ev(self, ev: float) -> bool:
        """CAP_PROP_AUTO_EXPOSURE to manual, then CAP_PROP_EXPOSURE relative to the level auto
        exposure had found: V4L2 counts exposure time in 100 us steps (multiply by 2^ev),
        DirectShow and Media Foundation in log2 seconds (add ev)."""
        cap = self.cap
        if cap is None:
            return False
        if getattr(self, "_exposure_base", None) is None:
            base = cap.get(cv2.CAP_PROP_EXPOSURE)
            manual = 1 if self.backend_name == "V4L2" else 0.25
            if not cap.set(cv2.CAP_PROP_AUTO_EXPOSURE, manual) or not math.isfinite(base):
                return False
            if self.backend_name == "V4L2" and base <= 0:
                base = 156.0  # 15.6 ms, a common default, where the driver reports none
            self._exposure_base = float(base)
        base = self._exposure_base
        value = base * 2.0 ** ev if self.backend_name == "V4L2" else base + ev
        if self.backend_name == "V4L2":
            value = max(1.0, round(value))
        ok = bool(cap.set(cv2.CAP_PROP_EXPOSURE, value))
        if ok:  # V4L2's steps round (and stop at 1, 100 us): the frames carry the EV applied
            self._exposure_ev = math.log2(value / base) if self.backend_name == "V4L2" \
                else float(ev)
        return ok

    def hold_white_balance(self) -> bool | None:
        """CAP_PROP_AUTO_WB off (V4L2 white_balance_automatic = 0), then CAP_PROP_WB_TEMPERATURE
        back to the temperature the automatic balance had reached, where the driver reports
        one (a driver may reset it when the automatic balance goes off). False where the
        backend refuses the property."""
        cap = self.cap
        if cap is None:
            return False
        temperature = cap.get(cv2.CAP_PROP_WB_TEMPERATURE)
        if not cap.set(cv2.CAP_PROP_AUTO_WB, 0):
            return False
        if math.isfinite(temperature) and temperature > 0:
            cap.set(cv2.CAP_PROP_WB_TEMPERATURE, temperature)
        return True

    def read(self) -> Frame | None:
        deadline = time.perf_counter() + _CAMERA_LOST_S
        while True:
            bgr = self._next_bgr()
            if bgr is not None:
                return self._frame(bgr, time.perf_counter() - self._t0)
            if self.cap is None or time.perf_counter() >= deadline:
                break
            time.sleep(0.02)
        raise SourceLostError(f"camera {self.device} stopped delivering frames after "
                              f"{self.index} (unplugged?); the last outputs are kept")

    def describe(self) -> str:
        return f"camera {self.device} ({self.backend_name})"
