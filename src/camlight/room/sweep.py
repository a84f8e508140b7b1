"""The simulated room sweep of the evaluation (docs/room-capture.md): a webcam held at the
display, turned out to about +-160 degrees of yaw and back while nodding from -40 up to +70
degrees of pitch, about 10 s at 30 frames/s, with the lagging auto exposure, sensor noise and
8-bit sRGB encoding of a real webcam.

Every frame is rendered by :func:`camlight.capture.simulate_webcam` (the evaluation's webcam
simulator, as an unclipped float frame) from a `Camera` turned to the frame's orientation; this
module only adds the path, the exposure controller and the encoding. The true orientations are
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

import numpy as np

from ..camera import Camera
from ..capture import simulate_webcam
from ..colour import linear_to_srgb, luminance
from ..envmap import EnvMap
from ..errors import UsageError

__all__ = ["SweepPath", "SweepFrames", "simulate_sweep", "sweep_path"]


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
    t = np.arange(path.frames) / path.frames
    yaw = math.radians(path.yaw_max_deg) * np.sin(2 * math.pi * t)
    up, down = math.radians(path.pitch_up_deg), math.radians(path.pitch_down_deg)
    c, a = (up + down) / 2, (up - down) / 2
    end = (path.frames - 1 - np.arange(path.frames)) / path.frames
    ramp = np.clip(np.minimum(t, end) / path.ramp, 0.0, 1.0) if path.ramp > 0 \
        else np.ones_like(t)
    pitch = ramp * (c + a * np.cos(2 * math.pi * path.nods * t))
    return yaw, pitch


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
    """

    codes: np.ndarray
    world_from_camera: np.ndarray
    exposure: np.ndarray
    camera: Camera
    path: SweepPath
    exposure_ev: np.ndarray | None = None


def simulate_sweep(panorama: EnvMap, camera: Camera, path: SweepPath | None = None, *,
                   rng: np.random.Generator | None = None, progress=None,
                   exposure=None) -> SweepFrames:
    """Render the sweep `path` of `panorama` seen by `camera` (its own orientation ignored).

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

    Returns
    -------
    SweepFrames : the 8-bit frames, their true rotations and gains, the home camera.
    """
    path = path or SweepPath()
    rng = rng if rng is not None else np.random.default_rng(0)
    home = replace(camera, yaw_rad=0.0, pitch_rad=0.0, roll_rad=0.0)
    yaws, pitches = sweep_path(path)
    n = yaws.size
    codes = np.empty((n, camera.height, camera.width, 3), np.uint8)
    rotations = np.empty((n, 3, 3))
    gains = np.empty(n)
    log_k = None
    evs = np.zeros(n)
    for i, (yaw, pitch) in enumerate(zip(yaws, pitches)):
        cam = replace(home, yaw_rad=float(yaw), pitch_rad=float(pitch))
        frame = simulate_webcam(panorama, cam, supersample=1, hdr=True)
        radiance = frame.linear / np.float32(frame.exposure)
        mean = max(float(luminance(radiance).mean()), 1e-12)
        if log_k is None:  # the home frame: exposed as the evaluation's single frame is
            log_k = math.log(path.key / mean)
            log_short = log_k + math.log(path.shortest_exposure / path.home_exposure)
        log_k = max(log_k, log_short)
        ev = 0.0
        if exposure is not None:
            ev = max(float(exposure.next_ev()), (log_short - log_k) / math.log(2.0))
        k = math.exp(log_k + ev * math.log(2.0))
        encoded = linear_to_srgb(np.clip(radiance * np.float32(k), 0.0, 1.0))
        if path.noise_std > 0:
            encoded = encoded + rng.normal(0.0, path.noise_std, encoded.shape).astype(np.float32)
        codes[i] = np.clip(np.round(encoded * 255.0), 0, 255).astype(np.uint8)
        rotations[i] = cam.world_from_camera
        gains[i], evs[i] = k, ev
        if exposure is not None:
            exposure.observe(codes[i], ev)
        if ev == 0.0:  # only the auto exposure's own frames meter the scene
            log_k += path.exposure_rate * (math.log(path.key) - math.log(k * mean))
        if progress:
            progress(i + 1, n)
    return SweepFrames(codes, rotations, gains, home, path, evs)
