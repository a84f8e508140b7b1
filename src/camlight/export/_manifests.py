"""The manifests of folders of faces: what the files are, their orientation and the levels'
roughness, marked with `EXPORT_GENERATOR`. See `camlight.export.forms`."""

from __future__ import annotations

from collections.abc import Sequence

from ..envmap import EnvMap
from ..projections import FACE_NAMES
from ._ggx import ggx_roughness

__all__ = ["EXPORT_GENERATOR", "describe_cube_export", "describe_ggx_export"]


#: the manifest's mark of an export folder that camlight wrote
EXPORT_GENERATOR = "camlight export"
#: the orientation of camlight's own faces, in a manifest's words
_GL_ORIENTATION = "OpenGL cube-map table (GL spec): upload each face as it is, top row first"


def describe_cube_export(size: int, flipped: bool, engine: dict | None = None,
                         orientation: str | None = None) -> dict:
    """The manifest.json of a folder of cube faces: what the six files are and how to read them.

    Parameters
    ----------
    size : int, the face size N in pixels.
    flipped : bool, whether the faces are mirrored in x (`flip_x`); the world's description
        says so.
    engine : dict or None, the engine preset's record (`EnginePreset.to_dict`), stored under
        "engine" (last); None for camlight's own conventions.
    orientation : str or None, how the faces are oriented, in words (default: the OpenGL
        cube-map table, upload as they are, top row first).

    Returns
    -------
    dict : JSON-ready {"generator": `EXPORT_GENERATOR`, "faces" (the six names in
        `FACE_NAMES` order), "size", "orientation", "world"[, "engine"]}.
    """
    doc = {
        "generator": EXPORT_GENERATOR,
        "faces": list(FACE_NAMES),
        "size": int(size),
        "orientation": _GL_ORIENTATION if orientation is None else orientation,
        "world": "camlight world frame (x right, y up, z toward the user)"
                 + ("; mirrored: L'(x,y,z) = L(-x,y,z) (--flip-x)" if flipped else ""),
    }
    if engine is not None:
        doc["engine"] = engine
    return doc


def describe_ggx_export(mips: Sequence[EnvMap], mapping: str, flipped: bool,
                        engine: dict | None = None) -> dict:
    """The manifest.json of a folder of GGX levels (files ``m<level>_<face>.<ext>``): the cube
    manifest (`describe_cube_export`, size that of level 0) and each level's size, perceptual
    roughness and GGX alpha, the mapping between them in words, and the integral.

    Parameters
    ----------
    mips : sequence of EnvMap, the levels as `ggx_prefilter` gives them (level 0 first).
    mapping : str, the roughness mapping they were made with (`ROUGHNESS_MAPPINGS`).
    flipped : bool, whether the map was mirrored in x before (`flip_x`).
    engine : dict or None, the engine preset's record (`EnginePreset.to_dict`), or None.

    Returns
    -------
    dict : JSON-ready: the cube manifest's keys, then "files", "levels" (one {"level", "size",
        "roughness", "alpha"} per level), "roughness", "integral" and "ktx2".

    Raises
    ------
    UsageError
        For an unknown mapping (`ggx_roughness`).
    """
    rough = ggx_roughness(len(mips), mapping)
    doc = describe_cube_export(int(mips[0].shape[1]), flipped, engine)
    doc.update({
        "files": "m<level>_<face>.<ext>",
        "levels": [{"level": k, "size": int(level.shape[1]), "roughness": r, "alpha": a}
                   for k, (level, (r, a)) in enumerate(zip(mips, rough))],
        "roughness": ("perceptual roughness r = level / (levels - 1), GGX alpha = r^2;"
                      " a shader samples lod = r * (levels - 1)")
        if mapping == "linear" else
        ("perceptual roughness r with r (2 - r) = level / (levels - 1) (Filament's "
         "cmgen), GGX alpha = r^2; a shader samples lod = (levels - 1) r (2 - r)"),
        "integral": "P(r) = int L(l) D(h) max(0, r.l) dl / int D(h) max(0, r.l) dl,"
                    " h = normalize(r + l) (split sum, n = v = r)",
        "ktx2": "not written: no libktx Python binding installs here",
    })
    return doc
