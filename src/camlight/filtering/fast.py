"""The fast, exact filter: the lobe integrals as one precomputed linear operator.

DESIGN.md's key fact: for a fixed camera (and fixed settings) every step from a frame's linear
radiance f to Q = (1 - alpha) P, and alpha itself, is linear and constant:

    Q(d) = sum_a W(d, w_a) Omega_a k_a A_a,    A_a = sum_t b_at f_t,

over the M x M angular map's pixels a (direction w_a, solid angle Omega_a, known flag k_a), the
map being a bilinear lookup A = B f of the frame (taps t with weights b_at), and W the normalized
lobe (diffuse, or Phong of exponent s). So Q = G f with G = W diag(Omega k) B, constant.

Making it cheap per frame:

1. Cells. The frame is averaged over a small grid of cells (about 1.25 degrees each for the
   default webcam; the glossy lobe of s = 32 is ~10 degrees wide), and G is summed over each
   cell's pixels: G_cell = sum_{t in cell} G_t. This is exact when f is constant over a cell,
   and the error is the lobe's variation across a cell times the frame's variation within it.
2. Mean removed. Q = G (f - mu) + (G 1) mu with mu the frame's mean colour and G 1 = 1 - alpha
   precomputed exactly: a constant frame gives the constant (white furnace) whatever follows.
3. Low rank. The diffuse operator is very smooth: a truncated SVD, G ~ U S V^T, keeps the
   relative Frobenius residual below `tolerance` with a few dozen ranks. The glossy operator is
   nearly full rank on the output pixels its lobe reaches; it is kept dense on exactly those
   rows (the others have 1 - alpha below 1e-6 and get Q = (1 - alpha) mu), or factored when
   that is cheaper.

A frame then costs one area downsample and a few small matrix products; the result is
deterministic (identical frames give bit-identical outputs) and noise-free.

The same machinery filters a given angular map with its mask (`FastFilter.filter`), taking the
angular map itself as the "frame": cells are blocks of its pixels, averaged over known pixels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..errors import InputError
from ._base import FilterResult
from .reference import _lobe_power, _source_geometry, output_directions

__all__ = ["FastFilter", "LinearFilterOperator", "build_operator", "downsample"]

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

    dirs (n, 3) unit, weight (n,) solid angle times interpolation weight, point (n,) int;
    point_rows, point_cols (p,) continuous source pixel coordinates (bilinear, clamped), and
    point_cell (p,) the cell each point is averaged into."""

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
    norm_d = 1.0 / math.pi
    norm_g = (exponent + 1.0) / (2.0 * math.pi)
    axes32 = axes.astype(np.float32)
    for start in range(0, dirs.shape[0], _CHUNK):
        sl = slice(start, start + _CHUNK)
        c = cell[sl]
        bounds = np.flatnonzero(np.r_[True, c[1:] != c[:-1]])
        w32 = weight[sl].astype(np.float32)
        cosines = _lobe_power(axes32 @ dirs[sl].T.astype(np.float32), 1.0)
        g_d[:, c[bounds]] += np.add.reduceat(cosines * w32, bounds, axis=1) * norm_d
        g_g[:, c[bounds]] += np.add.reduceat(_lobe_power(cosines, exponent) * w32, bounds,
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
    """Q = g1 mu + scatter(rows, left @ (right @ (f - mu))), mu = mu_weights @ f; `right` is
    factored from the mean-free operator G - (G 1) mu_weights^T, so its truncation error only
    touches what differs from the mean."""

    g1: np.ndarray         # (A,) float64: sum of the operator's row = 1 - alpha, unclipped
    rows: np.ndarray       # (k,) the rows computed (the others: Q = g1 mu)
    left: np.ndarray | None  # (k, r) float32, or None when `right` is the dense (k, cells) rows
    right: np.ndarray      # (r, cells) or (k, cells) float32

    def apply(self, dev: np.ndarray, mu: np.ndarray) -> np.ndarray:
        """Q from the deviation dev = f - mu (which a constant frame makes exactly 0)."""
        q = np.multiply.outer(self.g1, mu.astype(np.float64))
        part = self.right @ dev
        if self.left is not None:
            part = self.left @ part
        q[self.rows] += part
        return q


def _compress(g: np.ndarray, mu_weights: np.ndarray, tolerance: float, rng) -> _Lobe:
    """Keep the rows that matter, remove the mean (G - (G 1) mu_w^T), and factor when a
    truncated SVD within `tolerance` costs fewer multiplications than the dense rows."""
    g1 = g.sum(axis=1)
    rows = np.flatnonzero(g1 > _NEGLIGIBLE)
    dense = g[rows] - np.outer(g1[rows], mu_weights)
    q = _randomized_range(dense, tolerance, rng) if rows.size else None
    if q is not None and q.shape[1] * (rows.size + g.shape[1]) < rows.size * g.shape[1]:
        return _Lobe(g1, rows, q.astype(np.float32), (q.T @ dense).astype(np.float32))
    return _Lobe(g1, rows, None, dense.astype(np.float32))


@dataclass(frozen=True, eq=False)
class LinearFilterOperator:
    """Precomputed frame -> (P, alpha) of both lobes for one source geometry.

    Read the source at (`point_rows`, `point_cols`) (bilinear), reduce with `cell_means`, then
    `apply`.
    """

    output_size: int
    diffuse: _Lobe          # rows: the valid output pixels, then +z (L_avg)
    glossy: _Lobe
    alpha_diffuse: np.ndarray  # (A_d,) float32, clipped to [0, 1]
    alpha_glossy: np.ndarray
    mean_weights: np.ndarray   # (cells,) the mean radiance of the known map from cell means
    mu_weights: np.ndarray     # (cells,) mu = mu_weights @ cell means, the removed mean
    point_order: np.ndarray    # (p,) points in cell order
    point_share: np.ndarray    # (p, 1) float32 each point's share of its cell's mean
    cell_starts: np.ndarray    # where each used cell's run of points begins
    cells_used: np.ndarray     # the cells those runs belong to
    n_cells: int
    point_rows: np.ndarray     # (p,) float32 source coordinates of the points, in cell order
    point_cols: np.ndarray

    def cell_means(self, point_values: np.ndarray) -> np.ndarray:
        """(cells, 3) float32 cell inputs from the points' radiance (p, 3), in cell order."""
        sums = np.add.reduceat(point_values * self.point_share, self.cell_starts, axis=0)
        if sums.shape[0] == self.n_cells:
            return sums
        out = np.zeros((self.n_cells, 3), np.float32)
        out[self.cells_used] = sums
        return out

    @property
    def rank(self) -> dict:
        return {name: (f"dense {lobe.rows.size}" if lobe.left is None else lobe.left.shape[1])
                for name, lobe in (("diffuse", self.diffuse), ("glossy", self.glossy))}

    def apply(self, cell_means: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Q_diffuse (A_d, 3), Q_glossy (A_g, 3)) float64, Q = sum over the known directions of
        lobe x radiance, from cell means (cells, 3) float32."""
        f = cell_means.reshape(-1, 3)
        mu = self.mu_weights @ f.astype(np.float64)  # float64: a constant frame gives it exactly
        dev = f - mu.astype(np.float32)
        return self.diffuse.apply(dev, mu), self.glossy.apply(dev, mu)

    def result(self, q_diffuse: np.ndarray, q_glossy: np.ndarray) -> FilterResult:
        """The FilterResult as angular maps: P = Q / (sum of the lobe weights over the known
        directions), the weighted mean over them as the reference defines it (a constant frame
        gives exactly its constant), alpha = 1 - that sum, clipped to [0, 1]."""
        _, valid = output_directions(self.output_size)

        def p_of(q, g1):
            safe = np.where(g1 > 0, g1, 1.0)
            return np.where(g1[:, None] > 0, q / safe[:, None], 0).astype(np.float32)

        p_d = p_of(q_diffuse, self.diffuse.g1)
        p_g = p_of(q_glossy, self.glossy.g1)
        n = self.output_size

        def to_map(values, channels):
            out = np.zeros((n, n) + channels, dtype=np.float32)
            out[valid] = values
            return out

        return FilterResult(
            p_diffuse=to_map(p_d[:-1], (3,)), alpha_diffuse=to_map(self.alpha_diffuse[:-1], ()),
            p_glossy=to_map(p_g, (3,)), alpha_glossy=to_map(self.alpha_glossy, ()),
            centre_p=p_d[-1], centre_alpha=float(self.alpha_diffuse[-1]),
        )

    def known_mean(self, cell_means: np.ndarray) -> np.ndarray:
        """The mean radiance over the known pixels of the angular map, (3,)."""
        return (self.mean_weights @ cell_means.reshape(-1, 3)).astype(np.float32)


def build_operator(quad: Quadrature, output_size: int = 64, glossy_exponent: float = 32.0,
                   tolerance: float = DEFAULT_TOLERANCE, mean_points: np.ndarray | None = None,
                   complete: bool = False) -> LinearFilterOperator:
    """Precompute the operator of a quadrature. Each cell's input is the weighted mean of its
    points' radiance, each point weighted by the total entry weight it carries (so a cell over
    which W is constant is integrated exactly). `mean_points` (bool (p,), default all) are the
    points whose plain mean is the extrapolation's fallback radiance. `complete`: the entries
    cover the whole sphere (nothing unknown), so alpha is exactly 0, as in the reference."""
    n_cells = quad.n_cells
    n_points = quad.point_rows.size
    point_weight = np.bincount(quad.point, quad.weight, minlength=n_points)
    cell_weight = np.bincount(quad.point_cell, point_weight, minlength=n_cells)
    axes, _ = output_directions(int(output_size))
    g_d, g_g = _operators(axes, quad.dirs, quad.weight, quad.point_cell[quad.point], n_cells,
                          float(glossy_exponent))
    g_g = g_g[:-1]  # the glossy lobe needs no +z row
    mu_w = cell_weight / cell_weight.sum() if cell_weight.sum() > 0 else np.zeros(n_cells)
    rng = np.random.default_rng(0)  # the sketch is seeded: the operator is deterministic
    diffuse = _compress(g_d, mu_w, tolerance, rng)
    glossy = _compress(g_g, mu_w, tolerance, rng)
    order = np.argsort(quad.point_cell, kind="stable")
    cell_sorted = quad.point_cell[order]
    starts = np.flatnonzero(np.r_[True, cell_sorted[1:] != cell_sorted[:-1]])
    share = point_weight[order] / np.where(cell_weight > 0, cell_weight, 1)[cell_sorted]
    used = cell_sorted[starts]
    mean_mask = np.ones(n_points, bool) if mean_points is None else np.asarray(mean_points)
    mean_w = np.zeros(n_cells)
    # the mean of the fallback points, expressed on cell means (exact when cells are uniform)
    np.add.at(mean_w, quad.point_cell[mean_mask], 1.0 / max(int(mean_mask.sum()), 1))
    return LinearFilterOperator(
        output_size=int(output_size), diffuse=diffuse, glossy=glossy,
        alpha_diffuse=np.clip(1.0 - diffuse.g1, 0, 1).astype(np.float32) * (not complete),
        alpha_glossy=np.clip(1.0 - glossy.g1, 0, 1).astype(np.float32) * (not complete),
        mean_weights=mean_w.astype(np.float32), mu_weights=mu_w,
        point_order=order, point_share=share.astype(np.float32)[:, None],
        cell_starts=starts, cells_used=used, n_cells=n_cells,
        point_rows=quad.point_rows[order].astype(np.float32),
        point_cols=quad.point_cols[order].astype(np.float32),
    )


def _angular_geometry(m: int):
    """Directions (M, M, 3), valid mask and solid angles of an M x M angular map (cached)."""
    flat_dirs, flat_omega = _source_geometry("angular", m, m)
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
    the glossy lobe of s = 32 is ~10 degrees wide, the diffuse one 90."""
    deg = 2.0
    wc = math.ceil(math.degrees(camera.fov_x_eff) / deg)
    hc = math.ceil(math.degrees(camera.fov_y_eff) / deg)
    return (int(np.clip(hc, 2, max(camera.height // 2, 2))),
            int(np.clip(wc, 2, max(camera.width // 2, 2))))


def camera_quadrature(camera, angular_size: int, prefill: bool = False,
                      cells: tuple[int, int] | None = None, coarse: int = 4):
    """The quadrature of the pipeline's M x M angular map for `camera`.

    Known angular pixels are points of their own, read at their bilinear frame coordinates
    (clamped: cv2.remap's BORDER_REPLICATE) and averaged into (hc, wc) frame cells. With
    `prefill` (the border mode) every other valid angular pixel reads the frame's border pixel
    nearest in image space (`Camera.border_pixel`): its bilinear taps are perimeter pixels,
    grouped into perimeter cells of about the frame cells' width, and entries of `coarse` x
    `coarse` blocks of angular pixels are merged per perimeter pixel.

    Returns (Quadrature, known mask (M, M), mean_points): the points whose mean is the
    fallback radiance of the extrapolation (the known ones).
    """
    m = int(angular_size)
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
    into `block` x `block` cells."""
    m = known.shape[0]
    dirs, _, omega = _angular_geometry(m)
    rows, cols = np.nonzero(known & (omega > 0))
    nc = -(-m // block)
    cell = (rows // block) * nc + cols // block
    return Quadrature(dirs[rows, cols], omega[rows, cols], np.arange(rows.size),
                      rows.astype(np.float64), cols.astype(np.float64), cell, nc * nc)


class FastFilter:
    """The exact, noise-free filter behind the registry's interface, for a given angular map.

    The operator is built once per (map size, known mask) and cached; cells are `block` x `block`
    pixels of the angular map. `samples` is ignored. For frames, `camlight.pipeline.Pipeline`
    builds the operator from the camera instead and never needs the angular map.
    """

    name = "fast"

    def __init__(self, output_size: int = 64, samples: int = 50, glossy_exponent: float = 32.0,
                 block: int = 4, tolerance: float = DEFAULT_TOLERANCE):
        self.output_size = int(output_size)
        self.samples = int(samples)
        self.glossy_exponent = float(glossy_exponent)
        self.block = int(block)
        self.tolerance = float(tolerance)
        self._cache: tuple[bytes, LinearFilterOperator] | None = None

    def operator(self, known: np.ndarray) -> LinearFilterOperator:
        key = np.packbits(known).tobytes() + bytes(str(known.shape), "ascii")
        if self._cache is None or self._cache[0] != key:
            _, valid, _ = _angular_geometry(known.shape[0])
            op = build_operator(angular_quadrature(known, self.block), self.output_size,
                                self.glossy_exponent, self.tolerance,
                                complete=bool(np.all(known[valid])))
            self._cache = (key, op)
        return self._cache[1]

    def filter(self, angular_rgb: np.ndarray, known: np.ndarray,
               rng: np.random.Generator | None = None) -> FilterResult:
        """Filter an angular map (M, M, 3) with its known mask (M, M); `rng` is unused."""
        known = np.asarray(known, dtype=bool)
        if angular_rgb.shape[:2] != known.shape or known.shape[0] != known.shape[1]:
            raise InputError(f"expected a square angular map and a mask of its shape, got "
                             f"{angular_rgb.shape} and {known.shape}")
        op = self.operator(known)
        values = np.asarray(angular_rgb, np.float32)[op.point_rows.astype(np.int64),
                                                     op.point_cols.astype(np.int64)]
        q_d, q_g = op.apply(op.cell_means(values))
        return op.result(q_d, q_g)
