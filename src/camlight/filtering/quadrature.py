"""The fast filter's quadratures: the lobe integrals as sums over a source's points
(`Quadrature`), for a camera's frames (`camera_quadrature`, `default_cells`) or an angular
map's known pixels (`angular_quadrature`); frame coordinates on a 1 / `POINT_GRID` pixel grid
(`on_subpixel_grid`). The operators built on them: `camlight.filtering.linear_operator`."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .reference import source_geometry

__all__ = ["POINT_GRID", "Quadrature", "angular_quadrature", "camera_quadrature", "default_cells", "on_subpixel_grid"]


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
