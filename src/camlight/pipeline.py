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
from dataclasses import asdict, dataclass, field

import cv2
import numpy as np

from ._checks import as_image
from .camera import Camera
from .envmap import EnvMap
from .errors import InputError, UsageError
from .extrapolation import Extrapolation
from .filtering import FilterResult, make_filter
from .filtering.fast import LinearFilterOperator, build_operator, camera_quadrature
from .projections import get_projection
from .sh import IRRADIANCE_FACTORS, sh_basis, sh_irradiance

__all__ = ["Estimate", "Pipeline", "Settings"]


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
            if int(getattr(self, name)) < 1:
                raise UsageError(f"{name} must be at least 1, got {getattr(self, name)}")
        if not self.glossy_exponent > 0:
            raise UsageError(f"the glossy exponent must be > 0, got {self.glossy_exponent}")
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
        self.camera = camera
        self.settings = settings or Settings()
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
        self._map_x = cols.astype(np.float32)
        self._map_y = rows.astype(np.float32)
        if s.extrapolation.prefill:
            b_rows, b_cols = camera.border_pixel(dirs)
            self._map_x = np.where(self.known, cols, b_cols).astype(np.float32)
            self._map_y = np.where(self.known, rows, b_rows).astype(np.float32)
        # the picture of the known directions: clamped coordinates are what BORDER_REPLICATE
        # reads; unknown ones point outside the frame and read BORDER_CONSTANT's 0
        self._show_x = np.where(self.known, np.clip(cols, 0, camera.width - 1), -16
                                ).astype(np.float32)
        self._show_y = np.where(self.known, np.clip(rows, 0, camera.height - 1), -16
                                ).astype(np.float32)
        out_dirs, self._out_valid = get_projection("angular").pixel_directions(s.output_size,
                                                                               s.output_size)
        omega = get_projection("angular").solid_angles(s.output_size, s.output_size)
        # radiance SH from the diffuse map: (9, N*N) weights, D_lm scaled by pi / A_l
        self._sh_from_diffuse = ((sh_basis(out_dirs) * omega[..., None]).reshape(-1, 9).T
                                 * (np.pi / IRRADIANCE_FACTORS)[:, None]).astype(np.float32)
        self.operator = fast_operator(camera, s) if self.fast else None
        if self.operator is not None:
            self._points_x = self.operator.point_cols[None]
            self._points_y = self.operator.point_rows[None]

    def check_frame(self, frame: np.ndarray) -> np.ndarray:
        frame = as_image(frame, "frame")
        if frame.shape[:2] != (self.camera.height, self.camera.width):
            raise InputError(f"frame is {frame.shape[1]}x{frame.shape[0]}, the camera "
                             f"{self.camera.width}x{self.camera.height}")
        return frame

    def _frame_shape_only(self, frame: np.ndarray) -> np.ndarray:
        """The fast path's check: shape and dtype here; finiteness on what is read of it."""
        frame = np.asarray(frame)
        if frame.ndim != 3 or frame.shape[2] not in (3, 4):
            return self.check_frame(frame)
        if frame.shape[:2] != (self.camera.height, self.camera.width):
            raise InputError(f"frame is {frame.shape[1]}x{frame.shape[0]}, the camera "
                             f"{self.camera.width}x{self.camera.height}")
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
                            borderMode=cv2.BORDER_REPLICATE)
        mask = self._valid if self.settings.extrapolation.prefill else self.known
        angular[~mask] = 0.0
        return angular, mask

    def shown_angular(self, frame_linear: np.ndarray) -> np.ndarray:
        """The angular map of the known directions only (unknown 0), as the estimate shows it:
        one remap, no masking pass."""
        frame = self._frame_shape_only(frame_linear)
        return cv2.remap(frame, self._show_x, self._show_y, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_CONSTANT, borderValue=0)

    def fast_filter(self, frame_linear: np.ndarray) -> tuple[FilterResult, np.ndarray]:
        """The fast filter on a frame: (P and alpha, the operator's cell inputs). Reads the
        frame only at the angular map's sample points (bilinear, as the map would)."""
        op = self.operator
        if op is None:
            raise UsageError(f"fast_filter needs the 'fast' filter, not {self.settings.filter!r}")
        frame = self._frame_shape_only(frame_linear)
        values = cv2.remap(frame, self._points_x, self._points_y, cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_REPLICATE)[0]
        cells = op.cell_means(values)
        if not np.isfinite(cells).all():
            raise InputError("frame: NaN or infinite values where the camera sees; expected "
                             "finite radiance")
        q_d, q_g = op.apply(cells)
        return op.result(q_d, q_g), cells

    def _fill_value(self, result: FilterResult, cells: np.ndarray) -> np.ndarray:
        """X of the extrapolation for the fast path (Extrapolation.fill_value without the map)."""
        ext = self.settings.extrapolation
        if ext.mode == "constant":
            return np.asarray(ext.rgb, dtype=np.float32)
        if ext.mode == "average" and result.centre_alpha < 1.0:
            return np.asarray(result.centre_p, dtype=np.float32)
        return self.operator.known_mean(cells)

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
        if self.fast:
            result, cells = self.fast_filter(frame_linear)
            x = self._fill_value(result, cells)
            diffuse = x + (1.0 - result.alpha_diffuse[..., None]) * (result.p_diffuse - x)
            glossy = x + (1.0 - result.alpha_glossy[..., None]) * (result.p_glossy - x)
            angular = None
            if not maps_only:
                shown = self.shown_angular(frame_linear)
                angular = EnvMap(shown, "angular", known=self.known)
            return self._finish(result, diffuse.astype(np.float32, copy=False),
                                glossy.astype(np.float32, copy=False), angular)
        angular, mask = self.angular_map(frame_linear)
        result = self.filter.filter(angular, mask, self.rng if rng is None else rng)
        diffuse, glossy = self.settings.extrapolation.apply(result, angular, mask)
        shown = None
        if not maps_only:
            data = angular.copy()
            data[~self.known] = 0.0
            shown = EnvMap(data, "angular", known=self.known)
        return self._finish(result, diffuse, glossy, shown)
