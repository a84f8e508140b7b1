"""The fast, exact filter: the lobe integrals as one precomputed linear operator
(docs/filtering.md).

The key fact: for a fixed camera (and fixed settings) every step from a frame's linear
radiance f to Q = (1 - alpha) P, and alpha itself, is linear and constant. The angular map is a
bilinear lookup of the frame, so over its known pixels i (direction w_i, solid angle Omega_i)

    Q(d) = sum_i W(d, w_i) Omega_i v_i,     v_i = the frame read (bilinearly) where pixel i looks,

with W the normalized lobe (diffuse, or Phong of exponent s). The frame is read only at those
points: the very values the paper's angular map holds, so this is the reference's quadrature,
not an approximation of the frame. Making it cheap per frame:

1. Cells. The points are averaged into cells of about 2 degrees of the frame, each weighted by
   its share of the cell's solid angle, and the operator G is summed per cell. Exact where W is
   constant over a cell (the glossy lobe of s = 32 is ~10 degrees wide).
2. Mean removed. Q = G (f - mu) + (G 1) mu, mu the frame's weighted mean colour and G 1 =
   1 - alpha precomputed in float64: a constant frame gives its constant (white furnace), and
   the truncation below touches only what differs from the mean.
3. Low rank. Each lobe's mean-free operator, on the rows whose lobe sees the frame at all, is
   factored by a randomized SVD to the smallest rank within `tolerance` (relative Frobenius
   residual), or kept dense where that is cheaper; both factors carry the row normalization,
   so they give P, the lobe-weighted mean over the known directions, directly.
4. Compact maps. alpha is constant per camera (shared, read-only maps); P and the final maps
   are computed on the compact rows and spread onto the N x N map with one take each.

The border mode (a prefill) adds the frame's perimeter pixels as points: each unseen angular
pixel reads the border pixel nearest in image space, i.e. bilinear taps on the perimeter.

A frame then costs one small remap (the points) and a few small matrix products; the result is
deterministic (identical frames give bit-identical outputs) and noise-free.

The same machinery filters a given angular map with its mask (`FastFilter`, the registry's
interface): the map itself is the source, cells are blocks of its pixels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._cache import KeyedCache
from .._diskcache import persistent
from ..projections import angular as _angular_projection
from ..errors import InputError
from ._base import FilterResult
from .kernels import lobe_norm, lobe_power, output_directions
from .reference import source_geometry

__all__ = [
    "DEFAULT_TOLERANCE",
    "FastFilter",
    "LinearFilterOperator",
    "POINT_GRID",
    "Quadrature",
    "angular_quadrature",
    "build_operator",
    "camera_operator",
    "camera_quadrature",
    "default_cells",
    "on_subpixel_grid",
    "operator_arrays",
    "operator_from_arrays",
]

#: relative Frobenius residual allowed in the truncated SVD of the (mean-free) operators
DEFAULT_TOLERANCE = 1e-2
#: rows whose whole lobe weight on the known directions is below this are not computed
_NEGLIGIBLE = 1e-6
#: entries (lobe evaluations) per chunk while building
_CHUNK = 1 << 12


@dataclass(frozen=True)
class Quadrature:
    """The lobe integrals as sums over entries e, whose radiance is read at source points i:

        Q(d) = sum_e W(d, dirs_e) weight_e v_{point_e},   v_i = source radiance at point i.

    Attributes
    ----------
    dirs : (n, 3) world unit directions of the entries.
    weight : (n,) solid angle (steradians) times interpolation weight of each entry.
    point : (n,) int, the source point each entry reads.
    point_rows, point_cols : (p,) continuous source pixel coordinates (row, column; bilinear,
        clamped) of the points.
    point_cell : (p,) int, the cell each point is averaged into.
    n_cells : the number of cells.
    """

    dirs: np.ndarray
    weight: np.ndarray
    point: np.ndarray
    point_rows: np.ndarray
    point_cols: np.ndarray
    point_cell: np.ndarray
    n_cells: int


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


#: the width of the operator's point layout (OpenCV's remap takes maps under 32767 columns)
_POINTS_PER_ROW = 8192

#: frame coordinates are multiples of 1 / POINT_GRID pixel (a shift of at most 1/8192 pixel):
#: then a point's fraction within its pixel stays exact in float32 when its 2 x 2 pixels are
#: moved to any position under 4096 (camlight.pipeline reads 8-bit frames that way, decoding
#: only those pixels); the pipeline's own remap tables are on the same grid
POINT_GRID = 4096


def on_subpixel_grid(coords: np.ndarray) -> np.ndarray:
    """Coordinates rounded to multiples of 1 / POINT_GRID pixel, float32, contiguous.

    Parameters
    ----------
    coords : pixel coordinates, any shape.

    Returns
    -------
    numpy.ndarray : the same shape, float32, C-contiguous (a remap table as OpenCV takes it).

    Examples
    --------
    >>> from camlight.filtering.fast import on_subpixel_grid
    >>> on_subpixel_grid([0.1, 2.5]) * 4096
    array([  410., 10240.], dtype=float32)
    """
    c = np.asarray(coords, dtype=np.float64)
    return np.ascontiguousarray(np.round(c * POINT_GRID) / POINT_GRID, dtype=np.float32)


def _angular_geometry(m: int):
    """Directions (M, M, 3), valid mask and solid angles of an M x M angular map (cached)."""
    flat_dirs, flat_omega = source_geometry("angular", m, m)
    return flat_dirs.reshape(m, m, 3), flat_omega.reshape(m, m) > 0, flat_omega.reshape(m, m)


def _merge(dirs, weight, group, point):
    """Merge entries with the same (group, point) into one: weight summed, direction the
    weighted mean direction. Used for the coarse parts of a quadrature."""
    key = group.astype(np.int64) * (int(point.max()) + 1 if point.size else 1) + point
    uniq, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    w = np.bincount(inverse, weight, minlength=uniq.size)
    d = np.stack([np.bincount(inverse, weight * dirs[:, k], minlength=uniq.size)
                  for k in range(3)], axis=1)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return d, w, point[first]


def default_cells(camera) -> tuple[int, int]:
    """About 2 degrees per cell across the frame, at least 2 and at most one per 2 pixels:
    the glossy lobe of s = 32 is ~10 degrees wide, the diffuse one 90.

    Parameters
    ----------
    camera : the camera (`camlight.Camera`); its effective apertures (after widening) count.

    Returns
    -------
    hc, wc : the cells down and across the frame.
    """
    deg = 2.0
    wc = math.ceil(math.degrees(camera.fov_x_eff) / deg)
    hc = math.ceil(math.degrees(camera.fov_y_eff) / deg)
    return (int(np.clip(hc, 2, max(camera.height // 2, 2))),
            int(np.clip(wc, 2, max(camera.width // 2, 2))))


def camera_quadrature(camera, angular_size: int, prefill: bool = False,
                      cells: tuple[int, int] | None = None, coarse: int | None = None):
    """The quadrature of the pipeline's M x M angular map for `camera`.

    Known angular pixels are points of their own, read at their bilinear frame coordinates
    (clamped: cv2.remap's BORDER_REPLICATE) and averaged into (hc, wc) frame cells. With
    `prefill` (the border mode) every other valid angular pixel reads the frame's border pixel
    nearest in image space (`Camera.border_pixel`): its bilinear taps are perimeter pixels,
    grouped into perimeter cells of about the frame cells' width, and entries of `coarse` x
    `coarse` blocks of angular pixels (default: about 1.2 degrees, M / 150) are merged per
    perimeter pixel.

    Parameters
    ----------
    camera : the camera (`camlight.Camera`).
    angular_size : M, the side of the angular map.
    prefill : add the border mode's perimeter points for the unknown directions.
    cells : (hc, wc) frame cells; None: `default_cells`.
    coarse : the side, in angular pixels, of the blocks merged per perimeter pixel; None:
        max(1, M // 150).

    Returns
    -------
    quad : the Quadrature (points in frame pixel coordinates).
    known : (M, M) bool, the angular pixels the camera sees.
    mean_points : (p,) bool, the points whose mean is the fallback radiance of the
        extrapolation (the known ones).
    """
    m = int(angular_size)
    coarse = max(1, m // 150) if coarse is None else int(coarse)
    dirs, valid, omega = _angular_geometry(m)
    rows, cols, seen = camera.direction_to_pixel(dirs)
    known = valid & seen
    h, w = camera.height, camera.width
    hc, wc = cells or default_cells(camera)
    use = known & (omega > 0)
    k_rows = np.clip(rows[use], 0, h - 1)
    k_cols = np.clip(cols[use], 0, w - 1)
    k_cell = (np.minimum(((k_rows + 0.5) * hc / h).astype(np.int64), hc - 1) * wc
              + np.minimum(((k_cols + 0.5) * wc / w).astype(np.int64), wc - 1))
    n_known = k_rows.size
    e_dirs, e_weight, e_point = dirs[use], omega[use], np.arange(n_known)
    p_rows, p_cols, p_cell = k_rows, k_cols, k_cell
    n_cells = hc * wc
    if prefill:
        unknown = valid & ~known & (omega > 0)
        u_dirs = dirs[unknown]
        b_rows, b_cols = camera.border_pixel(u_dirs)
        y0 = np.floor(b_rows).astype(np.int64)
        x0 = np.floor(b_cols).astype(np.int64)
        fy, fx = b_rows - y0, b_cols - x0
        y1, x1 = np.minimum(y0 + 1, h - 1), np.minimum(x0 + 1, w - 1)
        t_rows = np.concatenate([y0, y0, y1, y1])
        t_cols = np.concatenate([x0, x1, x0, x1])
        t_w = (np.concatenate([(1 - fy) * (1 - fx), (1 - fy) * fx, fy * (1 - fx), fy * fx])
               * np.tile(omega[unknown], 4))
        t_dirs = np.tile(u_dirs, (4, 1))
        ur, uc = np.nonzero(unknown)
        t_group = np.tile((ur // coarse) * (m // coarse + 1) + uc // coarse, 4)
        keep = t_w > 0
        pix = t_rows[keep] * w + t_cols[keep]
        uniq, t_point = np.unique(pix, return_inverse=True)
        d, wt, pt = _merge(t_dirs[keep], t_w[keep], t_group[keep], t_point)
        per_r, per_c = np.divmod(uniq, w)
        # position along the perimeter, clockwise from the top-left corner
        pos = np.select([per_r == 0, per_c == w - 1, per_r == h - 1],
                        [per_c, w + per_r, w + h + (w - 1 - per_c)], 2 * w + h + (h - 1 - per_r))
        seg = max(1, round(w / wc))
        per_cell = n_cells + pos // seg
        n_cells += int(-(-(2 * (w + h)) // seg))
        e_dirs = np.concatenate([e_dirs, d])
        e_weight = np.concatenate([e_weight, wt])
        e_point = np.concatenate([e_point, n_known + pt])
        p_rows = np.concatenate([p_rows, per_r.astype(np.float64)])
        p_cols = np.concatenate([p_cols, per_c.astype(np.float64)])
        p_cell = np.concatenate([p_cell, per_cell])
    quad = Quadrature(e_dirs, e_weight, e_point, p_rows, p_cols, p_cell, n_cells)
    mean_points = np.zeros(p_rows.size, bool)
    mean_points[:n_known] = True
    return quad, known, mean_points


def angular_quadrature(known: np.ndarray, block: int) -> Quadrature:
    """The quadrature of an M x M angular map's known pixels, read from that map, averaged
    into `block` x `block` cells.

    Parameters
    ----------
    known : (M, M) bool, the known mask of the map.
    block : the cells' side in pixels.

    Returns
    -------
    Quadrature : one entry and one point per known pixel of solid angle > 0 (points at the
        pixels' integer row and column).
    """
    m = known.shape[0]
    dirs, _, omega = _angular_geometry(m)
    rows, cols = np.nonzero(known & (omega > 0))
    nc = -(-m // block)
    cell = (rows // block) * nc + cols // block
    return Quadrature(dirs[rows, cols], omega[rows, cols], np.arange(rows.size),
                      rows.astype(np.float64), cols.astype(np.float64), cell, nc * nc)


#: camera operators by (camera, angular size, output size, exponent, prefill): building one
#: takes a second or two, and live sessions or tests rebuild pipelines for the same camera
_CAMERA_OPERATORS: KeyedCache[LinearFilterOperator] = KeyedCache(maxsize=4)


def camera_operator(camera, angular_size: int, output_size: int = 64,
                    glossy_exponent: float = 32.0, prefill: bool = False,
                    tolerance: float = DEFAULT_TOLERANCE) -> LinearFilterOperator:
    """The operator from a camera's frames to P and alpha of an M x M angular map's lobes
    (`camera_quadrature`, `build_operator`); the last few are cached.

    Parameters
    ----------
    camera : the camera (`camlight.Camera`).
    angular_size : M, the side of the angular map whose quadrature it computes.
    output_size : N, the side of the output angular maps.
    glossy_exponent : s, the Phong exponent of the glossy lobe.
    prefill : the border mode: unknown directions read the frame's border pixel, alpha 0.
    tolerance : the relative Frobenius residual allowed in the truncated SVDs.

    Returns
    -------
    LinearFilterOperator : reads the frame at its points (frame pixel coordinates).
    """
    key = (camera, int(angular_size), int(output_size), float(glossy_exponent), bool(prefill),
           float(tolerance))

    def build() -> LinearFilterOperator:
        quad, _, mean_points = camera_quadrature(camera, angular_size, prefill)
        return build_operator(quad, output_size, glossy_exponent, tolerance,
                              mean_points=mean_points, complete=prefill)
    # kept on disk too (camlight._diskcache): a later run for this camera starts at once
    return _CAMERA_OPERATORS.get(key, lambda: persistent(
        "fast-operator", repr(key), build, operator_arrays, operator_from_arrays))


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


class FastFilter:
    """The exact, noise-free filter behind the registry's interface, for a given angular map.

    The operator is built once per (map size, known mask) and cached; cells are `block` x `block`
    pixels of the angular map. `samples` is ignored. For frames, `camlight.pipeline.Pipeline`
    builds the operator from the camera instead and never needs the angular map.

    Parameters
    ----------
    output_size : N, the side of the output angular maps.
    samples : accepted for the registry's interface, ignored.
    glossy_exponent : s, the Phong exponent of the glossy lobe.
    block : the cells' side in pixels of the angular map.
    tolerance : the relative Frobenius residual allowed in the truncated SVDs.
    """

    name = "fast"

    def __init__(self, output_size: int = 64, samples: int = 50, glossy_exponent: float = 32.0,
                 block: int = 4, tolerance: float = DEFAULT_TOLERANCE):
        self.output_size = int(output_size)
        self.samples = int(samples)
        self.glossy_exponent = float(glossy_exponent)
        self.block = int(block)
        self.tolerance = float(tolerance)
        self._operators: KeyedCache[LinearFilterOperator] = KeyedCache(maxsize=1)

    def for_camera(self, camera, angular_size: int, prefill: bool = False
                   ) -> LinearFilterOperator:
        """The operator of this filter for a camera's frames: what `Pipeline` runs, reading the
        frame only at the angular map's sample points (`camera_operator`).

        Parameters
        ----------
        camera : the camera (`camlight.Camera`).
        angular_size : M, the side of the angular map.
        prefill : the border mode (unknown directions read the frame's border pixel).

        Returns
        -------
        LinearFilterOperator
        """
        return camera_operator(camera, angular_size, self.output_size, self.glossy_exponent,
                               prefill, self.tolerance)

    def operator(self, known: np.ndarray) -> LinearFilterOperator:
        """The operator for angular maps with this known mask (the last one is cached).

        Parameters
        ----------
        known : (M, M) bool, the known mask.

        Returns
        -------
        LinearFilterOperator : reads the angular map at its pixels; alpha exactly 0 where
            every valid pixel is known.
        """
        key = np.packbits(known).tobytes() + bytes(str(known.shape), "ascii")

        def build() -> LinearFilterOperator:
            _, valid, _ = _angular_geometry(known.shape[0])
            return build_operator(angular_quadrature(known, self.block), self.output_size,
                                  self.glossy_exponent, self.tolerance,
                                  complete=bool(np.all(known[valid])))
        return self._operators.get(key, build)

    def filter(self, angular_rgb: np.ndarray, known: np.ndarray,
               rng: np.random.Generator | None = None) -> FilterResult:
        """Filter an angular map with its known mask.

        Parameters
        ----------
        angular_rgb : (M, M, 3) linear RGB angular map, world frame.
        known : (M, M) bool, its known mask.
        rng : unused (the filter is deterministic).

        Returns
        -------
        FilterResult : (N, N, 3) P and (N, N) alpha of both lobes, float32, and L_avg.

        Raises
        ------
        InputError
            If the map is not square or the mask is not of its shape.
        """
        known = np.asarray(known, dtype=bool)
        if angular_rgb.shape[:2] != known.shape or known.shape[0] != known.shape[1]:
            raise InputError(f"expected a square angular map and a mask of its shape, got "
                             f"{angular_rgb.shape} and {known.shape}")
        op = self.operator(known)
        values = np.asarray(angular_rgb, np.float32)[op.point_rows.astype(np.int64),
                                                     op.point_cols.astype(np.int64)]
        return op.result(*op.compact(op.cell_means(values)))


def _stored_solid_angles(height: int, width: int, build):
    """A large mirror ball's solid angles through the disk cache (the projection, which does no
    file I/O, asks through `projections.angular.solid_angle_store`)."""
    def unpack(arrays: dict) -> np.ndarray:
        if arrays["omega"].shape != (height, width):
            raise ValueError("a stored map of another size")
        return arrays["omega"]
    return persistent("angular-solid-angles", f"{height}x{width}", build,
                      lambda omega: {"omega": omega}, unpack)


# the pipeline's 600 x 600 mirror ball takes a few tenths of a second to integrate: kept between
# runs once the fast filter is loaded
_angular_projection.solid_angle_store = _stored_solid_angles
