"""The registry of export formats: each format `camlight export --format` writes is one
`ExportFormat` object in `EXPORT_FORMATS`, as the projections, lens models, filters and fills
are one object each in theirs (docs/layout.md).

A format says what it is and writes itself:

- ``name``, the registry name (``--format NAME``); ``summary``, what it is in words;
- ``extensions``, the output file types it writes (empty for a folder: ``folder`` True);
- ``options``, the `ExportRequest` fields it reads besides the map (``size``, ``ext``,
  ``levels``, ``roughness_mapping``, ``samples``);
- ``check_out(out)``, the output path's checks (before any work); ``check_request`` the
  options' checks;
- ``write(request) -> (preview, summary)``: the files, all or nothing, on `export.files`' and
  `io`'s atomic writers; a preview image (linear RGB) and a one-line summary of what it wrote.

The command line (`cli/export.py`), batch (`batch/tasks.py`, `output_name`), serve's
``/capabilities`` and the studio's buttons read this registry; which formats an engine takes
is its preset's ``formats`` (`camlight.engines`). A new format is one class here (its maths in
`export.forms`, its file writer in `export.files` where it needs a new one) and
``register_format``: nothing else changes.

>>> sorted(EXPORT_FORMATS)[:3]
['angular', 'cross', 'cube-faces']
>>> EXPORT_FORMATS["sh-json"].extensions
('.json',)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import engines
from .._checks import choose
from ..envmap import EnvMap
from ..errors import UsageError
from ..io import HDR_EXTENSIONS, atomic_write, write_hdr_image, write_json
from ..projections import FACE_NAMES, faces_to_cross, get_projection
from ..sh import sh_project_envmap
from . import babylon_env, forms, gltf_ibl
from .files import (KTX2_VK_FORMATS, check_export_folder, write_cube_folder, write_ggx_folder,
                    write_gltf, write_ktx2, write_ultrahdr)
from .ultrahdr import check_height, encode_gain_map

__all__ = [
    "EXPORT_FORMATS",
    "VK_FORMATS",
    "ExportFormat",
    "ExportRequest",
    "capabilities",
    "get_format",
    "register_format",
]


@dataclass(frozen=True)
class ExportRequest:
    """What one export writes: the map, where, for which engine, and the format's options.

    Attributes
    ----------
    envmap : EnvMap, the map (linear RGB radiance, camlight's world; already mirrored when
        ``flip_x``).
    out : pathlib.Path, the output file or folder.
    engine : EnginePreset or None, the engine whose plain loader it is for (None: camlight's
        own conventions, OpenGL cube faces).
    size : int or None, the output height; the face size for cube formats (None: the
        format's default from the map).
    ext : str, the file type of faces in a folder ("exr" or "hdr").
    flip_x : bool, whether the map was mirrored in x (the manifests say so).
    levels : int or None, GGX levels (None: log2(size) - 1).
    roughness_mapping : str, a key of `forms.ROUGHNESS_MAPPINGS`.
    samples : int, GGX importance samples per texel.
    progress : callable or None, ``progress(level, levels)`` for long formats.
    vk_format : str, a KTX2 pixel format: "rgba16f" or "rgba32f" (`files.KTX2_VK_FORMATS`).
    jpeg_quality : int, the JPEG quality of an Ultra HDR's SDR image, 1..100.
    """

    envmap: EnvMap
    out: Path
    engine: engines.EnginePreset | None = None
    size: int | None = None
    ext: str = "exr"
    flip_x: bool = False
    levels: int | None = None
    roughness_mapping: str = "linear"
    samples: int = 256
    progress: Callable[[int, int], None] | None = None
    vk_format: str = "rgba16f"
    jpeg_quality: int = 95

    @property
    def height(self) -> int:
        """The lat-long / angular height asked for, or the one the map stands for."""
        return self.size or _height(self.envmap)

    @property
    def face_size(self) -> int:
        """The cube face size asked for, or the one the map stands for."""
        return self.size or get_projection("cube").size_for_height(_height(self.envmap))


class ExportFormat:
    """One export format (module docstring): a subclass sets the class attributes and
    `write`.

    Attributes
    ----------
    name : str, the registry name (``--format NAME``).
    summary : str, what it writes, in words (``--help``, docs, ``/capabilities``).
    extensions : tuple of str, the output file types (lower case, with the dot); empty for a
        folder.
    folder : bool, whether it writes a folder (of faces and a manifest).
    options : tuple of str, the `ExportRequest` fields it reads besides the map and engine.
    cube : bool, whether its output is a cube (faces, cross or levels).
    """

    name: str = ""
    summary: str = ""
    extensions: tuple[str, ...] = ()
    folder: bool = False
    options: tuple[str, ...] = ()
    cube: bool = False

    def check_out(self, out: Path) -> None:
        """Refuse an output path this format cannot write, before any work.

        Parameters
        ----------
        out : pathlib.Path, the output file or folder.

        Raises
        ------
        UsageError
            A file name of another type; a file where a folder goes; a folder that holds
            files no camlight export wrote (`export.files.check_export_folder`).
        """
        if self.folder:
            if out.exists() and not out.is_dir():
                raise UsageError(f"{self.name} writes a folder; a file is in the way",
                                 param="out", value=out)
            check_export_folder(out)  # before any work: ggx-mips computes for seconds
        elif out.suffix.lower() not in self.extensions:
            raise UsageError(f"{self.name} writes {self._file_words()}", param="out", value=out)

    def _file_words(self) -> str:
        if set(self.extensions) == set(HDR_EXTENSIONS):
            return "an .exr or .hdr file"
        return "a " + " or ".join(self.extensions) + " file"

    def check_request(self, size: int | None) -> None:
        """Refuse options this format cannot take, before any work (default: none).

        Parameters
        ----------
        size : int or None, the ``--size`` asked for.
        """

    def output_name(self, stem: str, ext: str) -> str:
        """The name of an output for an input called `stem` (batch's per-input outputs).

        Parameters
        ----------
        stem : str, the item's name.
        ext : str, the run's default file type for files that can be .exr or .hdr.

        Returns
        -------
        str : ``stem`` for a folder, ``stem`` + the one extension for a one-type file,
            ``stem.ext`` otherwise.
        """
        if self.folder:
            return stem
        if len(self.extensions) == 1:
            return stem + self.extensions[0]
        return f"{stem}.{ext}"

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:
        """Write the export.

        Parameters
        ----------
        request : ExportRequest, the map, the output and the options.

        Returns
        -------
        preview : numpy.ndarray (H, W, 3), linear RGB, a picture of what was written.
        summary : str, one line: what was written.
        """
        raise NotImplementedError

    def to_dict(self) -> dict:
        """The format as JSON (``/capabilities``, docs).

        Returns
        -------
        dict : {"name", "summary", "extensions", "folder", "options", "engines" (the presets
            that take it)}.
        """
        return {"name": self.name, "summary": self.summary,
                "extensions": list(self.extensions), "folder": self.folder,
                "options": list(self.options),
                "engines": [e.name for e in engines.ENGINES.values() if self.name in e.formats]}


EXPORT_FORMATS: dict[str, ExportFormat] = {}


def register_format(format_class: type[ExportFormat]) -> type[ExportFormat]:
    """Class decorator: add one instance of an `ExportFormat` subclass to `EXPORT_FORMATS`.

    Parameters
    ----------
    format_class : type, an `ExportFormat` subclass with a unique ``name``.

    Returns
    -------
    type : `format_class`, unchanged.

    Raises
    ------
    ValueError
        For an empty or already registered name.
    """
    name = format_class.name
    if not name or name in EXPORT_FORMATS:
        raise ValueError(f"export format {name!r}: empty or already registered")
    EXPORT_FORMATS[name] = format_class()
    return format_class


def get_format(name: str) -> ExportFormat:
    """The registered export format of a name; an unknown name lists the valid ones.

    Parameters
    ----------
    name : str, a key of `EXPORT_FORMATS`.

    Returns
    -------
    ExportFormat : the registered instance.

    Raises
    ------
    UsageError
        For an unknown name.
    """
    return EXPORT_FORMATS[choose(name, EXPORT_FORMATS, "export format")]


def capabilities() -> dict:
    """What camlight exports and for which engines, as JSON (serve's ``/capabilities``; the
    studio builds its export buttons from it).

    Returns
    -------
    dict : {"formats": [`ExportFormat.to_dict`, ...], "engines": [{"name", "title",
        "formats", "sh_form", "lux_per_unit", "verified"}, ...]}, in registry order.
    """
    return {"formats": [f.to_dict() for f in EXPORT_FORMATS.values()],
            "engines": [{"name": e.name, "title": e.title, "formats": list(e.formats),
                         "sh_form": e.sh_form, "lux_per_unit": e.lux_per_unit,
                         "verified": e.verified} for e in engines.ENGINES.values()]}


def _height(envmap: EnvMap) -> int:
    """The height a map stands for (a cube of faces N: 2 N rows)."""
    return envmap.proj.nominal_height(*envmap.shape)


# -- the formats -------------------------------------------------------------------------------


@register_format
class CubeFaces(ExportFormat):
    """A folder of six faces px nx py ny pz nz.<ext> and a manifest.json."""

    name = "cube-faces"
    summary = ("a folder with px nx py ny pz nz.{exr,hdr} in OpenGL order and orientation "
               "(for an engine, as its loader reads them) and a manifest.json")
    folder = True
    cube = True
    options = ("size", "ext")

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:  # noqa: D102
        n, ext, engine = request.face_size, request.ext, request.engine
        if engine is None:
            faces = forms.cube_faces(request.envmap, n, progress=request.progress)
            n = faces["px"].shape[0]
            write_cube_folder(request.out, faces, ext, forms.describe_cube_export(
                n, request.flip_x))
            return faces_to_cross(faces), f"6 faces {n}x{n} .{ext}"
        faces = engines.engine_cube_faces(request.envmap, engine, n, ext)
        write_cube_folder(request.out, faces, ext, engines.engine_cube_manifest(engine, n, ext))
        shown = {k: (v[::-1] if ext == "exr" and engine.exr_faces_bottom_first else v)
                 for k, v in faces.items()}
        return faces_to_cross(shown), f"6 faces {n}x{n} .{ext} for {engine.title}"


@register_format
class Cross(ExportFormat):
    """A 4:3 horizontal cross of the six faces, one image."""

    name = "cross"
    summary = "a 4:3 horizontal cross of the OpenGL faces, one .exr or .hdr"
    extensions = HDR_EXTENSIONS
    cube = True
    options = ("size",)

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:  # noqa: D102
        cross = faces_to_cross(forms.cube_faces(request.envmap, request.face_size,
                                                progress=request.progress))
        write_hdr_image(request.out, cross)
        return cross, f"horizontal cross {cross.shape[1]}x{cross.shape[0]}"


class _MapFile(ExportFormat):
    """The map in one projection, one image (camlight's own layout; an engine's lat-long)."""

    extensions = HDR_EXTENSIONS
    options = ("size",)

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:  # noqa: D102
        envmap, engine = request.envmap, request.engine
        if engine is not None:
            image = engines.engine_latlong(envmap, engine, request.height)
            write_hdr_image(request.out, image)
            return image, f"latlong {image.shape[1]}x{image.shape[0]} for {engine.title}"
        result = envmap if envmap.projection == self.name and request.size in (
            None, envmap.shape[0]) else envmap.convert(self.name, request.height)
        write_hdr_image(request.out, result.data)
        return result.data, f"{self.name} {result.shape[1]}x{result.shape[0]}"


@register_format
class LatLong(_MapFile):
    """An equirectangular map, one image (with --for, in the engine's own formula)."""

    name = "latlong"
    summary = ("a 2:1 lat-long (equirectangular) .exr or .hdr (for an engine, in its own "
               "equirectangular formula)")


@register_format
class Angular(_MapFile):
    """An angular (light-probe) map, one image."""

    name = "angular"
    summary = "an angular map (Debevec's light probe) .exr or .hdr"


@register_format
class ShJson(ExportFormat):
    """SH coefficients in the three.js / WebXR form and Filament's pre-scaled form (also
    ARCore's), as JSON; with --for, also the engine's form over its axes."""

    name = "sh-json"
    summary = ("SH coefficients in the three.js/WebXR form and Filament's pre-scaled form (also "
               "ARCore's), for an engine also in its form over its axes")
    extensions = (".json",)

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:  # noqa: D102
        envmap, engine = request.envmap, request.engine
        preview = forms.sh_diffuse_latlong(sh_project_envmap(envmap))
        if engine is None:
            write_json(request.out, forms.sh_json(envmap))
            return preview, "SH (9, 3): threejs, filament, arcore_raw"
        write_json(request.out, engines.engine_sh_json(envmap, engine))
        return preview, f"SH (9, 3) in {engine.sh_form} form for {engine.title}"


@register_format
class GgxMips(ExportFormat):
    """A folder of GGX-prefiltered cube faces m<level>_<face>.<ext> and a manifest.json."""

    name = "ggx-mips"
    summary = ("a folder of GGX-prefiltered cube faces m<level>_<face>.<ext>, roughness "
               "level/(levels-1) (or Filament's quadratic), with a manifest.json")
    folder = True
    cube = True
    options = ("size", "ext", "levels", "roughness_mapping", "samples")

    def check_request(self, size: int | None) -> None:  # noqa: D102
        if size is not None and size & (size - 1):
            raise UsageError("ggx-mips needs a power-of-two face size", param="size", value=size)

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:  # noqa: D102
        size = request.size or 128
        mips = _ggx_levels(request, size)
        engine = request.engine
        manifest = forms.describe_ggx_export(mips, request.roughness_mapping, request.flip_x,
                                             engine.to_dict() if engine is not None else None)
        write_ggx_folder(request.out, mips, request.ext, manifest)
        return (forms.mip_chain_cross(mips),
                f"{len(mips)} GGX levels, faces {size} .. {mips[-1].shape[1]}")


def _ggx_levels(request: ExportRequest, size: int) -> list[EnvMap]:
    return forms.ggx_prefilter(request.envmap, size, request.levels, request.samples,
                               request.progress, request.roughness_mapping)


def _faces_array(level: EnvMap, engine: engines.EnginePreset | None) -> np.ndarray:
    """(6, N, N, 3) faces of a cube EnvMap, px nx py ny pz nz, in the engine's sampling."""
    n = level.shape[1]
    if engine is None:
        return level.data.reshape(6, n, n, 3)
    faces = engines.engine_cube_faces(level, engine, n, "hdr")  # rows top first
    return np.stack([faces[f] for f in FACE_NAMES])


@register_format
class Ktx2Cube(ExportFormat):
    """A KTX 2.0 cube: the GGX mip chain (as ggx-mips) in one file, RGBA16F or RGBA32F."""

    name = "ktx2"
    summary = ("a KTX 2.0 cube map .ktx2, uncompressed RGBA16F (or RGBA32F), with the GGX mip "
               "chain of ggx-mips as its levels (faces +X -X +Y -Y +Z -Z, the GL/Vulkan table)")
    extensions = (".ktx2",)
    cube = True
    options = ("size", "levels", "roughness_mapping", "samples", "vk_format")

    def check_request(self, size: int | None) -> None:  # noqa: D102
        EXPORT_FORMATS["ggx-mips"].check_request(size)

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:  # noqa: D102
        size = request.size or 128
        mips = _ggx_levels(request, size)
        write_ktx2(request.out, [_faces_array(m, request.engine) for m in mips],
                   request.vk_format, cube=True)
        return (forms.mip_chain_cross(mips),
                f"KTX2 cube {request.vk_format}, {len(mips)} GGX levels, faces {size} .. "
                f"{mips[-1].shape[1]}")


@register_format
class Ktx2LatLong(ExportFormat):
    """A KTX 2.0 2D texture holding the lat-long, one level."""

    name = "ktx2-latlong"
    summary = ("a KTX 2.0 2D texture .ktx2 of the 2:1 lat-long, uncompressed RGBA16F (or "
               "RGBA32F), rows top first (KTXorientation rd)")
    extensions = (".ktx2",)
    options = ("size", "vk_format")

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:  # noqa: D102
        image = _latlong_image(request)
        write_ktx2(request.out, [image], request.vk_format, cube=False)
        return image, f"KTX2 lat-long {request.vk_format} {image.shape[1]}x{image.shape[0]}"


def _latlong_image(request: ExportRequest) -> np.ndarray:
    """The request's map as a (H, 2H, 3) lat-long: camlight's, or in the engine's formula."""
    envmap = request.envmap
    if request.engine is not None:
        return engines.engine_latlong(envmap, request.engine, request.height)
    return (envmap if envmap.projection == "latlong" and request.size in (None, envmap.shape[0])
            else envmap.convert("latlong", request.height)).data


#: the engines whose Ultra HDR reader is not the standard formula: its gain map is solved for
#: theirs (`ultrahdr.ULTRAHDR_TARGETS`)
_GAIN_MAP_READERS = {"three": "three"}


@register_format
class UltraHdr(ExportFormat):
    """An Ultra HDR JPEG of the lat-long: an SDR JPEG and a gain map that restores the map."""

    name = "ultrahdr"
    summary = ("an Ultra HDR JPEG .jpg of the 2:1 lat-long (Ultra HDR v1: an auto-exposed SDR "
               "JPEG and a gain map that restores the radiance); for three, solved for its "
               "UltraHDRLoader")
    extensions = (".jpg",)
    options = ("size", "jpeg_quality")

    def check_request(self, size: int | None) -> None:  # noqa: D102
        if size is not None:
            check_height(size)

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:  # noqa: D102
        check_height(request.height)
        image = _latlong_image(request)
        engine = request.engine
        reader = _GAIN_MAP_READERS.get(engine.name, "standard") if engine else "standard"
        gain_map = encode_gain_map(image, request.jpeg_quality, reader)
        write_ultrahdr(request.out, gain_map)
        size = request.out.stat().st_size
        return image, (f"Ultra HDR {image.shape[1]}x{image.shape[0]}, {size} bytes, SDR "
                       f"exposure {gain_map.exposure:.3g}, gain 2^{gain_map.gain_map_min:.2f}.."
                       f"2^{gain_map.gain_map_max:.2f} for {reader} readers"
                       + (f" ({engine.title})" if engine else ""))


@register_format
class BabylonEnv(ExportFormat):
    """Babylon.js' prefiltered environment .env (`export.babylon_env`): the GGX chain on
    Babylon's roughness law in RGBD PNG faces, and the irradiance as its spherical polynomial.

    A .env has one reader, Babylon, so it is always written in Babylon's axes and face table
    (the `babylon` preset's), with or without ``--for babylon``.
    """

    name = "babylon-env"
    summary = ("Babylon.js' prefiltered environment .env: the GGX mip chain on Babylon's "
               "roughness law (lod = 0.8 log2(size alpha)) down to 1x1 as RGBD PNG faces, and "
               "the irradiance as Babylon's spherical polynomial; always in Babylon's axes")
    extensions = (".env",)
    cube = True
    options = ("size", "samples")

    def check_request(self, size: int | None) -> None:  # noqa: D102
        if size is not None and size & (size - 1):
            raise UsageError("babylon-env needs a power-of-two face size", param="size",
                             value=size)

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:  # noqa: D102
        size = request.size or 128
        engine = engines.ENGINES["babylon"]
        mips = forms.ggx_prefilter(request.envmap, size, samples=request.samples,
                                   progress=request.progress,
                                   alphas=babylon_env.babylon_alphas(size))
        polynomial = babylon_env.spherical_polynomial(sh_project_envmap(request.envmap),
                                                      engine.matrix)
        blob, clipped = babylon_env.env_bytes([_faces_array(m, engine) for m in mips],
                                              polynomial)
        atomic_write(request.out, lambda tmp: Path(tmp).write_bytes(blob))
        note = _clipped_note(clipped)
        return (forms.mip_chain_cross(mips),
                f"Babylon .env, {len(mips)} GGX levels, faces {size} .. 1, RGBD PNG{note}")


def _clipped_note(clipped: int) -> str:
    """The summary's note on texels brighter than RGBD holds (none: empty)."""
    if not clipped:
        return ""
    return (f"; {clipped} texel{'s' if clipped != 1 else ''} above RGBD's "
            f"{babylon_env.RGBD_MAX:g} clipped")


#: the frame Babylon's glTF loader gives a file's content (`gltf_ibl.BABYLON_FROM_GLTF`), as a
#: preset for `_faces_array`: faces in the GL table over it
_GLTF_IN_BABYLON = engines.EnginePreset("gltf-ibl", "Babylon.js glTF loader", "",
                                        engine_from_world=gltf_ibl.BABYLON_FROM_GLTF)


@register_format
class GltfIbl(ExportFormat):
    """glTF 2.0 with EXT_lights_image_based (`export.gltf_ibl`): the irradiance SH and the GGX
    specular cube (RGBD PNGs) in one .glb or .gltf, for Babylon's glTF loader (the extension's
    reader), in glTF's frame as that loader places a file's content.
    """

    name = "gltf-ibl"
    summary = ("glTF 2.0 .glb/.gltf with EXT_lights_image_based: irradiance SH and the GGX "
               "specular cube (RGBD PNG faces, roughness 1 at faces 16) as Babylon's glTF "
               "loader reads them, in the file's own frame")
    extensions = (".glb", ".gltf")
    cube = True
    options = ("size", "samples")

    def check_request(self, size: int | None) -> None:  # noqa: D102
        if size is not None and size & (size - 1):
            raise UsageError("gltf-ibl needs a power-of-two face size", param="size",
                             value=size)

    def output_name(self, stem: str, ext: str) -> str:  # noqa: D102
        return stem + ".glb"  # batch's per-input files: binary glTF, whatever the run's ext

    def write(self, request: ExportRequest) -> tuple[np.ndarray, str]:  # noqa: D102
        size = request.size or 128
        axes = np.asarray(gltf_ibl.BABYLON_FROM_GLTF)
        mips = forms.ggx_prefilter(request.envmap, size, samples=request.samples,
                                   progress=request.progress,
                                   alphas=gltf_ibl.gltf_ibl_alphas(size))
        harmonics = babylon_env.irradiance_harmonics(sh_project_envmap(request.envmap), axes)
        doc, binary, clipped = gltf_ibl.gltf_ibl_document(
            [_faces_array(m, _GLTF_IN_BABYLON) for m in mips], harmonics)
        write_gltf(request.out, doc, binary=binary)
        note = _clipped_note(clipped)
        return (forms.mip_chain_cross(mips),
                f"glTF EXT_lights_image_based, {len(mips)} GGX levels, faces {size} .. "
                f"{mips[-1].shape[1]}, RGBD PNG{note}")


#: the KTX2 pixel formats (``--vk-format``)
VK_FORMATS = tuple(KTX2_VK_FORMATS)
