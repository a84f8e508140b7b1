"""GET /export/ENGINE.zip of `camlight serve`: the current lighting as one engine takes it (its
preset's maps, SH and lights, and a manifest), as one zip file made in memory.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import engines
from .. import export as ex
from ..io import write_hdr_image
from .hub import estimate_maps

__all__ = ["export_zip"]


def export_zip(snap, engine: engines.EnginePreset, size: int = 64) -> bytes:
    """The lighting of a snapshot as `engine` takes it, as one zip file (in memory):

    - diffuse and glossy maps in each map format the preset has a verified loader for:
      lat-long (`latlong_diffuse.hdr`, `latlong_glossy.hdr`, size x 2 size) and cube faces
      (`cube_diffuse/px.hdr` ..., size / 2 a side, the preset's face type);
    - `sh.json`: the SH in the engine's form and axes (where the engine takes SH);
    - `lights.json`: the dominant light in the engine's axes and lux; `lights.gltf` (glTF
      KHR_lights_punctual) for the engines that import lights as glTF (gltf, blender);
    - `manifest.json`: the preset and what each file is.

    Parameters
    ----------
    snap : the hub's snapshot (its record and estimate).
    engine : the preset.
    size : the lat-long maps' height; the cube faces get size / 2 (at least 1).

    Returns
    -------
    bytes : the zip file.
    """
    import io as _io
    import zipfile

    record = snap.record
    files: dict[str, bytes] = {}
    manifest = {"engine": engine.to_dict(), "frame": record.get("frame"),
                "timestamp": record.get("timestamp"), "files": {}}
    _zip_maps(snap.estimate, engine, size, files, manifest["files"])
    if engine.sh_form is not None:
        files["sh.json"] = _zip_sh(record, engine)
        manifest["files"]["sh.json"] = f"SH (9, 3) in {engine.sh_form} form over the engine's axes"
    _zip_lights(record, engine, files, manifest["files"])
    files["manifest.json"] = json.dumps(manifest, indent=1).encode()
    buf = _io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            z.writestr(name, data)
    return buf.getvalue()


def _zip_maps(estimate, engine: engines.EnginePreset, size: int, files: dict,
              described: dict) -> None:
    """export_zip's maps: each map format of the preset, diffuse then glossy, into `files`
    (name -> bytes), each described in `described` (the manifest's files)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for which in ("diffuse", "glossy"):
            envmap = estimate_maps(estimate, which)
            if "latlong" in engine.formats:
                path = tmp / f"latlong_{which}.hdr"
                write_hdr_image(path, engines.engine_latlong(envmap, engine, size))
                files[path.name] = path.read_bytes()
                described[path.name] = (f"{which} lat-long: "
                                        f"{engine.how_to_load('latlong')}")
            if "cube-faces" in engine.formats:
                ext = engine.face_ext
                faces = engines.engine_cube_faces(envmap, engine, max(1, size // 2), ext)
                folder = tmp / f"cube_{which}"
                folder.mkdir()
                for path in ex.write_faces(folder, faces, ext):
                    files[f"{folder.name}/{path.name}"] = path.read_bytes()
                described[f"cube_{which}/"] = (
                    f"{which} cube faces px nx py ny pz nz .{ext}: "
                    f"{engine.how_to_load('cube-faces')}"
                    + ("; EXR faces bottom row first" if ext == "exr"
                       and engine.exr_faces_bottom_first else ""))


def _zip_sh(record: dict, engine: engines.EnginePreset) -> bytes:
    """export_zip's sh.json: the record's SH in the engine's form and axes."""
    form = engines.engine_sh(np.asarray(record["sh_radiance"]), engine)
    return json.dumps({
        "form": form["form"], "axes": form["axes"],
        "coefficients": np.round(form["coefficients"], 7).tolist(),
        "flat": np.round(form["coefficients"], 7).ravel().tolist(), **form["layouts"]},
        indent=1).encode()


def _zip_lights(record: dict, engine: engines.EnginePreset, files: dict,
                described: dict) -> None:
    """export_zip's lights.json (the dominant light in the engine's axes and lux) and, for
    the engines that import lights as glTF, lights.gltf."""
    d = np.asarray(record["dominant_light"]["direction"], np.float64)
    rgb = np.asarray(record["dominant_light"]["rgb"], np.float64)
    lights = {"dominant": {"direction": engines.engine_directions(d, engine).tolist(),
                           "rgb": rgb.tolist(), "lux": (engine.lux_per_unit * rgb).tolist()},
              "lux_per_unit": engine.lux_per_unit}
    files["lights.json"] = json.dumps(lights, indent=1).encode()
    described["lights.json"] = "the dominant light in the engine's axes and lux"
    if engine.gltf_lights:
        from types import SimpleNamespace

        # glTF's frame is camlight's (docs/engines.md): the light in camlight's axes
        glight = SimpleNamespace(direction=d, rgb=rgb, name="camlight_dominant_light")
        doc = ex.gltf_document([glight], engine.lux_per_unit,
                               extras={"camlight": {"frame": record.get("frame")}})
        files["lights.gltf"] = json.dumps(doc, indent=1).encode()
        described["lights.gltf"] = ("the dominant light as a glTF KHR_lights_punctual "
                                    "directional light")
