"""The ground-truth protocol: each panorama and yaw through the simulated webcam and the
pipeline in every configuration, scored against the exact truth (`evaluate`, `Config`,
`EvalResult`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .._cache import KeyedCache
from ..camera import Camera
from ..capture import WebcamSimulator, default_webcam
from ..extrapolation import Extrapolation, parse_extrapolation, shipped_prior
from ..filtering.exact import ExactFilter
from ..pipeline import Pipeline, Settings
from .panoramas import PanoramaTruth
from .prior_fit import file_digest
from .truth import METRICS, TRUTH_ROWS, exact_lobe_maps, metrics

__all__ = ["Config", "EvalResult", "evaluate"]


@dataclass(frozen=True)
class Config:
    """One row of the table: an extrapolation mode, a camera variant.

    Attributes
    ----------
    mode : an extrapolation mode as `parse_extrapolation` reads it (e.g. "average", "border",
        "prior").
    hdr : the camera delivers the unclipped linear frame instead of 8-bit sRGB.
    widen : factor on both apertures of the equidistant camera the pipeline believes in (paper
        section 6.4); 1 keeps the simulated webcam's own pinhole model.
    """

    mode: str
    hdr: bool = False
    widen: float = 1.0

    @property
    def label(self) -> str:
        """The row's name: the mode, then ``+widenW`` and ``+hdr`` where they apply."""
        return self.mode + (f"+widen{self.widen:g}" if self.widen != 1.0 else "") + \
            ("+hdr" if self.hdr else "")

    @property
    def extrapolation(self) -> Extrapolation:
        """The `Extrapolation` that `mode` names (`parse_extrapolation`)."""
        return parse_extrapolation(self.mode)


@dataclass
class EvalResult:
    """Everything `evaluate` measured: one row per (panorama, yaw, config), and maps to show.

    Attributes
    ----------
    rows : one dict per (panorama, yaw, config): ``panorama``, ``yaw_deg`` (degrees),
        ``config`` (its label), ``mode``, ``hdr``, ``widen``, ``prior_loo`` and the `METRICS`.
    configs : the configs, in the table's order.
    maps : panorama name -> {"truth": (diffuse, glossy), label: (diffuse, glossy, alpha)} at
        the first yaw: (N, N, 3) linear RGB angular maps in world frame at the camera's
        exposure, alpha (N, N) the unseen fraction of the diffuse lobe.
    truth_rows : rows of the lat-long copy the truth was computed on.
    """

    rows: list[dict] = field(default_factory=list)
    configs: list[Config] = field(default_factory=list)
    maps: dict = field(default_factory=dict)  # panorama -> {"truth": (d, g), label: (d, g, a)}
    truth_rows: int = TRUTH_ROWS

    def summary(self) -> dict[str, dict[str, float]]:
        """Mean of every metric per config label over all rows.

        Returns
        -------
        dict : config label -> {metric name: mean over the panoramas and yaws}, in `configs`
            order (NaN for a config with no rows).
        """
        out = {}
        for c in self.configs:
            rows = [r for r in self.rows if r["config"] == c.label]
            out[c.label] = {m: float(np.mean([r[m] for r in rows])) for m in METRICS}
        return out


class _Runner:
    """Pipelines per (camera, prefill or not), sharing one filter; estimates per config.

    Every estimate goes through the public Pipeline the CLI ships: one projection and one
    filter call per frame and prefill kind, then `Pipeline.estimate` with each config's fill.
    `filter_name` None: the evaluation's own ExactFilter is the pipeline's filter
    (independent of the filters under test, deterministic); else a name of FILTERS, run as
    `convert` and `live` run it (the fast filter as its camera operator)."""

    def __init__(self, settings: Settings, filter_name: str | None = None):
        self.settings = settings
        self.filter_name = filter_name
        # the exact filter (the default, or named) is built once and shared by every pipeline
        self.filter = ExactFilter(settings.output_size, settings.glossy_exponent,
                                  settings.angular_size) if filter_name in (None, "exact") \
            else None
        self._pipelines: KeyedCache[Pipeline] = KeyedCache(maxsize=64)

    def pipeline(self, camera: Camera, ext: Extrapolation) -> Pipeline:
        def build() -> Pipeline:
            settings = replace(self.settings, extrapolation=ext)
            if self.filter is not None:
                return Pipeline(camera, settings, filter=self.filter)
            return Pipeline(camera, replace(settings, filter=self.filter_name))

        return self._pipelines.get((camera, ext.prefill), build)

    def estimate(self, camera: Camera, frame: np.ndarray, exts: Sequence[Extrapolation]):
        """(diffuse, glossy, alpha) per extrapolation; one filter call per prefill kind."""
        results = {}
        out = []
        for ext in exts:
            pipe = self.pipeline(camera, ext)
            if ext.prefill not in results:
                projected = pipe.project(frame)
                results[ext.prefill] = (projected, pipe.filter_projected(projected))
            projected, filtered = results[ext.prefill]
            est = pipe.estimate(projected, filtered, fill=ext.fill(), maps_only=True)
            out.append((est.diffuse, est.glossy, est.alpha))
        return out


#: the last runner (its exact filter and its pipelines), kept between calls as the truth operator
#: is: a batch worker evaluates one panorama a call, and building the exact filter's weights
#: again for each was a quarter of its time
_RUNNERS: KeyedCache[_Runner] = KeyedCache(maxsize=1)


def _runner_for(settings: Settings, filter_name: str | None = None) -> _Runner:
    """The `_Runner` of `settings` and `filter_name`, the last one kept (see `_RUNNERS`)."""
    return _RUNNERS.get((settings, filter_name), lambda: _Runner(settings, filter_name))


def evaluate(panoramas: Sequence[str | Path], *, yaws_rad: Sequence[float] = (0.0,),
             configs: Sequence[Config] = (Config("average"),), settings: Settings | None = None,
             camera: Camera | None = None, truth_rows: int = TRUTH_ROWS, keep_maps: bool = True,
             prior=None, filter_name: str | None = None,
             progress: Callable[[int, int, str], None] | None = None) -> EvalResult:
    """Run the protocol of the module docstring.

    `panoramas` are paths of lat-long .exr/.hdr files; each is scored at every yaw in every
    config. `settings` are the pipeline's (output size, glossy exponent, angular size); the
    extrapolation comes from each config. Maps of the first yaw are kept for pictures.
    `filter_name` None filters with the evaluation's own ExactFilter; a name of FILTERS (e.g.
    the fast one) runs that filter instead.

    The ``prior`` mode uses `prior` (default: the shipped LightingPrior); a panorama that prior
    was fitted on (same file digest) is scored by the prior refitted without it (leave-one-out),
    never by a model that has seen it; such rows say ``"prior_loo": true``.

    Parameters
    ----------
    panoramas : paths of lat-long .exr/.hdr panoramas (e.g. `find_panoramas`).
    yaws_rad : the turns of each panorama about world +y, radians (a light at +z moves toward
        +x); the camera stays put, looking along +z.
    configs : the table's rows: mode and camera variant each.
    settings : the pipeline's `Settings` (default `Settings()`); its extrapolation is replaced
        by each config's.
    camera : the simulated webcam (default `default_webcam`: 800 x 600, 62 x 48 degrees); a
        config's widening reads its frame as equidistant with both apertures x widen.
    truth_rows : rows of the lat-long copy the truth is computed on.
    keep_maps : keep the first yaw's maps in `EvalResult.maps` (for
        `camlight.render.figures.panorama_figure`).
    prior : the LightingPrior of the ``prior`` mode, or None for the shipped one.
    filter_name : None for `ExactFilter`, else a name of the filter registry.
    progress : called as progress(done, total, text) before each (panorama, yaw) and once at
        the end with done == total.

    Returns
    -------
    EvalResult : the rows (metrics per panorama, yaw and config), the configs, the kept maps.

    Raises
    ------
    InputError : an unreadable or unusable panorama (before that panorama's work).
    """
    settings = settings or Settings()
    camera = camera or default_webcam()
    scorer = _Scorer(_runner_for(settings, filter_name), camera, settings, configs)
    result = EvalResult(configs=list(configs), truth_rows=truth_rows)
    total = len(panoramas) * len(yaws_rad)
    step = 0
    for path in panoramas:
        pano = PanoramaTruth.load(path, truth_rows)
        exts, loo = _extrapolations(configs, path, prior, settings)
        sim = WebcamSimulator(pano.full, camera)  # the camera's sample directions, once
        for yi, yaw in enumerate(yaws_rad):
            if progress:
                progress(step, total, f"{pano.name} yaw {math.degrees(yaw):.0f}")
            keep = keep_maps and yi == 0
            rows, maps = scorer.view(pano, sim, exts, loo, yaw, keep)
            result.rows += rows
            if keep:
                result.maps.setdefault(pano.name, {}).update(maps)
            step += 1
    if progress:
        progress(total, total, "done")
    return result


class _Scorer:
    """`evaluate`'s scoring of one view (a panorama at a yaw) in every config: the configs
    grouped by the frame they read (hdr, widen), each frame made once."""

    def __init__(self, runner: _Runner, camera: Camera, settings: Settings,
                 configs: Sequence[Config]):
        self.runner, self.camera, self.settings = runner, camera, settings
        self.groups: dict[tuple[bool, float], list[Config]] = {}
        for c in configs:
            self.groups.setdefault((c.hdr, c.widen), []).append(c)

    def view(self, pano: PanoramaTruth, sim: WebcamSimulator, exts: dict, loo: bool,
             yaw: float, keep: bool) -> tuple[list[dict], dict]:
        """The rows of one view, one a config, and (where `keep`) its maps as
        `EvalResult.maps` holds a panorama's (else {})."""
        settings = self.settings
        true_d, true_g = exact_lobe_maps(pano.small, settings.output_size,
                                         settings.glossy_exponent, yaw)
        rows, maps = [], {}
        frames, radiance = {}, None
        for (hdr, widen), cs in self.groups.items():
            if hdr not in frames:  # the LDR and HDR frames of a view: one lookup
                radiance = sim.radiance(yaw) if radiance is None else radiance
                frames[hdr] = sim.frame(yaw, hdr=hdr, radiance=radiance)
            frame = frames[hdr]
            cam = self.camera if widen == 1.0 else replace(self.camera, model="equidistant",
                                                           widen=float(widen))
            k = frame.exposure
            estimates = self.runner.estimate(cam, frame.linear, [exts[c] for c in cs])
            for c, (d, g, a) in zip(cs, estimates):
                row = {"panorama": pano.name, "yaw_deg": round(math.degrees(yaw), 6),
                       "config": c.label, "mode": c.mode, "hdr": c.hdr, "widen": c.widen,
                       "prior_loo": loo and c.mode == "prior"}
                row.update(metrics(d, g, true_d * k, true_g * k))
                rows.append(row)
                if keep:
                    maps[c.label] = (d, g, a)
            if keep:
                maps["truth"] = (true_d * k, true_g * k)
        return rows, maps


def _extrapolations(configs, path, prior, settings):
    """Each config's Extrapolation for one panorama, and whether the prior left it out."""
    exts, loo = {}, False
    for c in configs:
        ext = replace(c.extrapolation, glossy_exponent=settings.glossy_exponent)
        if ext.mode == "prior":
            model = prior if prior is not None else shipped_prior()
            digest = file_digest(path)
            if digest in model.digests:
                model, loo = model.without(model.digests.index(digest)), True
            ext = ext.with_options(prior=model)
        exts[c] = ext
    return exts, loo
