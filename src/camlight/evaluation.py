"""Plausibility measured against real ground truth (docs/evaluation.md;
the paper's figure 4, measured instead of shown).

For every panorama E (a full-sphere HDR lat-long capture) and yaw:

1. Truth: E turned by the yaw (``EnvMap.rotated``), exposed by k; its diffuse and glossy maps
   computed exactly by brute force (:func:`exact_lobe_maps`) on an area-correct downsampled
   copy of E (256 x 128 lat-long by default, see ``TRUTH_ROWS``; docs/evaluation.md shows that
   this has converged).
2. Camera: :func:`camlight.capture.simulate_webcam` (800 x 600, 62 x 48 degrees, pinhole, 2 x 2
   supersampled, exposure k to mean luminance 0.18, 8-bit sRGB; optionally the unclipped float
   variant), optionally fed to a pipeline that believes in a widened equidistant camera (paper
   section 6.4).
3. The pipeline in each extrapolation mode, with an exact (noise-free) filter.
4. Metrics on luminance Y over the normals n a viewer at +z sees (n_z >= 0) of the N x N
   angular output map, each pixel weighted by its solid angle Omega (equal weight per direction
   of the sphere):

       rel_rmse = sqrt(sum Omega (Y_est - Y_true)^2 / sum Omega Y_true^2)
       si_rmse  = same with Y_est replaced by s Y_est, s = sum Omega Y_est Y_true /
                  sum Omega Y_est^2 (the best scalar fit: a webcam cannot know absolute scale)

   for the diffuse map and the glossy map, and ``light_angle_deg``: the angle between the
   dominant light directions of estimate and truth, a dominant direction being that of the
   first moment of the diffuse map's luminance over the whole sphere,
   normalize(sum Omega Y(n) n). Because D is the radiance convolved with the clamped cosine,
   this is the direction of the radiance's own first moment (its SH band-1 vector): the
   direction a renderer would give a single key light.
"""

from __future__ import annotations

import math
import os
import stat
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ._cache import KeyedCache
from .camera import Camera
from .capture import WebcamSimulator, default_webcam
from .colour import luminance
from .envmap import EnvMap, read_panorama
from .errors import InputError
from .extrapolation import (FEATURES, Extrapolation, LightingPrior, _sh_operator,
                            parse_extrapolation, sample_features, shipped_prior)
from .filtering.exact import ExactFilter
from .filtering.kernels import lobe_kernel, output_directions
from .io import content_digest
from .pipeline import Pipeline, Settings
from .projections import get_projection

__all__ = [
    "Config", "EvalResult", "METRICS", "PanoramaTruth", "TRUTH_ROWS",
    "TruthOperator", "dominant_direction", "error_map", "evaluate", "exact_lobe_maps",
    "file_digest", "find_panoramas", "fit_prior", "load_panorama", "lobe_kernel", "metrics",
    "truth_operator",
]

#: rows of the lat-long copy the truth is computed on (256 x 128 pixels)
TRUTH_ROWS = 128
METRICS = ("si_rmse_diffuse", "rel_rmse_diffuse", "si_rmse_glossy", "rel_rmse_glossy",
           "light_angle_deg")
PANORAMA_SUFFIXES = (".exr", ".hdr")


# ----------------------------------------------------------------------------------------------
# exact lobe integrals


def _output_axes(output_size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Valid directions (K, 3) of the N x N angular output map (`output_directions` without
    its +z), its mask, solid angles (N, N)."""
    axes, valid = output_directions(output_size)
    return axes[:-1], valid, get_projection("angular").solid_angles(output_size, output_size)


class TruthOperator:
    """Exact lobe integrals of every lat-long map of one shape: two (K, S) matrices, built once.

    Row i of each holds lobe_kernel(n_i, w_j) / sum_j of it for the N x N angular output axes
    n_i and the lat-long pixel centres w_j (each pixel a point light of its solid angle). A yaw
    that is a whole number of pixel columns turns the lat-long map by rolling its columns
    (exact); any other yaw resamples it (EnvMap.rotated, bilinear).

    Parameters
    ----------
    shape : (H, W) of the lat-long maps it takes (the truth copy, 128 x 256 by default).
    output_size : N, the side of the angular output maps (pixels).
    glossy_exponent : s, the normalized Phong lobe's exponent of the glossy map (the diffuse
        map is the clamped cosine).
    """

    def __init__(self, shape: tuple[int, int], output_size: int = 64,
                 glossy_exponent: float = 32.0):
        self.shape, self.output_size = tuple(shape), int(output_size)
        axes, self.valid, _ = _output_axes(self.output_size)
        ll = get_projection("latlong")
        dirs, _ = ll.pixel_directions(*self.shape)
        omega = ll.solid_angles(*self.shape)
        self._w = []
        for exponent in (None, float(glossy_exponent)):
            w = lobe_kernel(axes, dirs.reshape(-1, 3), omega.ravel(), exponent)
            w /= np.maximum(w.sum(axis=1, keepdims=True), 1e-30)
            self._w.append(w)

    def maps(self, envmap: EnvMap, yaw_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(diffuse, glossy) N x N angular maps of `envmap` turned by `yaw_rad`.

        Parameters
        ----------
        envmap : a lat-long map of the operator's `shape`, linear RGB radiance.
        yaw_rad : the turn about world +y, radians (right-handed: a light at +z moves toward
            +x), as `EnvMap.rotated`.

        Returns
        -------
        diffuse, glossy : (N, N, 3) float32 angular maps in world frame (docs/conventions.md),
            linear RGB in the map's radiance units: D(n) indexed by the normal n, G(r) by the
            reflection direction r; pixels outside the disk 0.

        Raises
        ------
        InputError : `envmap` is not lat-long of the operator's shape.
        """
        if envmap.projection != "latlong" or envmap.shape != self.shape:
            raise InputError(f"expected a {self.shape} lat-long map, got {envmap.shape} "
                             f"{envmap.projection}")
        w = self.shape[1]
        shift = yaw_rad / (2 * math.pi) * w
        if abs(shift - round(shift)) < 1e-6:
            # turning by +yaw moves a light at +z toward +x, i.e. toward lower columns
            data = np.roll(envmap.data, -int(round(shift)), axis=1)
        else:
            data = envmap.rotated(yaw_rad).data
        return self.maps_many(data[None])[0]

    def maps_many(self, stacked: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """(diffuse, glossy) of many lat-long maps at once, in one product per lobe (the
        training set's turned copies).

        Parameters
        ----------
        stacked : (V, H, W, 3) lat-long maps of the operator's `shape`, linear RGB radiance,
            already turned as wanted.

        Returns
        -------
        list of (diffuse, glossy) : per map, (N, N, 3) float32 angular maps as `maps` gives
            them.

        Raises
        ------
        InputError : `stacked` is not (V, H, W, 3) of the operator's shape.
        """
        if stacked.ndim != 4 or stacked.shape[1:] != self.shape + (3,):
            raise InputError(f"expected (V, {self.shape[0]}, {self.shape[1]}, 3) lat-long maps, "
                             f"got {stacked.shape}")
        v = stacked.shape[0]
        values = np.ascontiguousarray(stacked.reshape(v, -1, 3).transpose(1, 0, 2)
                                      .reshape(-1, v * 3), dtype=np.float32)
        n = self.output_size
        out = []
        for w_ in self._w:
            res = (w_ @ values).reshape(-1, v, 3)
            maps = np.zeros((v, n, n, 3), dtype=np.float32)
            maps[:, self.valid] = res.transpose(1, 0, 2)
            out.append(maps)
        return list(zip(out[0], out[1]))


#: the last truth operator (one panorama size at a time, as the evaluation runs them)
_TRUTH_OPERATORS: KeyedCache = KeyedCache(maxsize=1)


def exact_lobe_maps(envmap: EnvMap, output_size: int = 64, glossy_exponent: float = 32.0,
                    yaw_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Exact (brute-force) diffuse and glossy N x N angular maps of the lat-long `envmap`
    turned by `yaw_rad` (see TruthOperator; the last operator is cached). Invalid pixels 0.

    Parameters
    ----------
    envmap : a lat-long map, linear RGB radiance (the truth copy: its size sets the cost,
        K x H W per lobe).
    output_size : N, the side of the angular output maps (pixels).
    glossy_exponent : s, the glossy lobe's Phong exponent.
    yaw_rad : the turn about world +y, radians (a light at +z moves toward +x).

    Returns
    -------
    diffuse, glossy : (N, N, 3) float32 world-frame angular maps, D(n) and G(r), linear RGB in
        the map's units, each lobe's weights normalized to sum 1.
    """
    return truth_operator(envmap.shape, output_size, glossy_exponent).maps(envmap, yaw_rad)


def truth_operator(shape: tuple[int, int], output_size: int = 64,
                   glossy_exponent: float = 32.0) -> TruthOperator:
    """The `TruthOperator` of lat-long maps of one shape, the last one kept (one panorama size
    at a time, as the evaluation and the training set use them).

    Parameters
    ----------
    shape : (H, W) of the lat-long maps.
    output_size : N, the side of the angular output maps (pixels).
    glossy_exponent : s, the glossy lobe's Phong exponent.

    Returns
    -------
    TruthOperator
    """
    key = (tuple(shape), int(output_size), float(glossy_exponent))
    return _TRUTH_OPERATORS.get(key, lambda: TruthOperator(shape, output_size, glossy_exponent))


# ----------------------------------------------------------------------------------------------
# metrics


def dominant_direction(diffuse: np.ndarray) -> np.ndarray:
    """normalize(sum Omega Y(n) n) over the whole sphere of an N x N angular diffuse map.

    Parameters
    ----------
    diffuse : (N, N, 3) angular diffuse map, linear RGB, world frame; pixels outside the disk
        are ignored.

    Returns
    -------
    numpy.ndarray : (3,) float64 unit world direction (+x right, +y up, +z toward the viewer),
        the first moment of the map's luminance; +z for a black map.
    """
    n = diffuse.shape[0]
    dirs, valid = get_projection("angular").pixel_directions(n, n)
    w = get_projection("angular").solid_angles(n, n) * luminance(diffuse) * valid
    v = np.einsum("hw,hwc->c", w, dirs)
    norm = np.linalg.norm(v)
    return v / norm if norm > 0 else np.array([0.0, 0.0, 1.0])


def metrics(est_diffuse, est_glossy, true_diffuse, true_glossy) -> dict[str, float]:
    """The metrics of the module docstring for one estimate against its truth.

    Parameters
    ----------
    est_diffuse, est_glossy : (N, N, 3) the estimate's angular diffuse and glossy maps, linear
        RGB, world frame.
    true_diffuse, true_glossy : (N, N, 3) the truth's, of the same N and exposure.

    Returns
    -------
    dict : `METRICS` -> float: ``si_rmse_diffuse``, ``rel_rmse_diffuse``, ``si_rmse_glossy``,
        ``rel_rmse_glossy`` (dimensionless ratios over the visible hemisphere n_z >= 0,
        solid-angle weighted) and ``light_angle_deg`` (degrees, in [0, 180]).
    """
    n = true_diffuse.shape[0]
    dirs, valid = get_projection("angular").pixel_directions(n, n)
    w = (get_projection("angular").solid_angles(n, n) * (valid & (dirs[..., 2] >= 0))).ravel()
    out = {}
    for name, est, true in (("diffuse", est_diffuse, true_diffuse),
                            ("glossy", est_glossy, true_glossy)):
        e = luminance(est).astype(np.float64).ravel()
        t = luminance(true).astype(np.float64).ravel()
        norm = math.sqrt(max(float(np.sum(w * t * t)), 1e-300))
        ee = float(np.sum(w * e * e))
        s = float(np.sum(w * e * t)) / ee if ee > 0 else 0.0
        out[f"si_rmse_{name}"] = math.sqrt(float(np.sum(w * (s * e - t) ** 2))) / norm
        out[f"rel_rmse_{name}"] = math.sqrt(float(np.sum(w * (e - t) ** 2))) / norm
    cos = float(np.clip(dominant_direction(est_diffuse) @ dominant_direction(true_diffuse), -1, 1))
    out["light_angle_deg"] = math.degrees(math.acos(cos))
    return out


def error_map(est: np.ndarray, true: np.ndarray) -> np.ndarray:
    """Per-pixel luminance error after the best scalar fit, relative to the truth's RMS: (N, N).

    The scale s and the RMS are those of `metrics` (solid-angle weighted over n_z >= 0); the
    map itself covers the whole disk.

    Parameters
    ----------
    est, true : (N, N, 3) angular maps (estimate, truth), linear RGB, world frame.

    Returns
    -------
    numpy.ndarray : (N, N) float32 (s Y_est - Y_true) / RMS(Y_true): positive where the
        estimate is too bright; 0 outside the disk.
    """
    n = true.shape[0]
    dirs, valid = get_projection("angular").pixel_directions(n, n)
    w = get_projection("angular").solid_angles(n, n) * (valid & (dirs[..., 2] >= 0))
    e, t = luminance(est).astype(np.float64), luminance(true).astype(np.float64)
    ee = float(np.sum(w * e * e))
    s = float(np.sum(w * e * t)) / ee if ee > 0 else 0.0
    rms = math.sqrt(max(float(np.sum(w * t * t) / max(np.sum(w), 1e-300)), 1e-300))
    return ((s * e - t) / rms * valid).astype(np.float32)


# ----------------------------------------------------------------------------------------------
# panoramas


def find_panoramas(folder: str | Path) -> list[Path]:
    """The .exr and .hdr files of a folder, sorted; a clear error for a bad folder.

    Parameters
    ----------
    folder : the folder (not searched recursively; the suffix matched in any case).

    Returns
    -------
    list of pathlib.Path : the panorama files, sorted by path.

    Raises
    ------
    InputError : no such folder, not a folder, no .exr/.hdr file in it, or a name with a
        panorama's suffix that is no file (a FIFO, a socket, a device, a symbolic link to
        nothing, a folder): it is named rather than skipped without a word.
    """
    folder = Path(folder)
    if not folder.exists():
        raise InputError(f"{folder}: no such folder")
    if not folder.is_dir():
        raise InputError(f"{folder}: not a folder (expected a folder of .exr/.hdr panoramas)")
    named = sorted(p for p in folder.iterdir() if p.suffix.lower() in PANORAMA_SUFFIXES)
    for p in named:
        if not p.is_file():
            raise InputError(f"{p}: {_what_it_is(p)}, not a panorama file; move it out of the "
                             f"folder")
    files = [p for p in named if p.is_file()]
    if not files:
        raise InputError(f"{folder}: no .exr or .hdr panoramas in this folder")
    return files


def _what_it_is(p: Path) -> str:
    """What a name that is no regular file is, in words (`find_panoramas`' error)."""
    if p.is_symlink() and not p.exists():
        return f"a symbolic link to {os.readlink(p)}, which does not exist"
    mode = p.stat().st_mode
    return ("a FIFO (named pipe)" if stat.S_ISFIFO(mode) else "a folder"
            if stat.S_ISDIR(mode) else "a socket" if stat.S_ISSOCK(mode)
            else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
            else "not a regular file")


def load_panorama(path: str | Path) -> EnvMap:
    """A lat-long panorama from .exr/.hdr, checked: 2:1-ish, finite, not all black
    (`camlight.envmap.read_panorama`).

    Parameters
    ----------
    path : the .exr or .hdr file.

    Returns
    -------
    EnvMap : "latlong", (H, W, 3) float32 linear RGB (centre +z, docs/conventions.md).

    Raises
    ------
    InputError : an unreadable or corrupt file, a shape that is not a panorama, or all black.
    """
    return read_panorama(path)


@dataclass(frozen=True, eq=False)
class PanoramaTruth:
    """A panorama and the downsampled copy its truth is computed on.

    Attributes
    ----------
    name : the file's stem (the panorama's name in rows and pictures).
    full : the panorama as read, lat-long linear RGB: what the simulated webcam sees.
    small : the area-correct lat-long copy of at most `TRUTH_ROWS` rows (`full` itself when it
        is no larger): what the truth is computed on.
    """

    name: str
    full: EnvMap
    small: EnvMap

    @classmethod
    def load(cls, path: str | Path, truth_rows: int = TRUTH_ROWS) -> "PanoramaTruth":
        """Read a panorama and make its truth copy.

        Parameters
        ----------
        path : the .exr or .hdr lat-long file (`load_panorama` checks it).
        truth_rows : rows of the truth copy (`EnvMap.convert` to lat-long, area-correct);
            a panorama with no more rows is kept as it is.

        Returns
        -------
        PanoramaTruth : name, full map and truth copy.
        """
        full = load_panorama(path)
        small = full if full.shape[0] <= truth_rows else full.convert("latlong", truth_rows)
        return cls(Path(path).stem, full, small)


# ----------------------------------------------------------------------------------------------
# the protocol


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
            ext = replace(ext, prior=model)
        exts[c] = ext
    return exts, loo


# ----------------------------------------------------------------------------------------------
# the learned prior (extrapolation mode ``prior``)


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
