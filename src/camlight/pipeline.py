"""Frame -> estimate: the paper's pipeline, with everything that depends only on the camera
precomputed once (docs/filtering.md). `Pipeline.process` is one straight line:

0. Frame stages (optional): callables frame -> linear frame, in order (e.g. an HDR merge of a
   bracket); the last must give the camera's (H, W, 3) linear RGB.
1. Project: the frame's linear radiance on the M x M angular map's directions (600 by default,
   bilinear), with the known mask: 1 where a frame pixel covers the direction. The seen samples
   (`camlight.extrapolation.Seen`) are what the fill reads.
2. Filter: P and alpha of the diffuse and glossy lobes on an N x N angular map.
3. Fill: X, the radiance of the unseen part of every lobe (`camlight.extrapolation.Fill`).
4. Blend, once: final = X + (1 - alpha) (P - X) (`camlight.filtering.kernels.blend`).
5. SH of the final diffuse map, and the Estimate.

With the default filter, ``fast`` (docs/filtering.md), steps 1 and 2 are one precomputed linear
operator of the camera's frames: the frame is read only at the angular map's sample points, and
the fills read those same samples, so the M x M map itself is made only for the estimate's
picture of it (skip it with ``process(frame, maps_only=True)``). The other filters (and any
object with a ``filter(angular_rgb, known, rng)`` method) take the angular map.
"""

from __future__ import annotations

import copy
import threading
from dataclasses import asdict, dataclass, field
from typing import Callable, Sequence

import cv2
import numpy as np

from ._checks import as_image, check_frame_dtype, check_non_negative, expect_type
from ._encoded_reader import _EncodedReader
from .camera import Camera
from .colour import EncodedFrame
from .envmap import EnvMap
from .errors import InputError, UsageError
from .extrapolation import Extrapolation, Fill, Seen, SeenGeometry, parse_extrapolation
from .filtering import FILTERS, FilterResult, make_filter
from .filtering.fast import on_subpixel_grid
from .filtering.kernels import blend
from .projections import get_projection
from .sh import IRRADIANCE_FACTORS, sh_basis, sh_irradiance

__all__ = ["Estimate", "FrameStage", "Pipeline", "Projected", "Settings"]

#: a frame stage: anything -> the next stage's input; the last gives a linear (H, W, 3) frame
FrameStage = Callable[[object], np.ndarray]


#: the largest Phong exponent of the glossy lobe: a lobe of about 0.2 degrees, far narrower
#: than a pixel of the maps (beyond it the lobe's normalization overflows float32)
MAX_EXPONENT = 1e5


@dataclass(frozen=True)
class Settings:
    """Everything about the pipeline that is not the camera. Defaults are the paper's, except
    the filter: ``fast`` computes the paper's integrals exactly, without its noise.

    Attributes
    ----------
    angular_size : M, the side in pixels of the angular map the frame is projected on (600).
    output_size : N, the side in pixels of the diffuse and glossy angular maps (64).
    filter : the filter's name in `camlight.filtering.FILTERS`: ``fast`` (default),
        ``montecarlo`` (the paper's), ``reference`` (brute force, slow) or ``exact`` (exact
        over pixel blocks; docs/layout.md, "What each filter computes").
    samples : directions drawn per output pixel and lobe by the ``montecarlo`` filter (50).
    glossy_exponent : the Phong exponent s of the glossy lobe, in (0, 1e5] (32).
    extrapolation : the fill of the unseen directions (`camlight.extrapolation.Extrapolation`:
        a fill's name and its own options; a mode's text, ``"constant:0.5"``, is parsed); a
        room is chosen here only: ``Extrapolation("room", {"room": room_map})``.
    seed : the seed of the pipeline's random generator (the Monte Carlo filter's directions),
        a whole number >= 0; None draws fresh entropy.

    Raises
    ------
    UsageError
        If a size or the sample count is not a whole number >= 1, the exponent or the seed is
        out of range, the filter or extrapolation is not a known one, or the filter cannot read
        an angular map of that size (the ``exact`` filter's blocks: a multiple of 5).
    """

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
            object.__setattr__(self, "extrapolation", parse_extrapolation(self.extrapolation))
        expect_type(self.extrapolation, Extrapolation, "extrapolation",
                    "a name such as 'average' or camlight.extrapolation.Extrapolation('average')")
        if self.seed is not None and (isinstance(self.seed, bool) or not isinstance(
                self.seed, (int, np.integer)) or self.seed < 0):
            raise UsageError(f"seed must be a whole number >= 0 or None, got {self.seed!r}")
        if self.filter not in FILTERS:
            raise UsageError(f"unknown filter {self.filter!r}; expected one of: "
                             f"{', '.join(FILTERS)}")
        check = getattr(FILTERS[self.filter], "check_angular_size", None)
        if check is not None:  # a filter that reads the angular map by blocks: before any work
            check(self.angular_size)

    def to_dict(self) -> dict:
        """The settings as plain JSON-ready values (the estimate folder's ``settings``).

        Returns
        -------
        dict : the fields by name, ``extrapolation`` as its text (``"room"`` with a room), then
            ``room``: None, or the room fill's room summarized (`RoomMap.summary`).
        """
        room = self.extrapolation.options.get("room")  # the room fill's option, or none
        return {**asdict(self), "extrapolation": str(self.extrapolation),
                "room": None if room is None else room.summary()}


@dataclass(frozen=True, eq=False)
class Estimate:
    """The lighting estimated from one frame.

    All maps are angular maps in the world frame (centre +z, toward the viewer; image right
    +x, up +y; docs/conventions.md); pixels outside the disk are 0.

    Attributes
    ----------
    angular : the M x M angular map of the frame (`camlight.EnvMap`, linear RGB, unknown
        directions 0) with its known mask; None when the estimate was made with
        ``maps_only=True``.
    diffuse, glossy : final (N, N, 3) angular maps, linear RGB, float32: D(n) indexed by the
        normal, G(r) by the reflected direction.
    alpha, alpha_glossy : (N, N) the unknown fraction of the diffuse and glossy lobes, in [0, 1].
    filtered : P and alpha before the fill (`camlight.filtering.FilterResult`).
    sh_radiance : (9, 3) radiance SH in the three.js/WebXR basis (camlight.sh), from the diffuse
        map: D = E / pi, so L_lm = (pi / A_l) D_lm.
    camera : the camera the frame came from (`camlight.Camera`).
    settings : the pipeline's `Settings`.
    sh_irradiance : (9, 3) irradiance SH, E_lm = A_l L_lm (Ramamoorthi and Hanrahan 2001);
        computed from `sh_radiance` when None is given.
    frame : the frame it was made from, as the pipeline read it (`Projected.frame`: linear
        (H, W, 3), or an 8-bit `EncodedFrame` kept encoded), or None.
    seen : the frame's seen samples (`camlight.extrapolation.Seen`), or None.
    fill : the fill that gave X (`camlight.extrapolation.Fill`), or None. With `frame` and
        `seen` it is what the filled radiance map needs (`camlight.radiance.radiance_map`):
        no pipeline and no second projection.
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
    frame: object = field(default=None, repr=False)
    seen: Seen | None = field(default=None, repr=False)
    fill: Fill | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.sh_irradiance is None:
            object.__setattr__(self, "sh_irradiance", sh_irradiance(self.sh_radiance))

    @property
    def diffuse_map(self) -> EnvMap:
        """The diffuse map as an N x N angular `camlight.EnvMap` (linear RGB, no mask)."""
        return EnvMap(self.diffuse, "angular")

    @property
    def glossy_map(self) -> EnvMap:
        """The glossy map as an N x N angular `camlight.EnvMap` (linear RGB, no mask)."""
        return EnvMap(self.glossy, "angular")


class Projected:
    """A frame on the pipeline's sample directions (step 1): what the filter and fill read.

    Made by `Pipeline.project`; the parameters are kept as attributes of the same names.

    Parameters
    ----------
    frame : the checked linear frame (H, W, 3) float32 (an 8-bit `EncodedFrame` stays
        encoded on the fast path).
    seen : the seen samples (`camlight.extrapolation.Seen`).
    angular, mask : the (M, M, 3) linear RGB angular map and the (M, M) bool mask the filter
        sees (map filters; else None).
    cells : the fast operator's cell means, (cells, 3) float32 (the fast filter; else None).
    """

    __slots__ = ("frame", "seen", "angular", "mask", "cells")

    def __init__(self, frame, seen, angular=None, mask=None, cells=None):
        self.frame, self.seen, self.angular, self.mask, self.cells = \
            frame, seen, angular, mask, cells


class Pipeline:
    """The pipeline for one camera configuration; call `process(frame)` for every frame.

    Parameters
    ----------
    camera : the camera model and orientation (camlight.camera.Camera).
    settings : everything else (Settings); its `filter` and `extrapolation` name the filter and
        the fill unless given here.
    filter : a filter object instead of the one Settings names: either with
        ``for_camera(camera, angular_size, prefill)`` giving a camera operator (the fast filter)
        or with ``filter(angular_rgb, known, rng) -> FilterResult`` on the angular map.
    fill : a `camlight.extrapolation.Fill` instead of the one Settings names.
    frame_stages : callables applied in order to what `process` is given, before projection
        (e.g. an HDR merge of a bracket of LDR frames); the last returns the linear frame.

    Attributes
    ----------
    camera, settings, filter, fill, frame_stages : as given (or made from `settings`).
    rng : the Monte Carlo filter's numpy Generator, seeded by ``settings.seed``.
    known : (M, M) bool, the angular map's directions a frame pixel covers.
    output_valid : (N, N) bool, the output maps' pixels inside the angular disk.
    operator : the fast filter's camera operator
        (`camlight.filtering.fast.LinearFilterOperator`), or None for a map filter.
    geometry : the seen samples' `camlight.extrapolation.SeenGeometry`, which the fill reads.

    Raises
    ------
    UsageError
        If `camera` or `settings` is not of its type.
    InputError
        If the fill refuses the camera (`Fill.check_camera`; the room's: any but its capture's).
    """

    def __init__(self, camera: Camera, settings: Settings | None = None, *, filter=None,
                 fill: Fill | None = None, frame_stages: Sequence[FrameStage] = ()):
        self.camera = expect_type(camera, Camera, "camera",
                                  "e.g. camlight.Camera.from_degrees(640, 480, 62, 48)")
        s = self.settings = expect_type(settings if settings is not None else Settings(),
                                        Settings, "settings")
        self.fill = fill if fill is not None else s.extrapolation.fill()
        self.fill.check_camera(camera)  # a fill bound to one camera refuses the others
        self.frame_stages = tuple(frame_stages)
        self.filter = filter if filter is not None else make_filter(
            s.filter, output_size=s.output_size, samples=s.samples,
            glossy_exponent=s.glossy_exponent)
        self.rng = np.random.default_rng(s.seed)
        prefill = self.fill.prefill
        m = s.angular_size
        dirs, valid = get_projection("angular").pixel_directions(m, m)
        rows, cols, seen = camera.direction_to_pixel(dirs)
        self.known = valid & seen
        omega_m = get_projection("angular").solid_angles(m, m)
        self._valid = valid
        # Remap tables. Known directions read the frame at clamped coordinates (what
        # BORDER_REPLICATE reads); the others point outside it and read BORDER_CONSTANT's 0, so
        # no masking pass is needed. A prefill fill reads the border pixel there instead.
        w, h = camera.width, camera.height
        # (on the fast operator's 1/4096-pixel grid, so that both read the same coordinates)
        self._show_x = on_subpixel_grid(np.where(self.known, np.clip(cols, 0, w - 1), -16))
        self._show_y = on_subpixel_grid(np.where(self.known, np.clip(rows, 0, h - 1), -16))
        if prefill:
            b_rows, b_cols = camera.border_pixel(dirs)
            self._map_x = on_subpixel_grid(
                np.where(valid, np.where(self.known, np.clip(cols, 0, w - 1), b_cols), -16))
            self._map_y = on_subpixel_grid(
                np.where(valid, np.where(self.known, np.clip(rows, 0, h - 1), b_rows), -16))
        else:
            self._map_x, self._map_y = self._show_x, self._show_y
        out_dirs, self.output_valid = get_projection("angular").pixel_directions(s.output_size,
                                                                                 s.output_size)
        omega = get_projection("angular").solid_angles(s.output_size, s.output_size)
        # radiance SH from the diffuse map: (9, N*N) weights, D_lm scaled by pi / A_l
        self._sh_from_diffuse = ((sh_basis(out_dirs) * omega[..., None]).reshape(-1, 9).T
                                 * (np.pi / IRRADIANCE_FACTORS)[:, None]).astype(np.float32)
        for_camera = getattr(self.filter, "for_camera", None)
        self.operator = for_camera(camera, m, prefill) if for_camera is not None else None
        order = None
        if self.operator is not None:
            # the fill reads the samples in the operator's own layout: its first points are
            # the seen pixels in row-major order; border points and padding weigh 0
            order = self.operator.point_index.ravel()
            order = np.where(order < int(np.count_nonzero(self.known & (omega_m > 0))), order, -1)
        #: the seen samples' geometry, in the layout the projection gives them
        self.geometry = SeenGeometry(self.known, s.output_size, s.glossy_exponent, order)
        self._reader: _EncodedReader | None = None
        self._reader_lock = threading.Lock()

    def __getstate__(self) -> dict:  # the reader and its lock are rebuilt where it is used
        state = self.__dict__.copy()
        state["_reader"], state["_reader_lock"] = None, None
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._reader_lock = threading.Lock()

    @property
    def fast(self) -> bool:
        """Whether the filter runs as a camera operator (reads the frame at sample points)."""
        return self.operator is not None

    def with_fill(self, fill: Fill) -> "Pipeline":
        """This pipeline with another fill, sharing the precomputation when the projection
        is the same (the fill's `prefill` unchanged); else a new one. This one is unchanged.

        Parameters
        ----------
        fill : the `camlight.extrapolation.Fill` of the new pipeline.

        Returns
        -------
        Pipeline : a shallow copy with `fill` (same camera, settings, filter and operator), or,
            when `fill.prefill` differs, a pipeline built anew.
        """
        if fill.prefill != self.fill.prefill:
            return Pipeline(self.camera, self.settings, filter=self.filter, fill=fill,
                            frame_stages=self.frame_stages)
        fill.check_camera(self.camera)
        other = copy.copy(self)
        other.fill = fill
        return other

    def _encoded_reader(self, frame: EncodedFrame) -> _EncodedReader | None:
        """The reader of 8-bit frames at the operator's points (built on the first one); None
        where it would not be exact (then the frame is decoded whole)."""
        if self._reader is None:
            with self._reader_lock:
                if self._reader is None:
                    op = self.operator
                    self._reader = _EncodedReader(op.point_cols, op.point_rows,
                                                  self.camera.width, self.camera.height)
        return self._reader if self._reader.exact else None

    def _check_size(self, frame: np.ndarray) -> None:
        if frame.shape[:2] != (self.camera.height, self.camera.width):
            raise InputError(f"frame is {frame.shape[1]}x{frame.shape[0]}, the camera "
                             f"{self.camera.width}x{self.camera.height}")

    def check_frame(self, frame: np.ndarray) -> np.ndarray:
        """The frame as (H, W, 3) float32 linear RGB, checked (shape, size, finite); an
        `EncodedFrame` is decoded.

        Parameters
        ----------
        frame : (H, W, 3) or (H, W, 4) linear RGB (alpha dropped) of the camera's size, float,
            or an `EncodedFrame`.

        Returns
        -------
        numpy.ndarray : (H, W, 3) float32 linear RGB.

        Raises
        ------
        InputError
            If the shape, dtype or size is wrong, or a value is NaN, infinite or negative.
        """
        if isinstance(frame, EncodedFrame):
            frame = frame.linear
        check_frame_dtype(frame)
        frame = as_image(frame, "frame")
        self._check_size(frame)
        check_non_negative(frame)
        return frame

    def _frame_shape_only(self, frame: np.ndarray) -> np.ndarray:
        """The fast path's check: shape and dtype here; finiteness on what is read of it."""
        if isinstance(frame, EncodedFrame):
            frame = frame.linear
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
        """The frame projected on the M x M angular map (bilinear), with the mask a map
        filter reads.

        Parameters
        ----------
        frame_linear : (H, W, 3) linear RGB frame of the camera's size (checked as
            `check_frame` does).

        Returns
        -------
        angular : (M, M, 3) float32 linear RGB; unknown directions 0, or, for a prefill fill,
            the frame's border pixel along their azimuth (docs/conventions.md).
        mask : (M, M) bool: the known mask, or, for a prefill fill, every valid direction (the
            unknown ones were filled from the border).
        """
        frame = self.check_frame(frame_linear)
        angular = cv2.remap(frame, self._map_x, self._map_y, cv2.INTER_LINEAR,
                            borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        mask = self._valid if self.fill.prefill else self.known
        return angular, mask

    def shown_angular(self, frame_linear: np.ndarray) -> np.ndarray:
        """The angular map of the known directions only (unknown 0), as the estimate shows it:
        one remap, no masking pass.

        Parameters
        ----------
        frame_linear : (H, W, 3) linear RGB frame of the camera's size, or an `EncodedFrame`
            (decoded whole); only its shape and dtype are checked here.

        Returns
        -------
        numpy.ndarray : (M, M, 3) float32 linear RGB angular map, world frame.
        """
        frame = self._frame_shape_only(frame_linear)
        return cv2.remap(frame, self._show_x, self._show_y, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_CONSTANT, borderValue=0)

    def mirror_ball(self, frame_linear: np.ndarray) -> EnvMap:
        """`Estimate.angular` of a frame: `shown_angular` with the known mask (the live writer's).

        Parameters
        ----------
        frame_linear : as `shown_angular` takes it.

        Returns
        -------
        EnvMap : the (M, M, 3) angular map, linear RGB, world frame, with `known`.
        """
        return EnvMap(self.shown_angular(frame_linear), "angular", known=self.known)

    # -- the straight line: project -> filter -> fill -> blend + SH -> Estimate ---------------

    def project(self, frame) -> Projected:
        """Step 0 and 1: the frame stages, then the frame on the sample directions.

        With the fast filter the frame is read at the operator's sample points only (an 8-bit
        `EncodedFrame` is decoded at the 2 x 2 pixels around them); else it is checked and
        projected on the M x M angular map.

        Parameters
        ----------
        frame : what the first frame stage takes, or, without stages, an (H, W, 3) linear RGB
            frame of the camera's size or an `EncodedFrame`.

        Returns
        -------
        Projected : the checked frame and its seen samples (plus the angular map and mask for
            map filters, the cell means for the fast one).

        Raises
        ------
        InputError
            If the frame's size or shape is wrong, or it is NaN, infinite or negative where
            the camera sees.
        """
        for stage in self.frame_stages:
            frame = stage(frame)
        op = self.operator
        if op is None:
            frame = self.check_frame(frame)
            angular, mask = self.angular_map(frame)
            return Projected(frame, Seen.from_map(self.geometry, angular, mask), angular, mask)
        reader = self._encoded_reader(frame) if isinstance(frame, EncodedFrame) else None
        if reader is not None:  # 8-bit: decode only around the points; the frame stays encoded
            self._check_size(frame)
        else:
            frame = self._frame_shape_only(frame)
        if reader is not None and op.point_rows.size:
            values = reader.read(frame)
        elif op.point_rows.size:
            values = cv2.remap(frame, op.point_cols, op.point_rows, cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_REPLICATE)
        else:  # the camera covers no pixel of the angular map: nothing is known
            values = np.zeros(op.point_rows.shape + (3,), np.float32)
        cells = op.cell_means(values)
        if not np.isfinite(cells).all():
            raise InputError("frame: NaN or infinite values where the camera sees; expected "
                             "finite radiance")
        check_non_negative(cells, "frame")
        radiance = values.reshape(-1, 3)
        return Projected(frame, Seen(self.geometry, radiance, lambda: op.known_mean(cells)),
                         cells=cells)

    def filter_projected(self, projected: Projected,
                         rng: np.random.Generator | None = None) -> FilterResult:
        """Step 2: P and alpha of both lobes (N x N angular maps).

        Parameters
        ----------
        projected : the frame from `project`.
        rng : the Monte Carlo filter's generator (default: the pipeline's own, seeded by
            `Settings.seed`); other filters ignore it.

        Returns
        -------
        FilterResult : (N, N, 3) P and (N, N) alpha of the diffuse and glossy lobes, float32,
            and those of the diffuse lobe about +z (the paper's L_avg).
        """
        if self.operator is not None:
            op = self.operator
            return op.result(*op.compact(projected.cells))
        return self.filter.filter(projected.angular, projected.mask,
                                  self.rng if rng is None else rng)

    def estimate(self, projected: Projected, filtered: FilterResult, *,
                 fill: Fill | None = None, maps_only: bool = False) -> Estimate:
        """Steps 3 to 5: the fill's X, the blend X + (1 - alpha) (P - X), the SH, and the
        Estimate.

        Parameters
        ----------
        projected : the frame from `project`.
        filtered : its P and alpha from `filter_projected`.
        fill : a fill instead of this pipeline's; it must share its `prefill` (else use
            `with_fill`).
        maps_only : leave `Estimate.angular` None (no M x M map is made).

        Returns
        -------
        Estimate : the final maps, their unseen fractions and the (9, 3) SH.

        Raises
        ------
        UsageError
            If `fill` projects the frame differently (another `prefill`).
        InputError
            If `fill` refuses the camera (`Fill.check_camera`).
        """
        fill = self.fill if fill is None else fill
        if fill.prefill != self.fill.prefill:
            raise UsageError(f"fill {fill.name!r} projects the frame differently from this "
                             f"pipeline's {self.fill.name!r}; use Pipeline.with_fill")
        if fill is not self.fill:
            fill.check_camera(self.camera)
        x_d, x_g = fill.values(projected.seen, filtered)
        # a filter gives P = 0 and alpha = 0 outside the disk, so the blend is 0 there
        diffuse = blend(filtered.p_diffuse, filtered.alpha_diffuse, x_d)
        glossy = blend(filtered.p_glossy, filtered.alpha_glossy, x_g)
        sh = (self._sh_from_diffuse @ diffuse.reshape(-1, 3)).astype(np.float64)
        angular = None
        if not maps_only:
            angular = self.mirror_ball(projected.frame)
        return Estimate(
            angular=angular, diffuse=diffuse, glossy=glossy,
            alpha=filtered.alpha_diffuse, alpha_glossy=filtered.alpha_glossy, filtered=filtered,
            sh_radiance=sh, camera=self.camera, settings=self.settings,
            sh_irradiance=sh_irradiance(sh), frame=projected.frame, seen=projected.seen,
            fill=fill,
        )

    def process(self, frame, rng: np.random.Generator | None = None,
                maps_only: bool = False) -> Estimate:
        """Estimate the lighting from one frame: a linear RGB frame (H, W, 3), or what the
        first frame stage takes.

        `rng` draws the Monte Carlo filter's directions (default: the pipeline's own, seeded by
        `Settings.seed`); other filters ignore it. With `maps_only` the estimate's `angular` is
        None: the fast filter then never builds the M x M map (the live path).

        Parameters
        ----------
        frame : (H, W, 3) float32 linear RGB of the camera's size, an `EncodedFrame` (8-bit
            codes as delivered, decoded by the frame's own table: sRGB's unless the
            camera's response curve is known; the fast filter decodes only its sample
            points), or what the first frame stage takes.
        rng : numpy Generator for the Monte Carlo filter, or None.
        maps_only : skip the M x M angular map of the estimate (`Estimate.angular` None).

        Returns
        -------
        Estimate : N x N angular diffuse and glossy maps (linear RGB, world frame: +z toward
            the viewer, docs/conventions.md), the unseen fractions, and (9, 3) SH.

        Examples
        --------
        A grey frame lights every direction it sees with its own radiance; the fill gives the
        rest a plausible value, so the diffuse map is grey too:

        >>> import numpy as np
        >>> from camlight import Camera, Pipeline, Settings
        >>> pipe = Pipeline(Camera.from_degrees(64, 48, 62, 48),
        ...                 Settings(angular_size=120, output_size=16, extrapolation="average"))
        >>> est = pipe.process(np.full((48, 64, 3), 0.5, np.float32), maps_only=True)
        >>> est.diffuse.shape, est.sh_radiance.shape, est.angular is None
        ((16, 16, 3), (9, 3), True)
        >>> centre = est.diffuse[8, 8]
        >>> bool(np.allclose(centre, 0.5, rtol=1e-4))
        True
        """
        projected = self.project(frame)
        return self.estimate(projected, self.filter_projected(projected, rng),
                             maps_only=maps_only)
