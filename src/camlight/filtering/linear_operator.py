"""The fast filter's operator: a quadrature's lobe integrals compressed into low-rank linear
maps from cell means to P and alpha (`build_operator`, `LinearFilterOperator`), and the
operator as named arrays, the form the disk cache stores (`operator_arrays`,
`operator_from_arrays`). The derivation: `camlight.filtering.fast`'s docstring."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._base import FilterResult
from .kernels import lobe_norm, lobe_power, output_directions
from .quadrature import Quadrature, on_subpixel_grid

__all__ = ["DEFAULT_TOLERANCE", "LinearFilterOperator", "build_operator", "operator_arrays", "operator_from_arrays"]


#: relative Frobenius residual allowed in the truncated SVD of the (mean-free) operators
DEFAULT_TOLERANCE = 1e-2
#: rows whose whole lobe weight on the known directions is below this are not computed
_NEGLIGIBLE = 1e-6
#: entries (lobe evaluations) per chunk while building
_CHUNK = 1 << 12

#: the width of the operator's point layout (OpenCV's remap takes maps under 32767 columns)
_POINTS_PER_ROW = 8192


def _operators(axes: np.ndarray, dirs, weight, cell, n_cells: int, exponent: float):
    """Dense diffuse and glossy operators (A, n_cells), float64, entries summed per cell."""
    order = np.argsort(cell, kind="stable")
    dirs, weight, cell = dirs[order], weight[order], cell[order]
    g_d = np.zeros((axes.shape[0], n_cells))
    g_g = np.zeros_like(g_d)
    norm_d = lobe_norm(None)
    norm_g = lobe_norm(exponent)
    axes32 = axes.astype(np.float32)
    for start in range(0, dirs.shape[0], _CHUNK):
        sl = slice(start, start + _CHUNK)
        c = cell[sl]
        bounds = np.flatnonzero(np.r_[True, c[1:] != c[:-1]])
        w32 = weight[sl].astype(np.float32)
        cosines = lobe_power(axes32 @ dirs[sl].T.astype(np.float32), 1.0)
        g_d[:, c[bounds]] += np.add.reduceat(cosines * w32, bounds, axis=1) * norm_d
        g_g[:, c[bounds]] += np.add.reduceat(lobe_power(cosines, exponent) * w32, bounds,
                                             axis=1) * norm_g
    return g_d, g_g


def _orthonormal(y: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the columns of a tall y, through the eigenvectors of the small
    Gram matrix (Cholesky-QR-like; twice, for accuracy). Small eigen-problems only: LAPACK on
    the tall matrix is slow when other processes hold the cores."""
    for _ in range(2):
        lam, v = np.linalg.eigh(y.T @ y)
        keep = lam > lam.max() * 1e-12
        y = y @ (v[:, keep] / np.sqrt(lam[keep]))
    return y


def _randomized_range(g: np.ndarray, tolerance: float, rng: np.random.Generator):
    """An orthonormal basis U (A, r) of the smallest rank r with ||G - U U^T G||_F <=
    tolerance ||G||_F, from one Gaussian sketch with a power iteration (Halko, Martinsson and
    Tropp 2011) and the singular vectors of the small projected matrix; None when no rank below
    min(G.shape) / 2 reaches the tolerance (then factoring does not pay)."""
    total = float(np.sum(g * g))
    if total == 0:
        return np.zeros((g.shape[0], 0))
    limit = min(g.shape) // 2
    sketch = min(limit, 256) + 8
    y = g @ rng.standard_normal((g.shape[1], sketch))
    q = _orthonormal(g @ (g.T @ _orthonormal(y)))
    b = q.T @ g
    sigma2, u = np.linalg.eigh(b @ b.T)
    sigma2, u = np.clip(sigma2[::-1], 0, None), u[:, ::-1]
    # residual after rank r: what the sketch missed plus the discarded singular values
    missed = max(total - float(np.sum(sigma2)), 0.0)
    tail = np.concatenate([np.cumsum(sigma2[::-1])[::-1], [0.0]])
    fits = np.flatnonzero(missed + tail <= tolerance**2 * total)
    if fits.size == 0 or fits[0] > limit:
        return None
    r = max(int(fits[0]), 1)
    return q @ u[:, :r]


@dataclass(frozen=True, eq=False)
class _Lobe:
    """One lobe's operator, in compact form.

    P on the computed rows is mu + left @ (right @ (f - mu)), mu = mu_weights @ f: `right` is
    factored from the mean-free operator G - (G 1) mu_weights^T (so its truncation error only
    touches what differs from the mean) and both factors carry the row normalization 1 / (G 1),
    P being the weighted mean over the known directions. The compact arrays hold the computed
    rows, then one row for every lobe that sees nothing of the frame (P = 0 there, alpha = 1
    within 1e-6), then a zero row for the map's invalid pixels; `map_index` spreads them onto
    the N x N map.
    """

    g1: np.ndarray           # (A,) float64: sum of the lobe weights over the known directions
    rows: np.ndarray         # (k,) the rows computed
    left: np.ndarray | None  # (k, r) float32, or None when `right` is the dense (k, cells) rows
    right: np.ndarray        # (r, cells) or (k, cells) float32
    keep: np.ndarray         # (k, 1) float32: 1 - alpha of the computed rows
    map_index: np.ndarray    # (N * N,) int: compact row of every output pixel
    alpha_map: np.ndarray    # (N, N) float32, read-only: alpha is constant per camera

    def compact_p(self, dev: np.ndarray, mu: np.ndarray) -> np.ndarray:
        """(k + 2, 3) float32 P from the deviation dev = f - mu (a constant frame: exactly 0)."""
        k = self.rows.size
        out = np.empty((k + 2, 3), np.float32)
        part = self.right @ dev
        out[:k] = self.left @ part if self.left is not None else part
        out[:k] += mu
        out[k:] = 0.0  # P is 0 where the lobe sees nothing, as in the reference
        return out

    def to_map(self, compact: np.ndarray) -> np.ndarray:
        n = math.isqrt(self.map_index.size)
        return np.take(compact, self.map_index, axis=0).reshape(n, n, 3)


def _compress(g: np.ndarray, mu_weights: np.ndarray, tolerance: float, rng,
              valid: np.ndarray, complete: bool) -> _Lobe:
    """Keep the rows that matter, remove the mean (G - (G 1) mu_w^T), normalize the rows, and
    factor when a truncated SVD within `tolerance` costs fewer multiplications than the dense
    rows."""
    g1 = g.sum(axis=1)
    rows = np.flatnonzero(g1 > _NEGLIGIBLE)
    dense = g[rows] - np.outer(g1[rows], mu_weights)
    q = _randomized_range(dense, tolerance, rng) if rows.size else None
    inv = (1.0 / g1[rows])[:, None]
    if q is not None and q.shape[1] * (rows.size + g.shape[1]) < rows.size * g.shape[1]:
        left, right = (q * inv).astype(np.float32), (q.T @ dense).astype(np.float32)
    else:
        left, right = None, (dense * inv).astype(np.float32)
    alpha = np.zeros(g.shape[0]) if complete else np.clip(1.0 - g1, 0.0, 1.0)
    if not complete:
        alpha[g1 <= _NEGLIGIBLE] = 1.0  # the rows not computed see nothing: P = 0, alpha = 1
    n_valid = int(valid.sum())
    compact_of_row = np.full(g.shape[0], rows.size)
    compact_of_row[rows] = np.arange(rows.size)
    map_index = np.full(valid.size, rows.size + 1)
    map_index[valid.ravel()] = compact_of_row[:n_valid]
    alpha_map = np.zeros(valid.shape, np.float32)
    alpha_map[valid] = alpha[:n_valid]
    alpha_map.setflags(write=False)
    return _Lobe(g1, rows, left, right, (1.0 - alpha[rows]).astype(np.float32)[:, None],
                 map_index, alpha_map)


@dataclass(frozen=True, eq=False)
class LinearFilterOperator:
    """Precomputed source -> (P, alpha) of both lobes for one source geometry.

    Per frame: read the source at (`point_rows`, `point_cols`) (bilinear), `cell_means`,
    `compact`, then `result`. The points are sorted by cell and laid out row-major in a
    (rows, width) array (a remap map stays under OpenCV's 32767 columns), the last row padded
    with copies of the first point at weight 0.

    Made by `build_operator` (or `camera_operator`); the fields are its precomputation.

    Attributes
    ----------
    output_size : N, the side of the output angular maps.
    diffuse, glossy : each lobe's compact operator (the diffuse one's rows: the valid output
        pixels, then +z for L_avg).
    mean_weights : (cells,) float32, the mean radiance of the known map from the cell means
        (the fills' fallback).
    mu_weights : (cells,) float64, mu = mu_weights @ cell means, the solid-angle weighted mean.
    point_rows, point_cols : (rows, width) float32 source coordinates (row, column) of the
        points, sorted by cell, on the 1/POINT_GRID pixel grid.
    point_share : (rows * width, 1) float32, each point's share of its cell's mean; 0: padding.
    point_index : (rows, width) int, the quadrature's point at each place; -1: padding.
    cell_starts : (used cells,) where each used cell's points start (flat index).
    cells_used : the cells of `cell_starts`; None when all are used, in order.
    n_cells : the number of cells.
    centre_alpha : alpha of the diffuse lobe about +z (the paper's L_avg), in [0, 1].
    """

    output_size: int
    diffuse: _Lobe          # rows: the valid output pixels, then +z (L_avg)
    glossy: _Lobe
    mean_weights: np.ndarray   # (cells,) the mean radiance of the known map from cell means
    mu_weights: np.ndarray     # (cells,) float64, mu = mu_weights @ cell means
    point_rows: np.ndarray     # (rows, width) float32 source coordinates, sorted by cell
    point_cols: np.ndarray
    point_share: np.ndarray    # (rows * width, 1) float32 share of its cell's mean; 0: padding
    point_index: np.ndarray    # (rows, width) the quadrature's point there; -1: padding
    cell_starts: np.ndarray    # (used cells,) where each used cell's points start (flat)
    cells_used: np.ndarray | None  # the cells of `cell_starts`; None: all, in order
    n_cells: int
    centre_alpha: float

    @property
    def rank(self) -> dict:
        """{"diffuse": r, "glossy": r}: each lobe's factored rank, or "dense k" for k dense
        rows."""
        return {name: (f"dense {lobe.rows.size}" if lobe.left is None else lobe.left.shape[1])
                for name, lobe in (("diffuse", self.diffuse), ("glossy", self.glossy))}

    def cell_means(self, point_values: np.ndarray) -> np.ndarray:
        """(cells, 3) float32 inputs from the radiance read at the points (rows, width, 3); one
        channel is taken as grey.

        Parameters
        ----------
        point_values : (rows, width, 3) or (rows, width, 1) linear radiance read at
            (`point_rows`, `point_cols`).

        Returns
        -------
        numpy.ndarray : (n_cells, 3) float32, each cell's share-weighted mean (unused cells 0).
        """
        out = np.zeros((self.n_cells, 3), np.float32)
        if not self.cell_starts.size:
            return out
        weighted = point_values.reshape(-1, point_values.shape[-1]) * self.point_share
        # the padding (weight 0) adds exactly 0 to the last cell
        means = np.add.reduceat(weighted, self.cell_starts, axis=0)
        if self.cells_used is None and means.shape[1] == 3:
            return means
        out[slice(None) if self.cells_used is None else self.cells_used] = means
        return out

    def compact(self, cell_means: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Compact P of the diffuse and glossy lobes (see `_Lobe`), float32.

        Parameters
        ----------
        cell_means : (n_cells, 3) from `cell_means`.

        Returns
        -------
        p_diffuse, p_glossy : (k + 2, 3) float32 linear RGB each: the computed rows, then a
            0 row for lobes that see nothing and one for invalid pixels (`result` spreads them
            on the map).
        """
        f = cell_means.reshape(-1, 3)
        mu = self.mu_weights @ f.astype(np.float64)  # float64: a constant frame gives it exactly
        mu32 = mu.astype(np.float32)
        dev = f - mu32
        return self.diffuse.compact_p(dev, mu32), self.glossy.compact_p(dev, mu32)

    def centre_p(self, p_diffuse: np.ndarray) -> np.ndarray:
        """P of the diffuse lobe about +z (the paper's L_avg), (3,).

        Parameters
        ----------
        p_diffuse : the compact diffuse P from `compact`.

        Returns
        -------
        numpy.ndarray : (3,) float32 linear RGB (0 when that lobe sees nothing), a copy.
        """
        return p_diffuse[self._centre_row].copy()

    @property
    def _centre_row(self) -> int:
        rows = self.diffuse.rows
        last = self.diffuse.g1.size - 1
        return rows.size if rows.size == 0 or rows[-1] != last else rows.size - 1

    def result(self, p_diffuse: np.ndarray, p_glossy: np.ndarray) -> FilterResult:
        """The FilterResult as angular maps; the alpha maps are shared and read-only.

        Parameters
        ----------
        p_diffuse, p_glossy : the compact P from `compact`.

        Returns
        -------
        FilterResult : (N, N, 3) P and (N, N) alpha of both lobes, float32, and L_avg.
        """
        return FilterResult(
            p_diffuse=self.diffuse.to_map(p_diffuse), alpha_diffuse=self.diffuse.alpha_map,
            p_glossy=self.glossy.to_map(p_glossy), alpha_glossy=self.glossy.alpha_map,
            centre_p=self.centre_p(p_diffuse), centre_alpha=self.centre_alpha,
        )

    def known_mean(self, cell_means: np.ndarray) -> np.ndarray:
        """The mean radiance over the known pixels of the angular map, (3,).

        Parameters
        ----------
        cell_means : (n_cells, 3) from `cell_means`.

        Returns
        -------
        numpy.ndarray : (3,) float32 linear RGB, the plain (unweighted) mean of the fallback
            points (exact when the cells are uniform).
        """
        return (self.mean_weights @ cell_means.reshape(-1, 3)).astype(np.float32)


def build_operator(quad: Quadrature, output_size: int = 64, glossy_exponent: float = 32.0,
                   tolerance: float = DEFAULT_TOLERANCE, mean_points: np.ndarray | None = None,
                   complete: bool = False) -> LinearFilterOperator:
    """Precompute the operator of a quadrature. Each cell's input is the weighted mean of its
    points' radiance, each point weighted by the total entry weight it carries (so a cell over
    which W is constant is integrated exactly). The low-rank sketch is seeded: the operator is
    deterministic.

    Parameters
    ----------
    quad : the quadrature (entries, points, cells).
    output_size : N, the side of the output angular maps.
    glossy_exponent : s, the Phong exponent of the glossy lobe.
    tolerance : the relative Frobenius residual allowed in each lobe's truncated SVD.
    mean_points : (p,) bool, the points whose plain mean is the extrapolation's fallback
        radiance; None: all.
    complete : the entries cover the whole sphere (nothing unknown), so alpha is exactly 0,
        as in the reference.

    Returns
    -------
    LinearFilterOperator
    """
    n_cells = quad.n_cells
    n_points = quad.point_rows.size
    point_weight = np.bincount(quad.point, quad.weight, minlength=n_points)
    cell_weight = np.bincount(quad.point_cell, point_weight, minlength=n_cells)
    axes, valid = output_directions(int(output_size))
    g_d, g_g = _operators(axes, quad.dirs, quad.weight, quad.point_cell[quad.point], n_cells,
                          float(glossy_exponent))
    g_g = g_g[:-1]  # the glossy lobe needs no +z row
    mu_w = cell_weight / cell_weight.sum() if cell_weight.sum() > 0 else np.zeros(n_cells)
    rng = np.random.default_rng(0)  # the sketch is seeded: the operator is deterministic
    diffuse = _compress(g_d, mu_w, tolerance, rng, valid, complete)
    glossy = _compress(g_g, mu_w, tolerance, rng, valid, complete)
    # points sorted by cell, laid out (rows, width), the last row padded with copies of the
    # first point at weight 0: one remap reads them all, one reduceat makes the cell means
    order = np.argsort(quad.point_cell, kind="stable")
    cell_sorted = quad.point_cell[order]
    used, starts = np.unique(cell_sorted, return_index=True)
    share = point_weight[order] / np.where(cell_weight > 0, cell_weight, 1)[cell_sorted]
    p = int(order.size)
    rows = max(1, -(-p // _POINTS_PER_ROW))
    width = max(1, -(-p // rows))
    pad = rows * width - p if p else 0
    take = np.concatenate([order, np.full(pad, order[0] if p else 0, order.dtype)])

    def laid_out(coords):
        return on_subpixel_grid(coords[take] if p else np.zeros(0)).reshape(-1, width)

    mean_mask = np.ones(n_points, bool) if mean_points is None else np.asarray(mean_points)
    mean_w = np.zeros(n_cells)
    # the mean of the fallback points, expressed on cell means (exact when cells are uniform)
    np.add.at(mean_w, quad.point_cell[mean_mask], 1.0 / max(int(mean_mask.sum()), 1))
    all_cells = used.size == n_cells
    return LinearFilterOperator(
        output_size=int(output_size), diffuse=diffuse, glossy=glossy,
        mean_weights=mean_w.astype(np.float32), mu_weights=mu_w,
        point_rows=laid_out(quad.point_rows), point_cols=laid_out(quad.point_cols),
        point_share=np.concatenate([share, np.zeros(pad)]).astype(np.float32)[:, None],
        point_index=np.concatenate([order, np.full(pad, -1, order.dtype)]).reshape(-1, width)
        if p else np.zeros((0, 1), np.int64),
        cell_starts=starts.astype(np.intp), cells_used=None if all_cells else used,
        n_cells=n_cells,
        centre_alpha=0.0 if complete else float(np.clip(1.0 - g_d[-1].sum(), 0.0, 1.0)),
    )


_LOBE_FIELDS = ("g1", "rows", "left", "right", "keep", "map_index", "alpha_map")
_OPERATOR_ARRAYS = ("mean_weights", "mu_weights", "point_rows", "point_cols", "point_share",
                    "point_index", "cell_starts", "cells_used")


def operator_arrays(op: LinearFilterOperator) -> dict[str, np.ndarray]:
    """A LinearFilterOperator as named arrays, bit for bit (`operator_from_arrays` inverts it):
    the form the disk cache stores.

    Parameters
    ----------
    op : the operator.

    Returns
    -------
    dict of name -> numpy.ndarray : fields that are None are left out.
    """
    arrays = {"output_size": np.array(op.output_size), "n_cells": np.array(op.n_cells),
              "centre_alpha": np.array(op.centre_alpha, np.float64)}
    for name in _OPERATOR_ARRAYS:
        if getattr(op, name) is not None:
            arrays[name] = getattr(op, name)
    for lobe in ("diffuse", "glossy"):
        for name in _LOBE_FIELDS:
            value = getattr(getattr(op, lobe), name)
            if value is not None:
                arrays[f"{lobe}.{name}"] = value
    return arrays


def operator_from_arrays(arrays: dict[str, np.ndarray]) -> LinearFilterOperator:
    """The LinearFilterOperator of `operator_arrays`, checked for consistency.

    Parameters
    ----------
    arrays : as `operator_arrays` gives them.

    Returns
    -------
    LinearFilterOperator

    Raises
    ------
    KeyError, ValueError
        If an array is missing or the arrays do not fit together.
    """
    n = int(arrays["output_size"])

    def lobe(prefix: str) -> _Lobe:
        parts = {name: arrays.get(f"{prefix}.{name}") for name in _LOBE_FIELDS}
        alpha_map = np.array(parts["alpha_map"], np.float32)
        alpha_map.setflags(write=False)  # shared and read-only, as built
        k = parts["rows"].size
        width = parts["right"].shape[1] if parts["right"].ndim == 2 else -1
        if alpha_map.shape != (n, n) or parts["map_index"].shape != (n * n,) \
                or parts["keep"].shape != (k, 1) or width != int(arrays["n_cells"]) \
                or (parts["left"] is None and parts["right"].shape[0] != k) \
                or (parts["left"] is not None and parts["left"].shape != (k, parts["right"].shape[0])):
            raise ValueError("the stored operator's arrays do not fit together")
        return _Lobe(parts["g1"], parts["rows"], parts["left"], parts["right"], parts["keep"],
                     parts["map_index"], alpha_map)

    return LinearFilterOperator(
        output_size=n, diffuse=lobe("diffuse"), glossy=lobe("glossy"),
        **{name: arrays.get(name) for name in _OPERATOR_ARRAYS},
        n_cells=int(arrays["n_cells"]), centre_alpha=float(arrays["centre_alpha"]))
