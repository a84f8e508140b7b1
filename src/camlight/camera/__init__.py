"""Camera models: pixel <-> direction for a webcam on the display (docs/conventions.md).

The webcam looks along +z (toward the user). Raw frames: the image column grows toward world -x;
mirrored ("selfie") frames: toward +x. Rows grow toward -y.

Pinhole, pixel (u, v) = (col, row) of a W x H frame, full apertures gx, gy:
    a = (2 (u + 1/2) / W - 1) tan(gx / 2),  b = (1 - 2 (v + 1/2) / H) tan(gy / 2),
    w_camera = normalize(-a, b, 1) raw, normalize(a, b, 1) mirrored.
Equidistant (the paper's artificial widening, section 6.4, valid up to 360 degrees):
    alpha = (2 (u + 1/2) / W - 1) gx / 2,  beta = (1 - 2 (v + 1/2) / H) gy / 2,
    theta = sqrt(alpha^2 + beta^2), phi = atan2(beta, alpha),
    w_camera = (sin theta cos phi, sin theta sin phi, cos theta), x negated for raw frames.
Widening by a factor w multiplies gx and gy by w. An orientation (yaw, pitch, roll) turns the
camera frame into the world frame: world_from_camera = R_y(yaw) R_x(-pitch) R_z(roll), so a
positive yaw turns the optical axis toward +x and a positive pitch turns it up.

One concern a module, each name re-exported here: `lens` (the `LensModel` interface and the
registry `CAMERA_MODELS`), one lens model a module (`pinhole`, `equidistant`, `opencv`,
`fisheye`; `_radial` what the distorting two share), `fov` (`parse_fov`,
`apertures_from_diagonal`), `webcam` (`Camera`).
"""

from __future__ import annotations

# every name the module camera.py had in __all__, so that `from camlight.camera import X` is
# unchanged; the models register in this order (the --projection choices, `CameraModel`)
from .lens import CAMERA_MODELS, CameraModel, LensModel, register_camera_model
from .pinhole import PinholeModel
from .equidistant import EquidistantModel
from .opencv import OpenCVModel
from .fisheye import FisheyeModel
from .fov import apertures_from_diagonal, parse_fov
from .webcam import Camera

__all__ = ["CAMERA_MODELS", "Camera", "CameraModel", "EquidistantModel", "FisheyeModel",
           "LensModel", "OpenCVModel", "PinholeModel", "apertures_from_diagonal", "parse_fov",
           "register_camera_model"]
