"""The engines' own lat-long formulas, direction (engine world) -> (u, v) with v = 0 at the
image's top row, and the analytic inverse of each (`_INVERSES`), which `camlight.engines`'
presets name (``latlong_uv``) and its pulls read; tests check each round trip."""

from __future__ import annotations

import math

import numpy as np

from .projections import get_projection


def _three_uv(d: np.ndarray) -> np.ndarray:
    # three.js equirectUv (common.glsl.js): u = atan(d.z, d.x) / 2pi + 0.5, v = asin(d.y) / pi
    # + 0.5 counted from the bottom (flipY textures): from the top, 0.5 - asin(d.y) / pi
    u = np.arctan2(d[..., 2], d[..., 0]) / (2 * math.pi) + 0.5
    v = 0.5 - np.arcsin(np.clip(d[..., 1], -1, 1)) / math.pi
    return np.stack([u, v], axis=-1)


def _blender_uv(d: np.ndarray) -> np.ndarray:
    # Cycles/EEVEE direction_to_equirectangular (z up): u = 0.5 - atan2(d.y, d.x) / 2pi,
    # v from the bottom = 0.5 + asin(d.z) / pi; from the top, 0.5 - asin(d.z) / pi
    u = 0.5 - np.arctan2(d[..., 1], d[..., 0]) / (2 * math.pi)
    v = 0.5 - np.arcsin(np.clip(d[..., 2], -1, 1)) / math.pi
    return np.stack([u, v], axis=-1)


def _unity_uv(d: np.ndarray) -> np.ndarray:
    # Unity Skybox/Panoramic ToRadialCoords: (0.5 - atan2(d.z, d.x) / 2pi, 1 - acos(d.y) / pi),
    # v from the bottom; from the top, acos(d.y) / pi
    u = 0.5 - np.arctan2(d[..., 2], d[..., 0]) / (2 * math.pi)
    v = np.arccos(np.clip(d[..., 1], -1, 1)) / math.pi
    return np.stack([u, v], axis=-1)


def _godot_uv(d: np.ndarray) -> np.ndarray:
    # Godot 4 sky.glsl (renderer_rd and gles3): SKY_COORDS = (atan(d.x, -d.z) wrapped to
    # [0, 2pi), acos(d.y)) / (2pi, pi), which PanoramaSkyMaterial reads as the texture's uv,
    # v = 0 at the image's top row
    u = np.mod(np.arctan2(d[..., 0], -d[..., 2]), 2 * math.pi) / (2 * math.pi)
    v = np.arccos(np.clip(d[..., 1], -1, 1)) / math.pi
    return np.stack([u, v], axis=-1)


def _babylon_uv(d: np.ndarray) -> np.ndarray:
    # Babylon.js HDRCubeTexture (PanoramaToCubeMapTools, then its cube faces as Babylon samples
    # them), as measured in Babylon 9.28 (tests/test_engines_browser.py): in Babylon's
    # left-handed world the direction d reads u = atan2(d.x, d.z) / 2pi + 1/2,
    # v = acos(d.y) / pi from the top row
    u = np.arctan2(d[..., 0], d[..., 2]) / (2 * math.pi) + 0.5
    v = np.arccos(np.clip(d[..., 1], -1, 1)) / math.pi
    return np.stack([u, v], axis=-1)


def _camlight_uv(d: np.ndarray) -> np.ndarray:
    """camlight's own lat-long formula (docs/conventions.md): the default `latlong_uv`.

    Parameters
    ----------
    d : numpy.ndarray (..., 3), unit directions in the engine's world (here camlight's).

    Returns
    -------
    numpy.ndarray : (..., 2) image coordinates (u right, v down from the top row), in [0, 1].
    """
    return get_projection("latlong").direction_to_uv(d)


def _pixel_uv(height: int, width: int) -> np.ndarray:
    j = (np.arange(width) + 0.5) / width
    i = (np.arange(height) + 0.5) / height
    return np.stack(np.broadcast_arrays(j[None, :], i[:, None]), axis=-1)


def _three_dir(uv):
    a = (uv[..., 0] - 0.5) * 2 * math.pi  # atan2(z, x)
    e = (0.5 - uv[..., 1]) * math.pi      # asin(y)
    return np.stack([np.cos(a) * np.cos(e), np.sin(e), np.sin(a) * np.cos(e)], axis=-1)


def _blender_dir(uv):
    a = (0.5 - uv[..., 0]) * 2 * math.pi  # atan2(y, x)
    e = (0.5 - uv[..., 1]) * math.pi      # asin(z)
    return np.stack([np.cos(a) * np.cos(e), np.sin(a) * np.cos(e), np.sin(e)], axis=-1)


def _unity_dir(uv):
    a = (0.5 - uv[..., 0]) * 2 * math.pi  # atan2(z, x)
    t = uv[..., 1] * math.pi              # acos(y)
    return np.stack([np.cos(a) * np.sin(t), np.cos(t), np.sin(a) * np.sin(t)], axis=-1)


def _godot_dir(uv):
    a = uv[..., 0] * 2 * math.pi  # atan2(x, -z)
    t = uv[..., 1] * math.pi      # acos(y)
    return np.stack([np.sin(a) * np.sin(t), np.cos(t), -np.cos(a) * np.sin(t)], axis=-1)


def _babylon_dir(uv):
    a = (uv[..., 0] - 0.5) * 2 * math.pi  # atan2(x, z)
    t = uv[..., 1] * math.pi              # acos(y)
    return np.stack([np.sin(a) * np.sin(t), np.cos(t), np.cos(a) * np.sin(t)], axis=-1)


def _camlight_dir(uv):
    return get_projection("latlong").uv_to_direction(uv)[0]


_INVERSES = {_three_uv: _three_dir, _blender_uv: _blender_dir, _unity_uv: _unity_dir,
             _godot_uv: _godot_dir, _babylon_uv: _babylon_dir, _camlight_uv: _camlight_dir}
