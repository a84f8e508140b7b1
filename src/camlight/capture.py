"""Frames in: still images, and a webcam simulated from a panorama (docs/evaluation.md, "Protocol",
step 2). Live sources (cameras, video files, image sequences) build on these."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .camera import Camera
from .colour import linear_to_srgb, luminance
from .envmap import EnvMap, rotation_y
from .io import decode_8bit

__all__ = ["SimulatedFrame", "simulate_webcam", "default_webcam"]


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


def simulate_webcam(panorama: EnvMap, camera: Camera | None = None, *, yaw_rad: float = 0.0,
                    supersample: int = 2, key: float = 0.18, hdr: bool = False,
                    noise_std: float = 0.0, rng: np.random.Generator | None = None
                    ) -> SimulatedFrame:
    """What `camera` records of `panorama` turned about +y by `yaw_rad`.

    Each pixel averages `supersample`^2 bilinear samples; the exposure k brings the mean
    luminance to `key`; the LDR frame is clipped to [0, 1], sRGB-encoded and quantized to 8 bits
    (with optional Gaussian sensor noise of `noise_std`, in encoded units, before quantizing).
    With `hdr` the frame stays linear and unclipped.
    """
    camera = camera or default_webcam()
    s = int(supersample)
    offsets = (np.arange(s) + 0.5) / s - 0.5
    rows, cols = np.meshgrid(np.arange(camera.height), np.arange(camera.width), indexing="ij")
    acc = np.zeros((camera.height, camera.width, 3), dtype=np.float64)
    turn = rotation_y(yaw_rad)
    for dy in offsets:
        for dx in offsets:
            dirs = camera.pixel_to_direction(rows + dy, cols + dx)
            acc += panorama.sample(dirs @ turn)  # R^T w: the turned panorama seen along w
    radiance = (acc / (s * s)).astype(np.float32)
    mean = float(luminance(radiance).mean())
    k = key / mean if mean > 0 else 1.0
    exposed = radiance * np.float32(k)
    if hdr:
        return SimulatedFrame(exposed, exposed, k)
    encoded = linear_to_srgb(np.clip(exposed, 0.0, 1.0))
    if noise_std > 0:
        rng = rng if rng is not None else np.random.default_rng()
        encoded = encoded + rng.normal(0.0, noise_std, encoded.shape).astype(np.float32)
    frame = np.clip(np.round(encoded * 255.0), 0, 255).astype(np.uint8)
    return SimulatedFrame(frame, decode_8bit(frame), k)
