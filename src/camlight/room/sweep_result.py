"""What `camlight eval --sweep` measured (`camlight.room.evaluation.evaluate_sweep`): its
configs and highlight methods, the rows' labels, the result and its summary, and the brightest
light the summary scores.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from ..evaluation import METRICS
from .highlights import _component_holding

__all__ = ["BRIGHTEST_LEVEL", "BRIGHTEST_TOLERANCE", "HIGHLIGHT_LOO_MIN", "HIGHLIGHT_METHODS",
           "SWEEP_CONFIGS", "SweepEvalResult", "brightest_light", "config_label",
           "panorama_source"]

SWEEP_CONFIGS = ("prior", "room", "room-true-rotations")

#: how the lights clipped in every frame are raised (`evaluate_sweep`'s ``highlights``):
#: kept as floors; the shipped law; the law refitted leaving the panorama out; the law fitted
#: on the other source's panoramas only (blender_* for pmndrs_*, and the reverse); the light's
#: own measured profile (camlight.room.highlights.ProfileEstimate, fitted to nothing), with the
#: prior that fills what the sweep never saw left out of the panorama ("profile") or of its
#: source ("profile-split"); and "oracle", the truth's own radiance given to every channel that
#: clipped in every frame: no estimate, the bound any estimate of what clipped can reach
HIGHLIGHT_METHODS = ("floor", "shipped", "loo", "split", "profile", "profile-split", "oracle")


def panorama_source(name: str) -> str:
    """The source a panorama comes from, by its name's prefix (the by-source split).

    Parameters
    ----------
    name : e.g. "blender_studio".

    Returns
    -------
    str : the part before the first "_" ("blender", "pmndrs"), the whole name without one.

    Examples
    --------
    >>> panorama_source("pmndrs_studio"), panorama_source("room")
    ('pmndrs', 'room')
    """
    return name.split("_", 1)[0]


def config_label(config: str, method: str) -> str:
    """The row label of a room config raised by a highlight method: "room[profile]".

    Parameters
    ----------
    config : "room" or "room-true-rotations".
    method : one of HIGHLIGHT_METHODS, or "file".

    Returns
    -------
    str

    Examples
    --------
    >>> config_label("room", "loo")
    'room[loo]'
    """
    return f"{config}[{method}]"


#: with at least this many panoramas the highlight model is refitted leaving each one out
HIGHLIGHT_LOO_MIN = 5
#: the brightest light's power counts as recovered within this relative error (25%)
BRIGHTEST_TOLERANCE = 0.25
#: the brightest light of the truth: its pixels above this fraction of the truth's brightest
#: pixel, connected to it, grown by one map pixel (the accumulation's blur)
BRIGHTEST_LEVEL = 0.1


@dataclass
class SweepEvalResult:
    """What `evaluate_sweep` measured.

    Attributes
    ----------
    rows : one dict per (panorama, config): the evaluation's metrics. Configs: "prior" (the
        single frame, its prior leave-one-out), "prior-split" (its prior fitted on the other
        source's panoramas, with ``split``), and per highlight method m "room[m]" and
        "room-true-rotations[m]".
    sweeps : one dict per panorama: frames used and skipped, keyframes, loop closures,
        coverage, rotation error percentiles (degrees), capture speed, the room's scale, the
        bracket's stops, the brightest light's recovered power per method, and with
        ``self_calibrate`` the camera found (``capture_camera``: model, fov_x_deg,
        distortion; None otherwise).
    rotation_errors_deg : panorama -> (n,) angle between each registered frame's rotation
        and the true one, degrees.
    maps : with ``keep_maps``: panorama -> the (N, N, 3) truth and estimated maps per config.
    rooms : with ``keep_maps``: panorama -> (true lat-long radiance, captured RoomMap).
    """

    rows: list[dict] = field(default_factory=list)       # one per (panorama, config)
    sweeps: list[dict] = field(default_factory=list)     # one per panorama
    rotation_errors_deg: dict = field(default_factory=dict)  # panorama -> (n,) registered
    maps: dict = field(default_factory=dict)             # panorama -> figure maps
    rooms: dict = field(default_factory=dict)            # panorama -> (truth lat-long, RoomMap)

    def configs(self) -> list[str]:
        """The configs of the rows, in the order they first appear.

        Returns
        -------
        list of str
        """
        return list(dict.fromkeys(r["config"] for r in self.rows))

    def summary(self) -> dict:
        """Mean metrics per config; pooled rotation error percentiles; mean coverage; the
        brightest light's recovered power.

        Returns
        -------
        dict : "configs" (config -> metric -> mean), rotation_median/p95/max_deg (pooled over
            the panoramas, when any frame registered), mean_coverage_sphere,
            mean_coverage_view_diffuse, mean_frames_skipped, mean_capture_fps,
            frames_skipped_total, frames_total, and "brightest" (method -> the fraction of the
            panoramas whose brightest light, unclipped at the shortest exposure, came within
            25% of its true power, and their count).
        """
        out: dict = {"configs": {}}
        for c in self.configs():
            rows = [r for r in self.rows if r["config"] == c]
            out["configs"][c] = {m: float(np.mean([r[m] for r in rows])) for m in METRICS}
        out.update(self._rotation_summary())
        if self.sweeps:
            out.update(self._sweep_means())
            out["brightest"] = self._brightest_summary()
        return out

    def _rotation_summary(self) -> dict:
        """rotation_median/p95/max_deg pooled over the panoramas (empty when no frame
        registered)."""
        errs = np.concatenate([np.asarray(v) for v in self.rotation_errors_deg.values()]) \
            if self.rotation_errors_deg else np.zeros(0)
        if not errs.size:
            return {}
        return {"rotation_median_deg": float(np.median(errs)),
                "rotation_p95_deg": float(np.percentile(errs, 95)),
                "rotation_max_deg": float(errs.max())}

    def _sweep_means(self) -> dict:
        """The sweeps' mean coverage, frames skipped and capture speed, and the frame
        totals."""
        out = {}
        for key in ("coverage_sphere", "coverage_view_diffuse", "frames_skipped",
                    "capture_fps"):
            out[f"mean_{key}"] = float(np.mean([s[key] for s in self.sweeps]))
        out["frames_skipped_total"] = int(sum(s["frames_skipped"] for s in self.sweeps))
        out["frames_total"] = int(sum(s["frames"] for s in self.sweeps))
        return out

    def _brightest_summary(self) -> dict:
        """Per method, the fraction of the panoramas whose brightest light (unclipped at the
        shortest exposure) came within BRIGHTEST_TOLERANCE of its true power."""
        unclipped = [s for s in self.sweeps if s["brightest"]["unclipped"]]
        out: dict = {"unclipped_panoramas": len(unclipped)}
        for m in self.sweeps[0]["brightest"]["ratio"]:
            ok = [abs(s["brightest"]["ratio"][m] - 1.0) <= BRIGHTEST_TOLERANCE
                  for s in unclipped]
            out[m] = float(np.mean(ok)) if ok else None
        return out


def brightest_light(truth: np.ndarray) -> np.ndarray:
    """The brightest light of a lat-long truth (H, 2H, 3): the pixels above BRIGHTEST_LEVEL of
    its brightest one (mean RGB) connected to it (8 neighbours, across the seam), grown by one
    pixel. (H, 2H) bool.

    Parameters
    ----------
    truth : (H, 2H, 3) linear lat-long radiance.

    Returns
    -------
    (H, 2H) bool mask.

    Examples
    --------
    >>> truth = np.full((8, 16, 3), 0.1, np.float32); truth[3, 5] = 10.0; truth[3, 6] = 5.0
    >>> int(brightest_light(truth).sum())     # two pixels and the ring around them
    12
    """
    lum = np.asarray(truth, np.float64).mean(axis=-1)
    seed = np.zeros(lum.shape, bool)
    seed[np.unravel_index(int(np.argmax(lum)), lum.shape)] = True
    region = _component_holding(lum >= BRIGHTEST_LEVEL * lum.max(), seed).astype(np.uint8)
    grown = cv2.dilate(np.concatenate([region[:, -1:], region, region[:, :1]], axis=1),
                       np.ones((3, 3), np.uint8))[:, 1:-1]
    return grown.astype(bool)
