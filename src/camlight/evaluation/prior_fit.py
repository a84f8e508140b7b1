"""Fitting the learned prior (extrapolation mode ``prior``) on ground-truth panoramas:
the per-frame statistics of each panorama (and its mirror image) and the ridge fit
(`fit_prior`; the model and its file are `camlight.extrapolation.prior`'s)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ..camera import Camera
from ..capture import WebcamSimulator, default_webcam
from ..colour import luminance
from ..envmap import EnvMap
from ..extrapolation import FEATURES, Extrapolation, LightingPrior, _sh_operator, sample_features
from ..filtering.exact import ExactFilter
from ..io import content_digest
from ..pipeline import Pipeline, Settings
from .panoramas import PanoramaTruth
from .truth import TRUTH_ROWS, _output_axes, exact_lobe_maps

__all__ = ["file_digest", "fit_prior"]


def file_digest(path: str | Path) -> str:
    """First 16 hex digits of the SHA-256 of a file: how a prior knows its training panoramas.

    Parameters
    ----------
    path : the file.

    Returns
    -------
    str : 16 lowercase hex digits (of `camlight.io.content_digest`).

    Raises
    ------
    InputError
        If the file cannot be read.
    """
    return content_digest(path)[:16]


def fit_prior(panoramas: Sequence[str | Path], *, yaws: int = 12, ridge: float = 1e-2,
              iters: int = 3, settings: Settings | None = None, camera: Camera | None = None,
              truth_rows: int = TRUTH_ROWS,
              progress: Callable[[int, int, str], None] | None = None):
    """Fit the ``prior`` mode's LightingPrior on panoramas (see camlight.extrapolation).

    Every panorama is seen at `yaws` evenly spaced yaws, as it is and mirrored left-right
    (a mirrored room is a room), by the LDR webcam of the protocol (at 200 x 150 pixels: the
    features and the filtered seen part do not depend on the resolution). For each frame the
    final diffuse map over the visible hemisphere is Y_final = y_s + X W, with y_s = (1 - alpha) Y_P
    the seen part and X = alpha mu B_j(d) f_k the fill's (B_j the cosine-filtered SH basis): the
    protocol's own error is linear in W, and LightingPrior.solve minimizes its scale-invariant
    form. The per-frame statistics are kept, so that leave-one-out refits are exact and cheap.

    Parameters
    ----------
    panoramas : paths of the training lat-long .exr/.hdr panoramas.
    yaws : how many yaws, evenly spaced over 2 pi about world +y, each panorama is seen at.
    ridge : the ridge regularization of the solve, relative to the mean diagonal of its normal
        matrix (see `LightingPrior.solve`).
    iters : rounds of re-solving with each frame's best scale (the scale-invariant
        refinement; 0 solves once).
    settings : the pipeline's `Settings` (default `Settings()`): output size, glossy exponent,
        angular size; the extrapolation is "average" (the prior's features and seen part).
    camera : the webcam (default `default_webcam`), used at 200 x 150 pixels.
    truth_rows : rows of the lat-long copy the truth is computed on.
    progress : called as progress(done, total, panorama name) before each frame and once at
        the end; total = panoramas x yaws x 2.

    Returns
    -------
    LightingPrior : the fitted prior, with the names, file digests and per-frame statistics
        of its training panoramas.
    """
    settings = settings or Settings()
    statistics = _PriorStatistics(settings, (camera or default_webcam()).with_size(200, 150))
    names, digests = [], []
    total = len(panoramas) * yaws * 2
    step = 0
    for index, path in enumerate(panoramas):
        pano = PanoramaTruth.load(path, truth_rows)
        for flip in (False, True):
            small = _mirrored(pano.small, flip)
            sim = WebcamSimulator(_mirrored(pano.full, flip), statistics.camera)
            for i in range(yaws):
                if progress:
                    progress(step, total, pano.name)
                step += 1
                yaw = 2 * math.pi * i / yaws
                statistics.add(index, sim.frame(yaw), small, yaw)
        names.append(pano.name)
        digests.append(file_digest(path))
    if progress:
        progress(total, total, "done")
    return LightingPrior.solve(statistics.arrays(), ridge, iters, names, digests)


def _mirrored(envmap: EnvMap, flip: bool) -> EnvMap:
    """A lat-long map mirrored left-right where `flip`, else the map itself."""
    return EnvMap(np.ascontiguousarray(envmap.data[:, ::-1]), "latlong") if flip else envmap


class _PriorStatistics:
    """`fit_prior`'s per-frame statistics, one frame at a time: the weighted normal-equation
    pieces of Y_final = y_s + X W over the visible hemisphere (`LightingPrior.solve` reads
    them: ``panorama``, ``a``, ``gy``, ``gs``, ``ts``, ``ss``)."""

    def __init__(self, settings: Settings, camera: Camera):
        self.settings, self.camera = settings, camera
        filt = ExactFilter(settings.output_size, settings.glossy_exponent,
                           settings.angular_size)
        self.pipe = Pipeline(camera, replace(settings, extrapolation=Extrapolation("average")),
                             filter=filt)
        axes, self.valid, omega = _output_axes(settings.output_size)
        self.w_px = (omega[self.valid] * (axes[:, 2] >= 0)).astype(np.float64)
        self.basis = _sh_operator(settings.output_size, None).astype(np.float64)  # (K, 9)
        self.stats: dict[str, list] = {k: [] for k in ("panorama", "a", "gy", "gs", "ts", "ss")}

    def add(self, index: int, frame, small: EnvMap, yaw: float) -> None:
        """One frame's statistics: the webcam's `frame` of panorama `index` (its truth from
        the lat-long copy `small`) at `yaw`."""
        valid, w_px, stats = self.valid, self.w_px, self.stats
        true_d, _ = exact_lobe_maps(small, self.settings.output_size,
                                    self.settings.glossy_exponent, yaw)
        y_true = luminance(true_d[valid] * frame.exposure).astype(np.float64)
        projected = self.pipe.project(frame.linear)
        res = self.pipe.filter_projected(projected)
        mu, _, f = sample_features(projected.seen)
        alpha = res.alpha_diffuse[valid].astype(np.float64)
        y_seen = (1.0 - alpha) * luminance(res.p_diffuse[valid]).astype(np.float64)
        x = ((alpha * mu)[:, None, None] * self.basis[:, :, None] * f[None, None, :]) \
            .reshape(-1, 9 * len(FEATURES))
        wt = w_px / max(float(np.sum(w_px * y_true ** 2)), 1e-30)
        stats["panorama"].append(index)
        stats["a"].append(x.T @ (x * wt[:, None]))
        stats["gy"].append(x.T @ (wt * y_true))
        stats["gs"].append(x.T @ (wt * y_seen))
        stats["ts"].append(float(np.sum(wt * y_true * y_seen)))
        stats["ss"].append(float(np.sum(wt * y_seen * y_seen)))

    def arrays(self) -> dict[str, np.ndarray]:
        """The statistics as arrays, one row a frame (``panorama`` int32, the rest float32)."""
        return {k: np.asarray(v, dtype=np.int32 if k == "panorama" else np.float32)
                for k, v in self.stats.items()}
