"""Environment maps: radiance L(w) on the sphere in one projection, with a known mask.

Resampling pulls: for each output pixel, where on the source does it come from. When the output
is coarser than the source, each output pixel averages a grid of sub-pixel samples, enough of
them to see every source pixel it covers (area-correct downsampling); the energy sum L * Omega of
a map is kept within a fraction of a percent across conversions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ._checks import as_directions, as_image, radiance_clamped
from .colour import LUMA_WEIGHTS
from .errors import InputError
from .projections import Projection, get_projection

__all__ = ["EnvMap", "read_panorama", "rotation_y", "sample_image"]


def rotation_y(yaw_rad: float) -> np.ndarray:
    """Rotation about +y by `yaw_rad` (right-handed: +z turns toward +x).

    Parameters
    ----------
    yaw_rad : float, the angle in radians; positive turns +z toward +x (seen from +y,
        counter-clockwise).

    Returns
    -------
    numpy.ndarray : (3, 3) float64 rotation matrix R, acting on column vectors (R @ w), world
        frame.
    """
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=np.float64)


def sample_image(data: np.ndarray, projection: Projection, dirs: np.ndarray) -> np.ndarray:
    """Bilinear lookup of an image in `projection` at unit directions.

    Parameters
    ----------
    data : numpy.ndarray (H, W, C), a map in `projection` (float32 linear RGB for radiance).
    projection : Projection, the map's projection; taps clamp (or wrap) as its `clamp_pixel`
        does.
    dirs : numpy.ndarray (..., 3), unit directions, world frame.

    Returns
    -------
    numpy.ndarray : (..., C), the bilinear mix of the four texels around each direction, in
        `data`'s dtype (float32 for float32 maps).
    """
    h, w = data.shape[:2]
    uv = projection.direction_to_uv(dirs)
    x = uv[..., 0] * w - 0.5
    y = uv[..., 1] * h - 0.5
    x0, x1, y0, y1, fx, fy = projection.clamp_pixel(x, y, h, w)
    fx = fx[..., None].astype(np.float32)
    fy = fy[..., None].astype(np.float32)
    top = data[y0, x0] * (1 - fx) + data[y0, x1] * fx
    bottom = data[y1, x0] * (1 - fx) + data[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


@dataclass(frozen=True, eq=False)
class EnvMap:
    """Incoming radiance L(w), float32 linear RGB (H, W, 3), in a named projection.

    `known` (H, W) is True where the radiance was observed; None means everything is known.

    Parameters
    ----------
    data : array_like (H, W, 3), linear RGB radiance, stored as float32 (a grey (H, W) is
        repeated to three channels, a fourth channel dropped); the shape must be a map of
        `projection` (`Projection.fits`).
    projection : str, a registered projection's name ("latlong", "angular", "cube",
        "mirrorball"); directions are world frame (docs/conventions.md).
    known : array_like (H, W) of bool, or None, where the radiance was observed.

    Raises
    ------
    InputError
        For data that is not an (H, W, 3) finite image of the projection's shape, or a mask
        of another shape.
    UsageError
        For an unknown projection name.
    """

    data: np.ndarray
    projection: str = "latlong"
    known: np.ndarray | None = field(default=None)

    def __post_init__(self) -> None:
        data = as_image(self.data, "environment map", min_size=1)
        proj = get_projection(self.projection)
        h, w = data.shape[:2]
        expected = proj.shape_for(proj.size_of(h, w))
        if (h, w) != expected:
            raise InputError(f"a {proj.name} map of height {h} must be {expected[1]} wide "
                             f"({proj.shape_note}), got {w}x{h}")
        object.__setattr__(self, "data", data)
        if self.known is not None:
            known = np.asarray(self.known, dtype=bool)
            if known.shape != (h, w):
                raise InputError(f"known mask: expected shape {(h, w)}, got {known.shape}")
            object.__setattr__(self, "known", known)

    @property
    def proj(self) -> Projection:
        """The `Projection` object named by `projection`."""
        return get_projection(self.projection)

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W): rows and columns of the map."""
        return self.data.shape[:2]

    @property
    def size(self) -> int:
        """The map's size as `convert` and `Projection.shape_for` take it: its height (a cube's
        face size)."""
        return self.proj.size_of(*self.shape)

    def write(self, path) -> "pathlib.Path":
        """Save the map's radiance as a linear .exr (float32, exact) or .hdr (RGBE, about 1%
        per channel), atomically (`camlight.io.write_hdr_image`). The projection is not stored
        in the file: `EnvMap.read(path, projection)` names it again; `known` is not saved.

        Parameters
        ----------
        path : str or os.PathLike, the file; its extension (.exr or .hdr) picks the format.

        Returns
        -------
        pathlib.Path : `path`.

        Raises
        ------
        UsageError
            For another extension.
        InputError
            When the file cannot be written (nothing is left half-written).

        Examples
        --------
        >>> import tempfile, numpy as np
        >>> from camlight import EnvMap
        >>> m = EnvMap(np.full((8, 16, 3), 0.5, np.float32))
        >>> with tempfile.TemporaryDirectory() as tmp:
        ...     back = EnvMap.read(m.write(f"{tmp}/room.exr"))
        >>> bool(np.array_equal(back.data, m.data)), back.projection
        (True, 'latlong')
        """
        from .io import write_hdr_image  # local: file I/O, which the export maths never reach

        return write_hdr_image(path, self.data)

    @classmethod
    def read(cls, path, projection: str = "latlong") -> "EnvMap":
        """A map read from a linear .exr or .hdr file (negative values clamped to 0).

        Parameters
        ----------
        path : str or os.PathLike, the .exr or .hdr file.
        projection : the map's projection (the file does not say it; default "latlong").

        Returns
        -------
        EnvMap

        Raises
        ------
        InputError
            For a missing or unreadable file, or an image that is not a map of `projection`.
        """
        from .io import read_hdr_image  # local: file I/O, which the export maths never reach

        return cls(read_hdr_image(path), projection)

    def directions(self) -> tuple[np.ndarray, np.ndarray]:
        """Directions of every pixel centre and the valid mask.

        Returns
        -------
        dirs : (H, W, 3) float64 unit directions, world frame.
        valid : (H, W) bool, the pixels that lie on the map (the disk of a disk projection).
        """
        return self.proj.pixel_directions(*self.shape)

    def solid_angles(self) -> np.ndarray:
        """Solid angle of every pixel.

        Returns
        -------
        numpy.ndarray : (H, W) float64, steradians; 0 outside the valid pixels; sums to 4 pi.
        """
        return self.proj.solid_angles(*self.shape)

    def energy(self) -> np.ndarray:
        """Sum over pixels of L * Omega, per channel (the integral of L over the sphere).

        Returns
        -------
        numpy.ndarray : (3,) float64, RGB, radiance times steradians (4 pi L0 for a constant
            L0). The `known` mask is not applied.
        """
        omega = self.solid_angles()
        return np.einsum("hw,hwc->c", omega, self.data.astype(np.float64))

    def sample(self, dirs) -> np.ndarray:
        """Bilinear radiance at unit world directions.

        Parameters
        ----------
        dirs : array_like (..., 3), unit directions, world frame.

        Returns
        -------
        numpy.ndarray : (..., 3) float32 linear RGB radiance.
        """
        return sample_image(self.data, self.proj, as_directions(dirs))

    def rotated(self, yaw_rad: float) -> "EnvMap":
        """The same lighting turned about +y by `yaw_rad` (a light at +z moves toward +x).

        Parameters
        ----------
        yaw_rad : float, radians, as `rotation_y` takes it.

        Returns
        -------
        EnvMap : a map of the same projection and shape, float32, pulled bilinearly; 0 outside
            the valid pixels; no known mask. `self` when `yaw_rad` is 0.
        """
        if yaw_rad == 0:
            return self
        dirs, valid = self.directions()
        source = dirs @ rotation_y(yaw_rad)  # R^T w: where the turned map's light came from
        data = np.where(valid[..., None], self.sample(source), 0.0).astype(np.float32)
        return EnvMap(data, self.projection)

    def scaled(self, factor: float) -> "EnvMap":
        """The map with its radiance multiplied by `factor`.

        Parameters
        ----------
        factor : float, the scale (unitless).

        Returns
        -------
        EnvMap : float32 data times `factor`; the projection and known mask kept.
        """
        return replace(self, data=(self.data * np.float32(factor)).astype(np.float32))

    def as_projection(self, projection: str, size: int | None = None, *,
                      progress=None) -> "EnvMap":
        """This map when it already is in `projection` and of `size`, else `convert`.

        Parameters
        ----------
        projection : a registered projection's name.
        size : the size wanted, as `Projection.shape_for` takes it (a cube's face size); None
            takes the map as it is when it is in `projection`, else `convert`'s default.
        progress : as for `convert`.

        Returns
        -------
        EnvMap : `self` (the same object, no copy) or the area-correct conversion.
        """
        target = get_projection(projection)
        if self.projection == target.name and size in (None, self.size):
            return self
        return self.convert(projection, size, progress=progress)

    def convert(self, projection: str, size: int | None = None, *,
                progress=None) -> "EnvMap":
        """Resample into `projection`, `size` pixels high (the face size for a cube).

        Parameters
        ----------
        projection : a registered projection's name.
        size : the output's size as `Projection.shape_for` takes it (default: the height this
            map stands for, `Projection.nominal_height` (a cube of faces N: 2 N rows), as the
            target reads it, `Projection.size_for_height` (a cube's faces: half of it)).
        progress : None, or called (done, total) as the conversion goes (a large map finer
            than its source takes tens of seconds): after the push, then per row of pulled
            sub-samples.

        Returns
        -------
        EnvMap : float32 (H, W, 3) linear radiance in `projection`; no known mask; 0 outside
        the projection's valid pixels.

        Notes
        -----
        Area-correct in both directions: every source pixel, split into sub-pixels, is pushed
        into the output pixels around it (bilinear splatting), weighted by its solid angle, so that an output
        pixel coarser than the source gets the solid-angle-weighted mean of all it covers and
        energy is kept (a small sun keeps its power). Output pixels finer than the source (too
        few sub-pixels landed) are pulled instead: 8 x 8 bilinear sub-samples of the source.
        """
        target = get_projection(projection)
        if size is None:  # the resolution the map stands for (a cube's 2 N rows), in `target`
            size = target.size_for_height(self.proj.nominal_height(*self.shape[:2]))
        if int(size) < 1:
            raise InputError(f"size must be at least 1, got {size}")
        h, w = target.shape_for(int(size))
        sums, weights, counts = _push(self, target, h, w)
        out = sums / np.maximum(weights, 1e-300)[..., None]
        dirs, valid = target.pixel_directions(h, w)
        pull = valid & (counts < _MIN_PUSHED)
        steps = 1 + (_PULL_SUBSAMPLES if np.any(pull) else 0)
        if progress is not None:
            progress(1, steps)
        if np.any(pull):
            rows, cols = np.nonzero(pull)
            out[rows, cols] = _pull(self, target, h, w, rows, cols, progress=None if
                                    progress is None else lambda i: progress(1 + i, steps))
        out[~valid] = 0.0
        return EnvMap(out.astype(np.float32), target.name)


#: Output pixels that receive fewer source sub-pixels than this are pulled instead of pushed.
_MIN_PUSHED = 16


def _push(source: EnvMap, target: Projection, h: int, w: int):
    """Sums of L * Omega, of Omega, and counts of the source sub-pixels landing in each pixel."""
    sh, sw = source.shape
    k = 4 if sh * sw <= 600_000 else 2 if sh * sw <= 2_500_000 else 1
    src_omega = source.solid_angles().ravel() / (k * k)
    src_data = source.data.reshape(-1, 3).astype(np.float64)
    keep = src_omega > 0
    if source.known is not None:
        keep &= source.known.ravel()
    idx_src = np.nonzero(keep)[0]
    sums = np.zeros((h * w, 3))
    weights = np.zeros(h * w)
    counts = np.zeros(h * w)
    offsets = (np.arange(k) + 0.5) / k - 0.5
    rows_src, cols_src = np.divmod(idx_src, sw)
    for dy in offsets:
        for dx in offsets:
            uv = np.stack([(cols_src + 0.5 + dx) / sw, (rows_src + 0.5 + dy) / sh], axis=-1)
            dirs, ok = source.proj.uv_to_direction(uv)
            t_uv = target.direction_to_uv(dirs)
            x0, x1, y0, y1, fx, fy = target.clamp_pixel(t_uv[:, 0] * w - 0.5, t_uv[:, 1] * h - 0.5,
                                                        h, w)
            # Bilinear (tent) splatting: the coverage each output pixel receives varies smoothly,
            # so that a small bright source keeps its energy wherever it lands.
            for tx, ty, wt_tap in ((x0, y0, (1 - fx) * (1 - fy)), (x1, y0, fx * (1 - fy)),
                                   (x0, y1, (1 - fx) * fy), (x1, y1, fx * fy)):
                t_idx = ty * w + tx
                wt = src_omega[idx_src] * ok * wt_tap
                weights += np.bincount(t_idx, wt, minlength=h * w)
                counts += np.bincount(t_idx, ok * wt_tap, minlength=h * w)
                for c in range(3):
                    sums[:, c] += np.bincount(t_idx, wt * src_data[idx_src, c], minlength=h * w)
    return sums.reshape(h, w, 3), weights.reshape(h, w), counts.reshape(h, w)


#: the pull's sub-samples per pixel side
_PULL_SUBSAMPLES = 8


def _pull(source: EnvMap, target: Projection, h: int, w: int, rows, cols,
          s: int = _PULL_SUBSAMPLES, progress=None):
    """Mean of s x s bilinear sub-samples of the source in the given output pixels;
    `progress(i)` after each of the s rows of sub-samples."""
    acc = np.zeros((rows.size, 3))
    count = np.zeros(rows.size)
    offsets = (np.arange(s) + 0.5) / s - 0.5
    kernel = _compiled_pull() if (target.name, source.projection) == ("cube", "latlong") \
        and rows.size * s * s >= _COMPILED_PULL_MIN_SAMPLES else None
    for i, dy in enumerate(offsets):
        if kernel is not None:  # all s sub-samples of this row in one compiled pass
            kernel(source.data, rows, cols, w, float(dy), offsets, acc, count)
            if progress is not None:
                progress(i + 1)
            continue
        for dx in offsets:
            uv = np.stack([(cols + 0.5 + dx) / w, (rows + 0.5 + dy) / h], axis=-1)
            dirs, ok = target.uv_to_direction(uv)
            acc += np.where(ok[:, None], source.sample(dirs), 0.0)
            count += ok
        if progress is not None:
            progress(i + 1)
    empty = count == 0  # a rim pixel that only grazes a disk: its centre's (clamped) direction
    if np.any(empty):
        dirs, _ = target.pixel_directions(h, w)
        acc[empty] = source.sample(dirs[rows[empty], cols[empty]])
        count[empty] = 1
    return acc / count[:, None]


def read_panorama(path, *, exact_ratio: bool = False) -> EnvMap:
    """A lat-long panorama from an .exr or .hdr file, checked: the one panorama loader (its
    pixels read by `camlight.io.read_hdr_image`).

    Parameters
    ----------
    path : str or os.PathLike, the file.
    exact_ratio : refuse anything but width = 2 x height (what the simulated webcam's turning
        and the bench's resampling assume); otherwise 1.5 to 2.5 is read as lat-long.

    Returns
    -------
    EnvMap : "latlong", linear RGB float32 (H, W, 3) (docs/conventions.md: centre +z).

    Raises
    ------
    InputError
        For an unreadable or corrupt file, a shape that is not a panorama (or smaller than 8
        rows), a panorama black everywhere, negative radiance (beyond a lossy EXR's small
        negatives, which are clamped) or values above MAX_RADIANCE.
    """
    from pathlib import Path

    from .io import read_hdr_image  # local: file I/O, which the export maths never reach

    path = Path(path)
    try:
        data = read_hdr_image(path, clamp_negative=False)
    except InputError:
        raise
    except Exception as exc:  # a corrupt file: the readers' own errors vary by format
        raise InputError(f"{path}: cannot read as an HDR image ({exc})") from None
    data = radiance_clamped(data, str(path))
    h, w = data.shape[:2]
    if exact_ratio and w != 2 * h:
        raise InputError(f"{path}: {w}x{h} is not a 2:1 lat-long panorama (expected width = "
                         f"2 x height)")
    if not 1.5 <= w / h <= 2.5 or h < 8:
        raise InputError(f"{path}: {w}x{h} is not a lat-long panorama (expected width = 2 x height)")
    if not np.any(data @ LUMA_WEIGHTS > 0):
        raise InputError(f"{path}: the panorama is black everywhere")
    return EnvMap(data, "latlong")


# -- the pull of a lat-long map into cube faces, compiled ---------------------------------------
# `camlight export --format cube-faces --size 256` of a 256 x 128 map pulls every output pixel
# (each is finer than the source): 6 x 256^2 pixels x 64 sub-samples, about 70 s in numpy on
# arrays of (P, 3); compiled, one loop over the pixels on every core. The kernel below is the
# numpy path's arithmetic written out for this pair (Cube.uv_to_direction,
# LatLong.direction_to_uv and clamp_pixel, sample_image's float32 blend, the float64 sums):
# the same floats up to the last bits of arctan2 / arcsin (libm's against numpy's; bit for bit
# on the maps measured), tests/test_envmap.py compares the two.

_PULL_KERNEL: list = []
#: sub-samples from which the compiled pull is worth loading numba (about a second of CPU):
#: fewer take the numpy path a fraction of a second
_COMPILED_PULL_MIN_SAMPLES = 1 << 21
#: range() in plain Python; numba's parallel range once numba is loaded (`_compiled_pull`)
_prange = range


def _compiled_pull():
    """The compiled cube-from-lat-long pull (numba, ``camlight[fast]``), or None without
    numba or with CAMLIGHT_NO_NUMBA=1 (the numpy path then runs). Compiled on first use and
    cached on disk by numba."""
    if not _PULL_KERNEL:
        # the export maths import envmap and touch no file or environment (tests/test_export.py)
        from ._numba import compile_pass  # local: it reads the environment

        _PULL_KERNEL.append(compile_pass(_pull_cube_from_latlong, parallel=True,
                                         prange_name="_prange"))  # the loop over pixels
    return _PULL_KERNEL[0]


#: Cube's face table (projections/cube.py `_FACES`), as arrays for the kernel: per face the
#: major axis and its sign, then the axes and signs of s and t
_CUBE_AXES = np.array([[0, 2, 1], [0, 2, 1], [1, 0, 2], [1, 0, 2], [2, 0, 1], [2, 0, 1]],
                      dtype=np.int64)
_CUBE_SIGNS = np.array([[1, -1, -1], [-1, 1, -1], [1, 1, 1], [-1, 1, -1], [1, 1, -1],
                        [-1, -1, -1]], dtype=np.float64)


def _pull_cube_from_latlong(data, rows, cols, n, dy, offsets, acc,
                            count):  # pragma: no cover - numba; tested against numpy
    """One row `dy` of sub-samples: for each output pixel (rows[p], cols[p]) of a cube of
    faces `n` (6 n x n) and each dx in `offsets`, the bilinear value of the lat-long `data`
    (H, W, 3) float32 at the sub-sample's direction, added to acc[p] (float64); count[p] += 1
    per sub-sample (every cube sub-sample is valid)."""
    h_src, w_src = data.shape[0], data.shape[1]
    axes, signs = _CUBE_AXES, _CUBE_SIGNS
    two_pi = 2.0 * np.pi
    one = np.float32(1.0)
    for p in _prange(rows.shape[0]):  # each pixel's sums alone: the same floats on any core
        v = (rows[p] + 0.5 + dy) / (6 * n)
        fv = v * 6.0
        face = min(max(int(np.floor(fv)), 0), 5)
        tc = 2.0 * (fv - face) - 1.0
        for k in range(offsets.shape[0]):
            sc = 2.0 * ((cols[p] + 0.5 + offsets[k]) / n) - 1.0
            # face_st_to_direction: the major axis's sign, the signed s and t on their axes
            m, a, b = signs[face, 0], signs[face, 1] * sc, signs[face, 2] * tc
            x = m if axes[face, 0] == 0 else (a if axes[face, 1] == 0 else b)
            y = m if axes[face, 0] == 1 else (a if axes[face, 1] == 1 else b)
            z = m if axes[face, 0] == 2 else (a if axes[face, 1] == 2 else b)
            norm = np.sqrt(x * x + y * y + z * z)
            x, y, z = x / norm, y / norm, z / norm
            phi = np.arctan2(-x, z)
            e = np.arcsin(min(max(y, -1.0), 1.0))
            px = (phi / two_pi + 0.5) * w_src - 0.5
            py = (0.5 - e / np.pi) * h_src - 0.5
            x0f, y0f = np.floor(px), np.floor(py)
            fx, fy = np.float32(px - x0f), np.float32(py - y0f)
            x0, y0 = int(x0f), int(y0f)
            x1 = (x0 + 1) % w_src
            x0 = x0 % w_src
            y1 = min(max(y0 + 1, 0), h_src - 1)
            y0 = min(max(y0, 0), h_src - 1)
            for c in range(3):
                top = data[y0, x0, c] * (one - fx) + data[y0, x1, c] * fx
                bottom = data[y1, x0, c] * (one - fx) + data[y1, x1, c] * fx
                acc[p, c] += top * (one - fy) + bottom * fy
            count[p] += 1.0
