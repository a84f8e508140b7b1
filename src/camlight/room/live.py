"""The room as the pipeline's fill (`Settings(room=...)`, `convert --room`, `live --room`), and
`--register`: the live camera's rotation against the room map, once at start.

`RoomMapFill` is a registered fill (camlight.extrapolation, name ``room``): for every output
direction its X is the mean of the room map over the part of the lobe the camera does not see,
times the ratio of live to room radiance over the window (camlight.room.fill explains the
math). What depends only on the camera and the room is built once per camera geometry
(`SeenGeometry.memo`); a frame costs one solid-angle-weighted mean of the seen samples and a
scale of two N x N maps.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..camera import Camera
from ..errors import InputError
from ..extrapolation import Fill, register_fill
from ..projections import get_projection
from .fill import RATIO_LIMIT
from .roommap import RoomMap

__all__ = ["RoomMapFill", "register_camera"]


@register_fill
class RoomMapFill(Fill):
    """X from a captured room map (see the module docstring). Build it with a `RoomMap`."""

    name = "room"

    def __init__(self, room: RoomMap | None = None):
        if room is None:
            raise InputError("the 'room' fill needs a room map: Settings(room=RoomMap.load(...))"
                             " or --room ROOM.exr")
        self.room = room

    @classmethod
    def from_extrapolation(cls, ext):
        raise InputError("the 'room' fill needs a room map: Settings(room=RoomMap.load(...)) "
                         "or --room ROOM.exr")

    def _prepare(self, geometry):
        from ..evaluation import lobe_kernel

        room = self.room
        h, w = room.shape
        ll = get_projection("latlong")
        dirs = ll.pixel_directions(h, w)[0].reshape(-1, 3)
        omega = ll.solid_angles(h, w).ravel()
        # a room pixel is seen if its direction falls on a known pixel of the angular map
        m = geometry.known.shape[0]
        uv = get_projection("angular").direction_to_uv(dirs)
        col = np.clip((uv[:, 0] * m).astype(np.intp), 0, m - 1)
        row = np.clip((uv[:, 1] * m).astype(np.intp), 0, m - 1)
        unknown = (~geometry.known[row, col]).astype(np.float32)
        values = room.radiance.reshape(-1, 3).astype(np.float32)
        n = geometry.output_size
        axes, valid = get_projection("angular").pixel_directions(n, n)
        axes = axes[valid]
        weighted = np.concatenate([values * unknown[:, None], unknown[:, None], values], axis=1)
        maps = []
        for exponent in (None, geometry.glossy_exponent):
            x = np.zeros((axes.shape[0], 3), np.float32)
            for start in range(0, axes.shape[0], 256):
                k = lobe_kernel(axes[start:start + 256], dirs, omega, exponent)
                sums = k @ weighted
                total = np.maximum(k.sum(axis=1, keepdims=True), 1e-30)
                part = sums[:, 3:4]
                x[start:start + 256] = np.where(part > 1e-6 * total,
                                                sums[:, :3] / np.maximum(part, 1e-30),
                                                sums[:, 4:] / total)
            out = np.zeros((n, n, 3), np.float32)
            out[valid] = x
            maps.append(out)
        # the room at the seen samples, clipped where the home frame clipped: its window mean
        from ..envmap import EnvMap
        at_seen = EnvMap(room.radiance, "latlong").sample(geometry.directions)
        w_seen = geometry.solid_angles.astype(np.float64)
        weights = (w_seen / max(float(w_seen.sum()), 1e-30)).astype(np.float32)
        room_mean = weights @ np.minimum(at_seen, 1.0)
        return maps[0], maps[1], weights, room_mean.astype(np.float64)

    def values(self, seen, filtered):
        x_d, x_g, weights, room_mean = seen.geometry.memo(("room", id(self.room)),
                                                          lambda: self._prepare(seen.geometry))
        live = (weights @ seen.radiance).astype(np.float64) if weights.size else room_mean
        s = np.where(room_mean > 1e-12, live / np.maximum(room_mean, 1e-12), 1.0)
        s = np.clip(s, 1.0 / RATIO_LIMIT, RATIO_LIMIT).astype(np.float32)
        return x_d * s, x_g * s


def register_camera(room: RoomMap, camera: Camera, frame_linear: np.ndarray) -> Camera:
    """`camera` turned to where `frame_linear` shows it looks in the room: the room map seen
    from the home pose (rendered at the frame's exposure) is the first frame of a tracker, the
    live frame the second. Raises InputError when they do not match (no rotation found)."""
    from ..capture import simulate_webcam
    from ..colour import luminance
    from ..envmap import EnvMap
    from .capture import codes_from_linear
    from .registration import RotationTracker

    home = replace(camera, yaw_rad=0.0, pitch_rad=0.0, roll_rad=0.0)
    view = simulate_webcam(EnvMap(room.radiance, "latlong"), home, supersample=1, hdr=True)
    live = np.asarray(frame_linear, np.float32)
    scale = float(luminance(live).mean()) / max(float(luminance(view.linear).mean()), 1e-12)
    tracker = RotationTracker(home)
    tracker.add(codes_from_linear(np.clip(view.linear * scale, 0.0, 1.0)))
    res = tracker.add(codes_from_linear(np.clip(live, 0.0, 1.0)))
    if res.rotation is None:
        raise InputError("--register: the live frame does not match the room map seen from the "
                         "home pose (is the webcam back on the display, in the same room?)")
    yaw, pitch, roll = _angles(res.rotation)
    return replace(camera, yaw_rad=yaw, pitch_rad=pitch, roll_rad=roll)


def _angles(world_from_camera: np.ndarray) -> tuple[float, float, float]:
    """(yaw, pitch, roll) of world_from_camera = R_y(yaw) R_x(-pitch) R_z(roll)."""
    r = np.asarray(world_from_camera)
    # the optical axis R e_z = (sin yaw cos pitch, sin pitch, cos yaw cos pitch)
    pitch = math.asin(float(np.clip(r[1, 2], -1.0, 1.0)))
    yaw = math.atan2(float(r[0, 2]), float(r[2, 2]))
    # R e_x = R_y(yaw) R_x(-pitch) (cos roll, sin roll, 0): its y component is
    # cos(pitch) sin(roll), and R e_y's is cos(pitch) cos(roll)
    roll = math.atan2(float(r[1, 0]), float(r[1, 1]))
    return yaw, pitch, roll
