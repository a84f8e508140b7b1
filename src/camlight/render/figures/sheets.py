"""An estimate's sheet (the paper's Figure 1, sheet.png), the training set's contact
sheet, the combined maps' spheres and a map's lights."""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from ...colour import LUMA_WEIGHTS, auto_exposure, luminance, to_preview
from ...envmap import EnvMap
from ...lights import LightingDesign, direction_to_latlong_pixel, to_latlong
from ...pipeline import Estimate
from ..labels import draw_label
from ..sphere import render_sphere
from ._drawing import _text_cell

__all__ = ["SHEET_LABELS", "lights_preview", "make_sheet", "preview_sheet", "spheres_picture"]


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
