"""Frame -> estimate: the paper's pipeline, with everything that depends only on the camera
precomputed once (DESIGN.md, "The paper's pipeline").

1. The frame's linear radiance is pulled onto an M x M angular map (600 by default, bilinear),
   with the known mask: 1 where a frame pixel covers the direction. Unknown directions are 0.
2. A filter gives P and alpha of the diffuse and glossy lobes on an N x N angular map.
3. The extrapolation mode gives the final maps, final = (1 - alpha) P + alpha X.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import cv2
import numpy as np

from ._checks import as_image
from .camera import Camera
from .envmap import EnvMap
from .errors import InputError, UsageError
from .extrapolation import Extrapolation
from .filtering import FilterResult, make_filter
from .projections import get_projection
from .sh import IRRADIANCE_FACTORS, sh_basis

__all__ = ["Estimate", "Pipeline", "Settings"]


@dataclass(frozen=True)
class Settings:
    """Everything about the pipeline that is not the camera. Defaults are the paper's."""

    angular_size: int = 600
    output_size: int = 64
    filter: str = "montecarlo"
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

    def to_dict(self) -> dict:
        d = asdict(self)
        d["extrapolation"] = str(self.extrapolation)
        return d


@dataclass(frozen=True, eq=False)
class Estimate:
    """The lighting estimated from one frame.

    angular : the M x M angular map of the frame (unknown directions 0) with its known mask.
    diffuse, glossy : final N x N angular maps, linear RGB, float32.
    alpha, alpha_glossy : the unknown fraction of the diffuse and glossy lobes, (N, N).
    filtered : P and alpha before extrapolation.
    sh_radiance : (9, 3) radiance SH in the three.js/WebXR basis (camlight.sh), from the diffuse
        map: D = E / pi, so L_lm = (pi / A_l) D_lm.
    """

    angular: EnvMap
    diffuse: np.ndarray
    glossy: np.ndarray
    alpha: np.ndarray
    alpha_glossy: np.ndarray
    filtered: FilterResult
    sh_radiance: np.ndarray
    camera: Camera
    settings: Settings

    @property
    def diffuse_map(self) -> EnvMap:
        return EnvMap(self.diffuse, "angular")

    @property
    def glossy_map(self) -> EnvMap:
        return EnvMap(self.glossy, "angular")


class Pipeline:
    """The pipeline for one camera configuration; call `process(frame)` for every frame."""

    def __init__(self, camera: Camera, settings: Settings | None = None):
        self.camera = camera
        self.settings = settings or Settings()
        s = self.settings
        self.filter = make_filter(s.filter, output_size=s.output_size, samples=s.samples,
                                  glossy_exponent=s.glossy_exponent)
        self.rng = np.random.default_rng(s.seed)
        m = s.angular_size
        dirs, valid = get_projection("angular").pixel_directions(m, m)
        rows, cols, seen = camera.direction_to_pixel(dirs)
        self.known = valid & seen
        self._map_x = cols.astype(np.float32)
        self._map_y = rows.astype(np.float32)
        if s.extrapolation.prefill:
            b_rows, b_cols = camera.border_pixel(dirs)
            self._map_x = np.where(self.known, cols, b_cols).astype(np.float32)
            self._map_y = np.where(self.known, rows, b_rows).astype(np.float32)
        self._valid = valid
        out_dirs, self._out_valid = get_projection("angular").pixel_directions(s.output_size,
                                                                               s.output_size)
        omega = get_projection("angular").solid_angles(s.output_size, s.output_size)
        # radiance SH from the diffuse map: (9, N*N) weights, D_lm scaled by pi / A_l
        self._sh_from_diffuse = ((sh_basis(out_dirs) * omega[..., None]).reshape(-1, 9).T
                                 * (np.pi / IRRADIANCE_FACTORS)[:, None]).astype(np.float32)

    def check_frame(self, frame: np.ndarray) -> np.ndarray:
        frame = as_image(frame, "frame")
        if frame.shape[:2] != (self.camera.height, self.camera.width):
            raise InputError(f"frame is {frame.shape[1]}x{frame.shape[0]}, the camera "
                             f"{self.camera.width}x{self.camera.height}")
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

    def process(self, frame_linear: np.ndarray, rng: np.random.Generator | None = None
                ) -> Estimate:
        """Estimate the lighting from one linear RGB frame (H, W, 3)."""
        angular, mask = self.angular_map(frame_linear)
        result = self.filter.filter(angular, mask, self.rng if rng is None else rng)
        diffuse, glossy = self.settings.extrapolation.apply(result, angular, mask)
        diffuse[~self._out_valid] = 0.0
        glossy[~self._out_valid] = 0.0
        shown = angular.copy()
        shown[~self.known] = 0.0
        return Estimate(
            angular=EnvMap(shown, "angular", known=self.known),
            diffuse=diffuse, glossy=glossy,
            alpha=result.alpha_diffuse, alpha_glossy=result.alpha_glossy,
            filtered=result,
            sh_radiance=(self._sh_from_diffuse @ diffuse.reshape(-1, 3)).astype(np.float64),
            camera=self.camera, settings=self.settings,
        )
