"""Exposure bracketing measured against real ground truth (docs/hdr.md).

The evaluation's webcam (camlight.capture.simulate_webcam: 800 x 600, 62 x 48 degrees, exposure
k to mean luminance 0.18) looks at the brightest region of each panorama (a lamp, a window, the
sun: the yaw is chosen so, see `brightest_yaw`) and delivers 8-bit sRGB frames at the EV stops
of a bracket; the EV 0 frame is the protocol's LDR frame. The frames are merged
(camlight.merge.merge_exposures) and compared with the truth, the unclipped exposed radiance
k E of the same view:

- ``seen_median_rel_error``: the median of |Y_est / Y_true - 1| over the seen window, the
  pixels where one of the exposures is unclipped in every channel (Y the luminance);
- ``light_power_fraction``: the recovered fraction sum Y_est Omega / sum Y_true Omega of the
  brightest light in view, the connected region around the brightest true pixel where
  Y_true >= Y_peak / 10, Omega the pixel's solid angle (pinhole: proportional to cos^3 of the
  angle from the optical axis); ``darkest_clips_light`` says whether the darkest exposure
  clipped any of it (then only a lower bound can come back);
- the pipeline as shipped (`Pipeline` with default `Settings`, the merge as its frame stage:
  `process` takes the bracket), against the
  exact lobe maps of k E (camlight.evaluation.metrics: diffuse and glossy rel-RMSE in absolute
  scale, scale-invariant RMSE, light angle);
- ``dominant_intensity_error``: the dominant light (camlight.lights.dominant_light) of the
  estimate's seen mirror-ball map against that of the truth panorama, est / true - 1, with
  ``dominant_angle_deg`` between their directions (a large angle: the truth's dominant light
  is out of view, and the error says nothing about the merge).

The same rows for the EV 0 frame alone (``ldr``) show what bracketing changes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from .camera import Camera
from .capture import default_webcam, simulate_webcam
from .colour import linear_to_srgb, luminance
from .envmap import EnvMap
from .evaluation import TRUTH_ROWS, PanoramaTruth, exact_lobe_maps, metrics
from .lights import dominant_light
from .merge import BracketMerge, MergedFrame, gains_from_ev, parse_ev
from .pipeline import Pipeline, Settings

__all__ = ["BRACKET_METRICS", "BracketResult", "brightest_yaw", "encode_bracket",
           "evaluate_bracket", "light_region"]

BRACKET_METRICS = ("seen_fraction", "seen_median_rel_error", "light_power_fraction",
                   "rel_rmse_diffuse", "rel_rmse_glossy", "si_rmse_diffuse",
                   "dominant_intensity_error")


def brightest_yaw(panorama: EnvMap, camera: Camera | None = None) -> float:
    """The yaw (radians, a whole number of pixel columns of `panorama`) that turns the
    brightest region within the camera's vertical reach to the centre of its view.

    The region's power is the luminance times solid angle, summed over the rows the camera
    sees at pitch 0 and over a box of a third of its horizontal aperture.

    Parameters
    ----------
    panorama : the lat-long truth panorama.
    camera : the webcam (its apertures give the reach and the box); default the evaluation's
        (camlight.capture.default_webcam).

    Returns
    -------
    float : the yaw in radians, 2 pi k / W for a whole number of columns k (positive turns the
        view toward +x, camlight.envmap.EnvMap.rotated).
    """
    camera = camera or default_webcam()
    h, w = panorama.shape
    dirs, _ = panorama.directions()
    elev = np.arcsin(np.clip(dirs[..., 1], -1, 1))
    reach = np.abs(elev) < 0.45 * camera.fov_y_eff
    power = (luminance(panorama.data) * panorama.solid_angles() * reach).sum(axis=0)
    box = max(1, int(round(camera.fov_x_eff / 3 / (2 * math.pi) * w)))
    smooth = np.convolve(np.concatenate([power[-box:], power, power[:box]]),
                         np.ones(box), "same")[box:-box]
    col = int(np.argmax(smooth))
    # turning by +yaw moves the panorama's columns toward lower ones (EnvMap.rotated): the
    # column col reaches the view's centre column w/2 after a shift of col - w/2 + 1/2
    shift = round(col - w / 2 + 0.5)
    return 2 * math.pi * shift / w


def encode_bracket(radiance: np.ndarray, ev: Sequence[float]) -> list[np.ndarray]:
    """What an 8-bit sRGB webcam records of linear `radiance` (H, W, 3) at each EV stop:
    radiance * 2^EV clipped to [0, 1], sRGB-encoded, rounded to codes (H, W, 3) uint8.

    Parameters
    ----------
    radiance : (H, W, 3) float32 linear RGB, exposed so that 1 is the EV 0 clip level.
    ev : the EV stops (camlight.merge.gains_from_ev orders and checks them).

    Returns
    -------
    list of (H, W, 3) uint8 : one frame per stop, RGB order, in the order of `gains_from_ev`.
    """
    return [np.round(linear_to_srgb(np.clip(radiance * np.float32(g), 0, 1)) * 255)
            .astype(np.uint8) for g in gains_from_ev(ev)]


def light_region(true_luminance: np.ndarray, fraction: float = 0.1) -> np.ndarray:
    """(H, W) bool: the 8-connected region around the brightest pixel where the luminance is
    at least `fraction` of its peak.

    Parameters
    ----------
    true_luminance : (H, W) linear luminance.
    fraction : the threshold as a share of the peak (0.1: a tenth).

    Returns
    -------
    (H, W) bool mask of that region.

    Examples
    --------
    >>> y = np.array([[0.0, 5.0, 0.0, 2.0], [0.0, 10.0, 0.0, 9.0]], np.float32)
    >>> light_region(y).astype(int).tolist()
    [[0, 1, 0, 0], [0, 1, 0, 0]]
    """
    peak = float(true_luminance.max())
    bright = (true_luminance >= fraction * peak).astype(np.uint8)
    _, labels = cv2.connectedComponents(bright, connectivity=8)
    at = np.unravel_index(int(np.argmax(true_luminance)), true_luminance.shape)
    return labels == labels[at]


def _pixel_solid_angles(camera: Camera) -> np.ndarray:
    """Relative solid angle of each pixel of a pinhole camera: cos^3 of the angle from the
    optical axis (the centre's direction)."""
    dirs = camera.pixel_directions()
    axis = camera.pixel_to_direction(np.array(camera.height / 2 - 0.5),
                                     np.array(camera.width / 2 - 0.5))
    return np.clip(dirs @ np.asarray(axis).reshape(3), 0, 1) ** 3


@dataclass
class BracketResult:
    """Rows of `evaluate_bracket`, one per (panorama, config), and pictures' inputs.

    Attributes
    ----------
    rows : one dict per (panorama, config): the module docstring's metrics and more.
    labels : the config labels, ``"ldr"`` first, then ``"bracket -4,-2,0"`` and so on.
    frames : with ``keep_frames``: panorama name -> {"truth": (H, W, 3) linear radiance,
        label: its `MergedFrame`}.
    """

    rows: list[dict] = field(default_factory=list)
    labels: list[str] = field(default_factory=list)
    frames: dict = field(default_factory=dict)  # panorama -> (truth, ldr, merged) radiance

    def summary(self) -> dict[str, dict[str, float]]:
        """Median of every metric per config label (the seen error is a median already).

        Returns
        -------
        dict : label -> {metric of BRACKET_METRICS: median over the panoramas}.
        """
        out = {}
        for label in self.labels:
            rows = [r for r in self.rows if r["config"] == label]
            out[label] = {m: float(np.median([r[m] for r in rows])) for m in BRACKET_METRICS}
        return out


def evaluate_bracket(panoramas: Sequence[str | Path], brackets: Sequence[Sequence[float]], *,
                     settings: Settings | None = None, camera: Camera | None = None,
                     truth_rows: int = TRUTH_ROWS, keep_frames: bool = False,
                     progress: Callable[[int, int, str], None] | None = None
                     ) -> BracketResult:
    """Run the protocol of the module docstring on each panorama for the EV 0 frame alone
    (``ldr``) and each bracket (a list of EV stops, e.g. [-4, -2, 0]).

    Parameters
    ----------
    panoramas : paths of the truth panoramas (lat-long HDR files).
    brackets : the brackets, each a list of EV stops.
    settings : the pipeline's settings (default `Settings()`, the shipped pipeline).
    camera : the webcam (default camlight.capture.default_webcam).
    truth_rows : rows of the reduced truth panorama the exact lobe maps are made from.
    keep_frames : keep each panorama's truth and merged frames in ``result.frames``.
    progress : called (done, total, panorama name) before each panorama and at the end.

    Returns
    -------
    BracketResult : one row per (panorama, config).

    Raises
    ------
    UsageError
        If a bracket's EV stops are unusable (camlight.merge.parse_ev).
    """
    settings = settings or Settings()
    camera = camera or default_webcam()
    brackets = [parse_ev(list(b)) for b in brackets]
    base = Pipeline(camera, settings)
    configs = [("ldr", np.array([0.0]))] + [(_label(b), b) for b in brackets]
    # the shipped pipeline with the bracket merge as its frame stage: process(frames) merges,
    # projects, filters, fills (docs/layout.md, "Frame stage")
    stages = {label: BracketMerge(ev) for label, ev in configs}
    pipelines = {label: Pipeline(camera, settings, filter=base.filter, frame_stages=(stage,))
                 for label, stage in stages.items()}
    omega = _pixel_solid_angles(camera)
    result = BracketResult(labels=[label for label, _ in configs])
    for step, path in enumerate(panoramas):
        pano = PanoramaTruth.load(path, truth_rows)
        if progress:
            progress(step, len(panoramas), pano.name)
        yaw = brightest_yaw(pano.small, camera)
        shot = simulate_webcam(pano.full, camera, yaw_rad=yaw, hdr=True)
        truth, k = shot.linear, shot.exposure
        y_true = luminance(truth)
        region = light_region(y_true)
        true_d, true_g = exact_lobe_maps(pano.small, settings.output_size,
                                         settings.glossy_exponent, yaw)
        true_light = dominant_light(EnvMap(pano.small.rotated(yaw).data * np.float32(k),
                                           "latlong"))
        for label, ev in configs:
            frames = encode_bracket(truth, ev)
            estimate = pipelines[label].process(frames)
            merged = stages[label].last
            row = {"panorama": pano.name, "config": label, "ev": ev.tolist(),
                   "yaw_deg": round(math.degrees(yaw), 6), "exposure_k": k}
            row.update(_frame_metrics(merged, truth, y_true, region, omega, ev))
            row.update(metrics(estimate.diffuse, estimate.glossy, true_d * k, true_g * k))
            est_light = dominant_light(estimate.angular)
            row["dominant_intensity"] = est_light.intensity
            row["true_dominant_intensity"] = true_light.intensity
            row["dominant_intensity_error"] = (est_light.intensity / true_light.intensity - 1
                                               if true_light.intensity > 0 else float("nan"))
            cos = float(np.clip(np.dot(est_light.direction, true_light.direction), -1, 1))
            row["dominant_angle_deg"] = math.degrees(math.acos(cos))
            result.rows.append(row)
            if keep_frames:
                result.frames.setdefault(pano.name, {"truth": truth})[label] = merged
    if progress:
        progress(len(panoramas), len(panoramas), "done")
    return result


def _label(ev: np.ndarray) -> str:
    return "bracket " + ",".join(f"{e:g}" for e in ev)


def _frame_metrics(merged: MergedFrame, truth: np.ndarray, y_true: np.ndarray,
                   region: np.ndarray, omega: np.ndarray, ev: np.ndarray) -> dict:
    y_est = luminance(merged.radiance)
    seen = merged.measured & (y_true > 0)
    rel = np.abs(y_est[seen] / y_true[seen] - 1) if seen.any() else np.array([np.nan])
    darkest = float(gains_from_ev(ev[:1])[0])
    return {
        "seen_fraction": float(seen.mean()),
        "seen_median_rel_error": float(np.median(rel)),
        "seen_p90_rel_error": float(np.percentile(rel, 90)),
        "light_pixels": int(region.sum()),
        "light_power_fraction": float((y_est * omega)[region].sum()
                                      / (y_true * omega)[region].sum()),
        "darkest_clips_light": bool((truth[region] * darkest >= 1.0).any()),
        "clipped_fraction": float(merged.clipped.mean()),
    }
