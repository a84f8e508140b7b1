"""An estimate as a folder of standard files: written all or nothing, and read back.

Everything is computed in memory first, written into a temporary folder inside the target (so
that the moves stay on the target's own filesystem: a mount point, a Docker volume, a symlink to
a USB disk), and only then moved into place file by file (each move atomic). A failure before the
move leaves the target untouched; a reader polling the folder never sees a half-written file.
Temporaries that a killed run left behind are removed by the next run.

Files: angular.exr (M x M, linear, unknown directions 0), known.png (the mask), diffuse.exr,
glossy.exr (N x N angular, extrapolated), alpha.exr (unknown fraction of the diffuse lobe),
estimate.json (settings, camera, mode, SH), PNG previews of each, and sheet.png: the paper's
Figure 1 as one picture (drawn by camlight.render.figures.make_sheet). Readers of such a
folder (`camlight render`, `camlight lights`, `camlight combine` and `serve --add-map`) go
through `read_estimate_maps`, `read_estimate_radiance` and `read_estimate_camera`.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from .camera import Camera
from .colour import auto_exposure
from .coverage import camera_coverage, cone_seen_fraction
from .envmap import EnvMap
from .errors import InputError, UsageError
from .io import read_hdr_image, write_folder, write_hdr_image, write_json, write_png
from .lights import DEFAULT_CONE_RAD, dominant_light
from .pipeline import Estimate
from .projections import get_projection
from .render.figures import make_sheet
from .sh import sh_irradiance

__all__ = ["CAMERA_IMAGE_FILES", "ESTIMATE_FILES", "estimate_summary", "known_mask",
           "read_estimate_camera", "read_estimate_maps", "read_estimate_radiance",
           "write_estimate"]

#: the files `write_estimate` writes into its folder
ESTIMATE_FILES = ("angular.exr", "angular.png", "known.png", "diffuse.exr", "diffuse.png",
                  "glossy.exr", "glossy.png", "alpha.exr", "alpha.png", "radiance.exr",
                  "radiance.png", "frame.png", "sheet.png", "estimate.json")


def estimate_summary(estimate: Estimate) -> dict:
    """The JSON-ready description of an estimate (settings, camera, SH).

    Parameters
    ----------
    estimate : the pipeline's estimate.

    Returns
    -------
    dict : camera, settings, extrapolation and filter names, ``known_fraction`` (the seen
        share of the sphere's solid angle), ``view_axis_diffuse_seen_fraction``, and the
        (9, 3) radiance and irradiance SH as nested lists (three.js order, world frame).
    """
    coverage = camera_coverage(estimate.camera)  # computed once per camera (cached)
    summary = {
        "camera": estimate.camera.to_dict(),
        "settings": estimate.settings.to_dict(),
        "extrapolation": str(estimate.settings.extrapolation),
        "filter": estimate.settings.filter,
        # the solid-angle fraction of the sphere the camera saw (not of the angular map's
        # pixels) and the seen share of the diffuse lobe at its view axis: camlight.coverage
        "known_fraction": coverage.seen_solid_angle_fraction,
        "view_axis_diffuse_seen_fraction": coverage.view_axis_diffuse_seen_fraction,
        "sh_basis": "three.js SphericalHarmonics3 / WebXR order, camlight world axes "
                    "(x right, y up, z toward the user); radiance coefficients, (9, 3) RGB",
        "sh_radiance": np.asarray(estimate.sh_radiance).tolist(),
    }
    sh_irr = getattr(estimate, "sh_irradiance", None)
    if sh_irr is not None:
        summary["sh_irradiance"] = np.asarray(sh_irr).tolist()
    else:
        summary["sh_irradiance"] = sh_irradiance(estimate.sh_radiance).tolist()
    return summary


def dominant_light_summary(radiance: EnvMap, camera, room=None) -> dict:
    """The dominant light of the filled radiance (camlight.lights.dominant_light) and how much
    of its cone the camera saw: 0 means the fill invented it (behind the display, say). With a
    captured `room` (camlight.room.RoomMap) filling the unseen, a light the camera does not see
    but the sweep measured (half or more of its cone's solid angle) comes from the room."""
    light = dominant_light(radiance, DEFAULT_CONE_RAD)
    seen = cone_seen_fraction(camera, light.direction, light.cone_rad)
    out = light.to_dict()
    out["seen_fraction"] = round(seen, 4)
    out["source"] = "seen" if seen >= 0.5 else "fill"
    if room is not None and seen < 0.5:
        ll = get_projection("latlong")
        dirs, _ = ll.pixel_directions(*room.shape)
        omega = ll.solid_angles(*room.shape) * (dirs @ np.asarray(light.direction) >=
                                                 math.cos(light.cone_rad))
        measured = float((omega * room.coverage).sum() / max(omega.sum(), 1e-30))
        out["room_measured_fraction"] = round(measured, 4)
        if measured >= 0.5:
            out["source"] = "room"
    return out


def known_mask(estimate: Estimate) -> np.ndarray:
    """The M x M angular mask of the directions the camera saw (from the estimate's angular
    map, or from its camera where the estimate was made without one).

    Parameters
    ----------
    estimate : the estimate (M is its ``settings.angular_size``).

    Returns
    -------
    (M, M) bool : True inside the angular disk where the camera sees the pixel's direction.
    """
    if estimate.angular is not None and estimate.angular.known is not None:
        return estimate.angular.known
    m = estimate.settings.angular_size
    dirs, valid = get_projection("angular").pixel_directions(m, m)
    _, _, seen = estimate.camera.direction_to_pixel(dirs)
    return valid & seen


def _preview_exposure(frame_linear: np.ndarray) -> float:
    """One exposure for every preview of an estimate, from the frame: an 8-bit frame is shown
    as it was recorded; a linear HDR frame is brought to a mean luminance of 0.18."""
    if float(frame_linear.max()) <= 1.0:
        return 1.0
    return auto_exposure(frame_linear)


#: the files that show what the camera saw (a webcam faces the user: their face, their room)
CAMERA_IMAGE_FILES = ("angular.exr", "angular.png", "frame.png", "sheet.png")


def write_estimate(estimate: Estimate, frame_linear: np.ndarray, out_dir: str | os.PathLike,
                   extra: dict | None = None, sheet: bool = True,
                   camera_images: bool = True, radiance: EnvMap | None = None) -> list[Path]:
    """Write `estimate` (and previews of `frame_linear`) into `out_dir`; returns the paths.

    With `camera_images` False only the lighting is written: none of CAMERA_IMAGE_FILES (the
    frame, the virtual mirror ball and the sheet that shows both), so the folder holds no
    picture of what the camera faced; the filtered maps are blurred by their lobes.

    `radiance` (camlight.radiance.radiance_map: the seen part and the fill, lat-long) is
    written as radiance.exr and radiance.png, with its dominant light in estimate.json.

    Parameters
    ----------
    estimate : the estimate; with `camera_images` it needs its angular map.
    frame_linear : (H, W, 3) float32 linear RGB frame it was made from (previews, exposure).
    out_dir : the folder, created if needed and written all or nothing (module docstring).
    extra : more keys for estimate.json (they override the summary's).
    sheet : write sheet.png (only with `camera_images`).
    camera_images : write the files that show what the camera saw (CAMERA_IMAGE_FILES).
    radiance : the filled lat-long radiance, or None.

    Returns
    -------
    list of Path : the files written, in `out_dir`.

    Raises
    ------
    InputError
        If a file cannot be written (the message names it in `out_dir`); the folder is then
        left as it was.
    """
    out_dir = Path(out_dir)
    exposure = _preview_exposure(frame_linear)
    summary = estimate_summary(estimate)
    summary["preview_exposure"] = exposure
    summary.update(extra or {})
    dominant = None
    if radiance is not None:
        summary["radiance"] = {"file": "radiance.exr", "projection": "latlong",
                               "size": [radiance.shape[1], radiance.shape[0]],
                               "what": "the seen radiance and the fill's, full sphere, linear"}
        # the filled map's dominant light, with how much of it the camera saw
        # (once per written estimate; the room is the room fill's option, or None)
        summary["dominant_light"] = dominant = dominant_light_summary(
            radiance, estimate.camera, estimate.settings.extrapolation.options.get("room"))
    sheet_img = make_sheet(frame_linear, estimate, exposure, radiance, dominant) \
        if sheet and camera_images else None

    return write_folder(out_dir, lambda tmp: _write_files(
        tmp, out_dir, estimate, frame_linear, exposure, sheet_img, summary, camera_images,
        radiance))


def _write_files(tmp: Path, out_dir: Path, estimate: Estimate, frame_linear: np.ndarray,
                 exposure: float, sheet_img, summary: dict, camera_images: bool,
                 radiance: EnvMap | None) -> None:
    """Every file of the folder into `tmp`; an error names the file in `out_dir`."""
    try:
        if camera_images:
            write_hdr_image(tmp / "angular.exr", estimate.angular.data)
            write_png(tmp / "angular.png", estimate.angular.data, exposure)
            write_png(tmp / "frame.png", frame_linear, exposure)
        write_png(tmp / "known.png", (known_mask(estimate).astype(np.uint8) * 255))
        write_hdr_image(tmp / "diffuse.exr", estimate.diffuse)
        write_png(tmp / "diffuse.png", estimate.diffuse, exposure)
        write_hdr_image(tmp / "glossy.exr", estimate.glossy)
        write_png(tmp / "glossy.png", estimate.glossy, exposure)
        alpha = np.repeat(estimate.alpha[..., None], 3, axis=-1)
        write_hdr_image(tmp / "alpha.exr", alpha)
        write_png(tmp / "alpha.png", np.round(np.clip(estimate.alpha, 0, 1) * 255).astype(np.uint8))
        if sheet_img is not None:
            write_png(tmp / "sheet.png", sheet_img)
        if radiance is not None:
            write_hdr_image(tmp / "radiance.exr", radiance.data)
            write_png(tmp / "radiance.png", radiance.data, exposure)
        write_json(tmp / "estimate.json", summary)
    except InputError as exc:
        raise InputError(str(exc).replace(str(tmp), str(out_dir))) from None


# -- reading an estimate folder back ----------------------------------------------------------

def _estimate_folder(folder: str | os.PathLike, what: str) -> Path:
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"{folder}: no such estimate folder (expected the output folder of "
                         f"'camlight convert' or 'camlight live', with {what})")
    return folder


def read_estimate_maps(folder: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """The filtered maps of an estimate folder: DIR/diffuse.exr and DIR/glossy.exr.

    Parameters
    ----------
    folder : what `write_estimate` (``camlight convert``, ``camlight live``) wrote.

    Returns
    -------
    (diffuse, glossy) : two (N, N, 3) float32 angular maps of linear radiance (world frame).

    Raises
    ------
    InputError
        If the folder or a map is missing, unreadable or not square.
    """
    folder = _estimate_folder(folder, "diffuse.exr and glossy.exr")
    maps = []
    for name in ("diffuse", "glossy"):
        path = folder / f"{name}.exr"
        if not path.exists():
            raise InputError(f"{folder}: no {name}.exr in the maps folder")
        data = read_hdr_image(path)
        if data.shape[0] != data.shape[1]:
            raise InputError(f"{path}: an angular map is square, got "
                             f"{data.shape[1]}x{data.shape[0]}")
        maps.append(data)
    return maps[0], maps[1]


def read_estimate_radiance(folder: str | os.PathLike, projection: str | None = None) -> EnvMap:
    """The filled full-sphere radiance of an estimate folder: DIR/radiance.exr (lat-long).

    Parameters
    ----------
    folder : what `write_estimate` wrote.
    projection : the projection the caller expects, or None; anything but ``"latlong"`` is
        refused (the file is lat-long).

    Returns
    -------
    EnvMap : (H, 2 H, 3) float32 lat-long linear radiance.

    Raises
    ------
    InputError
        If there is no radiance.exr, or it cannot be read.
    UsageError
        If `projection` names another projection.
    """
    radiance = Path(folder) / "radiance.exr"
    if not radiance.is_file():
        raise InputError(f"{folder}: a folder, but no radiance.exr in it (expected an estimate "
                         "folder from 'camlight convert' or 'camlight live', or a map file)")
    if projection not in (None, "latlong"):
        raise UsageError(f"{folder}: an estimate folder's radiance.exr is lat-long, not "
                         f"{projection}")
    return EnvMap(read_hdr_image(radiance), "latlong")


def read_estimate_camera(folder: str | os.PathLike) -> Camera | None:
    """The camera an estimate folder was made with, from DIR/estimate.json's ``camera``.

    Parameters
    ----------
    folder : what `write_estimate` wrote.

    Returns
    -------
    Camera | None : the camera (size, apertures, model, mirroring, widening, orientation), or
        None where there is no estimate.json or its camera cannot be read.
    """
    meta = Path(folder) / "estimate.json"
    if not meta.is_file():
        return None
    try:
        cam = json.loads(meta.read_text()).get("camera")
    except (OSError, ValueError, AttributeError, RecursionError):  # RecursionError: too deep
        return None
    if not isinstance(cam, dict):
        return None
    try:
        return Camera.from_dict(cam)
    except (KeyError, TypeError, ValueError):  # a CamlightError is a ValueError too
        return None
