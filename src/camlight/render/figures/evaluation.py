"""The evaluation's figures: one panorama's estimates against the truth, the room
capture's rows above it, the sweep evaluation's configs as bars, frames in false-colour
luminance (`camlight eval`, `eval --sweep`, `eval --bracket`, `merge-hdr`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import cv2
import numpy as np

from ...colour import auto_exposure, luminance, to_preview
from ...projections import get_projection
from ..sphere import render_sphere
from ._drawing import _text, _text_cell

if TYPE_CHECKING:  # only named in signatures
    from ...merge import MergedFrame
    from ...room.roommap import RoomMap

__all__ = ["bracket_figure", "false_colour", "panorama_figure",
           "sweep_figure", "sweep_methods_figure"]


def _error_colours(err: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Signed error -> uint8 RGB: white 0, red where the estimate is too bright, blue too dark,
    full colour at |err| >= 1 (the truth's RMS over the visible hemisphere)."""
    e = np.clip(err, -1.0, 1.0)
    rgb = np.stack([1 - np.maximum(-e, 0), 1 - np.abs(e), 1 - np.maximum(e, 0)], axis=-1)
    rgb[~valid] = 0.0
    return np.round(rgb * 255).astype(np.uint8)


def panorama_figure(maps: dict, labels: Sequence[str], cell: int = 128) -> np.ndarray:
    """The paper's figures 3 and 4, measured: one row per estimate under the truth's row.

    Columns: diffuse sphere (albedo 0.8), glossy sphere (a chrome-like Phong sphere), the
    diffuse and glossy angular maps, the unknown fraction alpha, and the diffuse error after the
    best scalar fit (white 0, red too bright, blue too dark, saturated at the truth's RMS; the
    scored region n_z >= 0 is the inner half of the disk). Every row shares the truth's exposure.
    `maps` holds "truth": (diffuse, glossy) and label: (diffuse, glossy, alpha). uint8 RGB.

    Parameters
    ----------
    maps : one panorama's entry of `camlight.evaluation.EvalResult.maps`: "truth" ->
        (diffuse, glossy) and label -> (diffuse, glossy, alpha), (N, N, 3) linear RGB angular
        maps in world frame, alpha (N, N).
    labels : the estimates' rows, in order, under the truth's; labels not in `maps` are left out.
    cell : the side of each picture cell, pixels (the label column is 150 wide).

    Returns
    -------
    numpy.ndarray : (30 + rows x cell, 150 + 6 cell, 3) uint8 sRGB RGB: a title row, then the
        truth and one row per estimate.
    """
    from ...evaluation import error_map, metrics  # local: heavy (outputs' sheet needs none)

    true_d, true_g = maps["truth"]
    n = true_d.shape[0]
    dirs, valid = get_projection("angular").pixel_directions(n, n)
    exposure = auto_exposure(true_d[valid], key=0.3)
    head = 150
    cols = ("diffuse sphere", "glossy sphere", "diffuse map", "glossy map", "alpha (unseen)",
            "diffuse error")
    rows_out = []

    def up(img):
        return cv2.resize(img, (cell, cell), interpolation=cv2.INTER_NEAREST)

    def label_cell(text, width, height):
        return _text_cell(text, width, height, (6, 22), 18, 0.45)

    title = np.concatenate([label_cell("", head, 30)] + [label_cell(c, cell, 30) for c in cols],
                           axis=1)
    rows_out.append(title)
    for label in ["truth", *labels]:
        if label not in maps:
            continue
        entry = maps[label]
        d, g = entry[0], entry[1]
        alpha = entry[2] if len(entry) > 2 else np.zeros((n, n), np.float32)
        sd, _ = render_sphere(d, None, cell, albedo=(0.8, 0.8, 0.8))
        sg, _ = render_sphere(None, g, cell, specular=(1.0, 1.0, 1.0))
        a = np.repeat((alpha * valid)[..., None], 3, axis=-1)
        err = error_map(d, true_d)
        text = "truth (exact)" if label == "truth" else label.replace("+", "\n+")
        if label != "truth":
            m = metrics(d, g, true_d, true_g)
            text += f"\nSI-RMSE D {m['si_rmse_diffuse']:.2f}\nSI-RMSE G {m['si_rmse_glossy']:.2f}" \
                    f"\nlight {m['light_angle_deg']:.0f} deg"
        cells = [label_cell(text, head, cell), to_preview(sd, exposure), to_preview(sg, exposure),
                 up(to_preview(d, exposure)), up(to_preview(g, exposure)),
                 up(np.round(np.clip(a, 0, 1) * 255).astype(np.uint8)),
                 up(_error_colours(err, valid)) if label != "truth"
                 else np.full((cell, cell, 3), 255, np.uint8)]
        rows_out.append(np.concatenate(cells, axis=1))
    return np.concatenate(rows_out, axis=0)


def sweep_figure(truth_latlong: np.ndarray, room: RoomMap, maps: dict, cell: int = 128
                 ) -> np.ndarray:
    """One panorama's picture of the room capture's evaluation: the true panorama, the room
    map and its coverage (top), then `panorama_figure`'s rows of lit spheres and maps for the
    single frame and the first two room configs in `maps` (the first highlight method's room,
    with the estimated and the true rotations), under the truth's.

    Parameters
    ----------
    truth_latlong : (H, 2H, 3) linear RGB, the true panorama as the sweep saw it (exposed).
    room : the captured `camlight.room.RoomMap` (its radiance and coverage are shown).
    maps : one panorama's entry of `camlight.room.evaluation.SweepEvalResult.maps`, as
        `panorama_figure` takes it.
    cell : the side of each picture cell of the lower rows, pixels.

    Returns
    -------
    numpy.ndarray : (h + the lower rows' height, 150 + 6 cell, 3) uint8 sRGB RGB, the three
        top tiles each a third of the width, h = width / 6 (at least 8).
    """
    rooms = [c for c in maps if c.startswith("room")][:2]  # the first method's two rows
    spheres = panorama_figure(maps, [c for c in ("prior",) if c in maps] + rooms, cell)
    width = spheres.shape[1]
    exposure = auto_exposure(truth_latlong, key=0.3)
    h = max(int(round(width / 3 / 2)), 8)
    tiles = []
    for img, label in ((to_preview(truth_latlong, exposure), "true panorama"),
                       (to_preview(room.radiance, exposure), "room map"),
                       (np.repeat(np.round(room.coverage[..., None] * 255).astype(np.uint8), 3,
                                  axis=-1), "coverage (white: seen)")):
        tile = cv2.resize(img, (width // 3, h), interpolation=cv2.INTER_AREA)
        tile = np.ascontiguousarray(tile)
        _text(tile, label, (6, 18), 0.5, (255, 64, 64))
        tiles.append(tile)
    top = np.concatenate(tiles, axis=1)
    if top.shape[1] < width:
        top = np.pad(top, ((0, 0), (0, width - top.shape[1]), (0, 0)), constant_values=255)
    return np.concatenate([top, spheres], axis=0)


#: `sweep_methods_figure`'s metrics: (key, title, target of the bracketed sweep, of the LDR one)
_SWEEP_METRICS = (("si_rmse_diffuse", "diffuse SI-RMSE", 0.07, 0.09),
                  ("si_rmse_glossy", "glossy SI-RMSE", 0.20, 0.24),
                  ("light_angle_deg", "light angle (deg)", 5.0, 7.0))
_SWEEP_COLOURS = ((70, 110, 190), (230, 130, 30), (120, 170, 90), (170, 80, 160))


def sweep_methods_figure(summaries: dict[str, dict], rows: Sequence[tuple[str, str]],
                         row_px: int = 26, panel_px: int = 300) -> np.ndarray:
    """The sweep evaluation's mean metrics as bars: one row per config, one bar per sweep
    (e.g. the LDR and the bracketed sweep), a panel per metric of _SWEEP_METRICS with the
    room capture's targets as lines (solid: the bracketed sweep's, dashed: the LDR sweep's).
    A black tick on a room config's bar marks the same config with the true rotations.

    Parameters
    ----------
    summaries : sweep name -> `SweepEvalResult.summary()` (its "configs"), in bar order.
    rows : (config, label) per row, top to bottom; a config a summary lacks draws no bar.
    row_px, panel_px : a row's height and a panel's plot width, pixels.

    Returns
    -------
    (H, W, 3) uint8 RGB picture.
    """
    label_px, top, bottom, gap = 300, 46, 40, 30
    height = top + bottom + row_px * len(rows)
    width = label_px + len(_SWEEP_METRICS) * (panel_px + gap) + 10
    img = np.full((height, width, 3), 255, np.uint8)
    names = list(summaries)
    bar = max((row_px - 6) // max(len(names), 1), 3)
    for i, (_, label) in enumerate(rows):
        _text(img, label, (8, top + i * row_px + row_px // 2 + 5), 0.42)
    for j, metric in enumerate(_SWEEP_METRICS):
        x0 = label_px + j * (panel_px + gap)
        _sweep_panel(img, summaries, rows, metric, x0, (top, height - bottom), row_px,
                     panel_px, bar)
    x = 8
    for k, name in enumerate(names):
        colour = _SWEEP_COLOURS[k % len(_SWEEP_COLOURS)]
        cv2.rectangle(img, (x, height - 18), (x + 14, height - 6), colour, -1)
        _text(img, name, (x + 20, height - 7), 0.42)
        x += 30 + 9 * len(name)
    _text(img, "| true rotations; red: targets (solid bracketed, dashed LDR)",
          (x + 10, height - 7), 0.42, (90, 90, 90))
    return img


def _sweep_panel(img: np.ndarray, summaries: dict, rows, metric: tuple, x0: int,
                 span_y: tuple[int, int], row_px: int, panel_px: int, bar: int) -> None:
    """One metric's panel of `sweep_methods_figure`, drawn into `img` from column x0: its
    title, axis, targets, ticks and a bar per config and sweep."""
    key, title, target, target_ldr = metric
    top, base = span_y
    values = [s["configs"][c][key] for s in summaries.values() for c, _ in rows
              if c in s["configs"]]
    hi = max(values + [target_ldr]) * 1.08 if values else 1.0

    def px(v):
        return int(round(x0 + min(v, hi) / hi * panel_px))

    _text(img, title, (x0, 18), 0.5)
    cv2.line(img, (x0, top - 4), (x0, base), (0, 0, 0), 1)
    for t, dashed in ((target, False), (target_ldr, True)):
        x = px(t)
        for y in range(top - 4, base, 6 if dashed else 1):
            cv2.line(img, (x, y), (x, min(y + (3 if dashed else 1), base)),
                     (200, 40, 40), 1)
    for tick in (0.0, hi / 2, hi):
        _text(img, f"{tick:.2f}" if hi < 5 else f"{tick:.0f}",
              (px(tick) - 12, base + 16), 0.38)
    for i, (config, _) in enumerate(rows):
        _sweep_bars(img, summaries, config, key, px, x0, top + i * row_px + 3, bar)


def _sweep_bars(img: np.ndarray, summaries: dict, config: str, key: str, px, x0: int,
                y0: int, bar: int) -> None:
    """One config's bars in a panel of `sweep_methods_figure`, a bar per sweep from row y0
    (`px`: a value's column), with a tick where the same config with true rotations ends."""
    for k, name in enumerate(summaries):
        m = summaries[name]["configs"].get(config)
        if m is None:
            continue
        y = y0 + k * bar
        colour = _SWEEP_COLOURS[k % len(_SWEEP_COLOURS)]
        cv2.rectangle(img, (x0 + 1, y), (px(m[key]), y + bar - 2), colour, -1)
        true = summaries[name]["configs"].get(config.replace("room[", "room-true-rotations["))
        if config.startswith("room[") and true is not None:
            x = px(true[key])
            cv2.line(img, (x, y - 1), (x, y + bar - 1), (0, 0, 0), 2)


def bracket_figure(truth: np.ndarray | None, ldr: MergedFrame, merged: MergedFrame,
                   labels: Sequence[str] = ("truth (unclipped)", "8-bit LDR (EV 0)",
                                            "merged bracket"),
                   width: int = 400, decades: tuple[float, float] = (-3.0, 3.0)) -> np.ndarray:
    """Truth (if given), LDR and merged frames side by side in false colour (`false_colour`).

    Parameters
    ----------
    truth : (H, W, 3) linear truth radiance, or None to leave it out.
    ldr, merged : the EV 0 frame and the bracket's, merged (camlight.merge.MergedFrame; their
        clipped pixels hatched).
    labels : the panels' titles (truth, LDR, merged; the last two when `truth` is None).
    width : each panel's width in pixels.
    decades : (low, high) log10 luminance range of the colour map.

    Returns
    -------
    (H, W, 3) uint8 RGB picture.
    """
    panels = [] if truth is None else [(labels[0], truth, None)]
    panels += [(labels[-2], ldr.radiance, ldr.clipped), (labels[-1], merged.radiance,
                                                         merged.clipped)]
    return false_colour(panels, width, decades)


def false_colour(panels: Sequence[tuple[str, np.ndarray, np.ndarray | None]], width: int = 400,
                 decades: tuple[float, float] = (-3.0, 3.0)) -> np.ndarray:
    """Linear frames side by side in false colour: log10 luminance from `decades`[0] to [1]
    on OpenCV's TURBO map (black below), white hatching where a value is a clipped lower bound
    (the panel's mask, (H, W) bool, or None), a colour bar below. `panels` holds
    (label, radiance (H, W, 3), clipped).

    Parameters
    ----------
    panels : (label, linear radiance (H, W, 3), clipped (H, W) bool or None) per panel.
    width : each panel's width in pixels (its height keeps the aspect).
    decades : (low, high) log10 luminance mapped to the ends of the colour map.

    Returns
    -------
    (H, W, 3) uint8 RGB picture: titled panels with 6-pixel gaps, the colour bar below.
    """
    lo, hi = decades
    out = []
    for text, data, clipped in panels:
        h = int(round(data.shape[0] * width / data.shape[1]))
        y = np.log10(np.maximum(luminance(data), 1e-12))
        t = np.clip((y - lo) / (hi - lo), 0, 1)
        rgb = cv2.applyColorMap(np.round(t * 255).astype(np.uint8), cv2.COLORMAP_TURBO)[..., ::-1]
        rgb = rgb.copy()
        rgb[y < lo] = 0
        if clipped is not None:
            hatch = ((np.add.outer(np.arange(data.shape[0]), np.arange(data.shape[1])) // 3) % 2
                     ).astype(bool)
            rgb[clipped & hatch] = 255
        rgb = cv2.resize(rgb, (width, h), interpolation=cv2.INTER_AREA)
        head = np.full((26, width, 3), 255, np.uint8)
        _text(head, text, (6, 18), 0.5)
        out.append(np.concatenate([head, rgb], axis=0))
        out.append(np.full((h + 26, 6, 3), 255, np.uint8))
    row = np.concatenate(out[:-1], axis=1)
    bar_w = row.shape[1]
    ramp = np.linspace(0, 255, bar_w - 170).astype(np.uint8)[None, :].repeat(14, axis=0)
    bar = np.full((40, bar_w, 3), 255, np.uint8)
    bar[4:18, 60:bar_w - 110] = cv2.applyColorMap(ramp, cv2.COLORMAP_TURBO)[..., ::-1]
    for d in np.arange(lo, hi + 1):
        x = int(60 + (d - lo) / (hi - lo) * (bar_w - 171))
        _text(bar, f"1e{int(d)}", (x - 12, 34), 0.4)
    _text(bar, "luminance,", (bar_w - 82, 14), 0.4)
    _text(bar, "EV 0 units", (bar_w - 82, 30), 0.4)
    return np.concatenate([row, bar], axis=0)
