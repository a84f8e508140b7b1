"""Live from the room: the live window replaces its part every frame, the room map supplies the
rest (docs/room-capture.md). `RoomMapFill` is the pipeline's fill for it (a registered
`camlight.extrapolation.Fill`, name ``room``), and its one option is the room: the spec
``Extrapolation("room", {"room": room})`` is the one way to choose a room (``--room`` and
serve's room switch build it).

For an output direction d of a lobe K (the diffuse clamped cosine or the glossy Phong lobe),
the room's fill value is the mean of the room map R over the part of the lobe the camera does
not see,

    X(d) = s * sum_(w unknown) K(d, w) R(w) Omega(w) / sum_(w unknown) K(d, w) Omega(w),

and the pipeline's blend final = X + (1 - alpha) (P - X) = (1 - alpha) P + alpha X is then the
lobe integral of the live radiance over the window plus that of the room over everything
else. s (per channel) is the ratio of live to room radiance over the window (solid-angle
weighted over the seen samples), so that a lamp switched off or daylight fading changes the
whole estimate consistently; the room is clipped there at the home frame's clip level
(radiance 1 in home units), as a live frame at the home exposure records it. X / s depends only
on the room and the camera: it is built once per camera geometry (`SeenGeometry.memo`, two
matrix products over the room's pixels), and a frame costs one weighted mean of the seen
samples and a scale of two N x N maps.
"""

from __future__ import annotations

import numpy as np

from .._checks import expect_type
from ..envmap import EnvMap
from ..errors import InputError
from ..extrapolation import Fill, FillOption, register_fill
from ..filtering.kernels import lobe_kernel
from ..projections import get_projection
from .roommap import RoomMap

__all__ = ["RATIO_LIMIT", "RoomMapFill", "RoomPrecomputed"]

#: the per-channel live / room ratio is kept within [1/RATIO_LIMIT, RATIO_LIMIT]
RATIO_LIMIT = 1e3


class RoomPrecomputed:
    """What a room fill needs for one camera geometry.

    Parameters
    ----------
    room : the captured room (lat-long, home-pose world frame).
    geometry : the camera's seen samples (camlight.extrapolation.SeenGeometry: its known
        mask, output size N and glossy exponent).

    Attributes
    ----------
    x_diffuse, x_glossy : (N, N, 3) the room's mean over the unseen part of every lobe (s = 1).
    unmeasured : (N, N) the fraction of each diffuse lobe that the room map fills from the
        prior (unseen by the live camera and by the sweep).
    weights : (n,) the seen samples' normalized solid angles.
    room_window_mean : (3,) the room's mean over the seen samples, clipped at 1 (home units).
    """

    def __init__(self, room: RoomMap, geometry):
        self.room = room  # kept alive with the cache entry that names it by id
        h, w = room.shape
        ll = get_projection("latlong")
        dirs = ll.pixel_directions(h, w)[0].reshape(-1, 3)
        omega = ll.solid_angles(h, w).ravel()
        # a room pixel is seen live if its direction falls on a known pixel of the angular map
        m = geometry.known.shape[0]
        uv = get_projection("angular").direction_to_uv(dirs)
        col = np.clip((uv[:, 0] * m).astype(np.intp), 0, m - 1)
        row = np.clip((uv[:, 1] * m).astype(np.intp), 0, m - 1)
        unknown = (~geometry.known[row, col]).astype(np.float32)
        values = room.radiance.reshape(-1, 3).astype(np.float32)
        unmeasured = unknown * (1.0 - room.coverage.ravel())
        # per room pixel, times its solid angle: unknown-weighted R, the unknown weight, all of
        # R, the unmeasured weight, the solid angle; then summed over 2 x 2 blocks down to at
        # most 64 rows (2.8 degrees: the lobes, 20 degrees and wider, do not resolve finer;
        # the window's edge stays exact through the fine unknown weights), 16 times fewer
        # kernel entries for the default 128 rows
        parts = np.concatenate([values * unknown[:, None], unknown[:, None], values,
                                unmeasured[:, None], np.ones_like(unknown)[:, None]], axis=1)
        parts = (parts * omega[:, None].astype(np.float32)).reshape(h, w, -1)
        while parts.shape[0] > 64 and parts.shape[0] % 2 == 0 and parts.shape[1] % 2 == 0:
            parts = parts.reshape(parts.shape[0] // 2, 2, parts.shape[1] // 2, 2, -1
                                  ).sum(axis=(1, 3))
        hc, wc = parts.shape[:2]
        dirs_c = ll.pixel_directions(hc, wc)[0].reshape(-1, 3)
        parts = parts.reshape(-1, parts.shape[-1])
        n = geometry.output_size
        axes, valid = get_projection("angular").pixel_directions(n, n)
        rows_v, cols_v = np.nonzero(valid)
        axes = axes[valid]
        self.unmeasured = np.zeros((n, n), np.float32)
        ones = np.ones(dirs_c.shape[0], np.float32)
        maps = []
        for exponent in (None, geometry.glossy_exponent):
            out = np.zeros((n, n, 3), np.float32)
            for start in range(0, axes.shape[0], 512):
                k = lobe_kernel(axes[start:start + 512], dirs_c, ones, exponent)
                sums = k @ parts
                total = np.maximum(sums[:, 8:9], 1e-30)
                part = sums[:, 3:4]
                # where the whole lobe is seen, alpha is 0 and X unused: the lobe's mean
                x = np.where(part > 1e-6 * total, sums[:, :3] / np.maximum(part, 1e-30),
                             sums[:, 4:7] / total)
                at = (rows_v[start:start + 512], cols_v[start:start + 512])
                out[at] = x
                if exponent is None:
                    self.unmeasured[at] = sums[:, 7] / total[:, 0]
            maps.append(out)
        self.x_diffuse, self.x_glossy = maps
        at_seen = EnvMap(room.radiance, "latlong").sample(geometry.directions)
        w_seen = geometry.solid_angles.astype(np.float64)
        self.weights = (w_seen / max(float(w_seen.sum()), 1e-30)).astype(np.float32)
        self.room_window_mean = (self.weights @ np.minimum(at_seen, 1.0)).astype(np.float64)

    def scale(self, radiance: np.ndarray) -> np.ndarray:
        """s (3,) float32 for the seen samples' live radiance (n, 3).

        Parameters
        ----------
        radiance : (n, 3) linear RGB of this frame's seen samples (the geometry's order).

        Returns
        -------
        (3,) float32 live / room ratio per channel over the window, within
        [1 / RATIO_LIMIT, RATIO_LIMIT]; 1 where the room is black there.
        """
        room = self.room_window_mean
        live = (self.weights @ radiance).astype(np.float64) if self.weights.size else room
        s = np.where(room > 1e-12, live / np.maximum(room, 1e-12), 1.0)
        return np.clip(s, 1.0 / RATIO_LIMIT, RATIO_LIMIT).astype(np.float32)


def _check_room(room: "RoomMap | None") -> "RoomMap | None":
    """The ``room`` option: a RoomMap, or None (refused when the fill is made: a mode name
    alone does not say which room)."""
    return None if room is None else expect_type(room, RoomMap, "room",
                                                 "a capture's ROOM.exr (RoomMap.load)")


@register_fill
class RoomMapFill(Fill):
    """X from a captured room map (module docstring). The pipeline builds it from the spec
    ``Extrapolation("room", {"room": room})``, and asks it to check its camera.

    Parameters
    ----------
    room : the captured room, the fill's one option (kept out of an Extrapolation's equality
        and repr, as the prior's model is); None raises (a fill named without its room).

    Raises
    ------
    InputError
        If `room` is None.
    UsageError
        If `room` is not a RoomMap.
    """

    name = "room"
    #: the room, kept out of the spec's equality and repr (a large object)
    options = (FillOption("room", None, _check_room, compare=False),)

    def __init__(self, room: RoomMap | None = None):
        if room is None:
            raise InputError("the 'room' fill needs a room map, a capture's ROOM.exr "
                             "(RoomMap.load)", param="room")
        self.room = _check_room(room)

    def check_camera(self, camera) -> None:
        """Refuse a live camera other than the one the room was captured with
        (`RoomMap.check_camera`): the room's geometry and the live window would not line up.

        Parameters
        ----------
        camera : the pipeline's camera.

        Raises
        ------
        InputError
            If the apertures differ by more than 0.5 degrees, or the lens model or mirroring.
        """
        self.room.check_camera(camera, "the room map")

    def precomputed(self, geometry) -> RoomPrecomputed:
        """The per-camera part (built once per geometry and room).

        Parameters
        ----------
        geometry : the camera's seen samples (camlight.extrapolation.SeenGeometry).

        Returns
        -------
        RoomPrecomputed : memoized on `geometry` by the room's id.
        """
        return geometry.memo(("room", id(self.room)), lambda: RoomPrecomputed(self.room,
                                                                               geometry))

    def values(self, seen, filtered):
        """(X diffuse, X glossy) of this frame: the room's unseen-lobe means times s.

        Parameters
        ----------
        seen : the frame's seen samples (camlight.extrapolation.Seen).
        filtered : the filter's result (unused: the room gives X).

        Returns
        -------
        x_diffuse, x_glossy : (N, N, 3) float32 linear RGB angular maps each.
        """
        pre = self.precomputed(seen.geometry)
        s = pre.scale(seen.radiance)
        return pre.x_diffuse * s, pre.x_glossy * s

    def radiance(self, seen, filtered, dirs: np.ndarray) -> np.ndarray:
        """F at world directions (K, 3): the room map there, scaled as `values` scales it
        (the filled radiance map of every capture, camlight.radiance).

        Parameters
        ----------
        seen : the frame's seen samples (their radiance gives s).
        filtered : the filter's result (unused).
        dirs : (K, 3) unit directions, world frame.

        Returns
        -------
        (K, 3) float32 linear RGB.
        """
        pre = self.precomputed(seen.geometry)
        return (EnvMap(self.room.radiance, "latlong").sample(dirs) * pre.scale(seen.radiance)
                ).astype(np.float32)
