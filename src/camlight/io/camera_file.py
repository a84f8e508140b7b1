"""CAMERA.json: a calibrated camera's file (its document, writing it, reading it back)."""

from __future__ import annotations

import math
import os
from pathlib import Path

from ..camera import Camera
from ..errors import CamlightError, InputError
from .json_files import read_json, write_json

__all__ = [
    "CAMERA_FORMAT",
    "CAMERA_VERSION",
    "camera_document",
    "read_camera",
    "write_camera",
]

#: the "format" marker and the newest version of CAMERA.json this camlight reads and writes:
#: 2 is a file whose ``response`` is a curve other than sRGB (a camlight that reads only 1
#: refuses it rather than decode its frames as sRGB); 1 is every other file (no curve, or
#: sRGB's)
CAMERA_FORMAT = "camlight-camera"
CAMERA_VERSION = 2
#: a CAMERA.json is a few hundred bytes; anything far larger is not one
_CAMERA_MAX_BYTES = 1 << 20


def camera_document(camera: Camera, *, rms_px: float | None = None,
                    source: str | None = None, **extra) -> dict:
    """The CAMERA.json document of `camera` (docs/camera.md): JSON-ready.

    Parameters
    ----------
    camera : the camera (its orientation and widening are not part of a calibration and are
        not written).
    rms_px : the calibration's RMS reprojection error in pixels, or None (not measured).
    source : what produced it ("calibrate-camera", "self-calibration", ...), or None.
    **extra : further JSON-ready fields kept in the file (views used, board, ...); a
        ``response`` (`camlight.response.ResponseCurve.to_dict`) other than sRGB makes the
        file version 2 (`CAMERA_VERSION`), else it is version 1.

    Returns
    -------
    dict : format, version, model, width, height, fx, fy, cx, cy, camera_matrix (OpenCV's K),
        distortion and distortion_names (OpenCV's order), mirrored, fov_x_deg and fov_y_deg
        (the undistorted model's apertures: what ``--fov`` would take), fov_seen_deg (x, y,
        diagonal: the angles the frame spans through the distortion), rms_reprojection_px,
        source, and `extra`.
    """
    seen = [math.degrees(a) for a in camera.apertures_seen()]
    response = extra.get("response")
    curve = isinstance(response, dict) and response.get("kind", "srgb") != "srgb"
    doc = {
        "format": CAMERA_FORMAT, "version": CAMERA_VERSION if curve else 1,
        "model": camera.model, "width": camera.width, "height": camera.height,
        "fx": camera.fx, "fy": camera.fy, "cx": camera.cx, "cy": camera.cy,
        "camera_matrix": camera.intrinsic_matrix.tolist(),
        "distortion": list(camera.distortion_coefficients),
        "distortion_names": list(camera.lens.coeff_names),
        "mirrored": bool(camera.mirrored),
        "fov_x_deg": math.degrees(camera.fov_x_eff), "fov_y_deg": math.degrees(camera.fov_y_eff),
        "fov_seen_deg": {"x": seen[0], "y": seen[1], "diagonal": seen[2]},
        "rms_reprojection_px": None if rms_px is None else float(rms_px),
        "source": source,
    }
    doc.update(extra)
    return doc


def write_camera(path: str | os.PathLike, camera: Camera, **fields) -> Path:
    """Write `camera` as CAMERA.json, atomically (`camera_document`'s fields).

    Parameters
    ----------
    path : the file.
    camera : the camera.
    **fields : `camera_document`'s keywords (rms_px, source, extras).

    Returns
    -------
    Path : `path`.

    Raises
    ------
    InputError
        If the write fails (the file is then as it was).
    """
    return write_json(path, camera_document(camera, **fields))


def read_camera(path: str | os.PathLike) -> Camera:
    """The camera of a CAMERA.json file (`write_camera`, `camlight calibrate-camera`).

    Parameters
    ----------
    path : the file.

    Returns
    -------
    Camera : at the home pose, with the file's model, size, intrinsics, distortion and feed.

    Raises
    ------
    InputError
        For a missing, unreadable, corrupt, too deeply nested or oversized file, one of
        another kind or a newer version, or impossible values, each in one line naming it.
    """
    path = Path(path)
    data = _read_camera_json(path)
    _check_camera_fields(path, data)
    fx, fy, cx, cy = (_camera_number(path, data, key) for key in ("fx", "fy", "cx", "cy"))
    try:
        return Camera.from_intrinsics(data["width"], data["height"], fx, fy, cx, cy,
                                      model=data["model"],
                                      distortion=tuple(data.get("distortion", [])),
                                      mirrored=bool(data.get("mirrored", False)))
    except CamlightError as exc:
        raise InputError(f"{path}: {exc}") from None


def _read_camera_json(path: Path) -> dict:
    """The JSON object of a CAMERA.json file of a version this camlight reads."""
    if not path.is_file():
        raise InputError(f"{path}: no such camera file")
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if size > _CAMERA_MAX_BYTES:
        raise InputError(f"{path}: not a CAMERA.json ({size} bytes; one is a few hundred)")
    data = read_json(path, "a camlight CAMERA.json")  # a JSON object, not nested deeply
    if data.get("format") != CAMERA_FORMAT:
        raise InputError(f"{path}: not a camlight CAMERA.json (expected format "
                         f"{CAMERA_FORMAT!r}, got {data.get('format')!r}; make one with "
                         "camlight calibrate-camera or camlight capture --write-camera)")
    version = data.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise InputError(f"{path}: CAMERA.json version must be a whole number >= 1, got "
                         f"{version!r}")
    if version > CAMERA_VERSION:
        raise InputError(f"{path}: CAMERA.json version {version} is newer than this camlight "
                         f"reads ({CAMERA_VERSION}): upgrade camlight")
    return data


def _check_camera_fields(path: Path, data: dict) -> None:
    """Check a CAMERA.json's size, distortion and model, in that order."""
    for key in ("width", "height"):
        value = data.get(key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 2:
            raise InputError(f"{path}: {key} must be a whole number of pixels >= 2, got "
                             f"{value!r}")
    coeffs = data.get("distortion", [])
    if not isinstance(coeffs, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in coeffs):
        raise InputError(f"{path}: distortion must be a list of numbers, got {coeffs!r}")
    model = data.get("model")
    if not isinstance(model, str):
        raise InputError(f"{path}: model must be a camera model's name, got {model!r}")


def _camera_number(path: Path, data: dict, key: str) -> float:
    """A CAMERA.json's finite number under key."""
    value = data.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value):
        raise InputError(f"{path}: {key} must be a finite number, got {value!r}")
    return float(value)
