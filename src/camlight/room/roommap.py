"""A captured room: the lat-long radiance map, its coverage weight, the camera that made it and
what the capture did; written as ROOM.exr + ROOM.json + ROOM.coverage.png, all or nothing.

Frames and units (docs/room-capture.md): lat-long (docs/conventions.md) in the
world frame of the home pose (the webcam on the display, looking along +z); radiance in the
units of the home frame's exposure, so a live frame at the home pose compares with it without a
scale unless the light changed. Directions the sweep never saw hold the fill (the learned
prior); `coverage` is 1 where measured, 0 where filled.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import cv2
import numpy as np

from ..camera import Camera
from .._checks import radiance_clamped
from ..errors import InputError
from ..io import (atomic_write_all, decode_image, json_text, read_hdr_image, read_json,
                  write_exr_file, write_png)

__all__ = ["RoomMap", "room_paths"]


def room_paths(path: str | os.PathLike) -> tuple[Path, Path, Path]:
    """(ROOM.exr, ROOM.json, ROOM.coverage.png) for a room map path ROOM.exr.

    Parameters
    ----------
    path : the room map's .exr path.

    Returns
    -------
    exr, json, coverage_png : Path each, side by side.

    Examples
    --------
    >>> [p.name for p in room_paths("captures/den.exr")]
    ['den.exr', 'den.json', 'den.coverage.png']
    """
    path = Path(path)
    base = path.with_suffix("")
    return path, base.with_suffix(".json"), Path(f"{base}.coverage.png")


@dataclass(frozen=True, eq=False)
class RoomMap:
    """A captured room (the module docstring gives its frame and units).

    Attributes
    ----------
    radiance : (H, 2H, 3) float32 linear RGB, lat-long, home-pose world frame, >= 0 (negative
        values are clamped on construction), in the home frame's exposure units.
    coverage : (H, 2H) float32 in [0, 1]: 1 where the sweep measured, 0 where filled.
    camera : the webcam at the home pose.
    info : the capture's record (JSON-ready).
    clipped : (H, 2H, 3) bool or None: the channels that clipped in every frame of the capture
        (their radiance is a floor, raised by `raised`); kept in memory only, not written.

    Raises
    ------
    InputError
        On construction, for a map that is not (H, 2H, 3) with H >= 4, has NaN or infinite
        values, or whose coverage has another shape.
    """

    radiance: np.ndarray
    coverage: np.ndarray
    camera: Camera
    info: dict = field(default_factory=dict)
    #: (H, 2H, 3) bool or None: the channels that clipped in every frame of the capture (their
    #: radiance is a floor, raised by `raised`); kept in memory only, not written
    clipped: np.ndarray | None = None

    def __post_init__(self) -> None:
        rad = np.asarray(self.radiance, np.float32)
        h = rad.shape[0] if rad.ndim == 3 else 0
        if rad.ndim != 3 or rad.shape != (h, 2 * h, 3) or h < 4:
            raise InputError(f"a room map is a lat-long RGB map, 2H x H; got shape {rad.shape}")
        if not np.all(np.isfinite(rad)):
            raise InputError("the room map has NaN or infinite values")
        cov = np.asarray(self.coverage, np.float32)
        if cov.shape != rad.shape[:2]:
            raise InputError(f"room coverage: expected shape {rad.shape[:2]}, got {cov.shape}")
        object.__setattr__(self, "radiance", np.maximum(rad, 0.0))
        object.__setattr__(self, "coverage", np.clip(cov, 0.0, 1.0))

    @property
    def shape(self) -> tuple[int, int]:
        """(H, 2H): the map's rows and columns."""
        return self.radiance.shape[:2]

    def summary(self) -> dict:
        """What an estimate records of the room it was lit by (`Settings.to_dict`'s ``room``).

        Returns
        -------
        dict : {"shape": [H, 2H], "coverage_sphere", "frames_used"} (the last two from
            `info`, None where it has none).
        """
        return {"shape": list(self.shape), "coverage_sphere": self.info.get("coverage_sphere"),
                "frames_used": self.info.get("frames_used")}

    def raised(self, model) -> "RoomMap":
        """The lights that clipped in every frame raised from their floors by `model` (a
        camlight.room.highlights.HighlightModel); the same map when nothing clipped or the
        clipped channels are not known (a map read from disk).

        Parameters
        ----------
        model : the trained highlight model, or camlight.room.highlights.ProfileEstimate (its
            ``apply`` raises each clipped light, its ``summary`` is recorded).

        Returns
        -------
        RoomMap : a new map; ``info["clipped_lights"]`` lists each light raised (an empty list
            when none), with the model's parameters beside it.
        """
        if self.clipped is None or not self.clipped.any():
            return replace(self, info={**self.info, "clipped_lights": [],
                                       "highlight_model": model.summary()})
        radiance, lights = model.apply(self.radiance, self.clipped)
        return replace(self, radiance=radiance,
                       info={**self.info, "clipped_lights": lights,
                             "highlight_model": model.summary()})

    def save(self, path: str | os.PathLike) -> list[Path]:
        """Write ROOM.exr, ROOM.json and ROOM.coverage.png, all or nothing (io.atomic_write_all:
        each to a temporary first, renamed into place only when all three are complete).

        Parameters
        ----------
        path : the .exr path (`room_paths` names the other two).

        Returns
        -------
        list of Path : the three files written.

        Raises
        ------
        InputError
            If `path` is not an .exr, one of the three paths is a folder, or a write fails.
        """
        exr, js, png = room_paths(path)
        if exr.suffix.lower() != ".exr":
            raise InputError(f"{exr}: a room map is written as .exr")
        for final in (exr, js, png):
            if final.is_dir():
                raise InputError(f"{final}: is a folder; the room map's files go there")
        text = json_text({**self.info, "camera": self.camera.to_dict(),
                          "map": {"projection": "latlong", "width": self.shape[1],
                                  "height": self.shape[0],
                                  "frame": "home pose (webcam on the display, +z)",
                                  "units": "radiance x the home frame's exposure"}}, js)
        rgb = np.ascontiguousarray(self.radiance, np.float32)
        coverage = np.round(self.coverage * 255).astype(np.uint8)
        return atomic_write_all([
            (exr, lambda tmp: write_exr_file(tmp, rgb)),
            (js, lambda tmp: Path(tmp).write_text(text + "\n")),
            (png, lambda tmp: write_png(tmp, coverage, atomic=False)),
        ])

    @classmethod
    def load(cls, path: str | os.PathLike) -> "RoomMap":
        """Read a room map written by `save` (ROOM.json and ROOM.coverage.png beside it).

        A missing coverage picture reads as coverage 1 everywhere; ``clipped`` is None.

        Parameters
        ----------
        path : the .exr path.

        Returns
        -------
        RoomMap

        Raises
        ------
        InputError
            If the map is unreadable or not 2H x H, holds negative radiance, values above
            MAX_RADIANCE or only zeros, ROOM.json is missing or not a room description (not
            a JSON object, nested too deeply), or the coverage picture is unreadable or has
            the wrong size.
        """
        exr, js, png = room_paths(path)
        radiance = radiance_clamped(read_hdr_image(exr, clamp_negative=False), str(exr))
        h, w = radiance.shape[:2]
        if w != 2 * h:
            raise InputError(f"{exr}: {w}x{h} is not a room map (a lat-long map, 2H x H)")
        if not radiance.any():
            raise InputError(f"{exr}: the room map is black everywhere (all zeros); capture "
                             "it again with 'camlight capture'")
        if not js.is_file():
            raise InputError(f"{exr}: {js.name} is missing beside it (the camera the room was "
                             "captured with); capture it again with 'camlight capture'")
        info = read_json(js, "a camlight room description")
        try:
            cam = info.pop("camera")
            # the room is held at its home pose: the capture camera's lens, no orientation
            camera = Camera.from_dict({**cam, "yaw_deg": 0.0, "pitch_deg": 0.0, "roll_deg": 0.0})
        except (ValueError, KeyError, TypeError, AttributeError) as exc:
            raise InputError(f"{js}: not a camlight room description ({exc})") from None
        coverage = np.ones((h, w), np.float32)
        if png.is_file():
            # camlight's decoder: its bomb check, and libpng's complaints kept off stderr
            img = decode_image(png, cv2.IMREAD_GRAYSCALE)
            if img.ndim != 2 or img.shape != (h, w) or img.dtype != np.uint8:
                raise InputError(f"{png}: expected a {w}x{h} grey coverage picture")
            coverage = img.astype(np.float32) / 255.0
        return cls(radiance, coverage, camera, info)

    def check_camera(self, camera: Camera, what: str = "room") -> None:
        """Refuse a live camera whose field of view differs from the capture's: the room's
        geometry and the live window would not line up.

        Parameters
        ----------
        camera : the live camera.
        what : the option named in the message.

        Raises
        ------
        InputError
            If the effective apertures differ by more than 0.5 degrees, or the lens model or
            mirroring differ.
        """
        a, b = self.camera, camera
        if abs(a.fov_x_eff - b.fov_x_eff) > math.radians(0.5) or \
                abs(a.fov_y_eff - b.fov_y_eff) > math.radians(0.5) or a.model != b.model or \
                a.mirrored != b.mirrored:
            raise InputError(
                f"{what}: the room was captured with a {math.degrees(a.fov_x_eff):.1f}x"
                f"{math.degrees(a.fov_y_eff):.1f} deg {a.model}{' mirrored' if a.mirrored else ''}"
                f" camera, this one is {math.degrees(b.fov_x_eff):.1f}x"
                f"{math.degrees(b.fov_y_eff):.1f} deg {b.model}{' mirrored' if b.mirrored else ''}"
                "; capture the room with this camera")
