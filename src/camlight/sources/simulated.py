"""``sim:PANORAMA``: a simulated webcam slowly turning around a lat-long panorama (``sim:demo``
is the shipped one), through `capture.WebcamSimulator`.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np

from ..capture import CameraEffects, WebcamSimulator
from ..envmap import read_panorama
from ..io import DEMO_PANORAMA_FILE, data_file
from .base import Frame, Source, _encoded_bgr8
from .options import SourceOptions, check_fps

__all__ = [
    "DEMO_PANORAMA",
    "SimulatedSource",
]


#: the demo panorama's file (``sim:demo``), found where the package data is (`io.data_file`)
DEMO_PANORAMA = Path(data_file(DEMO_PANORAMA_FILE))


class SimulatedSource(Source):
    """A webcam looking around a lat-long panorama, turning about +y at `sim_turn_deg_s`.

    Frame n shows the panorama turned by yaw = turn * n / fps, as `capture.WebcamSimulator`
    renders it with its `fast` lookup (one sample per pixel, one `cv2.remap` a frame). The
    exposure k is fixed at the first frame's (mean luminance 0.18, as a camera with its exposure
    locked); frames are clipped, encoded (sRGB, or by the options' `response`), given optional
    Gaussian noise and quantized to 8 bits by the simulator, then decoded like a real
    camera's (by the same curve).

    Parameters
    ----------
    panorama : a lat-long panorama's file ("" or "demo": the shipped one).
    options : the source's options (its camera, resolution, fps, turn rate, noise, seed).
    """

    kind = "sim"
    finite = False  # it turns for as long as it is read
    lossless = True  # a frame is rendered when read
    recorded = False  # it honours set_exposure_ev
    realtime_default = True

    def __init__(self, panorama: str | os.PathLike, options: SourceOptions):
        self.path = DEMO_PANORAMA if str(panorama) in ("", "demo") else Path(panorama)
        self.notes = []
        panorama = read_panorama(self.path, exact_ratio=True)  # the turning assumes 2:1
        self.width, self.height = options.width or 640, options.height or 480
        self.camera = options.camera(self.width, self.height)
        self.nominal_fps = check_fps(options.fps) if options.fps else 30.0
        self.turn_rad_s = math.radians(options.sim_turn_deg_s)
        self.noise = float(options.sim_noise)
        self.rng = np.random.default_rng(options.seed)
        self.index = 0
        self.table = options.decode_table  # a stated curve: the webcam encodes by it
        effects = None if self.table is None else CameraEffects(response=options.response)
        self.simulator = WebcamSimulator(panorama, self.camera, supersample=1,
                                         noise_std=self.noise, fast=True, effects=effects)
        self.exposure = self.simulator.exposure_for(self.simulator.radiance(0.0))
        #: the EV asked with set_exposure_ev (the simulated webcam honours it exactly)
        self.exposure_ev: float | None = None

    exposure_control = "simulated: the frame's exposure k times 2^ev, exactly"

    def set_exposure_ev(self, ev: float) -> bool:
        self.exposure_ev = float(ev)
        return True

    def _radiance(self, yaw_rad: float) -> np.ndarray:
        return self.simulator.radiance(yaw_rad) * np.float32(self.exposure)

    def frame_yaw(self, index: int) -> float:
        """The yaw (radians) the camera has turned to at frame `index`.

        Parameters
        ----------
        index : the frame's number, from 0.

        Returns
        -------
        float : turn rate * index / fps.
        """
        return self.turn_rad_s * index / self.nominal_fps

    def encoded(self, index: int) -> np.ndarray:
        """The 8-bit RGB frame `index` as the simulated camera delivers it.

        Parameters
        ----------
        index : the frame's number, from 0.

        Returns
        -------
        numpy.ndarray : (H, W, 3) uint8 codes (sRGB, or the stated response curve's).
        """
        linear = self._radiance(self.frame_yaw(index))
        if self.exposure_ev:
            linear *= np.float32(2.0 ** self.exposure_ev)
        return self.simulator.codes(linear, self.rng)

    def read(self) -> Frame | None:
        rgb8 = self.encoded(self.index)
        captured_at = time.perf_counter()
        encoded, stats = _encoded_bgr8(rgb8, "rgb", self.table)
        frame = Frame(self.index, self.index / self.nominal_fps, captured_at, encoded, stats,
                      None, self.exposure_ev)
        self.index += 1
        return frame

    def describe(self) -> str:
        return f"simulated webcam around {self.path.name}"
