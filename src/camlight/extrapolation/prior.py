"""The learned prior: `LightingPrior`, the linear model from the frame's nine features to the
SH of the unseen lighting's luminance (how it was made: docs/evaluation.md), the features
themselves, and its file beside it (a compressed .npz: `read_prior`, `write_prior`, and the
package's `shipped_prior`).
"""

from __future__ import annotations

import math
import os
import zipfile
import zlib
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import BinaryIO

import numpy as np

from ..colour import LUMA_WEIGHTS
from ..errors import InputError
from ..io import PRIOR_FILE, atomic_write, check_readable, data_file
from .seen import Seen, SeenGeometry, _geometry_of

__all__ = [
    "LightingPrior",
    "frame_features",
    "read_prior",
    "sample_features",
    "shipped_prior",
    "write_prior",
]

#: luminance weights (camlight.colour), in float64 for the features' sums
LUMINANCE_WEIGHTS = LUMA_WEIGHTS.astype(np.float64)
LUMINANCE_WEIGHTS_32 = LUMA_WEIGHTS.astype(np.float32)


#: the ``prior`` mode's fill is at least this fraction of the seen mean RGB
PRIOR_FLOOR = 0.1

#: features of :func:`frame_features`, in order
FEATURES = ("one", "u", "v", "uu", "vv", "uv", "log_contrast", "log_u", "log_v")


def sample_features(seen: Seen) -> tuple[float, np.ndarray, np.ndarray]:
    """(mu, mean RGB (3,), features (9,)) of the seen samples of a frame.

    With Y the luminance, Omega the solid angle and E[.] the Omega-weighted mean over the seen
    directions, u = (w_x - E[w_x]) / sd(w_x) and v = (w_y - E[w_y]) / sd(w_y) are the seen
    directions' standardized horizontal and vertical coordinates (so the features do not depend
    on the aperture or resolution), mu = E[Y], l = log(max(Y, 1e-4 mu)), and the features are
    1, E[Y u]/mu, E[Y v]/mu, E[Y u^2]/mu - 1, E[Y v^2]/mu - 1, E[Y u v]/mu - E[u v],
    log(E[Y^2]/mu^2), E[(l - E[l]) u], E[(l - E[l]) v]: where in the frame the light is (in
    linear and in log terms), and how peaked it is. All are unchanged when the frame is scaled.

    Parameters
    ----------
    seen : the frame's seen samples.

    Returns
    -------
    mu : E[Y], the seen mean luminance (0 when nothing is seen or everything is black).
    mean_rgb : (3,) E[rgb], linear RGB.
    f : (9,) the features, in the order of `FEATURES` (1 then zeros when mu is 0).
    """
    nf = len(FEATURES)
    none = np.array([1.0] + [0.0] * (nf - 1))
    geo = seen.geometry.memo("features", lambda: _feature_geometry(seen.geometry))
    if geo is None:
        return 0.0, np.zeros(3), none
    bw, uv, eu, ev = geo
    # two small float32 matrix products over the samples carry every sum: bw holds the rows
    # w, w u, w v, w u^2, w v^2, w u v (w the normalized solid angles). (Matrix-matrix products
    # only: OpenBLAS runs a matrix-vector or dot product over this many samples on its threads,
    # which costs milliseconds a frame when the cores are busy.)
    rgb = seen.radiance
    sums = (bw @ rgb).astype(np.float64)  # (6, 3): E[rgb], E[rgb u], ...
    mean_rgb = sums[0]
    mu = float(mean_rgb @ LUMINANCE_WEIGHTS)
    if mu <= 0:
        return 0.0, mean_rgb, none
    m = sums[1:] @ LUMINANCE_WEIGHTS / mu  # E[Y u]/mu, E[Y v]/mu, E[Y u^2]/mu, ...
    yn = rgb @ LUMINANCE_WEIGHTS_32
    yn *= np.float32(1.0 / mu)
    z = np.empty((2, yn.size), np.float32)
    np.multiply(yn, yn, out=z[0])
    np.log(np.maximum(yn, np.float32(1e-4), out=yn), out=z[1])
    t = (bw[:3] @ z.T).astype(np.float64)  # E[yn^2], E[l]; E[l u], E[l v]
    e_l = t[0, 1]
    f = np.array([1.0, m[0], m[1], m[2] - 1.0, m[3] - 1.0, m[4] - uv,
                  math.log(max(t[0, 0], 1e-12)), t[1, 1] - e_l * eu, t[2, 1] - e_l * ev])
    return mu, mean_rgb, f


def frame_features(angular_rgb: np.ndarray, known: np.ndarray
                   ) -> tuple[float, np.ndarray, np.ndarray]:
    """:func:`sample_features` of the seen pixels of an angular map (M, M, 3).

    Parameters
    ----------
    angular_rgb : (M, M, 3) linear RGB angular map.
    known : (M, M) bool, its known mask.

    Returns
    -------
    mu, mean_rgb, f : as `sample_features`: the seen mean luminance, (3,) mean RGB, (9,)
        features.
    """
    return sample_features(Seen.from_map(_geometry_of(known), angular_rgb))


def _feature_geometry(geo: SeenGeometry):
    """The rows w, w u, w v, w u^2, w v^2, w u v (6, n) of the seen samples (w their normalized
    solid angles, u and v their standardized coordinates), and E[u v], E[u], E[v]."""
    if not geo.size:
        return None
    w = geo.solid_angles.astype(np.float64)
    w /= w.sum()
    d = geo.directions.astype(np.float64)
    u = d[:, 0] - w @ d[:, 0]
    v = d[:, 1] - w @ d[:, 1]
    u /= max(math.sqrt(w @ (u * u)), 1e-9)
    v /= max(math.sqrt(w @ (v * v)), 1e-9)
    bw = np.stack([w, w * u, w * v, w * u * u, w * v * v, w * u * v]).astype(np.float32)
    return bw, float(w @ (u * v)), float(w @ u), float(w @ v)


@dataclass(frozen=True, eq=False)
class LightingPrior:
    """t = W f: the order-2 SH luminance of the whole sphere, in units of the seen mean mu,
    from the frame's features; W is (9, F).

    It keeps the sufficient statistics of every training frame (`stats`, see
    camlight.evaluation.fit_prior) and the panorama each came from, so that a panorama it was
    fitted on can be scored by the model refitted without it (leave-one-out): `without(i)`.
    Fitting minimizes the scale-invariant error of the final diffuse map over the visible
    hemisphere, sum_i min_s_i ||s_i y_i(W) - t_i||^2 / ||t_i||^2, by alternating: solve W for
    fixed scales s_i (a ridge least squares), then set each s_i to its best fit, `iters` times.
    Its file is read and written beside it (read_prior, write_prior, shipped_prior); `to_arrays` and
    `from_arrays` are the model as named arrays.

    Attributes
    ----------
    weights : (9, F) W, F = len(FEATURES): SH coefficients (three.js order) per feature.
    ridge : the ridge strength, relative to the mean diagonal of the normal matrix.
    iters : the alternations of the fit.
    names, digests : the training panoramas' names and content digests, in panorama order.
    stats : per training frame, arrays keyed ``panorama`` (its index), ``a``, ``gy``, ``gs``,
        ``tt``, ``ts``, ``ss`` (see `solve`); None for a model without them (no `without`).
    """

    weights: np.ndarray
    ridge: float = 1e-2
    iters: int = 3
    names: tuple[str, ...] = ()
    digests: tuple[str, ...] = ()
    stats: dict | None = None  # per training frame: panorama, a, gy, gs, tt, ts, ss

    def predict(self, angular_rgb: np.ndarray, known: np.ndarray) -> np.ndarray:
        """(9, 3) radiance SH of the fill F for the frame an angular map (M, M, 3) holds.

        Parameters
        ----------
        angular_rgb : (M, M, 3) linear RGB angular map of the frame.
        known : (M, M) bool, its known mask.

        Returns
        -------
        numpy.ndarray : (9, 3) float32 radiance SH (three.js order, world frame), linear RGB.
        """
        return self.coefficients(*frame_features(angular_rgb, known))

    def coefficients(self, mu: float, mean_rgb: np.ndarray, f: np.ndarray) -> np.ndarray:
        """(9, 3) radiance SH of F from the frame's features (frame_features):
        mu t c_rgb with t = W f and c_rgb = mean_rgb / mu.

        Parameters
        ----------
        mu : the seen mean luminance.
        mean_rgb : (3,) the seen mean linear RGB.
        f : (F,) the features.

        Returns
        -------
        numpy.ndarray : (9, 3) float32 radiance SH, linear RGB; zeros when mu <= 0.
        """
        if mu <= 0:
            return np.zeros((9, 3), dtype=np.float32)
        t = self.weights @ f
        chroma = mean_rgb / mu
        return (mu * t[:, None] * chroma[None, :]).astype(np.float32)

    def without(self, index: int) -> "LightingPrior":
        """The model refitted on every panorama but number `index` (same ridge, iterations).

        Parameters
        ----------
        index : the panorama's position in `names`.

        Returns
        -------
        LightingPrior : fitted on the other panoramas' frames (their indices renumbered).

        Raises
        ------
        InputError
            If the model keeps no training statistics.
        """
        if self.stats is None:
            raise InputError("this prior has no training statistics to refit")
        keep = self.stats["panorama"] != index
        stats = {k: v[keep] for k, v in self.stats.items()}
        names = tuple(n for i, n in enumerate(self.names) if i != index)
        digests = tuple(n for i, n in enumerate(self.digests) if i != index)
        stats["panorama"] = np.searchsorted(np.delete(np.arange(len(self.names)), index),
                                            stats["panorama"])
        return LightingPrior.solve(stats, self.ridge, self.iters, names, digests)

    @classmethod
    def solve(cls, stats: dict, ridge: float = 1e-2, iters: int = 3, names=(), digests=()
              ) -> "LightingPrior":
        """Fit W from per-frame statistics: with X_i the frame's design matrix (the fill's
        contribution per weight), w the visible-hemisphere solid angles, t_i the truth and
        y_s,i the seen part: a = X^T w X / ||t||^2, gy = X^T w t / ||t||^2,
        gs = X^T w y_s / ||t||^2, tt = 1, ts = <t, y_s>_w / ||t||^2, ss = <y_s, y_s>_w / ||t||^2.

        Parameters
        ----------
        stats : per-frame arrays keyed ``a`` (S, K, K), ``gy``, ``gs`` (S, K), ``ts``, ``ss``
            (S,), and ``panorama`` (S,), kept in the model; K = 9 F.
        ridge : the ridge strength, relative to the mean diagonal of the normal matrix.
        iters : the alternations of W and the scales after the first solve.
        names, digests : the training panoramas' names and digests, kept in the model.

        Returns
        -------
        LightingPrior : W (9, F) and what it was fitted from.
        """
        a, gy, gs = stats["a"].astype(np.float64), stats["gy"].astype(np.float64), \
            stats["gs"].astype(np.float64)
        ts, ss = stats["ts"].astype(np.float64), stats["ss"].astype(np.float64)
        k = a.shape[1]
        scale = np.ones(a.shape[0])
        for it in range(int(iters) + 1):
            s2 = scale ** 2
            big_a = np.einsum("i,ijk->jk", s2, a)
            big_b = np.einsum("i,ij->j", scale, gy) - np.einsum("i,ij->j", s2, gs)
            x = np.linalg.solve(big_a + ridge * np.trace(big_a) / k * np.eye(k), big_b)
            # best scale of each frame's final map e = y_s + X x: <e, t> / <e, e>
            et = ts + gy @ x
            ee = ss + 2 * (gs @ x) + np.einsum("j,ijk,k->i", x, a, x)
            scale = np.where(ee > 0, et / np.maximum(ee, 1e-30), 1.0)
        return cls(x.reshape(9, -1), float(ridge), int(iters), tuple(names), tuple(digests),
                   stats)

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The model as named arrays, the inverse of `from_arrays` (what
        `write_prior` stores).

        Returns
        -------
        dict of str to numpy.ndarray : ``weights`` (9, F), ``ridge`` and ``iters`` (0-d),
            ``names`` and ``digests`` (str, one per panorama), ``features`` (the names of
            `FEATURES` it was fitted for) and ``stats_<key>`` for each training statistic.
        """
        return {"weights": self.weights, "ridge": np.asarray(self.ridge),
                "iters": np.asarray(self.iters), "names": np.array(self.names),
                "digests": np.array(self.digests), "features": np.array(FEATURES),
                **{f"stats_{k}": v for k, v in (self.stats or {}).items()}}

    @classmethod
    def from_arrays(cls, arrays) -> "LightingPrior":
        """The model of the named arrays `to_arrays` gives, checked.

        Parameters
        ----------
        arrays : a mapping of str to array, with the keys of `to_arrays` (``stats_<key>``
            optional: without them the model has no `without`).

        Returns
        -------
        LightingPrior

        Raises
        ------
        InputError
            If an array is missing or malformed, the model was fitted for other features, or
            the weights are not (9, F) finite numbers.
        """
        try:
            features = tuple(str(f) for f in np.atleast_1d(arrays["features"]))
            if features != FEATURES:
                raise InputError(f"a prior for other features {features}")
            weights = arrays["weights"]
            if weights.shape != (9, len(FEATURES)) or weights.dtype.kind not in "fiu" \
                    or not np.all(np.isfinite(weights)):
                raise InputError(f"not a camlight lighting prior (weights of shape "
                                 f"{weights.shape}, {weights.dtype}; expected (9, "
                                 f"{len(FEATURES)}) finite numbers)")
            stats = {k[6:]: v for k, v in arrays.items() if k.startswith("stats_")} or None
            return cls(weights, float(arrays["ridge"]), int(arrays["iters"]),
                       tuple(str(n) for n in arrays["names"]),
                       tuple(str(d) for d in arrays["digests"]), stats)
        except InputError:
            raise
        except KeyError as exc:
            raise InputError(f"not a camlight lighting prior (no {exc} array)") from None
        except (AttributeError, TypeError, ValueError) as exc:
            raise InputError(f"not a camlight lighting prior ({exc})") from None

    @staticmethod
    def shipped() -> "LightingPrior":
        """The shipped prior: the same as `shipped_prior`.

        Returns
        -------
        LightingPrior : the package's camlight/data/lighting_prior.npz (loaded once).
        """
        return shipped_prior()


# -- the prior's file (a compressed .npz; the shipped one among the package data) -----------

def write_prior(prior: LightingPrior, path: str | os.PathLike) -> Path:
    """Write a LightingPrior as a compressed ``.npz``, atomically: the arrays of
    `LightingPrior.to_arrays`, the symmetric per-frame matrices ``stats_a`` (S, K, K) as their
    upper triangles (S, K (K + 1) / 2) in float32.

    Parameters
    ----------
    prior : the model.
    path : the file; ``.npz`` is added when the name does not end with it (as numpy does).

    Returns
    -------
    Path : the file written.

    Raises
    ------
    InputError
        If the file cannot be written (it is then as it was).
    """
    path = Path(path)
    if not path.name.endswith(".npz"):
        path = path.with_name(path.name + ".npz")
    arrays = {k: _upper_triangles(v) if k == "stats_a" else v
              for k, v in prior.to_arrays().items()}

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:  # a file object: numpy adds no suffix to the temporary
            np.savez_compressed(f, **arrays)
    return atomic_write(path, write)


def read_prior(path: str | os.PathLike | BinaryIO) -> LightingPrior:
    """Read a LightingPrior that `write_prior` wrote.

    Parameters
    ----------
    path : the ``.npz`` file (a path or a binary file object).

    Returns
    -------
    LightingPrior

    Raises
    ------
    InputError
        If the file is missing or cannot be read, is not a prior, was made for other features
        or holds weights of another shape.
    """
    if isinstance(path, (str, os.PathLike)):
        check_readable(Path(path))
    try:
        loaded = np.load(path, allow_pickle=False)
    except (ValueError, EOFError):  # numpy's word for anything but .npy/.npz is about pickles
        loaded = None
    except (OSError, zipfile.BadZipFile) as exc:
        raise InputError(f"{path}: not a camlight lighting prior ({exc})") from None
    if not isinstance(loaded, np.lib.npyio.NpzFile):
        raise InputError(f"{path}: not a camlight lighting prior (not an .npz archive)")
    try:
        with loaded as z:
            arrays = {k: z[k] for k in z.files}
        if "stats_a" in arrays:
            arrays["stats_a"] = _symmetric(arrays["stats_a"])
    except (OSError, EOFError, ValueError, zipfile.BadZipFile, zlib.error) as exc:
        raise InputError(f"{path}: not a camlight lighting prior ({exc})") from None
    try:
        return LightingPrior.from_arrays(arrays)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None


@lru_cache(maxsize=1)
def shipped_prior() -> LightingPrior:
    """The prior the ``prior`` extrapolation uses by default: camlight/data/lighting_prior.npz,
    fitted on the 19 panoramas of data/envmaps (docs/evaluation.md). Read once (cached).

    Returns
    -------
    LightingPrior

    Raises
    ------
    InputError
        If the package lacks the file.
    """
    file = data_file(PRIOR_FILE)
    if not file.is_file():
        raise InputError(f"the shipped lighting prior (camlight/data/{PRIOR_FILE}) is "
                         "missing; regenerate it with 'camlight eval --fit-prior'")
    with resources.as_file(file) as path:
        return read_prior(path)


def _upper_triangles(value: np.ndarray) -> np.ndarray:
    """Symmetric (S, K, K) matrices as their upper triangles (S, K (K + 1) / 2), float32."""
    rows, cols = np.triu_indices(value.shape[1])
    return value[:, rows, cols].astype(np.float32)


def _symmetric(value: np.ndarray) -> np.ndarray:
    """The inverse of `_upper_triangles`: (S, T) upper triangles as (S, K, K) float32."""
    if value.ndim != 2:
        raise ValueError(f"stats_a of shape {value.shape}, expected (S, K (K + 1) / 2)")
    k = int((math.isqrt(8 * value.shape[1] + 1) - 1) // 2)
    if k * (k + 1) // 2 != value.shape[1]:
        raise ValueError(f"stats_a rows of {value.shape[1]}, not a triangle's K (K + 1) / 2")
    out = np.zeros((value.shape[0], k, k), dtype=np.float32)
    rows, cols = np.triu_indices(k)
    out[:, rows, cols] = value
    out[:, cols, rows] = value
    return out
