"""Environment maps in the formats engines and content tools read (docs/lighting-design.md):
cube faces and the horizontal cross, SH coefficients in engine forms, GGX mip chains, glTF
lights. `camlight export` writes them; `camlight.engines` turns them into what one engine's
loader expects.

The package is in two parts, so that the maths can be used, tested and reasoned about with no
file in sight, and a registry:

- `camlight.export.forms`, the maths: the faces of a map and its mirror in x, the SH forms
  and their JSON document, the GGX prefiltered levels, the manifests' contents, the glTF
  document. Arrays and JSON-ready dicts in, arrays and dicts out; it imports no file I/O.
- `camlight.export.files`, the writers: folders of faces and GGX levels (checked before any
  work, written all or nothing), their manifests, .gltf and .glb files; every file operation
  of an export, on camlight.io's atomic writers.
- `camlight.export.formats`, the registry of export formats (`EXPORT_FORMATS`: one
  `ExportFormat` object a format, with its name, extensions, options and ``write``), which the
  command line, batch, serve and the studio read. It is imported by name
  (``from camlight.export.formats import get_format``), not re-exported here: it reads the
  engine presets, which import ``export.forms``.

Every name of both is re-exported here (``from camlight.export import ggx_prefilter,
write_gltf``), as are the cube layouts of `camlight.projections` (`strip_to_faces`,
`faces_to_cross`, ...) and `camlight.sh.sh_polynomials`, which an export's user needs beside
them.
"""

from __future__ import annotations

from .files import (MANIFEST, check_export_folder, write_cube_folder, write_directory,
                    write_faces, write_ggx_folder, write_gltf, write_manifest)
from .forms import (CONDON_SHORTLEY_SIGNS, CROSS_CELLS, EXPORT_GENERATOR, LUX_PER_UNIT,
                    ROUGHNESS_MAPPINGS, cross_to_faces, cube_faces, describe_cube_export, describe_ggx_export, faces_to_cross,
                    faces_to_strip, flip_faces_x, flip_x, ggx_d, ggx_prefilter, ggx_roughness,
                    gltf_document, mip_chain_cross, quaternion_from_z, sh_diffuse_latlong,
                    sh_forms, sh_json, sh_polynomials, sh_prescale_factors, strip_to_faces,
                    unity_sh_document)

__all__ = [
    # the maths (forms)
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
    # the writers (files)
    "MANIFEST",
    "check_export_folder",
    "write_cube_folder",
    "write_directory",
    "write_faces",
    "write_ggx_folder",
    "write_gltf",
    "write_manifest",
]
