"""Every picture camlight draws for a person to look at, one module: the evaluation's figures,
the estimate folder's sheet, the training set's contact sheet, and the other commands' pictures.

The maths modules compute; this module draws what they computed (OpenCV's resizing, text and
shapes on uint8 RGB arrays) and none of them imports it. The pictures, and who writes them:

- `panorama_figure`: one panorama's estimates against the truth (`camlight eval`);
- `sweep_figure`: the room capture's rows above it (`camlight eval --sweep`);
- `sweep_methods_figure`: the sweep evaluation's configs as bars, LDR against bracketed
  sweeps, leave-one-out against the by-source split (docs/room-capture.md);
- `bracket_figure` / `false_colour`: frames in false-colour luminance (`camlight eval
  --bracket`, `camlight merge-hdr`);
- `make_sheet`: the paper's Figure 1, an estimate folder's sheet.png (camlight.outputs, for
  `convert`, `demo` and `live`);
- `preview_sheet`: samples of a training set (`camlight batch dataset`);
- `spheres_picture`: two spheres lit by combined maps (`camlight combine --spheres`);
- `lights_preview`: a map with its median-cut and dominant lights (`camlight lights`);
- `response_plot`: a camera's response curve (`camlight calibrate-response`);
- `calibration_figure`: a camera calibration's corners and residuals (`camlight
  calibrate-camera`);
- `filter_comparison`: the filters' maps and flicker (`camlight bench --picture`);
- `camera_effects_figure`: a simulated webcam frame without and with its defects
  (docs/room-capture.md, benchmarks/bench_sweep_registration.py --picture).

Every picture is (H, W, 3) uint8 RGB (sRGB encoded where it shows radiance). Labels on a
picture are `camlight.render.labels`'s; black text on a picture's own white cells is drawn here.
Nothing here needs the ``gl`` extra (the spheres are `camlight.render.sphere`'s, in numpy).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import cv2
import numpy as np

from ..colour import LUMA_WEIGHTS, SRGB_DECODE_LUT, auto_exposure, luminance, to_preview
from ..envmap import EnvMap
from ..lights import LightingDesign, direction_to_latlong_pixel, to_latlong
from ..pipeline import Estimate
from ..projections import get_projection
from .labels import draw_label
from .sphere import render_sphere

if TYPE_CHECKING:  # only named in signatures: the estimate's sheet loads none of them
    from ..merge import MergedFrame, Response
    from ..room.roommap import RoomMap

__all__ = ["SHEET_LABELS", "bracket_figure", "calibration_figure", "camera_effects_figure",
           "response_curves_figure",
           "false_colour", "filter_comparison",
           "lights_preview", "make_sheet", "panorama_figure", "preview_sheet", "response_plot",
           "spheres_picture", "sweep_figure", "sweep_methods_figure"]

_FONT = cv2.FONT_HERSHEY_SIMPLEX


def _text(img: np.ndarray, text: str, origin_px: tuple[int, int], scale: float,
          colour: tuple[int, int, int] = (0, 0, 0)) -> None:
    """One line of anti-aliased text into `img` in place, its baseline's left end at
    `origin_px` (x, y)."""
    cv2.putText(img, text, origin_px, _FONT, scale, colour, 1, cv2.LINE_AA)


def _text_cell(text: str, width: int, height: int, origin_px: tuple[int, int], line_px: int,
               scale: float) -> np.ndarray:
    """A white (height, width, 3) cell with `text` in black, its lines (split at newlines)
    `line_px` apart, the first's baseline at `origin_px`."""
    img = np.full((height, width, 3), 255, np.uint8)
    x, y = origin_px
    for i, line in enumerate(text.split("\n")):
        _text(img, line, (x, y + line_px * i), scale)
    return img


# ----------------------------------------------------------------------------------------------
# the evaluation's figures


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
    from ..evaluation import error_map, metrics  # local: heavy (outputs' sheet needs none)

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


# ----------------------------------------------------------------------------------------------
# an estimate's sheet (sheet.png)

#: the sheet's panels, left to right, one letter each
SHEET_LABELS = ("(a) frame", "(b) virtual mirror ball", "(c) diffuse", "(d) glossy",
                "(e) diffuse sphere", "(f) glossy sphere", "(g) filled radiance")

#: the sheet's panel height, pixels
_SHEET_PANEL = 256


def _panel(image_rgb8: np.ndarray, label: str, height: int = _SHEET_PANEL,
           interpolation: int = cv2.INTER_AREA) -> np.ndarray:
    """`image_rgb8` resized to `height` rows (its aspect kept), `label` on its top-left."""
    h, w = image_rgb8.shape[:2]
    width = max(1, int(round(w * height / h)))
    panel = cv2.resize(image_rgb8, (width, height), interpolation=interpolation)
    return draw_label(np.ascontiguousarray(panel), label)


def make_sheet(frame_linear: np.ndarray, estimate: Estimate, exposure: float,
               radiance: EnvMap | None = None, dominant: dict | None = None) -> np.ndarray:
    """The paper's Figure 1 as one uint8 RGB picture: (a) frame, (b) virtual mirror ball,
    (c) diffuse, (d) glossy, (e) a diffuse and (f) a glossy sphere lit by them, and with a
    radiance map (g) the filled radiance, its dominant light ringed and labelled with how much
    of it the camera saw (red: invented by the fill).

    Parameters
    ----------
    frame_linear : (H, W, 3) float32 linear RGB frame.
    estimate : its estimate, with its angular map (``maps_only`` False).
    exposure : the scale every panel's linear radiance gets before sRGB encoding.
    radiance : the filled lat-long radiance (camlight.radiance.radiance_map), or None for six
        panels.
    dominant : `camlight.outputs.dominant_light_summary` of `radiance` (the ring and its
        label), or None.

    Returns
    -------
    (256, W, 3) uint8 sRGB picture, RGB order: the panels 256 pixels high, 4-pixel gaps.
    """
    diffuse_sphere, _ = render_sphere(estimate.diffuse, None, _SHEET_PANEL,
                                      albedo=(1.0, 1.0, 1.0))
    glossy_sphere, _ = render_sphere(None, estimate.glossy, _SHEET_PANEL,
                                     specular=(1.0, 1.0, 1.0))
    nearest = cv2.INTER_NEAREST
    images = [(frame_linear, cv2.INTER_AREA), (estimate.angular.data, cv2.INTER_AREA),
              (estimate.diffuse, nearest), (estimate.glossy, nearest),
              (diffuse_sphere, cv2.INTER_AREA), (glossy_sphere, cv2.INTER_AREA)]
    panels = [_panel(to_preview(image, exposure), label, interpolation=interpolation)
              for (image, interpolation), label in zip(images, SHEET_LABELS)]
    if radiance is not None:
        panels.append(_radiance_panel(radiance, exposure, dominant))
    gap = np.full((_SHEET_PANEL, 4, 3), 32, dtype=np.uint8)
    row = []
    for p in panels:
        row += [p, gap]
    return np.concatenate(row[:-1], axis=1)


def _radiance_panel(radiance: EnvMap, exposure: float, dominant: dict | None) -> np.ndarray:
    """The sheet's panel (g): the filled radiance, its dominant light ringed (red where the
    fill invented it, green where seen or measured by the room sweep) and labelled."""
    panel = _panel(to_preview(radiance.data, exposure), SHEET_LABELS[6],
                   interpolation=cv2.INTER_LINEAR)
    if dominant is not None:
        h, w = panel.shape[:2]
        row, col = direction_to_latlong_pixel(np.asarray(dominant["direction"]), h, w)
        seen = dominant["seen_fraction"]
        source = dominant["source"]
        colour = (255, 50, 50) if source == "fill" else (60, 220, 60)
        cv2.circle(panel, (int(round(col)), int(round(row))), 10, colour, 2, cv2.LINE_AA)
        text = {"seen": f"dominant light: {100 * seen:.0f}% seen",
                "room": f"dominant light: {100 * seen:.0f}% seen, measured by the room sweep",
                }.get(source, f"dominant light: {100 * seen:.0f}% seen, invented by the fill")
        draw_label(panel, text, (4, h - 24))
    return panel


# ----------------------------------------------------------------------------------------------
# the other commands' pictures


def preview_sheet(samples: Sequence[dict], cell: int = 128) -> np.ndarray:
    """A picture of training samples, one row each: the webcam frame, the diffuse and glossy
    truth (both at one exposure per row, chosen from the diffuse map), and alpha (white: unseen).

    Parameters
    ----------
    samples : samples as `camlight.dataset.read_shard` yields them.
    cell : each map's cell size in pixels (the frame's cell is 4/3 as wide).

    Returns
    -------
    (24 + cell * len(samples), W, 3) uint8 RGB picture, a header row first.
    """
    def fit(img: np.ndarray, width: int) -> np.ndarray:
        h = min(cell, max(1, round(img.shape[0] * width / img.shape[1])))
        out = cv2.resize(img, (width, h), interpolation=cv2.INTER_AREA
                         if img.shape[1] > width else cv2.INTER_NEAREST)
        pad = np.zeros((cell, width, 3), np.uint8)
        pad[:out.shape[0]] = out
        return pad

    def label(text: str, width: int, height: int) -> np.ndarray:
        return _text_cell(text, width, height, (4, 16), 15, 0.4)

    frame_w = round(cell * 4 / 3)
    head = [label("", 150, 24), label("webcam frame (8-bit)", frame_w, 24),
            label("diffuse (exact)", cell, 24), label("glossy (exact)", cell, 24),
            label("alpha (unseen)", cell, 24)]
    rows = [np.concatenate(head, axis=1)]
    for s in samples:
        m = s["meta"]
        text = (f"{m['panorama'][:20]}\nview {m['view']}\nyaw {m['panorama_yaw_deg']:.0f} "
                f"pitch {m['pitch_deg']:.0f}\nroll {m['roll_deg']:.0f} fov {m['fov_x_deg']:.0f}"
                f"\nkey {m['key']:.2f} noise {m['noise_std']:.3f}")
        alpha = np.repeat(np.clip(s["alpha"], 0, 1)[..., None], 3, axis=-1)
        inside = s["diffuse"].reshape(-1, 3)[np.any(s["diffuse"].reshape(-1, 3) > 0, axis=1)]
        k = auto_exposure(inside, key=0.3) if len(inside) else 1.0
        cells = [label(text, 150, cell), fit(s["frame"], frame_w),
                 fit(to_preview(s["diffuse"], k), cell), fit(to_preview(s["glossy"], k), cell),
                 fit(np.round(alpha * 255).astype(np.uint8), cell)]
        rows.append(np.concatenate(cells, axis=1))
    return np.concatenate(rows, axis=0)


def spheres_picture(diffuse: np.ndarray, glossy: np.ndarray, size: int = 256) -> np.ndarray:
    """8-bit picture: a white diffuse sphere and a glossy (Phong) sphere side by side, lit by
    the filtered maps and exposed together (the diffuse sphere's mean at 0.5).

    Parameters
    ----------
    diffuse, glossy : (N, N, 3) angular maps, linear RGB (as `camlight.combine.filtered_maps`
        gives them).
    size : int, each sphere's picture size in pixels.

    Returns
    -------
    numpy.ndarray : (size, 2 size, 3) uint8 sRGB: the diffuse sphere left, the glossy right.
    """
    matte, mask = render_sphere(diffuse, None, size, albedo=(1.0, 1.0, 1.0))
    shiny, _ = render_sphere(None, glossy, size, specular=(1.0, 1.0, 1.0))
    mean = float(luminance(matte)[mask].mean())
    exposure = 0.5 / mean if mean > 0 else 1.0
    return np.concatenate([to_preview(matte, exposure), to_preview(shiny, exposure)], axis=1)


def lights_preview(latlong: EnvMap, design: LightingDesign, width: int = 1024) -> np.ndarray:
    """An 8-bit picture of the lat-long map (auto-exposed) with the median-cut regions (grey
    outlines), each light (a dot whose area grows with its power) and the dominant light (a red
    ring of its cone's size with a cross).

    Parameters
    ----------
    latlong : the map (any projection: it is shown as lat-long, `camlight.lights.to_latlong`).
    design : its `camlight.lights.extract_lights` result.
    width : the picture's width in pixels (its height keeps the 2:1 aspect).

    Returns
    -------
    (width / 2, width, 3) uint8 sRGB RGB picture.
    """
    latlong = to_latlong(latlong)
    h0, w0 = latlong.shape
    scale = width / w0
    h, w = int(round(h0 * scale)), int(width)
    img = cv2.resize(latlong.data, (w, h), interpolation=cv2.INTER_AREA if scale < 1
                     else cv2.INTER_NEAREST)
    img = np.ascontiguousarray(to_preview(img, auto_exposure(img)))
    powers = np.array([float(light.rgb @ LUMA_WEIGHTS.astype(np.float64))
                       for light in design.lights])
    top = max(float(powers.max()), 1e-300) if powers.size else 1.0
    for light, power in zip(design.lights, powers):
        r0, r1, c0, c1 = light.region
        gh, gw = light.grid
        sy, sx = h / gh, w / gw
        cv2.rectangle(img, (int(c0 * sx), int(r0 * sy)), (int(c1 * sx) - 1, int(r1 * sy) - 1),
                      (150, 150, 150), 1)
        row, col = direction_to_latlong_pixel(light.direction, h, w)
        radius = max(2, int(round(6 * math.sqrt(power / top))))
        cv2.circle(img, (int(col), int(row)), radius, (255, 220, 0), -1,  # yellow (RGB)
                   cv2.LINE_AA)
        cv2.circle(img, (int(col), int(row)), radius, (0, 0, 0), 1, cv2.LINE_AA)
    row, col = direction_to_latlong_pixel(design.dominant.direction, h, w)
    ring = max(4, int(round(design.dominant.cone_rad / math.pi * h)))
    centre = (int(round(col)), int(round(row)))
    cv2.circle(img, centre, ring, (255, 40, 40), 2, cv2.LINE_AA)
    cv2.drawMarker(img, centre, (255, 40, 40), cv2.MARKER_CROSS, 2 * ring, 1, cv2.LINE_AA)
    return img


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
