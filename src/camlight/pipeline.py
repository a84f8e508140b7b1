"""Frame -> estimate: the paper's pipeline, with everything that depends only on the camera
precomputed once (DESIGN.md, "The paper's pipeline").

1. The frame's linear radiance is pulled onto an M x M angular map (600 by default, bilinear),
   with the known mask: 1 where a frame pixel covers the direction. Unknown directions are 0.
2. A filter gives P and alpha of the diffuse and glossy lobes on an N x N angular map.
3. The extrapolation mode gives the final maps, final = (1 - alpha) P + alpha X.

With the default filter, ``fast`` (docs/filtering.md), steps 1 and 2 are one precomputed linear
operator of the frame: the frame is read only at the angular map's sample points, and the
angular map itself is built only for the estimate's picture of it (skip it with
``process(frame, maps_only=True)``). The ``montecarlo`` (the paper's) and ``reference`` (exact,
slow) filters take the angular map.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import asdict, dataclass, field, replace

import cv2
import numpy as np

from ._checks import as_image, check_frame_dtype, check_non_negative, expect_type
from .camera import Camera
from .envmap import EnvMap
from .errors import InputError, UsageError
from .extrapolation import DIRECTIONAL_MODES, Extrapolation
from .filtering import FilterResult, make_filter
from .filtering.fast import LinearFilterOperator, build_operator, camera_quadrature
from .projections import get_projection
from .sh import IRRADIANCE_FACTORS, sh_basis, sh_irradiance

__all__ = ["Estimate", "Pipeline", "Settings"]


#: the largest Phong exponent of the glossy lobe: a lobe of about 0.2 degrees, far narrower
#: than a pixel of the maps (beyond it the lobe's normalization overflows float32)
MAX_EXPONENT = 1e5


@dataclass(frozen=True)
class Settings:
    """Everything about the pipeline that is not the camera. Defaults are the paper's, except
    the filter: ``fast`` computes the paper's integrals exactly, without its noise."""

    angular_size: int = 600
    output_size: int = 64
    filter: str = "fast"
    samples: int = 50
    glossy_exponent: float = 32.0
    extrapolation: Extrapolation = field(default_factory=Extrapolation)
    seed: int | None = None

    def __post_init__(self) -> None:
        for name in ("angular_size", "output_size", "samples"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise UsageError(f"{name} must be a whole number >= 1, got {value!r}")
        if not (isinstance(self.glossy_exponent, (int, float, np.number))
                and 0 < self.glossy_exponent <= MAX_EXPONENT):
            raise UsageError(f"the glossy exponent must be in (0, {MAX_EXPONENT:g}], got "
                             f"{self.glossy_exponent}")
        if isinstance(self.extrapolation, str):  # Settings(extrapolation="average")
            from .extrapolation import parse_extrapolation
            object.__setattr__(self, "extrapolation", parse_extrapolation(self.extrapolation))
        expect_type(self.extrapolation, Extrapolation, "extrapolation",
                    "a name such as 'average' or camlight.extrapolation.Extrapolation('average')")
        if self.seed is not None and (isinstance(self.seed, bool) or not isinstance(
                self.seed, (int, np.integer)) or self.seed < 0):
            raise UsageError(f"seed must be a whole number >= 0 or None, got {self.seed!r}")
        from .filtering import FILTERS
        if self.filter not in FILTERS:
            raise UsageError(f"unknown filter {self.filter!r}; expected one of: "
                             f"{', '.join(FILTERS)}")

    def to_dict(self) -> dict:
        d = asdict(self)
        d["extrapolation"] = str(self.extrapolation)
        return d


@dataclass(frozen=True, eq=False)
class Estimate:
    """The lighting estimated from one frame.

    angular : the M x M angular map of the frame (unknown directions 0) with its known mask;
        None when the estimate was made with ``maps_only=True``.
    diffuse, glossy : final N x N angular maps, linear RGB, float32.
    alpha, alpha_glossy : the unknown fraction of the diffuse and glossy lobes, (N, N).
    filtered : P and alpha before extrapolation.
    sh_radiance : (9, 3) radiance SH in the three.js/WebXR basis (camlight.sh), from the diffuse
        map: D = E / pi, so L_lm = (pi / A_l) D_lm.
    sh_irradiance : (9, 3) irradiance SH, E_lm = A_l L_lm (Ramamoorthi and Hanrahan 2001).
    """

    angular: EnvMap | None
    diffuse: np.ndarray
    glossy: np.ndarray
    alpha: np.ndarray
    alpha_glossy: np.ndarray
    filtered: FilterResult
    sh_radiance: np.ndarray
    camera: Camera
    settings: Settings
    sh_irradiance: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.sh_irradiance is None:
            object.__setattr__(self, "sh_irradiance", sh_irradiance(self.sh_radiance))

    @property
    def diffuse_map(self) -> EnvMap:
        return EnvMap(self.diffuse, "angular")

    @property
    def glossy_map(self) -> EnvMap:
        return EnvMap(self.glossy, "angular")


#: fast operators by (camera, angular size, output size, exponent, prefill): building one takes
#: a second or two, and live sessions or tests rebuild pipelines for the same camera
_OPERATORS: OrderedDict[tuple, LinearFilterOperator] = OrderedDict()
_OPERATORS_KEPT = 4


def fast_operator(camera: Camera, settings: Settings) -> LinearFilterOperator:
    """The fast filter's operator for a camera and settings (cached, the last few kept)."""
    key = (camera, settings.angular_size, settings.output_size,
           float(settings.glossy_exponent), settings.extrapolation.prefill)
    op = _OPERATORS.get(key)
    if op is None:
        quad, _, mean_points = camera_quadrature(camera, settings.angular_size,
                                                 settings.extrapolation.prefill)
        op = build_operator(quad, settings.output_size, settings.glossy_exponent,
                            mean_points=mean_points, complete=settings.extrapolation.prefill)
        _OPERATORS[key] = op
        while len(_OPERATORS) > _OPERATORS_KEPT:
            _OPERATORS.popitem(last=False)
    _OPERATORS.move_to_end(key)
    return op


class Pipeline:
    """The pipeline for one camera configuration; call `process(frame)` for every frame."""

    def __init__(self, camera: Camera, settings: Settings | None = None):
        self.camera = expect_type(camera, Camera, "camera",
                                  "e.g. camlight.Camera.from_degrees(640, 480, 62, 48)")
        self.settings = expect_type(settings if settings is not None else Settings(), Settings,
                                    "settings")
        s = self.settings
        self.fast = s.filter == "fast"
        self.filter = make_filter(s.filter, output_size=s.output_size, samples=s.samples,
                                  glossy_exponent=s.glossy_exponent)
        self.rng = np.random.default_rng(s.seed)
        m = s.angular_size
        dirs, valid = get_projection("angular").pixel_directions(m, m)
        rows, cols, seen = camera.direction_to_pixel(dirs)
        self.known = valid & seen
        self._valid = valid
        # Remap tables. Known directions read the frame at clamped coordinates (what
        # BORDER_REPLICATE reads); the others point outside it and read BORDER_CONSTANT's 0, so
        # no masking pass is needed. A prefill mode reads the border pixel there instead.
        w, h = camera.width, camera.height
        self._show_x = np.where(self.known, np.clip(cols, 0, w - 1), -16).astype(np.float32)
        self._show_y = np.where(self.known, np.clip(rows, 0, h - 1), -16).astype(np.float32)
        if s.extrapolation.prefill:
            b_rows, b_cols = camera.border_pixel(dirs)
            self._map_x = np.where(valid, np.where(self.known, np.clip(cols, 0, w - 1), b_cols),
                                   -16).astype(np.float32)
            self._map_y = np.where(valid, np.where(self.known, np.clip(rows, 0, h - 1), b_rows),
                                   -16).astype(np.float32)
        else:
            self._map_x, self._map_y = self._show_x, self._show_y
        out_dirs, self._out_valid = get_projection("angular").pixel_directions(s.output_size,
                                                                               s.output_size)
        omega = get_projection("angular").solid_angles(s.output_size, s.output_size)
        # radiance SH from the diffuse map: (9, N*N) weights, D_lm scaled by pi / A_l
        self._sh_from_diffuse = ((sh_basis(out_dirs) * omega[..., None]).reshape(-1, 9).T
                                 * (np.pi / IRRADIANCE_FACTORS)[:, None]).astype(np.float32)
        self.operator = fast_operator(camera, s) if self.fast else None
        if self.operator is not None:
            self._points_x = self.operator.point_cols
            self._points_y = self.operator.point_rows
            self._sh_from_compact = self.operator.diffuse.compact_weights(
                self._sh_from_diffuse.astype(np.float64)).astype(np.float32)

    def _check_size(self, frame: np.ndarray) -> None:
        if frame.shape[:2] != (self.camera.height, self.camera.width):
            raise InputError(f"frame is {frame.shape[1]}x{frame.shape[0]}, the camera "
                             f"{self.camera.width}x{self.camera.height}")

    def check_frame(self, frame: np.ndarray) -> np.ndarray:
        check_frame_dtype(frame)
        frame = as_image(frame, "frame")
        self._check_size(frame)
        check_non_negative(frame)
        return frame

    def _frame_shape_only(self, frame: np.ndarray) -> np.ndarray:
        """The fast path's check: shape and dtype here; finiteness on what is read of it."""
        frame = np.asarray(frame)
        check_frame_dtype(frame)
        if frame.ndim != 3 or frame.shape[2] not in (3, 4):
            return self.check_frame(frame)
        self._check_size(frame)
        if frame.shape[2] == 4:
            frame = frame[..., :3]
        if frame.dtype != np.float32 or not frame.flags.c_contiguous:
            frame = np.ascontiguousarray(frame, dtype=np.float32)
        return frame

    def angular_map(self, frame_linear: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(angular RGB (M, M, 3), mask) of a linear frame. The mask is the known mask, or, for
        a prefill mode, every valid direction (the unknown ones were filled from the border)."""
        frame = self.check_frame(frame_linear)
        angular = cv2.remap(frame, self._map_x, self._map_y, cv2.INTER_LINEAR,
                            borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        mask = self._valid if self.settings.extrapolation.prefill else self.known
        return angular, mask

    def shown_angular(self, frame_linear: np.ndarray) -> np.ndarray:
        """The angular map of the known directions only (unknown 0), as the estimate shows it:
        one remap, no masking pass."""
        frame = self._frame_shape_only(frame_linear)
        return cv2.remap(frame, self._show_x, self._show_y, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_CONSTANT, borderValue=0)

    def fast_compact(self, frame_linear: np.ndarray):
        """The fast filter on a frame: (compact P of the diffuse and glossy lobes, the cell
        inputs). Reads the frame only at the angular map's sample points (bilinear, as the map
        would); see camlight.filtering.fast."""
        op = self.operator
        if op is None:
            raise UsageError(f"the fast path needs the 'fast' filter, not {self.settings.filter!r}")
        frame = self._frame_shape_only(frame_linear)
        if self._points_x.size:
            values = cv2.remap(frame, self._points_x, self._points_y, cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_REPLICATE)
        else:  # the camera covers no pixel of the angular map: nothing is known
            values = np.zeros(self._points_x.shape + (3,), np.float32)
        cells = op.cell_means(values)
        if not np.isfinite(cells).all():
            raise InputError("frame: NaN or infinite values where the camera sees; expected "
                             "finite radiance")
        check_non_negative(cells, "frame")
        p_d, p_g = op.compact(cells)
        return p_d, p_g, cells

    def fast_filter(self, frame_linear: np.ndarray) -> FilterResult:
        """P and alpha of the fast filter for a frame, as angular maps."""
        p_d, p_g, _ = self.fast_compact(frame_linear)
        return self.operator.result(p_d, p_g)

    def _fill_value(self, centre_p: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """X of the extrapolation for the fast path (Extrapolation.fill_value without the map)."""
        ext = self.settings.extrapolation
        if ext.mode == "constant":
            return np.asarray(ext.rgb, dtype=np.float32)
        if ext.mode == "average" and self.operator.centre_alpha < 1.0:
            return centre_p.astype(np.float32)
        return self.operator.known_mean(cells)

    def _process_fast(self, frame_linear: np.ndarray, maps_only: bool) -> Estimate:
        op = self.operator
        p_d, p_g, cells = self.fast_compact(frame_linear)
        result = op.result(p_d, p_g)
        x = self._fill_value(result.centre_p, cells)
        final_d = op.diffuse.compact_final(p_d, x)
        final_g = op.glossy.compact_final(p_g, x)
        sh = (self._sh_from_compact @ final_d).astype(np.float64)
        angular = None
        if not maps_only:
            angular = EnvMap(self.shown_angular(frame_linear), "angular", known=self.known)
        return Estimate(
            angular=angular, diffuse=op.diffuse.to_map(final_d), glossy=op.glossy.to_map(final_g),
            alpha=result.alpha_diffuse, alpha_glossy=result.alpha_glossy, filtered=result,
            sh_radiance=sh, camera=self.camera, settings=self.settings,
            sh_irradiance=sh_irradiance(sh),
        )

    def _finish(self, result: FilterResult, diffuse: np.ndarray, glossy: np.ndarray,
                angular: EnvMap | None) -> Estimate:
        diffuse[~self._out_valid] = 0.0
        glossy[~self._out_valid] = 0.0
        sh = (self._sh_from_diffuse @ diffuse.reshape(-1, 3)).astype(np.float64)
        return Estimate(
            angular=angular, diffuse=diffuse, glossy=glossy,
            alpha=result.alpha_diffuse, alpha_glossy=result.alpha_glossy, filtered=result,
            sh_radiance=sh, camera=self.camera, settings=self.settings,
            sh_irradiance=sh_irradiance(sh),
        )

    def process(self, frame_linear: np.ndarray, rng: np.random.Generator | None = None,
                maps_only: bool = False) -> Estimate:
        """Estimate the lighting from one linear RGB frame (H, W, 3).

        `rng` draws the Monte Carlo filter's directions (default: the pipeline's own, seeded by
        `Settings.seed`); other filters ignore it. With `maps_only` the estimate's `angular` is
        None: the fast filter then never builds the M x M map (the live path).
        """
        ext = self.settings.extrapolation
        if ext.mode in DIRECTIONAL_MODES:
            # [issue 4 hook] a directional mode's X(d) (camlight.extrapolation) reads the seen
            # part of the angular map: the filter's P and alpha, then Extrapolation.apply.
            angular = self.shown_angular(frame_linear)
            result = self.fast_filter(frame_linear) if self.fast else \
                self.filter.filter(angular, self.known, self.rng if rng is None else rng)
            ext = replace(ext, glossy_exponent=self.settings.glossy_exponent)
            diffuse, glossy = ext.apply(result, angular, self.known)
            shown = None if maps_only else EnvMap(angular, "angular", known=self.known)
            return self._finish(result, diffuse, glossy, shown)
        if self.fast:
            return self._process_fast(frame_linear, maps_only)
        angular, mask = self.angular_map(frame_linear)
        result = self.filter.filter(angular, mask, self.rng if rng is None else rng)
        diffuse, glossy = self.settings.extrapolation.apply(result, angular, mask)
        shown = None
        if not maps_only:
            data = angular if not self.settings.extrapolation.prefill else \
                self.shown_angular(frame_linear)
            shown = EnvMap(data, "angular", known=self.known)
        return self._finish(result, diffuse, glossy, shown)
