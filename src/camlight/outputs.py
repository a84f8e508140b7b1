"""Writing an estimate as a folder of standard files, all or nothing.

Everything is computed in memory first, written into a temporary folder inside the target (so
that the moves stay on the target's own filesystem: a mount point, a Docker volume, a symlink to
a USB disk), and only then moved into place file by file (each move atomic). A failure before the
move leaves the target untouched; a reader polling the folder never sees a half-written file.
Temporaries that a killed run left behind are removed by the next run.

Files: angular.exr (M x M, linear, unknown directions 0), known.png (the mask), diffuse.exr,
glossy.exr (N x N angular, extrapolated), alpha.exr (unknown fraction of the diffuse lobe),
estimate.json (settings, camera, mode, SH), PNG previews of each, and sheet.png: the paper's
Figure 1 as one picture.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import cv2
import numpy as np

from .colour import auto_exposure, to_preview
from .io import clean_stale_temporaries, temp_prefix, write_hdr_image, write_json, write_png
from .pipeline import Estimate
from .render import render_sphere

__all__ = ["ESTIMATE_FILES", "estimate_summary", "make_sheet", "write_estimate"]

PANEL = 256

#: the files `write_estimate` writes into its folder
ESTIMATE_FILES = ("angular.exr", "angular.png", "known.png", "diffuse.exr", "diffuse.png",
                  "glossy.exr", "glossy.png", "alpha.exr", "alpha.png", "frame.png",
                  "sheet.png", "estimate.json")


def estimate_summary(estimate: Estimate) -> dict:
    """The JSON-ready description of an estimate (settings, camera, SH)."""
    summary = {
        "camera": estimate.camera.to_dict(),
        "settings": estimate.settings.to_dict(),
        "extrapolation": str(estimate.settings.extrapolation),
        "filter": estimate.settings.filter,
        "known_fraction": float(estimate.angular.known.mean()) if estimate.angular.known
        is not None else 1.0,
        "sh_basis": "three.js SphericalHarmonics3 / WebXR order, camlight world axes "
                    "(x right, y up, z toward the user); radiance coefficients, (9, 3) RGB",
        "sh_radiance": np.asarray(estimate.sh_radiance).tolist(),
    }
    sh_irr = getattr(estimate, "sh_irradiance", None)
    if sh_irr is not None:
        summary["sh_irradiance"] = np.asarray(sh_irr).tolist()
    else:
        from .sh import sh_irradiance
        summary["sh_irradiance"] = sh_irradiance(estimate.sh_radiance).tolist()
    return summary


def _panel(image_rgb8: np.ndarray, label: str, height: int = PANEL,
           interpolation: int = cv2.INTER_AREA) -> np.ndarray:
    h, w = image_rgb8.shape[:2]
    width = max(1, int(round(w * height / h)))
    panel = cv2.resize(image_rgb8, (width, height), interpolation=interpolation)
    panel = np.ascontiguousarray(panel)
    cv2.putText(panel, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(panel, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1,
                cv2.LINE_AA)
    return panel


def make_sheet(frame_linear: np.ndarray, estimate: Estimate, exposure: float) -> np.ndarray:
    """The paper's Figure 1 as one uint8 RGB picture: (a) frame, (b) virtual mirror ball,
    (c) diffuse, (d) glossy, (e) a diffuse and a glossy sphere lit by them."""
    diffuse_sphere, _ = render_sphere(estimate.diffuse, None, PANEL, albedo=(1.0, 1.0, 1.0))
    glossy_sphere, _ = render_sphere(None, estimate.glossy, PANEL, specular=(1.0, 1.0, 1.0))
    panels = [
        _panel(to_preview(frame_linear, exposure), "(a) frame"),
        _panel(to_preview(estimate.angular.data, exposure), "(b) virtual mirror ball"),
        _panel(to_preview(estimate.diffuse, exposure), "(c) diffuse", interpolation=cv2.INTER_NEAREST),
        _panel(to_preview(estimate.glossy, exposure), "(d) glossy", interpolation=cv2.INTER_NEAREST),
        _panel(to_preview(diffuse_sphere, exposure), "(e) diffuse sphere"),
        _panel(to_preview(glossy_sphere, exposure), "(e) glossy sphere"),
    ]
    gap = np.full((PANEL, 4, 3), 32, dtype=np.uint8)
    row = []
    for p in panels:
        row += [p, gap]
    return np.concatenate(row[:-1], axis=1)


def _preview_exposure(frame_linear: np.ndarray) -> float:
    """One exposure for every preview of an estimate, from the frame: an 8-bit frame is shown
    as it was recorded; a linear HDR frame is brought to a mean luminance of 0.18."""
    if float(frame_linear.max()) <= 1.0:
        return 1.0
    return auto_exposure(frame_linear)


def write_estimate(estimate: Estimate, frame_linear: np.ndarray, out_dir: str | os.PathLike,
                   extra: dict | None = None, sheet: bool = True) -> list[Path]:
    """Write `estimate` (and previews of `frame_linear`) into `out_dir`; returns the paths."""
    out_dir = Path(out_dir)
    exposure = _preview_exposure(frame_linear)
    known = estimate.angular.known
    summary = estimate_summary(estimate)
    summary["preview_exposure"] = exposure
    summary.update(extra or {})
    sheet_img = make_sheet(frame_linear, estimate, exposure) if sheet else None

    if out_dir.exists() and not out_dir.is_dir():
        from .errors import InputError
        raise InputError(f"{out_dir}: exists and is not a folder")
    created = not out_dir.exists()
    out_dir.mkdir(parents=True, exist_ok=True)
    clean_stale_temporaries(out_dir)
    tmp = Path(tempfile.mkdtemp(prefix=temp_prefix(), dir=out_dir))
    done = False
    try:
        _write_files(tmp, out_dir, estimate, frame_linear, exposure, known, sheet_img, summary)
        written = []
        for path in sorted(tmp.iterdir()):
            os.replace(path, out_dir / path.name)
            written.append(out_dir / path.name)
        done = True
        return written
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if created and not done:
            try:
                out_dir.rmdir()  # only if still empty: a folder this call made and left unused
            except OSError:
                pass


def _write_files(tmp: Path, out_dir: Path, estimate: Estimate, frame_linear: np.ndarray,
                 exposure: float, known: np.ndarray, sheet_img, summary: dict) -> None:
    """Every file of the folder into `tmp`; an error names the file in `out_dir`."""
    from .errors import InputError
    try:
        write_hdr_image(tmp / "angular.exr", estimate.angular.data)
        write_png(tmp / "angular.png", estimate.angular.data, exposure)
        write_png(tmp / "known.png", (known.astype(np.uint8) * 255))
        write_hdr_image(tmp / "diffuse.exr", estimate.diffuse)
        write_png(tmp / "diffuse.png", estimate.diffuse, exposure)
        write_hdr_image(tmp / "glossy.exr", estimate.glossy)
        write_png(tmp / "glossy.png", estimate.glossy, exposure)
        alpha = np.repeat(estimate.alpha[..., None], 3, axis=-1)
        write_hdr_image(tmp / "alpha.exr", alpha)
        write_png(tmp / "alpha.png", np.round(np.clip(estimate.alpha, 0, 1) * 255).astype(np.uint8))
        write_png(tmp / "frame.png", frame_linear, exposure)
        if sheet_img is not None:
            write_png(tmp / "sheet.png", sheet_img)
        write_json(tmp / "estimate.json", summary)
    except InputError as exc:
        raise InputError(str(exc).replace(str(tmp), str(out_dir))) from None
