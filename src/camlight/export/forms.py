"""The maths of camlight's exports: maps, coefficients and documents in the forms engines and
content tools read (docs/lighting-design.md), as arrays and JSON-ready dicts; no file is
opened here (`camlight.export.files` writes them).

Cube faces
    Six square images named px nx py ny pz nz (+X, -X, +Y, -Y, +Z, -Z), each in the OpenGL
    cube-map orientation of the GL specification's table (docs/conventions.md,
    projections/cube.py): uploaded to a GL cube texture as they are, top row first, and
    sampled with a world direction w they return L(w).
    `flip_x` mirrors the world's x axis, L'(x, y, z) = L(-x, y, z), for engines that mirror
    (left-handed frames such as DirectX-style engines, or an engine whose skybox appears
    mirrored): faces px and nx swap and every face is flipped left-right, an exact permutation of
    texels (derived from the table: +X (s, t) <- -X (1 - s, t); +-Y, +-Z (s, t) <- (1 - s, t)).

Horizontal cross
    A 4N x 3N image: +Y above, then -X +Z +X -Z, then -Y below +Z, every face in its GL
    orientation as stored (so the seams are continuous, the layout HDRShop, cmft and most cube
    tools read). Empty cells are black.

SH JSON
    `sh_forms` gives the nine RGB coefficients in three forms: three.js / WebXR radiance,
    Filament's pre-scaled irradiance (also what ARCore's sample feeds its shader), and the
    Condon-Shortley-signed radiance of Filament's and ARCore's raw coefficients (formulas there).
    `sh_json` is the document that holds all three; `sh_diffuse_latlong` draws the diffuse map
    they stand for.

GGX mip chain
    `ggx_prefilter`: level k of L has faces N / 2^k, perceptual roughness r_k = k / (L - 1) and
    GGX alpha_k = r_k^2 (a shader picks lod = r (L - 1)); or, with mapping "filament", the
    quadratic r_k (2 - r_k) = k / (L - 1) of today's Filament cmgen. Level 0 is the map itself.

Manifests
    `describe_cube_export` and `describe_ggx_export`: the manifest.json of a folder of faces
    (what the files are, their orientation, the levels' roughness), marked with
    `EXPORT_GENERATOR` so that a later export may replace the folder.

glTF lights
    `gltf_document`: a glTF 2.0 scene of KHR_lights_punctual directional lights (one per light,
    its node turned by `quaternion_from_z`), in camlight's world frame, which is glTF's.

One part a private module, every name re-exported here: _faces.py (cube faces, mirror in x),
_harmonics.py (SH in engine forms), _ggx.py (the GGX mip chain), _manifests.py (the
manifests' contents), _gltf_lights.py (the glTF document).
"""

from __future__ import annotations

from ..projections import (CROSS_CELLS, cross_to_faces, faces_to_cross, faces_to_strip,
                           flip_faces_x, strip_to_faces)
from ..sh import sh_polynomials
from ._faces import cube_faces, flip_x
from ._ggx import ROUGHNESS_MAPPINGS, ggx_d, ggx_prefilter, ggx_roughness, mip_chain_cross
from ._gltf_lights import LUX_PER_UNIT, gltf_document, quaternion_from_z
from ._harmonics import (CONDON_SHORTLEY_SIGNS, sh_diffuse_latlong, sh_forms, sh_json,
                        sh_prescale_factors, unity_sh_document)
from ._manifests import EXPORT_GENERATOR, describe_cube_export, describe_ggx_export

__all__ = [
    "CONDON_SHORTLEY_SIGNS",
    "CROSS_CELLS",
    "EXPORT_GENERATOR",
    "LUX_PER_UNIT",
    "ROUGHNESS_MAPPINGS",
    "cross_to_faces",
    "cube_faces",
    "describe_cube_export",
    "describe_ggx_export",
    "faces_to_cross",
    "faces_to_strip",
    "flip_faces_x",
    "flip_x",
    "ggx_d",
    "ggx_prefilter",
    "ggx_roughness",
    "gltf_document",
    "mip_chain_cross",
    "quaternion_from_z",
    "sh_diffuse_latlong",
    "sh_forms",
    "sh_json",
    "sh_polynomials",
    "sh_prescale_factors",
    "strip_to_faces",
    "unity_sh_document",
]

