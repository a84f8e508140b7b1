"""Combining environment maps (paper section 6.3): several captures, or a capture and a fixed
map (a key light a designer adds), as one lighting.

    L(w) = sum_i weight_i L_i(R_y(yaw_i)^T w)

Each map is first turned by its yaw about +y (a light at +z moves toward +x, `EnvMap.rotated`)
in its own projection and resolution, then resampled area-correctly (`EnvMap.convert`) to the
common projection and size, so every map's energy is kept within a fraction of a percent; maps
already in the common projection and size are used as they are (no resampling: cheap enough to
run every frame). The result is an ordinary map: it filters like a capture.

Known masks: where every input already is in the common projection and size, the result's mask
is the AND of the inputs' masks (a direction is known only where every input that has a mask
saw it); resampled inputs count as fully known.

`load_envmap` reads a map file and infers its projection from its shape: 2:1 lat-long,
1:1 angular (or mirror ball, by `projection`), 1:6 a cube strip (faces stacked vertically in
camlight's order), 4:3 a horizontal cross (turned into a cube strip).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from ._checks import expect_type
from .envmap import EnvMap
from .errors import InputError, UsageError
from .filtering.reference import exact_maps
from .io import read_hdr_image
from .projections import cross_to_faces, faces_to_strip, get_projection
from .sh import sh_project_envmap

__all__ = ["INPUT_PROJECTIONS", "combine_maps", "filtered_maps", "infer_projection", "live_addition",
           "load_envmap"]

#: the projections a map file may be read as ("cross" is turned into "cube")
INPUT_PROJECTIONS = ("latlong", "angular", "mirrorball", "cube", "cross")
#: the projections told by their aspect, in the order tried (a 1:1 map is read as angular)
_INFERRED = ("latlong", "angular", "cube", "cross")


def infer_projection(height: int, width: int, projection: str | None = None) -> str:
    """The projection of an H x W map file: `projection` if given (checked), else by aspect.

    Parameters
    ----------
    height, width : the image's shape in pixels.
    projection : one of `INPUT_PROJECTIONS`, or None to infer it: 2:1 lat-long, 1:1 angular,
        1:6 cube strip, 4:3 horizontal cross (`Projection.fits`; the cross is the cube's layout).

    Returns
    -------
    str : the projection's name ("cross" for a horizontal cross).

    Raises
    ------
    UsageError
        For an unknown projection name.
    InputError
        For a shape that does not fit.
    """
    def fits(name: str) -> bool:
        if name == "cross":
            return 3 * width == 4 * height and height % 3 == 0
        return get_projection(name).fits(height, width)

    if projection is not None:
        if projection not in INPUT_PROJECTIONS:
            raise UsageError(f"unknown projection {projection!r}; expected one of: "
                             f"{', '.join(INPUT_PROJECTIONS)}")
        if not fits(projection):
            need = "4:3" if projection == "cross" else get_projection(projection).ratio_text
            raise InputError(f"a {projection} map is {need} (width:height), got {width}x{height}")
        return projection
    for name in _INFERRED:
        if fits(name):
            return name
    raise InputError(f"cannot tell the projection of a {width}x{height} map: expected 2:1 "
                     f"lat-long, 1:1 angular, 1:6 cube strip or 4:3 horizontal cross")


def load_envmap(path: str | os.PathLike, projection: str | None = None) -> EnvMap:
    """Read an .exr or .hdr environment map; the projection is inferred (see module docs).

    A folder is an estimate (what `camlight convert` and `camlight live` write): its filled
    full-sphere radiance, DIR/radiance.exr (lat-long), is the map.

    Parameters
    ----------
    path : str or os.PathLike, an .exr or .hdr file (linear RGB radiance), or an estimate
        folder.
    projection : str or None, one of `INPUT_PROJECTIONS`, or None to infer it from the aspect
        (`infer_projection`); a "cross" is turned into a cube strip.

    Returns
    -------
    EnvMap : float32 (H, W, 3) linear radiance, world frame, in the projection read (a cross
        becomes "cube", (6 N, N, 3)); no known mask.

    Raises
    ------
    InputError
        For a missing, unreadable or corrupt file, a folder without radiance.exr, or a shape
        that fits no projection.
    UsageError
        For an unknown projection, or one other than lat-long for an estimate folder.
    """
    if Path(path).is_dir():  # an estimate folder: outputs' reader
        from .outputs import read_estimate_radiance  # local: heavy (the sheet's figures stack)
        return read_estimate_radiance(path, projection)
    data = read_hdr_image(path)
    name = infer_projection(data.shape[0], data.shape[1], projection)
    if name == "cross":
        return EnvMap(faces_to_strip(cross_to_faces(data)), "cube")
    try:
        return EnvMap(data, name)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None


def combine_maps(maps: Sequence[EnvMap], weights: Sequence[float] | None = None,
                 yaws_rad: Sequence[float] | None = None, projection: str | None = None,
                 size: int | None = None, *,
                 progress: Callable[[int, int], None] | None = None) -> EnvMap:
    """Weighted sum of maps, each turned by its yaw, in one projection and size.

    Parameters
    ----------
    maps : environment maps of any projections and sizes (at least one).
    weights : one finite weight per map (default 1 each: the lights add up). A negative weight
        subtracts (a capture with a lamp on minus one with it off isolates the lamp); the sum
        is clamped at 0, radiance being non-negative.
    yaws_rad : one yaw per map, radians about +y (default 0).
    projection : the result's projection (default: the first map's).
    size : the result's height (a cube's face size; default: the first map's size when it is in
        `projection`, else the height it stands for, `Projection.nominal_height`: its own, a
        cube's 2 N).
    progress : called as progress(i, count) after the i-th map (1-based) is added.

    For live use (a capture combined with a fixed key-light map every frame) convert the fixed
    map once, ``fixed = combine_maps([key], [1], [yaw], "angular", n)``, then call
    ``combine_maps([capture, fixed], weights, None, "angular", n)``: no resampling, one
    multiply-add per pixel.

    Returns
    -------
    EnvMap : float32 (H, W, 3) linear radiance in `projection`, `size`, clamped at 0; its known
        mask the AND of the inputs' masks where every input already was in that projection and
        size, else None.

    Raises
    ------
    UsageError
        For no maps, a map that is not an EnvMap, weights or yaws of the wrong count or not
        finite, or a size below 1.
    """
    maps, weights, yaws_rad = _checked_terms(maps, weights, yaws_rad)
    first = maps[0]
    projection = first.projection if projection is None else projection
    size = _result_size(first, projection, size)
    total = None
    known = None
    for i, (envmap, weight, yaw) in enumerate(zip(maps, weights, yaws_rad), start=1):
        target = _target_shape(projection, size)
        if envmap.projection == projection and envmap.shape == target:
            turned = envmap.rotated(yaw) if yaw else envmap
            if yaw == 0 and envmap.known is not None:
                known = envmap.known if known is None else known & envmap.known
        else:
            turned = (envmap.rotated(yaw) if yaw else envmap).convert(projection, size)
        term = turned.data.astype(np.float64) * weight
        total = term if total is None else total + term
        if progress:
            progress(i, len(maps))
    return EnvMap(np.maximum(total, 0.0).astype(np.float32), projection, known)


def _checked_terms(maps, weights, yaws_rad) -> tuple[list, list[float], list[float]]:
    """combine_maps' maps, weights and yaws checked, as lists (weights 1 and yaws 0 where
    none are given)."""
    maps = list(maps)
    if not maps:
        raise UsageError("combine needs at least one map")
    for i, m in enumerate(maps):
        expect_type(m, EnvMap, f"maps[{i}]", "wrap an array as EnvMap(data, 'latlong') or read "
                    "a file with camlight.combine.load_envmap")
    count = len(maps)
    weights = [1.0] * count if weights is None else [float(w) for w in weights]
    yaws_rad = [0.0] * count if yaws_rad is None else [float(y) for y in yaws_rad]
    if len(weights) != count:
        raise UsageError(f"expected {count} weights (one per map), got {len(weights)}")
    if len(yaws_rad) != count:
        raise UsageError(f"expected {count} yaws (one per map), got {len(yaws_rad)}")
    if not all(math.isfinite(w) for w in weights + yaws_rad):
        raise UsageError("weights and yaws must be finite numbers")
    return maps, weights, yaws_rad


def _result_size(first: EnvMap, projection: str, size: int | None) -> int:
    """The result's size: `size`, else the first map's size, or the height it stands for in
    another projection."""
    if size is None:
        size = first.size if first.projection == projection else \
            first.proj.nominal_height(*first.shape)
    size = int(size)
    if size < 1:
        raise UsageError(f"size must be at least 1, got {size}")
    return size


def _target_shape(projection: str, size: int) -> tuple[int, int]:
    return get_projection(projection).shape_for(size)


def filtered_maps(envmap: EnvMap, output_size: int = 64, glossy_exponent: float = 32.0,
                  working_size: int = 128) -> tuple[np.ndarray, np.ndarray]:
    """Exact diffuse and glossy angular maps (N, N, 3) of a fully known map: the reference
    quadrature (filtering/reference.py) over the map resampled area-correctly to a
    2 `working_size` x `working_size` lat-long (energy kept; finer detail than the lobes need).

    Filtering is linear, so the filtered maps of a combination are the same combination of the
    filtered maps (tests/test_combine.py).

    Parameters
    ----------
    envmap : EnvMap, any projection, fully known (the mask is not used).
    output_size : int, N of the N x N angular maps.
    glossy_exponent : float, the normalized Phong exponent s of the glossy map.
    working_size : int, rows of the lat-long map the quadrature runs over (a lat-long map at
        most this high is taken as it is).

    Returns
    -------
    diffuse, glossy : (N, N, 3) angular maps, linear RGB (world frame, docs/conventions.md):
        D(n) indexed by the normal, G(r) by the reflected view direction.
    """
    work = envmap if envmap.projection == "latlong" and envmap.shape[0] <= working_size \
        else envmap.convert("latlong", working_size)
    return exact_maps(EnvMap(work.data, "latlong"), output_size, glossy_exponent)


def live_addition(maps: Sequence[EnvMap], weights: Sequence[float] | None = None,
                  yaws_rad: Sequence[float] | None = None, output_size: int = 64,
                  glossy_exponent: float = 32.0):
    """A hook for `camlight.live.run_live` that adds fixed maps (a key light the designer adds,
    a second capture) to every live estimate, weighted and turned.

    The combination is filtered once, exactly; each frame then costs one add per map pixel:
    since filtering is linear, filtered(capture + sum w_i M_i) = filtered(capture) +
    filtered(sum w_i M_i). The SH are added the same way. The weights are in the live
    estimate's units (the camera's exposure-scaled radiance).

    Parameters
    ----------
    maps : sequence of EnvMap, the fixed maps (any projections), combined with `combine_maps`
        into a 256 x 128 lat-long.
    weights : sequence of float or None, one per map (default 1 each).
    yaws_rad : sequence of float or None, one yaw per map, radians about +y (default 0).
    output_size : int, N of the live estimate's N x N diffuse and glossy maps.
    glossy_exponent : float, the live pipeline's Phong exponent.

    Returns
    -------
    callable : add(estimate) -> the `Estimate` with the filtered maps and the (9, 3) radiance
        SH added (sh_irradiance reset to None); raises UsageError for an estimate of another
        size. Its attribute ``radiance`` is the added lat-long radiance (EnvMap).
    """
    fixed = combine_maps(maps, weights, yaws_rad, "latlong", 128)
    diffuse, glossy = (m.astype(np.float32) for m in filtered_maps(fixed, output_size,
                                                                      glossy_exponent))
    sh = sh_project_envmap(fixed)

    def add(estimate):
        if estimate.diffuse.shape != diffuse.shape:
            raise UsageError(f"the added maps were filtered at {diffuse.shape[0]} px, the live "
                             f"estimate is {estimate.diffuse.shape[0]} px")
        return replace(estimate, diffuse=estimate.diffuse + diffuse,
                       glossy=estimate.glossy + glossy,
                       sh_radiance=estimate.sh_radiance + sh, sh_irradiance=None)

    add.radiance = fixed  # the added radiance itself (lat-long), for the filled radiance map
    return add
