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
    """The evaluation's webcam: 800 x 600, 62 x 48 degrees, pinhole, looking along +z.

    Parameters
    ----------
    mirrored : whether its frames are mirrored ("selfie"): the image column grows toward world
        +x instead of -x (docs/conventions.md).

    Returns
    -------
    Camera : W 800 x H 600 pixels, full apertures 62 x 48 degrees (held in radians), no
        rotation: the optical axis is world +z, toward the viewer.
    """
    return Camera.from_degrees(800, 600, 62.0, 48.0, mirrored=mirrored)


@dataclass(frozen=True, eq=False)
class SimulatedFrame:
    """A simulated webcam frame.

    Attributes
    ----------
    encoded : (H, W, 3) what the camera delivers: uint8 sRGB RGB codes (LDR) or, for the HDR
        variant, float32 linear RGB (then the same array as `linear`).
    linear : (H, W, 3) float32 linear RGB, the radiance the pipeline sees (the decoded frame
        for LDR: `io.decode_8bit` of `encoded`, so within [0, 1]; unclipped for HDR).
    exposure : k, the dimensionless scale applied to the panorama's radiance before clipping
        (it brings the mean frame luminance to the simulator's key, 0.18 by default).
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
        """The linear radiance the camera sees of the panorama turned by `yaw_rad` about +y,
        before exposure.

        Parameters
        ----------
        yaw_rad : the panorama's turn about world +y, radians (right-handed: positive turns
            +z toward +x); the camera stays put.

        Returns
        -------
        numpy.ndarray : (H, W, 3) float32 linear RGB of the camera's size, in the panorama's
            radiance units; each pixel the mean of its supersample^2 bilinear samples (one
            `cv2.remap` lookup for `fast`).
        """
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
        """The auto exposure: k = key / mean luminance of `radiance` (1 for a black frame).

        Parameters
        ----------
        radiance : (H, W, 3) linear RGB, the frame before exposure (`radiance`).

        Returns
        -------
        float : k, dimensionless; `radiance` * k has mean Rec. 709 luminance `key`.
        """
        mean = float(luminance(radiance).mean())
        return self.key / mean if mean > 0 else 1.0

    def codes(self, exposed: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """The 8-bit sRGB RGB codes of exposed linear radiance: clipped to [0, 1],
        sRGB-encoded, given the sensor noise (from `rng`), quantized.

        Parameters
        ----------
        exposed : (H, W, 3) linear RGB, already scaled by the exposure (1 is the sensor's
            white).
        rng : numpy Generator for the Gaussian noise of `noise_std` (encoded units, added
            before rounding), or None for a fresh unseeded one; unused when `noise_std` is 0.

        Returns
        -------
        numpy.ndarray : (H, W, 3) uint8 sRGB codes, round(255 * encoded) clipped to [0, 255]
            (for `fast` the encoding is by 16-bit table).
        """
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
        the lookup when one view is wanted both ways.

        Parameters
        ----------
        yaw_rad : the panorama's turn about world +y, radians (as in `radiance`).
        hdr : keep the frame linear and unclipped (no encoding, no noise, no quantizing).
        rng : numpy Generator for the sensor noise (see `codes`), or None.
        radiance : (H, W, 3) linear RGB, the unexposed view `radiance(yaw_rad)` if already
            made; None looks it up. Not checked against `yaw_rad`.

        Returns
        -------
        SimulatedFrame : the encoded frame (uint8 sRGB, or float32 linear with `hdr`), its
            linear RGB decoding, and the exposure k.
        """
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

    Parameters
    ----------
    panorama : the environment (any projection), linear RGB radiance.
    camera : the webcam (default `default_webcam`: 800 x 600, 62 x 48 degrees, raw).
    yaw_rad : the panorama's turn about world +y, radians (positive turns +z toward +x).
    supersample : s, a whole number >= 1; each pixel averages s^2 bilinear samples.
    key : the mean frame luminance the auto exposure aims at (linear, 0.18 by default).
    hdr : return the exposed frame linear and unclipped instead of 8-bit sRGB.
    noise_std : Gaussian sensor noise, in encoded sRGB units [0, 1], before quantizing.
    rng : numpy Generator for the noise, or None for a fresh unseeded one.

    Returns
    -------
    SimulatedFrame : `encoded` (H, W, 3) uint8 sRGB (float32 linear with `hdr`), `linear`
        (H, W, 3) float32 linear RGB, and the exposure k, for the camera's H x W.
    """
    sim = WebcamSimulator(panorama, camera, supersample=supersample, key=key,
                          noise_std=noise_std)
    return sim.frame(yaw_rad, hdr=hdr, rng=rng)
