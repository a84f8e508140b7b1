"""The simulated room sweep of the evaluation (docs/room-capture.md): a webcam held at the
display, turned out to about +-160 degrees of yaw and back while nodding from -40 up to +70
degrees of pitch, about 10 s at 30 frames/s, with the lagging auto exposure, sensor noise and
8-bit sRGB encoding of a real webcam.

Every frame is the panorama's radiance along the camera's pixel rays turned to the frame's
orientation, with the defects of `camlight.capture.CameraEffects` where asked (motion blur
along the path, rolling shutter, lens distortion, vignetting, a lagging white balance, JPEG);
this module adds the path, the exposure controller and the encoding. The true orientations are
returned for scoring; the capture never reads them.

Path (t in [0, 1] over the sweep, angles in radians):

    yaw(t)   = yaw_max sin(2 pi t)                        (out to +yaw_max, back, to -yaw_max, home)
    pitch(t) = r(t) (c + a cos(2 pi n t)),  c = (up + down) / 2,  a = (up - down) / 2

with n = 3 nods starting toward the ceiling and r(t) a ramp from 0 to 1 over the first
`ramp` fraction of the sweep and back to 0 over the last (the first and last frames are the
home pose: the camera comes back to the display). Each azimuth is passed twice;
with 3 nods the second pass nods a quarter period out of phase with the first, so it crosses
the middle heights where the first one turns: 91.5% of the sphere is seen, 99.6% of the
directions from -30 to +60 degrees of elevation (measured on a 128 x 64 grid). An even number of nods
puts both passes' middle crossings at the same azimuths and leaves holes at lamp height
(4 nods: 93% of the sphere but 98% of that band, diamonds at +20 degrees).

Auto exposure: a lagging controller in log space aims the frame's mean luminance at `key`,
log k_(i+1) = log k_i + rate (log key - log(k_i m_i)), with m_i the mean luminance of frame i's
radiance; the home frame is exposed exactly (k_0 = key / m_0), so the room map's units are
those of the evaluation's single home frame.

Exposure range (a bracketed sweep, `exposure`): the home frame's auto exposure is
`home_exposure` (1/60 s; units of 100 us, V4L2's exposure_time_absolute, as the camera backends
count it) and the shortest the camera can take `shortest_exposure` (1 unit: 1/10,000 s), 7.4
EV below it. A frame asked for `ev` stops gets the auto exposure's level times 2^ev, never
below the shortest (the auto exposure itself is held there too; above a webcam's longest,
1/30 s, its analogue gain takes over, so the level is not limited there); only the frames at
EV 0 meter the scene, so the auto exposure keeps its lag between the darker frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np

from ..camera import Camera
from ..capture import CameraEffects, GreyWorldBalance
from ..colour import luminance
from ..envmap import EnvMap
from ..errors import UsageError

__all__ = ["SweepPath", "SweepFrames", "pixel_samples", "simulate_sweep", "sweep_angles",
           "sweep_path"]


@dataclass(frozen=True)
class SweepPath:
    """The evaluation's sweep: timing, extent of the path and the camera's behaviour.

    Attributes
    ----------
    seconds, fps : the sweep's length (s) and frame rate (frames/s), both > 0.
    yaw_max_deg : the yaw reached on either side, degrees.
    pitch_up_deg, pitch_down_deg : the nods' highest and lowest pitch, degrees (up positive).
    nods : nods over the sweep (>= 0; 3 by default, see the module docstring).
    ramp : the fraction of the sweep over which the pitch ramps in from the home pose, and
        back out at its end.
    key : the mean frame luminance the auto exposure aims at.
    exposure_rate : the controller's rate per frame in log space (1: no lag).
    noise_std : the sensor noise's standard deviation, sRGB-encoded units (1/255: one code).
    home_exposure, shortest_exposure : the home frame's auto exposure and the camera's
        shortest, in 100 us units (V4L2's; 1/60 s and 1/10,000 s: module docstring).

    Raises
    ------
    UsageError
        On construction, for a non-positive length or rate, or negative nods.
    """

    seconds: float = 10.0
    fps: float = 30.0
    yaw_max_deg: float = 160.0
    pitch_up_deg: float = 70.0
    pitch_down_deg: float = -40.0
    nods: int = 3
    ramp: float = 0.06
    key: float = 0.18
    exposure_rate: float = 0.15
    noise_std: float = 1.0 / 255.0
    home_exposure: float = 10_000.0 / 60.0
    shortest_exposure: float = 1.0

    def __post_init__(self) -> None:
        if not (self.seconds > 0 and self.fps > 0):
            raise UsageError(f"a sweep needs a positive length and rate, got {self.seconds} s "
                             f"at {self.fps} frames/s")
        if self.nods < 0:
            raise UsageError(f"nods must be >= 0, got {self.nods}")

    @property
    def frames(self) -> int:
        """The number of frames, round(seconds x fps), at least 1."""
        return max(int(round(self.seconds * self.fps)), 1)


def sweep_path(path: SweepPath) -> tuple[np.ndarray, np.ndarray]:
    """(yaw_rad, pitch_rad), each (n,), of every frame of the sweep.

    Parameters
    ----------
    path : the sweep.

    Returns
    -------
    yaw_rad, pitch_rad : (n,) float64 radians each (n = ``path.frames``): the module
        docstring's yaw(t) and pitch(t) at t = i / n; the first frame is the home pose.

    Examples
    --------
    >>> yaw, pitch = sweep_path(SweepPath(seconds=1.0, fps=4.0))
    >>> np.degrees(yaw).round(3).tolist(), float(pitch[0])
    ([0.0, 160.0, 0.0, -160.0], 0.0)
    """
    return sweep_angles(path, np.arange(path.frames, dtype=np.float64))


def sweep_angles(path: SweepPath, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(yaw_rad, pitch_rad) of the path at any frame times: `sweep_path` between frames (the
    times a blurred exposure or a rolling shutter passes through).

    Parameters
    ----------
    path : the sweep.
    frame : (...) times in frames (frame i at i; before 0 and after the last the pitch stays
        home and the yaw goes on along its sine).

    Returns
    -------
    yaw_rad, pitch_rad : (...) float64 radians.
    """
    n = path.frames
    f = np.asarray(frame, np.float64)
    t = f / n
    yaw = math.radians(path.yaw_max_deg) * np.sin(2 * math.pi * t)
    up, down = math.radians(path.pitch_up_deg), math.radians(path.pitch_down_deg)
    c, a = (up + down) / 2, (up - down) / 2
    end = (n - 1 - f) / n
    ramp = np.clip(np.minimum(t, end) / path.ramp, 0.0, 1.0) if path.ramp > 0 \
        else np.ones_like(t)
    pitch = ramp * (c + a * np.cos(2 * math.pi * path.nods * t))
    return yaw, pitch


def _world_from_camera(yaw: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    """(..., 3, 3) R_y(yaw) R_x(-pitch), `Camera.world_from_camera` with no roll, batched."""
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    z = np.zeros_like(yaw)
    one = np.ones_like(yaw)
    ry = np.stack([np.stack([cy, z, sy], -1), np.stack([z, one, z], -1),
                   np.stack([-sy, z, cy], -1)], -2)
    rx = np.stack([np.stack([one, z, z], -1), np.stack([z, cp, sp], -1),
                   np.stack([z, -sp, cp], -1)], -2)
    return ry @ rx


class _Renderer:
    """Radiance of a panorama along world directions: one `cv2.remap` of a lat-long map (one
    wrapped column each side), `EnvMap.sample` for other projections."""

    def __init__(self, panorama: EnvMap):
        self.panorama = panorama
        self.latlong = panorama.projection == "latlong"
        if self.latlong:
            data = panorama.data
            self._pano = np.ascontiguousarray(np.concatenate([data[:, -1:], data, data[:, :1]],
                                                             1))

    def __call__(self, dirs: np.ndarray) -> np.ndarray:
        if not self.latlong:
            return self.panorama.sample(dirs).astype(np.float32)
        h, w = self.panorama.data.shape[:2]
        d = dirs.astype(np.float32)
        # lat-long (docs/conventions.md): azimuth phi = atan2(-x, z), elevation asin(y)
        phi = np.arctan2(-d[..., 0], d[..., 2])
        elev = np.arcsin(np.clip(d[..., 1], -1.0, 1.0))
        cols = (phi * np.float32(w / (2 * np.pi)) + np.float32(w / 2 + 0.5))
        rows = (np.float32(h / 2 - 0.5) - elev * np.float32(h / np.pi))
        return cv2.remap(self._pano, cols, rows, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)


def _sub_frames(path: SweepPath, effects: CameraEffects, index: int, camera: Camera
                ) -> np.ndarray:
    """The offsets (frames) from frame `index`'s time of the sub-frames its exposure
    integrates: the midpoints of m equal parts of the exposure, m such that the camera turns
    at most a pixel between two (at most 32; the bilinear lookup blends within a pixel);
    (0,) for an instant exposure."""
    span = effects.exposure_s * path.fps
    if span <= 0:
        return np.zeros(1)
    yaw, pitch = sweep_angles(path, np.array([index - span / 2, index + span / 2]))
    r = _world_from_camera(yaw, pitch)
    turn = math.acos(float(np.clip((np.trace(r[0].T @ r[1]) - 1) / 2, -1, 1)))
    m = int(np.clip(math.ceil(turn * camera.width / camera.fov_x_eff), 1, 32))
    return ((np.arange(m) + 0.5) / m - 0.5) * span


@dataclass(frozen=True, eq=False)
class SweepFrames:
    """A simulated sweep: what the camera delivered and, for scoring only, the truth.

    Attributes
    ----------
    codes : (n, H, W, 3) uint8 sRGB RGB frames, as a webcam delivers them.
    world_from_camera : (n, 3, 3) true rotations (the home pose's world frame).
    exposure : (n,) the true gain k_i of each frame (radiance x k_i before encoding).
    camera : the webcam at the home pose (no orientation).
    path : the sweep it followed.
    exposure_ev : (n,) the exposure each frame really got, EV stops relative to the auto
        exposure's level (0 for every frame of a sweep without `exposure`; a darker frame
        asked beyond the shortest exposure gets the shortest's).
    effects : the camera's defects it was rendered with.
    white_balance : (n, 3) the auto white balance's gains per frame (ones without it).
    """

    codes: np.ndarray
    world_from_camera: np.ndarray
    exposure: np.ndarray
    camera: Camera
    path: SweepPath
    exposure_ev: np.ndarray | None = None
    effects: CameraEffects = CameraEffects()
    white_balance: np.ndarray | None = None


def _balance(awb: GreyWorldBalance, exposed: np.ndarray, balance: np.ndarray, i: int,
             held: bool) -> None:
    """Frame i's white balance into balance[i], applied to `exposed` in place: the lagging
    grey world's, or where `held` (a bracket: the capture turns a camera's automatic balance
    off with its exposure, Source.hold_white_balance) the one the first frame settled on."""
    balance[i] = balance[0] if held and i else awb.gains(exposed)
    exposed *= balance[i].astype(np.float32)


def simulate_sweep(panorama: EnvMap, camera: Camera, path: SweepPath | None = None, *,
                   rng: np.random.Generator | None = None, progress=None,
                   exposure=None, effects: CameraEffects | None = None) -> SweepFrames:
    """Render the sweep `path` of `panorama` seen by `camera` (its own orientation ignored).

    Each frame is the panorama's radiance along the camera's pixel rays (through the effects'
    lens distortion; s x s rays a pixel, averaged, where the camera's pixels are coarser than
    the panorama's: `pixel_samples`) turned to the frame's rotation, integrated over the exposure
    (`CameraEffects.exposure_s`, a bracket's darker frame 2^ev of it: sub-frames at the
    rotations the path passes through, one every pixel of motion, each row at its own time
    with a rolling shutter), times the vignetting; then exposed by the
    lagging auto exposure (metered on that radiance), white-balanced (the lagging grey world,
    with ``awb_rate``; a bracketed sweep holds the home frame's balance, as the capture
    asks of a camera with its manual exposure), clipped, encoded by the effects' response curve (sRGB by default), given the sensor noise, quantized to 8 bits and,
    with ``jpeg_quality``, JPEG-compressed. The true rotation of a frame is the path's at the
    frame's time (the middle of its exposure and of its readout).

    Parameters
    ----------
    panorama : the room's radiance (any projection; the evaluation's lat-long truth).
    camera : the webcam (size, apertures, lens); turned per frame from the home pose.
    path : the sweep (default `SweepPath()`).
    rng : the sensor noise's generator (default seeded with 0).
    progress : called (frames done, total) after each frame, or None.
    exposure : the bracket (camlight.room.capture.SweepBracket, anything with ``next_ev()``
        and ``observe(codes, ev)``): asked for each frame's EV before it is rendered, told the
        codes and the EV the frame really got; None: every frame at the auto exposure.
    effects : the camera's defects (default none: a perfect pinhole, lossless frames).

    Returns
    -------
    SweepFrames : the 8-bit frames, their true rotations and gains, the home camera.
    """
    path = path or SweepPath()
    effects = effects or CameraEffects()
    rng = rng if rng is not None else np.random.default_rng(0)
    home = replace(camera, yaw_rad=0.0, pitch_rad=0.0, roll_rad=0.0)
    render = _Renderer(panorama)
    rays, rows_late, sub = _sweep_rays(effects, home, panorama, path)
    vignette = effects.vignette(home)[..., None] if effects.vignetting else None
    awb = GreyWorldBalance(effects.awb_rate) if effects.awb_rate > 0 else None
    h, w = camera.height, camera.width
    yaws, pitches = sweep_path(path)
    n = yaws.size
    codes = np.empty((n, h, w, 3), np.uint8)
    rotations = _world_from_camera(yaws, pitches)
    gains = np.empty(n)
    balance = np.ones((n, 3))
    log_k = None
    evs = np.zeros(n)
    for i in range(n):
        asked = float(exposure.next_ev()) if exposure is not None else 0.0
        ev = asked if log_k is None else _frame_ev(asked, log_k, log_short)
        radiance = _frame_radiance(render, path, _shutter(effects, ev), home, rays, rows_late, i,
                                   sub)
        if vignette is not None:
            radiance *= vignette
        mean = max(float(luminance(radiance).mean()), 1e-12)
        if log_k is None:  # the home frame: exposed as the evaluation's single frame is
            log_k = math.log(path.key / mean)
            log_short = log_k + math.log(path.shortest_exposure / path.home_exposure)
            ev = _frame_ev(asked, log_k, log_short)
        log_k = max(log_k, log_short)
        k = math.exp(log_k + ev * math.log(2.0))
        exposed = radiance * np.float32(k)
        if awb is not None:
            _balance(awb, exposed, balance, i, held=exposure is not None)
        codes[i] = _codes(exposed, effects, path.noise_std, rng)
        gains[i], evs[i] = k, ev
        if exposure is not None:
            exposure.observe(codes[i], ev)
        if ev == 0.0:  # only the auto exposure's own frames meter the scene
            log_k += path.exposure_rate * (math.log(path.key) - math.log(k * mean))
        if progress:
            progress(i + 1, n)
    return SweepFrames(codes, rotations, gains, home, path, exposure_ev=evs, effects=effects,
                       white_balance=balance)


def _shutter(effects: CameraEffects, ev: float) -> CameraEffects:
    """The effects a frame at `ev` is rendered with: a darker frame's shutter is open 2^ev as
    long as the level's (a webcam's exposure control is its exposure time), so its motion blur
    is that much shorter; a frame at or above the level keeps the level's."""
    if ev >= 0 or effects.exposure_s <= 0:
        return effects
    return replace(effects, exposure_s=effects.exposure_s * 2.0 ** ev)


def _frame_ev(asked: float, log_k: float, log_short: float) -> float:
    """The EV a frame asked for `asked` gets at the auto exposure's level exp(`log_k`): never
    below the camera's shortest exposure exp(`log_short`) (nor the level itself below it)."""
    return max(asked, (log_short - max(log_k, log_short)) / math.log(2.0))


def _frame_radiance(render, path: SweepPath, effects: CameraEffects, home: Camera,
                    rays: np.ndarray, rows_late: np.ndarray, i: int, sub: int = 1
                    ) -> np.ndarray:
    """Frame `i`'s radiance (H, W, 3) float32 along the camera's pixel `rays`, averaged over
    its exposure's sub-frames, each row at its own time (`rows_late`, frames) with a rolling
    shutter."""
    h, w = home.height, home.width
    radiance = np.zeros((h, w, 3), np.float32)
    offsets = _sub_frames(path, effects, i, home)
    for off in offsets:
        if effects.readout_s > 0:  # one rotation per row
            r = _world_from_camera(*sweep_angles(path, i + off + rows_late)
                                   ).astype(np.float32)
            dirs = np.einsum("rij,rwj->rwi", r, rays)
        else:
            r = _world_from_camera(*sweep_angles(path, np.array(i + off))).astype(np.float32)
            dirs = rays @ r.T
        seen = render(dirs)
        radiance += seen if sub == 1 else seen.reshape(h, sub, w, sub, 3).mean(axis=(1, 3))
    radiance *= np.float32(1.0 / len(offsets))
    return radiance


def pixel_samples(camera: Camera, panorama: EnvMap) -> int:
    """Rays per pixel, each way, that `simulate_sweep` averages: enough that they lie no
    farther apart than the panorama's pixels (a lat-long one's: 180 degrees over its rows;
    another projection's: the square root of its mean solid angle a pixel), at most 8; 1 for
    a camera finer than the panorama (the default 320 x 240 sweep on every panorama here).

    Parameters
    ----------
    camera : the sweep's webcam.
    panorama : the room it sees.

    Returns
    -------
    int : s >= 1, the frame is rendered as s x s rays a pixel, averaged.

    Examples
    --------
    >>> pano = EnvMap(np.zeros((512, 1024, 3), np.float32), "latlong")
    >>> pixel_samples(Camera.from_degrees(320, 240, 62.0, 48.0), pano)
    1
    >>> pixel_samples(Camera.from_degrees(70, 40, 62.0, 48.0), pano)
    3
    """
    h, w = panorama.data.shape[:2]
    pano_px = math.pi / h if panorama.projection == "latlong" else math.sqrt(4 * math.pi / (h * w))
    camera_px = camera.fov_x_eff / camera.width
    return int(min(max(math.ceil(camera_px / pano_px - 1e-6), 1), 8))


def _sweep_rays(effects: CameraEffects, home: Camera, panorama: EnvMap, path: SweepPath
                ) -> tuple[np.ndarray, np.ndarray, int]:
    """(rays (s H, s W, 3) float32 in the camera frame, each ray row's readout delay in frames
    (s H,), s): s x s rays a pixel where its pixels are coarser than the panorama's
    (`pixel_samples`: a pixel integrates what falls on it; one ray would pick a small sun or
    miss it), through the effects' lens."""
    sub = pixel_samples(home, panorama)
    rows, cols = _sub_pixel_grid(home, sub)
    rays = effects.pixel_rays(home, rows, cols).astype(np.float32)
    row_of = np.arange(home.height) if rows is None else rows[:, 0]
    rows_late = ((row_of / max(home.height - 1, 1)) - 0.5) * effects.readout_s * path.fps
    return rays, rows_late, sub


def _sub_pixel_grid(camera: Camera, sub: int) -> tuple[np.ndarray | None, np.ndarray | None]:
    """(rows, cols) of `sub` x `sub` rays spread evenly over each pixel, (s H, s W) each, the
    s x s of a pixel together; (None, None) for one ray a pixel (the pixels' centres)."""
    if sub == 1:
        return None, None
    offsets = (np.arange(sub) + 0.5) / sub - 0.5
    rows = (np.arange(camera.height)[:, None] + offsets[None, :]).ravel()
    cols = (np.arange(camera.width)[:, None] + offsets[None, :]).ravel()
    return np.meshgrid(rows, cols, indexing="ij")


def _codes(exposed: np.ndarray, effects: CameraEffects, noise_std: float,
           rng: np.random.Generator) -> np.ndarray:
    """An exposed frame's 8-bit codes: clipped, encoded by the effects' response curve, given
    the sensor noise (`noise_std`, in [0, 1] code units), quantized and compressed."""
    encoded = effects.response.encode(np.clip(exposed, 0.0, 1.0))
    if noise_std > 0:
        encoded = encoded + rng.normal(0.0, noise_std, encoded.shape).astype(np.float32)
    return effects.compress(np.clip(np.round(encoded * 255.0), 0, 255).astype(np.uint8))
