"""Frames in: still images, and a webcam simulated from a panorama (docs/evaluation.md, "Protocol",
step 2). Live sources (cameras, video files, image sequences) build on these.

`WebcamSimulator` is the one simulated webcam: the evaluation protocol's supersampled stills
(`simulate_webcam`) and the live `sim:PANORAMA` source (`sources.SimulatedSource`, its `fast`
lookup) are both its frames.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .camera import Camera
from .colour import SRGB_ENCODE_LUT_16, linear_to_srgb, luminance
from .envmap import EnvMap, rotation_y
from .errors import UsageError
from .io import decode_8bit

__all__ = ["SimulatedFrame", "WebcamSimulator", "simulate_webcam", "default_webcam"]


def default_webcam(mirrored: bool = False) -> Camera:
    """The evaluation's webcam: 800 x 600, 62 x 48 degrees, pinhole, looking along +z."""
    return Camera.from_degrees(800, 600, 62.0, 48.0, mirrored=mirrored)


@dataclass(frozen=True, eq=False)
class SimulatedFrame:
    """A simulated webcam frame.

    encoded : what the camera delivers: uint8 sRGB RGB (LDR) or float32 linear (HDR variant).
    linear : the linear radiance the pipeline sees (the decoded frame), float32 (H, W, 3).
    exposure : k, the scale applied to the panorama's radiance (mean frame luminance 0.18).
    """

    encoded: np.ndarray
    linear: np.ndarray
    exposure: float


class WebcamSimulator:
    """A webcam `camera` looking at `panorama` turned about +y by any yaw.

    What depends only on the camera (the directions of its pixels' samples, or for `fast` the
    pixel -> panorama lookup) is made once; each frame is then the panorama's radiance at
    those samples, exposed and encoded as a webcam does.

    Parameters
    ----------
    panorama : the environment (any projection; lat-long for `fast`), linear radiance.
    camera : the webcam (default `default_webcam`).
    supersample : s; each pixel averages s^2 bilinear samples of the panorama, on the s x s grid
        of offsets (i + 1/2) / s - 1/2 pixels.
    key : the exposure k brings the frame's mean luminance to `key` (auto exposure).
    noise_std : Gaussian sensor noise in encoded units [0, 1], added after the sRGB encoding
        and before the 8-bit quantization.
    fast : the live path (30 frames a second): one sample per pixel of a lat-long panorama.
        Turning about +y shifts a lat-long map sideways, so the pixel -> panorama lookup is
        made once and each frame is one `cv2.remap` with the columns shifted by yaw W / 2 pi;
        the sRGB encoding is by table (`SRGB_ENCODE_LUT_16`) and the noise is drawn in
        float32. It matches the exact lookup within bilinear interpolation and the table's
        rounding (tests/test_sources.py).

    Examples
    --------
    >>> pano = EnvMap(np.full((8, 16, 3), 2.0, np.float32), "latlong")
    >>> sim = WebcamSimulator(pano, Camera.from_degrees(8, 6, 60.0, 45.0), supersample=1)
    >>> shot = sim.frame(yaw_rad=0.5)
    >>> shot.encoded.dtype.name, shot.encoded.shape, round(shot.exposure, 3)
    ('uint8', (6, 8, 3), 0.09)
    """

    def __init__(self, panorama: EnvMap, camera: Camera | None = None, *, supersample: int = 2,
                 key: float = 0.18, noise_std: float = 0.0, fast: bool = False):
        self.panorama = panorama
        self.camera = camera = camera or default_webcam()
        self.supersample = s = int(supersample)
        self.key = float(key)
        self.noise_std = float(noise_std)
        self.fast = bool(fast)
        if s < 1:
            raise UsageError(f"expected a whole number >= 1, got {supersample}",
                             param="supersample")
        if self.fast:
            if s != 1 or panorama.projection != "latlong":
                raise UsageError("the fast lookup takes one sample per pixel of a lat-long "
                                 f"panorama, got supersample {s} of a {panorama.projection} map",
                                 param="fast")
            data = panorama.data
            h, w = data.shape[:2]
            # one wrapped column on each side so that bilinear lookups across the seam are right
            self._pano = np.ascontiguousarray(np.concatenate([data[:, -1:], data, data[:, :1]],
                                                             1))
            self._pano_w = w
            dirs = camera.pixel_directions()
            # lat-long (docs/conventions.md): azimuth phi = atan2(-x, z) = 2 pi (u - 1/2),
            # elevation e = asin(y)
            phi = np.arctan2(-dirs[..., 0], dirs[..., 2])
            elev = np.arcsin(np.clip(dirs[..., 1], -1.0, 1.0))
            self._cols = ((phi / (2 * np.pi) + 0.5) * w - 0.5).astype(np.float32)
            self._rows = ((0.5 - elev / np.pi) * h - 0.5).astype(np.float32)
        else:
            offsets = (np.arange(s) + 0.5) / s - 0.5
            rows, cols = np.meshgrid(np.arange(camera.height), np.arange(camera.width),
                                     indexing="ij")
            self._dirs = [camera.pixel_to_direction(rows + dy, cols + dx)
                          for dy in offsets for dx in offsets]

    def radiance(self, yaw_rad: float = 0.0) -> np.ndarray:
        """(H, W, 3) float32: the linear radiance the camera sees of the panorama turned by
        `yaw_rad` about +y, before exposure."""
        if self.fast:
            # the turned panorama seen along w is the panorama at R_y(yaw)^T w: azimuth + yaw
            shift = yaw_rad / (2 * np.pi) * self._pano_w
            cols = np.mod(self._cols + np.float32(shift) + 0.5, self._pano_w) + 0.5
            return cv2.remap(self._pano, cols, self._rows, cv2.INTER_LINEAR,
                             borderMode=cv2.BORDER_REPLICATE)
        acc = np.zeros((self.camera.height, self.camera.width, 3), dtype=np.float64)
        turn = rotation_y(yaw_rad)
        for dirs in self._dirs:
            acc += self.panorama.sample(dirs @ turn)  # R^T w: the turned panorama seen along w
        n = self.supersample
        return (acc / (n * n)).astype(np.float32)

    def exposure_for(self, radiance: np.ndarray) -> float:
        """k = key / mean luminance of `radiance` (1 for a black frame)."""
        mean = float(luminance(radiance).mean())
        return self.key / mean if mean > 0 else 1.0

    def codes(self, exposed: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """The 8-bit sRGB RGB codes (H, W, 3) uint8 of exposed linear radiance: clipped to
        [0, 1], sRGB-encoded, given the sensor noise (from `rng`), quantized."""
        if self.fast:
            index = np.clip(exposed, 0.0, 1.0) * np.float32(65535) + np.float32(0.5)
            encoded = SRGB_ENCODE_LUT_16[index.astype(np.uint16)]  # sRGB by table (16-bit)
            if self.noise_std > 0:
                rng = rng if rng is not None else np.random.default_rng()
                encoded += rng.standard_normal(encoded.shape, dtype=np.float32) \
                    * np.float32(self.noise_std)
        else:
            encoded = linear_to_srgb(np.clip(exposed, 0.0, 1.0))
            if self.noise_std > 0:
                rng = rng if rng is not None else np.random.default_rng()
                encoded = encoded + rng.normal(0.0, self.noise_std, encoded.shape
                                               ).astype(np.float32)
        return np.clip(np.round(encoded * np.float32(255)), 0, 255).astype(np.uint8)

    def frame(self, yaw_rad: float = 0.0, *, hdr: bool = False,
              rng: np.random.Generator | None = None, radiance: np.ndarray | None = None
              ) -> SimulatedFrame:
        """The frame at `yaw_rad`, auto-exposed to `key`: 8-bit (decoded as a camera's frame
        is) or, with `hdr`, linear and unclipped. `radiance` (from `radiance(yaw_rad)`) saves
        the lookup when one view is wanted both ways."""
        radiance = self.radiance(yaw_rad) if radiance is None else radiance
        k = self.exposure_for(radiance)
        exposed = radiance * np.float32(k)
        if hdr:
            return SimulatedFrame(exposed, exposed, k)
        frame = self.codes(exposed, rng)
        return SimulatedFrame(frame, decode_8bit(frame), k)


def simulate_webcam(panorama: EnvMap, camera: Camera | None = None, *, yaw_rad: float = 0.0,
                    supersample: int = 2, key: float = 0.18, hdr: bool = False,
                    noise_std: float = 0.0, rng: np.random.Generator | None = None
                    ) -> SimulatedFrame:
    """What `camera` records of `panorama` turned about +y by `yaw_rad`: one
    `WebcamSimulator` frame.

    Each pixel averages `supersample`^2 bilinear samples; the exposure k brings the mean
    luminance to `key`; the LDR frame is clipped to [0, 1], sRGB-encoded and quantized to 8 bits
    (with optional Gaussian sensor noise of `noise_std`, in encoded units, before quantizing).
    With `hdr` the frame stays linear and unclipped. For several yaws of one camera, make one
    `WebcamSimulator` and call its `frame`.
    """
    sim = WebcamSimulator(panorama, camera, supersample=supersample, key=key,
                          noise_std=noise_std)
    return sim.frame(yaw_rad, hdr=hdr, rng=rng)
