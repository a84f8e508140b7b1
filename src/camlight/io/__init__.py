"""Reading and writing images and files: .hdr, .exr, .png, .jpg, .json, CAMERA.json and the
package's data files; arrays in, arrays out (no module of camlight's models is imported here:
the panorama loader is `camlight.envmap.read_panorama`, the prior's file
`camlight.extrapolation.read_prior`).

Arrays in memory are RGB; OpenCV's BGR order is converted here and nowhere else. Every write
goes to a temporary file in the same folder and is renamed into place, so a reader never sees a
half-written file.

One concern a module, each name re-exported here: `images` (.hdr, .exr, .png, camera frames),
`headers` (the decompression-bomb guard), `atomic` (atomic writes, folders, output paths),
`native` (native code's chatter captured), `json_files` (JSON), `data` (the package's data
files), `camera_file` (CAMERA.json).
"""

from __future__ import annotations

# every name the module io.py had, __all__'s and those other modules import (json_text,
# decode_image, temp_prefix, _json_default, ...), so that `from camlight.io import X` is unchanged
from .native import native_stderr_captured
from .headers import HEADER_FORMATS, MAX_IMAGE_PIXELS, check_image_data, image_header_size
from .atomic import (TEMP_PREFIX, atomic_write, atomic_write_all, check_readable, check_writable,
    clean_stale_temporaries, make_out_folder, temp_prefix, write_folder)
from .images import (HDR_EXTENSIONS, LDR_EXTENSIONS, decode_8bit, decode_image, read_frame,
    read_hdr_image, write_exr_file, write_hdr_image, write_png)
from .json_files import MAX_JSON_DEPTH, json_depth, json_text, read_json, write_json, _json_default
from .data import DEMO_PANORAMA_FILE, PRIOR_FILE, content_digest, data_file
from .camera_file import CAMERA_FORMAT, CAMERA_VERSION, camera_document, read_camera, write_camera

__all__ = [
    "CAMERA_FORMAT",
    "CAMERA_VERSION",
    "HDR_EXTENSIONS",
    "MAX_IMAGE_PIXELS",
    "DEMO_PANORAMA_FILE",
    "PRIOR_FILE",
    "TEMP_PREFIX",
    "atomic_write",
    "atomic_write_all",
    "camera_document",
    "check_image_data",
    "check_readable",
    "check_writable",
    "clean_stale_temporaries",
    "content_digest",
    "data_file",
    "image_header_size",
    "json_depth",
    "make_out_folder",
    "native_stderr_captured",
    "read_camera",
    "read_frame",
    "read_hdr_image",
    "read_json",
    "write_camera",
    "write_exr_file",
    "write_folder",
    "write_hdr_image",
    "write_json",
    "write_png",
]
