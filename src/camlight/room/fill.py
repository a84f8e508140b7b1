"""Live from the room: the live window replaces its part every frame, the room map supplies the
rest (docs/room-capture.md).

For an output direction d of a lobe K (the diffuse clamped cosine or the glossy Phong lobe),
the room's fill value is the mean of the room map R over the part of the lobe the camera does
not see,

    X(d) = s * sum_(w unknown) K(d, w) R(w) Omega(w) / sum_(w unknown) K(d, w) Omega(w),

and the pipeline's blend final = X + (1 - alpha) (P - X) = (1 - alpha) P + alpha X is then the
lobe integral of the live radiance over the window plus that of the room over everything
else. s (per channel) is the ratio of live to room radiance over the window, so that a lamp
switched off or daylight fading changes the whole estimate consistently. X / s depends only on
the room and the camera: it is computed once (two matrix products over the room's pixels), and
a frame costs the ratio and a scale of two N x N maps. The room's window mean is taken with
the room clipped at the home frame's clip level (radiance 1 in home units), as a live frame at
the home exposure records it.
"""

from __future__ import annotations

import numpy as np

from ..camera import Camera
from ..filtering import FilterResult
from ..projections import get_projection
from .roommap import RoomMap

__all__ = ["RoomFill", "window_mean"]

#: the per-channel live / room ratio is kept within [1/RATIO_LIMIT, RATIO_LIMIT]
RATIO_LIMIT = 1e3


def window_mean(angular_rgb: np.ndarray, known: np.ndarray) -> np.ndarray:
    """The plain mean radiance (3,) of the known pixels of an angular map (what the fast
    filter's `known_mean` gives, for the other filters)."""
    k = np.asarray(known, bool)
    if not k.any():
        return np.zeros(3, np.float32)
    return angular_rgb[k].mean(axis=0).astype(np.float32)


class RoomFill:
    """The room's part of every lobe for one camera pose (module docstring).

    Parameters
    ----------
    room : the captured room (lat-long, home frame).
    camera : the live camera, with its orientation in the home frame (the home pose by
        default); checked against the room's camera (field of view, model, feed).
    output_size, glossy_exponent : the pipeline's N and Phong exponent.
    """

    def __init__(self, room: RoomMap, camera: Camera, output_size: int = 64,
                 glossy_exponent: float = 32.0):
        from ..evaluation import lobe_kernel

        room.check_camera(camera)
        self.room, self.camera = room, camera
        self.output_size = int(output_size)
        ll = get_projection("latlong")
        h, w = room.shape
        dirs = ll.pixel_directions(h, w)[0].reshape(-1, 3)
        omega = ll.solid_angles(h, w).ravel()
        _, _, known = camera.direction_to_pixel(dirs)
        values = room.radiance.reshape(-1, 3).astype(np.float32)
        unknown = (~known).astype(np.float32)
        om_known = omega * known
        clipped = np.minimum(values, 1.0)
        self.room_window_mean = ((om_known @ clipped) / max(float(om_known.sum()), 1e-30)
                                 ).astype(np.float32)
        ang = get_projection("angular")
        axes, valid = ang.pixel_directions(self.output_size, self.output_size)
        self._valid = valid
        axes = axes[valid]
        unmeasured = unknown * (1.0 - room.coverage.ravel())
        weighted = np.concatenate([values * unknown[:, None], unknown[:, None], values,
                                   unmeasured[:, None]], axis=1)
        maps = []
        #: (N, N) the fraction of each diffuse lobe the room map fills from the prior
        self.unmeasured = np.zeros((self.output_size, self.output_size), np.float32)
        rows_v, cols_v = np.nonzero(valid)
        for exponent in (None, float(glossy_exponent)):
            x = np.zeros((axes.shape[0], 3), np.float32)
            for start in range(0, axes.shape[0], 256):
                k = lobe_kernel(axes[start:start + 256], dirs, omega, exponent)
                sums = k @ weighted  # (k, 8): unknown-weighted R, unknown weight, all of R,
                total = np.maximum(k.sum(axis=1, keepdims=True), 1e-30)  # unmeasured weight
                part = sums[:, 3:4]
                # where the whole lobe is seen, alpha is 0 and X is not used: the lobe's mean
                x[start:start + 256] = np.where(part > 1e-6 * total,
                                                sums[:, :3] / np.maximum(part, 1e-30),
                                                sums[:, 4:7] / total)
                if exponent is None:  # the prior-filled fraction of each diffuse lobe
                    self.unmeasured[rows_v[start:start + 256], cols_v[start:start + 256]] = \
                        sums[:, 7] / total[:, 0]
            m = np.zeros((self.output_size, self.output_size, 3), np.float32)
            m[valid] = x
            maps.append(m)
        self.x_diffuse, self.x_glossy = maps

    def scale(self, live_window_mean: np.ndarray) -> np.ndarray:
        """s (3,): live over room radiance over the window, per channel."""
        live = np.asarray(live_window_mean, np.float64).reshape(3)
        room = self.room_window_mean.astype(np.float64)
        s = np.where(room > 1e-12, live / np.maximum(room, 1e-12), 1.0)
        return np.clip(s, 1.0 / RATIO_LIMIT, RATIO_LIMIT).astype(np.float32)

    def values(self, live_window_mean: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """X of both lobes, (N, N, 3) each, for a frame whose window mean is given."""
        s = self.scale(live_window_mean)
        return self.x_diffuse * s, self.x_glossy * s

    def apply(self, result: FilterResult, live_window_mean: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
        """Final (diffuse, glossy) N x N maps from the filter's result on the live frame:
        X + (1 - alpha) (P - X) with X from `values`."""
        x_d, x_g = self.values(live_window_mean)
        d = x_d + (1.0 - result.alpha_diffuse[..., None]) * (result.p_diffuse - x_d)
        g = x_g + (1.0 - result.alpha_glossy[..., None]) * (result.p_glossy - x_g)
        d[~self._valid] = 0.0
        g[~self._valid] = 0.0
        return d.astype(np.float32), g.astype(np.float32)
