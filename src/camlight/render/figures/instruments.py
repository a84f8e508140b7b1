"""The instruments' pictures: a camera's response curves, a calibration's corners and
residuals, the filters' comparison, a simulated webcam's defects."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import cv2
import numpy as np

from ...colour import SRGB_DECODE_LUT, to_preview
from ..labels import draw_label
from ._drawing import _FONT, _text

if TYPE_CHECKING:  # only named in signatures
    from ...merge import Response

__all__ = ["calibration_figure", "camera_effects_figure", "filter_comparison",
           "response_curves_figure", "response_plot"]


def response_plot(response: Response, width: int = 640, height: int = 420) -> np.ndarray:
    """The response curve as a picture: log10 of the linear value f⁻¹(z) against the code z,
    one line per channel, sRGB's decoding in grey for comparison.

    Parameters
    ----------
    response : the camera's `camlight.merge.Response`.
    width, height : the picture's size in pixels.

    Returns
    -------
    (height, width, 3) uint8 RGB picture.
    """
    img = np.full((height, width, 3), 255, np.uint8)
    left, right, top, bottom = 70, 20, 30, 50
    table = response.table.astype(np.float64)
    z = np.arange(1, 256)
    curves = [(np.log10(np.maximum(SRGB_DECODE_LUT[1:], 1e-6)), (170, 170, 170))]
    colours = ((220, 40, 40), (30, 160, 30), (40, 70, 220))
    curves += [(np.log10(np.maximum(table[1:, c], 1e-6)), colours[c]) for c in range(3)]
    lo = min(float(c.min()) for c, _ in curves)
    hi = max(float(c.max()) for c, _ in curves)
    lo, hi = np.floor(lo), np.ceil(hi)

    def xy(code, value):
        x = left + (code - 1) / 254 * (width - left - right)
        y = top + (hi - value) / max(hi - lo, 1e-9) * (height - top - bottom)
        return np.stack([x, y], axis=-1)

    for decade in np.arange(lo, hi + 1):
        (x0, y0), (x1, _) = xy(np.array([1, 255]), np.array([decade, decade]))
        cv2.line(img, (int(x0), int(y0)), (int(x1), int(y0)), (230, 230, 230), 1)
        _text(img, f"1e{int(decade)}", (8, int(y0) + 5), 0.45)
    for code in (1, 64, 128, 192, 255):
        x, y = xy(np.array([code]), np.array([lo]))[0]
        _text(img, str(code), (int(x) - 10, int(y) + 20), 0.45)
    for values, colour in curves:
        pts = xy(z, values).round().astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(img, [pts], False, colour, 2, cv2.LINE_AA)
    _text(img, f"response {response.name!r}: linear value (log) vs 8-bit code", (left, 20), 0.5)
    _text(img, "R G B measured; grey: sRGB", (left, height - 10), 0.45, (90, 90, 90))
    return img


def response_curves_figure(curves: Sequence[tuple[str, np.ndarray, tuple[int, int, int], int]],
                           width: int = 900, height: int = 420) -> np.ndarray:
    """Inverse response curves side by side, in linear units and in log10: the relative linear
    value g(z) of every 8-bit code z (docs/camera.md, "The response curve").

    Parameters
    ----------
    curves : (label, (256,) g per code, RGB colour, line width) each; a label "" draws the
        curve without a legend entry (many thin fitted curves under one label).
    width, height : the picture's size in pixels (two panels).

    Returns
    -------
    (height, width, 3) uint8 RGB picture.
    """
    img = np.full((height, width, 3), 255, np.uint8)
    half = width // 2
    left, right, top, bottom = 60, 15, 30, 70
    z = np.arange(256)
    for panel, log in ((0, False), (1, True)):
        x0 = panel * half + left
        pw, ph = half - left - right, height - top - bottom
        lo, hi = (-4.0, 0.0) if log else (0.0, 1.0)

        def xy(code, value, x0=x0, pw=pw, ph=ph, lo=lo, hi=hi):
            v = np.clip(value, lo, hi)
            return np.stack([x0 + code / 255 * pw, top + (hi - v) / (hi - lo) * ph], axis=-1)

        ticks = np.arange(lo, hi + 0.5) if log else np.linspace(0, 1, 6)
        for t in ticks:
            (ax, ay), (bx, _) = xy(np.array([0, 255]), np.array([t, t]))
            cv2.line(img, (int(ax), int(ay)), (int(bx), int(ay)), (230, 230, 230), 1)
            _text(img, f"1e{int(t)}" if log else f"{t:.1f}", (x0 - 50, int(ay) + 5), 0.42)
        for code in (0, 64, 128, 192, 255):
            x, y = xy(np.array([code]), np.array([lo]))[0]
            _text(img, str(code), (int(x) - 10, int(y) + 18), 0.42)
        for _, table, colour, thick in curves:
            g = np.asarray(table, np.float64)
            keep = z >= 1 if log else z >= 0
            values = np.log10(np.maximum(g[keep], 1e-6)) if log else g[keep]
            pts = xy(z[keep], values).round().astype(np.int32).reshape(-1, 1, 2)
            cv2.polylines(img, [pts], False, colour, int(thick), cv2.LINE_AA)
        _text(img, "linear value (log10) vs 8-bit code" if log else
              "linear value vs 8-bit code", (x0, 20), 0.5)
    x = left
    for label, _, colour, _ in curves:
        if not label:
            continue
        cv2.line(img, (x, height - 22), (x + 24, height - 22), colour, 3, cv2.LINE_AA)
        _text(img, label, (x + 30, height - 17), 0.45)
        x += 40 + int(cv2.getTextSize(label, _FONT, 0.45, 1)[0][0])
    return img


def calibration_figure(views: Sequence[np.ndarray], detected: Sequence[np.ndarray],
                       projected: Sequence[np.ndarray], labels: Sequence[str], title: str,
                       cell_width: int = 400, columns: int = 3, max_views: int = 9
                       ) -> np.ndarray:
    """A calibration as a picture: each view dimmed, its detected corners (green rings) and the
    residual vectors from each corner to where the fitted camera puts it (red, magnified by
    the one factor stated in the title line, so that the largest is about 8% of a cell).

    Parameters
    ----------
    views : the views used, (H, W, 3) uint8 RGB each, all one size.
    detected, projected : per view, (k, 2) corner pixels (x = col, y = row) as found and as
        reprojected.
    labels : one line per view (its name and RMS error).
    title : the first line (the camera and the overall RMS error); the magnification is added.
    cell_width : each view's width in the picture, pixels.
    columns : views per row.
    max_views : views drawn at most (the first ones).

    Returns
    -------
    (H, W, 3) uint8 RGB picture.
    """
    n = min(len(views), max_views)
    h0, w0 = views[0].shape[:2]
    scale = cell_width / w0
    cell_h = int(round(h0 * scale))
    rows = max(1, math.ceil(n / columns))
    head = 28
    img = np.full((head + rows * cell_h, columns * cell_width, 3), 255, np.uint8)
    worst = max((float(np.abs(p - d).max()) for d, p in zip(detected[:n], projected[:n])),
                default=0.0)
    gain = 10 ** math.floor(math.log10(0.08 * cell_width / max(worst * scale, 1e-6)))
    _text(img, f"{title}; residuals x{gain:g}", (8, 19), 0.5)
    for k in range(n):
        r, c = divmod(k, columns)
        x0, y0 = c * cell_width, head + r * cell_h
        cell = cv2.resize(views[k], (cell_width, cell_h), interpolation=cv2.INTER_AREA)
        cell = (cell.astype(np.float32) * 0.55 + 255 * 0.45).astype(np.uint8)
        for (dx, dy), (px, py) in zip(detected[k], projected[k]):
            a = (int(round((dx + 0.5) * scale - 0.5)), int(round((dy + 0.5) * scale - 0.5)))
            b = (int(round(a[0] + (px - dx) * scale * gain)),
                 int(round(a[1] + (py - dy) * scale * gain)))
            cv2.circle(cell, a, 3, (20, 150, 40), 1, cv2.LINE_AA)
            cv2.line(cell, a, b, (220, 30, 30), 1, cv2.LINE_AA)
        draw_label(cell, labels[k], (4, 4), 0.45)
        img[y0:y0 + cell_h, x0:x0 + cell_width] = cell
    return img


def filter_comparison(reference: Sequence[np.ndarray], fast: Sequence[np.ndarray],
                      montecarlo: Sequence[np.ndarray], flicker: Sequence[np.ndarray],
                      valid: np.ndarray, exposure: float, size: int = 192) -> np.ndarray:
    """The filters side by side (`camlight bench --picture`): rows diffuse and glossy, columns
    exact, fast, Monte Carlo, |fast - exact| x 10, |MC - exact| x 10; a third row the temporal
    flicker of fast and Monte Carlo (std/mean of the luminance, x 2, grey). Every map is shown
    inside `valid` only.

    Parameters
    ----------
    reference, fast, montecarlo : (diffuse, glossy) of the exact filter, the fast one and the
        Monte Carlo one, (N, N, 3) linear RGB angular maps each.
    flicker : (fast, Monte Carlo) relative flicker maps, (N, N) each.
    valid : (N, N) bool, the angular disk.
    exposure : the scale of the maps' radiance before sRGB encoding.
    size : each tile's side, pixels.

    Returns
    -------
    (3 size, 5 size, 3) uint8 sRGB RGB picture, the columns' titles in white on the first row.
    """
    def tile(img, k=exposure):
        img = np.where(valid[..., None], img, 0).astype(np.float32)
        return cv2.resize(to_preview(img, k), (size, size), interpolation=cv2.INTER_NEAREST)

    rows = []
    for ref, f, m in zip(reference, fast, montecarlo):
        rows.append(np.hstack([tile(ref), tile(f), tile(m), tile(10 * np.abs(f - ref)),
                               tile(10 * np.abs(m - ref))]))
    flick = [tile(np.repeat(2 * rel[..., None], 3, -1), 1.0) for rel in flicker]
    blank = np.zeros_like(flick[0])
    rows.append(np.hstack([blank, flick[0], flick[1], blank, blank]))
    sheet = np.vstack(rows)
    labels = ["exact", "fast", "Monte Carlo", "|fast-exact| x10", "|MC-exact| x10"]
    for j, text in enumerate(labels):
        _text(sheet, text, (j * size + 6, 18), 0.5, (255, 255, 255))
    _text(sheet, "flicker (std/mean) x2", (size + 6, 2 * size + 18), 0.5, (255, 255, 255))
    return sheet


def camera_effects_figure(frames: Sequence[tuple[str, np.ndarray]], width: int = 480
                          ) -> np.ndarray:
    """Webcam frames side by side, each with its title (e.g. a perfect camera's frame and the
    same frame with camlight.capture.CameraEffects' defects), a 1-pixel grey gap between.

    Parameters
    ----------
    frames : (title, (H, W, 3) uint8 sRGB RGB codes) per panel, all of one size.
    width : each panel's width in pixels (the frames are resized to it, nearest pixel, so
        that blocking and blur show as they are).

    Returns
    -------
    (H', W', 3) uint8 RGB picture.
    """
    panels = []
    for title, codes in frames:
        codes = np.asarray(codes, np.uint8)
        h = int(round(codes.shape[0] * width / codes.shape[1]))
        big = cv2.resize(codes, (width, h), interpolation=cv2.INTER_NEAREST)
        panels.append(draw_label(np.ascontiguousarray(big), title))
    gap = np.full((panels[0].shape[0], 2, 3), 128, np.uint8)
    out = [panels[0]]
    for p in panels[1:]:
        out += [gap, p]
    return np.concatenate(out, axis=1)
