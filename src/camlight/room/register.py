"""`--register`: the live camera's rotation against the room map, once at start."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..camera import Camera
from ..capture import simulate_webcam
from ..colour import luminance
from ..envmap import EnvMap
from ..errors import InputError
from .capture import codes_from_linear
from .registration import RegistrationOptions, RotationTracker
from .roommap import RoomMap

__all__ = ["register_camera"]


def register_camera(room: RoomMap, camera: Camera, frame_linear: np.ndarray) -> Camera:
    """`camera` turned to where `frame_linear` shows it looks in the room: the room map seen
    from the home pose (rendered at the frame's exposure) is the first frame of a tracker, the
    live frame the second.

    Parameters
    ----------
    room : the captured room (lat-long, home-pose world frame).
    camera : the live webcam (its orientation is replaced).
    frame_linear : (H, W, 3) float32 linear RGB live frame, any exposure (it is matched to the
        room's mean luminance).

    Returns
    -------
    Camera : `camera` with the yaw, pitch and roll (radians) the tracker found.

    Raises
    ------
    InputError
        When the frames do not match (no rotation found).
    """
    home = replace(camera, yaw_rad=0.0, pitch_rad=0.0, roll_rad=0.0)
    view = simulate_webcam(EnvMap(room.radiance, "latlong"), home, supersample=1, hdr=True)
    live = np.asarray(frame_linear, np.float32)
    scale = float(luminance(live).mean()) / max(float(luminance(view.linear).mean()), 1e-12)
    # the room map is coarser than the frame: track at two pixels per room pixel
    room_px = 2 * math.pi / room.shape[1]
    width = int(np.clip(round(2 * camera.fov_x_eff / room_px), 64, 320))
    tracker = RotationTracker(home, RegistrationOptions(track_width=width))
    tracker.add(codes_from_linear(np.clip(view.linear * scale, 0.0, 1.0)))
    res = tracker.add(codes_from_linear(np.clip(live, 0.0, 1.0)))
    if res.rotation is None:
        raise InputError("the live frame does not match the room map seen from the home pose "
                         "(is the webcam back on the display, in the same room?)",
                         param="frame_linear")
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
