"""The truth of the protocol and its metrics: the exact diffuse and glossy lobe maps of a
panorama (brute force over an area-correct lat-long copy, one operator a panorama size
kept) and the numbers an estimate is scored by (docs/evaluation.md).

The truth is the quantity `camlight.filtering.exact_maps` (the brute-force reference) defines,
computed here as one dense matrix per lat-long shape, so that many maps of one size (the
yaws of a panorama, the training set's copies) cost one product each and a whole-column yaw
is a roll. Its float32 row-normalized weights are not the reference's bits (float32 within
chunks, float64 across): the two agree to float32 rounding (about 1e-6 relative,
tests/test_evaluation.py), and neither calls the other, since either way some table's numbers
would change in their last bits."""

from __future__ import annotations

import math

import numpy as np

from .._cache import KeyedCache
from ..colour import luminance
from ..envmap import EnvMap
from ..errors import InputError
from ..filtering.kernels import lobe_kernel, output_directions
from ..projections import get_projection

__all__ = ["METRICS", "TRUTH_ROWS", "TruthOperator", "dominant_direction", "error_map",
           "exact_lobe_maps", "metrics", "truth_operator"]


#: rows of the lat-long copy the truth is computed on (256 x 128 pixels)
TRUTH_ROWS = 128
METRICS = ("si_rmse_diffuse", "rel_rmse_diffuse", "si_rmse_glossy", "rel_rmse_glossy",
           "light_angle_deg")


def _output_axes(output_size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Valid directions (K, 3) of the N x N angular output map (`output_directions` without
    its +z), its mask, solid angles (N, N)."""
    axes, valid = output_directions(output_size)
    return axes[:-1], valid, get_projection("angular").solid_angles(output_size, output_size)


class TruthOperator:
    """Exact lobe integrals of every lat-long map of one shape: two (K, S) matrices, built once
    (the brute-force reference's D and G, `filtering.exact_maps`, as a matrix).

    Row i of each holds lobe_kernel(n_i, w_j) / sum_j of it for the N x N angular output axes
    n_i and the lat-long pixel centres w_j (each pixel a point light of its solid angle). A yaw
    that is a whole number of pixel columns turns the lat-long map by rolling its columns
    (exact); any other yaw resamples it (EnvMap.rotated, bilinear).

    Parameters
    ----------
    shape : (H, W) of the lat-long maps it takes (the truth copy, 128 x 256 by default).
    output_size : N, the side of the angular output maps (pixels).
    glossy_exponent : s, the normalized Phong lobe's exponent of the glossy map (the diffuse
        map is the clamped cosine).
    """

    def __init__(self, shape: tuple[int, int], output_size: int = 64,
                 glossy_exponent: float = 32.0):
        self.shape, self.output_size = tuple(shape), int(output_size)
        axes, self.valid, _ = _output_axes(self.output_size)
        ll = get_projection("latlong")
        dirs, _ = ll.pixel_directions(*self.shape)
        omega = ll.solid_angles(*self.shape)
        self._w = []
        for exponent in (None, float(glossy_exponent)):
            w = lobe_kernel(axes, dirs.reshape(-1, 3), omega.ravel(), exponent)
            w /= np.maximum(w.sum(axis=1, keepdims=True), 1e-30)
            self._w.append(w)

    def maps(self, envmap: EnvMap, yaw_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(diffuse, glossy) N x N angular maps of `envmap` turned by `yaw_rad`.

        Parameters
        ----------
        envmap : a lat-long map of the operator's `shape`, linear RGB radiance.
        yaw_rad : the turn about world +y, radians (right-handed: a light at +z moves toward
            +x), as `EnvMap.rotated`.

        Returns
        -------
        diffuse, glossy : (N, N, 3) float32 angular maps in world frame (docs/conventions.md),
            linear RGB in the map's radiance units: D(n) indexed by the normal n, G(r) by the
            reflection direction r; pixels outside the disk 0.

        Raises
        ------
        InputError : `envmap` is not lat-long of the operator's shape.
        """
        if envmap.projection != "latlong" or envmap.shape != self.shape:
            raise InputError(f"expected a {self.shape} lat-long map, got {envmap.shape} "
                             f"{envmap.projection}")
        w = self.shape[1]
        shift = yaw_rad / (2 * math.pi) * w
        if abs(shift - round(shift)) < 1e-6:
            # turning by +yaw moves a light at +z toward +x, i.e. toward lower columns
            data = np.roll(envmap.data, -int(round(shift)), axis=1)
        else:
            data = envmap.rotated(yaw_rad).data
        return self.maps_many(data[None])[0]

    def maps_many(self, stacked: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """(diffuse, glossy) of many lat-long maps at once, in one product per lobe (the
        training set's turned copies).

        Parameters
        ----------
        stacked : (V, H, W, 3) lat-long maps of the operator's `shape`, linear RGB radiance,
            already turned as wanted.

        Returns
        -------
        list of (diffuse, glossy) : per map, (N, N, 3) float32 angular maps as `maps` gives
            them.

        Raises
        ------
        InputError : `stacked` is not (V, H, W, 3) of the operator's shape.
        """
        if stacked.ndim != 4 or stacked.shape[1:] != self.shape + (3,):
            raise InputError(f"expected (V, {self.shape[0]}, {self.shape[1]}, 3) lat-long maps, "
                             f"got {stacked.shape}")
        v = stacked.shape[0]
        values = np.ascontiguousarray(stacked.reshape(v, -1, 3).transpose(1, 0, 2)
                                      .reshape(-1, v * 3), dtype=np.float32)
        n = self.output_size
        out = []
        for w_ in self._w:
            res = (w_ @ values).reshape(-1, v, 3)
            maps = np.zeros((v, n, n, 3), dtype=np.float32)
            maps[:, self.valid] = res.transpose(1, 0, 2)
            out.append(maps)
        return list(zip(out[0], out[1]))


#: the last truth operator (one panorama size at a time, as the evaluation runs them)
_TRUTH_OPERATORS: KeyedCache = KeyedCache(maxsize=1)


def exact_lobe_maps(envmap: EnvMap, output_size: int = 64, glossy_exponent: float = 32.0,
                    yaw_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Exact (brute-force) diffuse and glossy N x N angular maps of the lat-long `envmap`
    turned by `yaw_rad` (see TruthOperator; the last operator is cached). Invalid pixels 0.

    At yaw 0 these are `filtering.exact_maps(envmap, ...)` to float32 rounding (the module
    docstring: the same integral, another arithmetic).

    Parameters
    ----------
    envmap : a lat-long map, linear RGB radiance (the truth copy: its size sets the cost,
        K x H W per lobe).
    output_size : N, the side of the angular output maps (pixels).
    glossy_exponent : s, the glossy lobe's Phong exponent.
    yaw_rad : the turn about world +y, radians (a light at +z moves toward +x).

    Returns
    -------
    diffuse, glossy : (N, N, 3) float32 world-frame angular maps, D(n) and G(r), linear RGB in
        the map's units, each lobe's weights normalized to sum 1.
    """
    return truth_operator(envmap.shape, output_size, glossy_exponent).maps(envmap, yaw_rad)


def truth_operator(shape: tuple[int, int], output_size: int = 64,
                   glossy_exponent: float = 32.0) -> TruthOperator:
    """The `TruthOperator` of lat-long maps of one shape, the last one kept (one panorama size
    at a time, as the evaluation and the training set use them).

    Parameters
    ----------
    shape : (H, W) of the lat-long maps.
    output_size : N, the side of the angular output maps (pixels).
    glossy_exponent : s, the glossy lobe's Phong exponent.

    Returns
    -------
    TruthOperator
    """
    key = (tuple(shape), int(output_size), float(glossy_exponent))
    return _TRUTH_OPERATORS.get(key, lambda: TruthOperator(shape, output_size, glossy_exponent))


def dominant_direction(diffuse: np.ndarray) -> np.ndarray:
    """normalize(sum Omega Y(n) n) over the whole sphere of an N x N angular diffuse map.

    Parameters
    ----------
    diffuse : (N, N, 3) angular diffuse map, linear RGB, world frame; pixels outside the disk
        are ignored.

    Returns
    -------
    numpy.ndarray : (3,) float64 unit world direction (+x right, +y up, +z toward the viewer),
        the first moment of the map's luminance; +z for a black map.
    """
    n = diffuse.shape[0]
    dirs, valid = get_projection("angular").pixel_directions(n, n)
    w = get_projection("angular").solid_angles(n, n) * luminance(diffuse) * valid
    v = np.einsum("hw,hwc->c", w, dirs)
    norm = np.linalg.norm(v)
    return v / norm if norm > 0 else np.array([0.0, 0.0, 1.0])


def metrics(est_diffuse, est_glossy, true_diffuse, true_glossy) -> dict[str, float]:
    """The metrics of the module docstring for one estimate against its truth.

    Parameters
    ----------
    est_diffuse, est_glossy : (N, N, 3) the estimate's angular diffuse and glossy maps, linear
        RGB, world frame.
    true_diffuse, true_glossy : (N, N, 3) the truth's, of the same N and exposure.

    Returns
    -------
    dict : `METRICS` -> float: ``si_rmse_diffuse``, ``rel_rmse_diffuse``, ``si_rmse_glossy``,
        ``rel_rmse_glossy`` (dimensionless ratios over the visible hemisphere n_z >= 0,
        solid-angle weighted) and ``light_angle_deg`` (degrees, in [0, 180]).
    """
    n = true_diffuse.shape[0]
    dirs, valid = get_projection("angular").pixel_directions(n, n)
    w = (get_projection("angular").solid_angles(n, n) * (valid & (dirs[..., 2] >= 0))).ravel()
    out = {}
    for name, est, true in (("diffuse", est_diffuse, true_diffuse),
                            ("glossy", est_glossy, true_glossy)):
        e = luminance(est).astype(np.float64).ravel()
        t = luminance(true).astype(np.float64).ravel()
        norm = math.sqrt(max(float(np.sum(w * t * t)), 1e-300))
        ee = float(np.sum(w * e * e))
        s = float(np.sum(w * e * t)) / ee if ee > 0 else 0.0
        out[f"si_rmse_{name}"] = math.sqrt(float(np.sum(w * (s * e - t) ** 2))) / norm
        out[f"rel_rmse_{name}"] = math.sqrt(float(np.sum(w * (e - t) ** 2))) / norm
    cos = float(np.clip(dominant_direction(est_diffuse) @ dominant_direction(true_diffuse), -1, 1))
    out["light_angle_deg"] = math.degrees(math.acos(cos))
    return out


def error_map(est: np.ndarray, true: np.ndarray) -> np.ndarray:
    """Per-pixel luminance error after the best scalar fit, relative to the truth's RMS: (N, N).

    The scale s and the RMS are those of `metrics` (solid-angle weighted over n_z >= 0); the
    map itself covers the whole disk.

    Parameters
    ----------
    est, true : (N, N, 3) angular maps (estimate, truth), linear RGB, world frame.

    Returns
    -------
    numpy.ndarray : (N, N) float32 (s Y_est - Y_true) / RMS(Y_true): positive where the
        estimate is too bright; 0 outside the disk.
    """
    n = true.shape[0]
    dirs, valid = get_projection("angular").pixel_directions(n, n)
    w = get_projection("angular").solid_angles(n, n) * (valid & (dirs[..., 2] >= 0))
    e, t = luminance(est).astype(np.float64), luminance(true).astype(np.float64)
    ee = float(np.sum(w * e * e))
    s = float(np.sum(w * e * t)) / ee if ee > 0 else 0.0
    rms = math.sqrt(max(float(np.sum(w * t * t) / max(np.sum(w), 1e-300)), 1e-300))
    return ((s * e - t) / rms * valid).astype(np.float32)
