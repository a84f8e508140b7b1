"""Fast resampling between projections: a precomputed cv2.remap table per geometry.

`EnvMap.convert` is area-correct (every source pixel pushed, energy kept) and takes seconds;
for live use and previews, `Resampler` pulls instead: for each target pixel centre w, the source
is read bilinearly at direction_to_uv(w), with `supersample`^2 sub-pixel samples averaged when
the target is coarser than the source. The table depends only on (source projection and shape,
target projection and shape, supersample) and is built once (cached by `resampler`); a 600 x
600 angular map to a 512 x 256 lat-long map then costs one cv2.remap (a fraction of a
millisecond).

Data of 3 or 4 channels: OpenCV's remap has a much faster path for 4 channels, so an RGBA map
(say, radiance with the known mask as alpha, which then comes out as the known fraction)
converts about twice as fast as an RGB one.

Seams are the source projection's (`Projection.remap_pixels`, `remap_pad`): a lat-long source
wraps in azimuth (its first and last columns are neighbours, two wrapped columns padded on each
side), a cube source is read within each face (taps clamped to the face), a disk source
(angular, mirror ball) is clamped to the image. Target pixels outside the target's valid domain
are 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np

from .envmap import EnvMap
from .errors import InputError
from .projections import get_projection, pixel_centres_uv

__all__ = ["Resampler", "resample", "resampler"]


@dataclass(frozen=True, eq=False)
class Resampler:
    """A precomputed pull from one projection and shape to another.

    Build it with `resampler(source, source_shape, target, size, supersample)`; call it on an
    (H, W, 3) or (H, W, 4) float32 array of the source shape (or an EnvMap) to get the target
    array with as many channels: (H', W', C) float32, 0 outside the target's valid pixels.

    Attributes
    ----------
    source : str, the source projection's name.
    source_shape : tuple of int, (H, W) of the source maps it reads.
    target : str, the target projection's name.
    target_shape : tuple of int, (H', W') of the maps it gives.
    supersample : int, s: s x s sub-pixel samples averaged per target pixel.
    _maps : tuple of (map_x, map_y) float32 (H', W') arrays, one pair per sub-sample: the
        continuous source pixel coordinates `cv2.remap` reads (padding columns counted).
    _valid : (H', W') bool, read-only, the target projection's valid pixels.
    _pad : int, columns of wrapped padding added on each side of the source (`remap_pad`).
    """

    source: str
    source_shape: tuple[int, int]
    target: str
    target_shape: tuple[int, int]
    supersample: int
    _maps: tuple  # ((map_x, map_y) float32 per sub-sample)
    _valid: np.ndarray
    _pad: int     # columns of wrap padding added on each side of the source (remap_pad)

    def __call__(self, data) -> np.ndarray:
        if isinstance(data, EnvMap):
            if data.projection != self.source:
                raise InputError(f"this resampler reads {self.source} maps, got "
                                 f"{data.projection}")
            data = data.data
        data = np.asarray(data)
        if data.ndim != 3 or data.shape[2] not in (3, 4):
            raise InputError(f"expected an (H, W, 3) or (H, W, 4) map, got shape {data.shape}")
        if data.shape[:2] != self.source_shape:
            raise InputError(f"expected a {self.source} map of shape {self.source_shape}, got "
                             f"{data.shape[:2]}")
        src = np.ascontiguousarray(data, dtype=np.float32)
        if self._pad:
            src = np.concatenate([src[:, -self._pad:], src, src[:, :self._pad]], axis=1)
        out = None
        for map_x, map_y in self._maps:
            sample = cv2.remap(src, map_x, map_y, cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_REPLICATE)
            out = sample if out is None else cv2.add(out, sample)
        if len(self._maps) > 1:
            out *= np.float32(1.0 / len(self._maps))
        if not self._all_valid:
            out[~self._valid] = 0.0
        return out

    @property
    def _all_valid(self) -> bool:
        return bool(self._valid.all())

    def envmap(self, env: EnvMap) -> EnvMap:
        """Resample an EnvMap (its known mask is not carried).

        Parameters
        ----------
        env : EnvMap, a map of the `source` projection and `source_shape`.

        Returns
        -------
        EnvMap : float32 linear RGB in the `target` projection, `target_shape`.

        Raises
        ------
        InputError
            For a map of another projection or shape.
        """
        return EnvMap(self(env), self.target)


def _source_pixels(source, shape, dirs):
    """Continuous source pixel coordinates (x, y) of directions, the seams kept by the source's
    projection (`Projection.remap_pixels`), and the wrap padding they expect."""
    proj = get_projection(source)
    x, y = proj.remap_pixels(proj.direction_to_uv(dirs), *shape)
    return x.astype(np.float32), y.astype(np.float32), proj.remap_pad


@lru_cache(maxsize=16)
def resampler(source: str, source_shape: tuple[int, int], target: str, size: int,
              supersample: int = 1) -> Resampler:
    """The cached Resampler from a `source` map of `source_shape` to `target`, `size` pixels
    high (the face size for a cube).

    Parameters
    ----------
    source : str, the source projection's name.
    source_shape : tuple of int, (H, W) of the source maps (hashable: the cache key).
    target : str, the target projection's name.
    size : int, the target's size as `Projection.shape_for` takes it (a cube's face size).
    supersample : int, s >= 1: s x s sub-pixel samples per target pixel (use s > 1 where the
        target is coarser than the source).

    Returns
    -------
    Resampler : built once per argument tuple (an LRU cache of 16).

    Raises
    ------
    InputError
        For a size or supersample below 1.
    UsageError
        For an unknown projection name.
    """
    src = get_projection(source)
    dst = get_projection(target)
    if int(size) < 1 or int(supersample) < 1:
        raise InputError(f"size and supersample must be at least 1, got {size}, {supersample}")
    h, w = dst.shape_for(int(size))
    s = int(supersample)
    offsets = (np.arange(s) + 0.5) / s - 0.5
    base = pixel_centres_uv(h, w)
    centre_dirs, valid = dst.pixel_directions(h, w)  # the projection's own valid pixels
    maps = []
    pad = 0
    for dy in offsets:
        for dx in offsets:
            if s == 1:
                dirs = centre_dirs
            else:
                dirs, inside = dst.uv_to_direction(np.clip(base + np.array([dx / w, dy / h]),
                                                           0.0, 1.0))
                dirs = np.where(inside[..., None], dirs, centre_dirs)
            x, y, pad = _source_pixels(src.name, tuple(source_shape), dirs)
            maps.append((x, y))
    valid.setflags(write=False)
    return Resampler(src.name, tuple(source_shape), dst.name, (h, w), s, tuple(maps), valid,
                     pad)


def resample(env: EnvMap, projection: str, size: int, supersample: int = 1) -> EnvMap:
    """`env` in `projection`, `size` pixels high, by a cached bilinear pull (fast).

    Parameters
    ----------
    env : EnvMap, any projection (its known mask is not carried).
    projection : str, the target projection's name.
    size : int, the target's size as `Projection.shape_for` takes it (a cube's face size).
    supersample : int, s x s sub-pixel samples per target pixel.

    Returns
    -------
    EnvMap : float32 linear RGB in `projection`; 0 outside its valid pixels. Not area-correct
        (`EnvMap.convert` is); energy is kept only approximately.
    """
    return resampler(env.projection, env.shape, projection, int(size), int(supersample)
                     ).envmap(env)
