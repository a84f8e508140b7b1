"""Engine presets: what each engine's plain loader expects, so that camlight's exports come out
right with no extra settings (docs/engines.md).

camlight's world is right-handed, +x right, +y up, +z toward the user, and its cube faces are
OpenGL's (docs/conventions.md). An engine differs from it in up to four ways, each stated here
once and applied by the export functions below:

- ``engine_from_world`` (3 x 3): the engine's world axes in camlight's. A direction w in
  camlight's world is ``engine_from_world @ w`` in the engine's (a mirror, det -1, for the
  left-handed engines).
- ``cube_sampling``: the matrix the engine applies to its own world direction before it reads a
  cube texture with the GL face table. three.js mirrors x there (``flipEnvMap`` in
  ``WebGLMaterials``, ``PMREMGenerator`` and ``LightProbeGenerator``); the others sample as GL.
- ``latlong_uv``: the engine's own equirectangular formula, direction (engine world) -> (u, v),
  v = 0 at the image's top row as the file stores it.
- row order and units: three.js's EXRLoader hands back rows bottom-first, so its EXR cube faces
  are written bottom row first; glTF light intensity per map irradiance unit (``lux_per_unit``).

Every exported texel is pulled: for each texel of the engine's layout, its direction in the
engine's world is mapped back to camlight's world and the map is read there (`EnvMap`'s
bilinear lookup, exact where the texel grids coincide: every preset here is a signed axis
permutation with quarter-turn rolls, so texel centres land on texel centres).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ._checks import choose
from ._engine_uv import (_INVERSES, _babylon_uv, _blender_uv, _camlight_uv, _godot_uv,
                         _pixel_uv, _three_uv, _unity_uv)
from .envmap import EnvMap, sample_image
from .errors import UsageError
from .export.forms import describe_cube_export, sh_forms, sh_json, unity_sh_document
from .projections import FACE_NAMES, get_projection
from .sh import sh_basis, sh_project_envmap

__all__ = [
    "ENGINES",
    "EnginePreset",
    "check_format",
    "engine_cube_faces",
    "engine_cube_manifest",
    "engine_directions",
    "engine_latlong",
    "engine_sh",
    "engine_sh_json",
    "get_engine",
    "rim_extended",
]


_I3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


@dataclass(frozen=True)
class EnginePreset:
    """What one engine's plain loader expects (module docstring; docs/engines.md).

    Attributes
    ----------
    name : str, the registry name (`--for NAME`).
    title : str, the engine and version, for messages and docs.
    loaders : str, the engine's loaders that take camlight's files, in words.
    engine_from_world : tuple, 3 x 3 nested tuple: the engine's world axes in camlight's, so
        that a camlight world direction w is ``engine_from_world @ w`` in the engine's world
        (det -1 for the left-handed engines).
    cube_sampling : tuple, 3 x 3 nested tuple the engine applies to its own world direction
        before reading a cube texture with the GL face table (three.js mirrors x).
    latlong_uv : callable or None, the engine's equirectangular formula: engine-world unit
        directions (..., 3) -> (u, v) (..., 2), v = 0 at the top row as the file stores it;
        None where no lat-long input is verified.
    exr_faces_bottom_first : bool, whether EXR cube faces are written bottom row first (the
        engine's EXR loader hands rows back bottom-first: three.js).
    sh_form : str or None, the key of `camlight.export.sh_forms` this engine takes
        ("threejs", "filament", "unity"), or None where the engine has no SH input.
    lux_per_unit : float, glTF light intensity (lux) per unit of map irradiance (683 lm/W where
        map radiance is read as W/m^2/sr; 1 to keep the environment's units).
    formats : tuple of str, the `camlight export --format` names this engine takes.
    face_ext : str, the file type of its cube faces ("exr" or "hdr").
    verified : str, how the preset was checked (which real engine, or numerically).
    notes : tuple of str, remarks for docs and ``--help``.
    load : tuple of (str, str), per export format (and "lights"): how the engine loads it.
    gltf_lights : bool, whether the engine imports lights as glTF (serve's zip then holds a
        ``lights.gltf``).
    """

    name: str
    title: str
    loaders: str
    engine_from_world: tuple = _I3
    cube_sampling: tuple = _I3
    latlong_uv: Callable[[np.ndarray], np.ndarray] | None = _camlight_uv
    exr_faces_bottom_first: bool = False
    sh_form: str | None = "threejs"
    lux_per_unit: float = 683.0
    formats: tuple[str, ...] = ()
    face_ext: str = "exr"
    verified: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)
    load: tuple[tuple[str, str], ...] = ()
    gltf_lights: bool = False

    def how_to_load(self, what: str) -> str:
        """How this engine loads one kind of export, in words (a zip's manifest, docs).

        Parameters
        ----------
        what : str, an export format name ("latlong", "cube-faces", ...) or "lights".

        Returns
        -------
        str : the engine's loader and its settings for it; `loaders` where none is given.
        """
        return dict(self.load).get(what, self.loaders)

    @property
    def matrix(self) -> np.ndarray:
        """engine_from_world as a (3, 3) array."""
        return np.asarray(self.engine_from_world, dtype=np.float64)

    def to_dict(self) -> dict:
        """The preset as JSON-ready values (what exports record of the engine).

        Returns
        -------
        dict : {"engine", "title", "loaders", "engine_from_world" (3 x 3 nested list),
            "sh_form", "lux_per_unit", "verified"}.
        """
        return {"engine": self.name, "title": self.title, "loaders": self.loaders,
                "engine_from_world": [list(r) for r in self.engine_from_world],
                "sh_form": self.sh_form, "lux_per_unit": self.lux_per_unit,
                "verified": self.verified}


_UNITY_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, -1.0))
_UNITY_LATLONG = ("a 2D texture (Texture Shape 2D, not Cube) on a Skybox/Panoramic material, "
                  "Mapping Latitude Longitude Layout, 360 degrees, Exposure 1")
_UNITY_CUBE = ("six faces in the importer's order +X -X +Y -Y +Z -Z: a Legacy Cubemap "
               "asset's slots Right, Left, Top, Bottom, Front, Back")

ENGINES: dict[str, EnginePreset] = {p.name: p for p in (
    EnginePreset(
        "three", "three.js (r187)",
        "HDRCubeTextureLoader (.hdr faces) or EXRLoader faces in a CubeTexture; HDRLoader / "
        "EXRLoader with EquirectangularReflectionMapping; LightProbe(SphericalHarmonics3)",
        cube_sampling=((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
        latlong_uv=_three_uv, exr_faces_bottom_first=True, sh_form="threejs", lux_per_unit=1.0,
        formats=("cube-faces", "latlong", "sh-json", "ultrahdr"), face_ext="hdr",
        verified="real three.js 0.187.0 in headless Chromium (tests/test_engines_browser.py)",
        notes=("three.js lights are not physically exposed: 1 unit per lux keeps them in the "
               "environment's units",),
        load=(("latlong", "HDRLoader (.hdr) or EXRLoader (.exr), texture.mapping = "
                          "EquirectangularReflectionMapping"),
              ("cube-faces", "HDRCubeTextureLoader with the six .hdr faces px nx py ny pz nz, "
                             "or EXRLoader faces in a CubeTexture"),
              ("sh-json", "new LightProbe(new SphericalHarmonics3().fromArray(engine.flat))"),
              ("ultrahdr", "new UltraHDRLoader().load(url), texture.mapping = "
                           "EquirectangularReflectionMapping"),
              ("lights", "GLTFLoader (KHR_lights_punctual)"))),
    EnginePreset(
        "filament", "Filament (1.53)",
        "Texture (SAMPLER_CUBEMAP) faces in GL order; IndirectLight.Builder().irradiance(3, sh)"
        "; Skybox",
        latlong_uv=None, sh_form="filament", lux_per_unit=1.0,
        formats=("cube-faces", "sh-json", "ggx-mips"), face_ext="exr",
        verified="real Filament 1.53.4 (npm) in headless Chromium (tests/test_engines_browser.py)",
        notes=("SH in Filament's pre-scaled form (also ARCore's sample's)",
               "lights at 1 lux per unit match an IndirectLight of intensity 1; scale both "
               "together"),
        load=(("cube-faces", "a Texture with Sampler SAMPLER_CUBEMAP, faces in GL order "
                             "(setImage with a FaceOffsets), for a Skybox or "
                             "IndirectLight.Builder().reflections"),
              ("sh-json", "IndirectLight.Builder().irradiance(3, engine.flat)"),
              ("ggx-mips", "one SAMPLER_CUBEMAP texture with a level per m<level>_ file set, "
                           "IndirectLight.Builder().reflections"),
              ("lights", "gltfio (KHR_lights_punctual)"))),
    EnginePreset(
        "gltf", "glTF 2.0 (KHR_lights_punctual)",
        "any glTF loader: glTF's frame is camlight's (right-handed, +Y up, front +Z)",
        latlong_uv=None, sh_form=None, lux_per_unit=683.0, formats=(),
        verified="gltf-validator 2.0.0-dev: 0 errors, 0 warnings (checked when the glTF export was written)",
        notes=("683 lm/W: map radiance read as W/m^2/sr, light intensity in lux",),
        load=(("lights", "any glTF 2.0 loader with KHR_lights_punctual"),), gltf_lights=True),
    EnginePreset(
        "blender", "Blender (3.4, Cycles/EEVEE world)",
        "World > Environment Texture (equirectangular) for the map; File > Import > glTF for "
        "the lights (the importer turns +Y up into +Z up and lux into W/m^2 by 683)",
        engine_from_world=((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
        latlong_uv=_blender_uv, sh_form=None, lux_per_unit=683.0, formats=("latlong",),
        verified="real Blender 3.4.1 (Debian) rendering a sphere in Cycles, when installed "
                 "(tests/test_engines_blender.py); numerically otherwise",
        notes=("Blender's world: x right, y away from the viewer, z up (glTF importer's frame)",),
        load=(("latlong", "World > Surface > Color: Environment Texture, Equirectangular, "
                          "default vector"),
              ("lights", "File > Import > glTF 2.0 (needs numpy: python3-numpy on Debian); "
                         "the importer turns +Y up into +Z up and lux into W/m^2 by 683")),
        gltf_lights=True),
    EnginePreset(
        "babylon", "Babylon.js (9.28, left-handed default scene)",
        "scene.environmentTexture = new HDRCubeTexture(url, scene, size) for the lat-long, "
        "new CubeTexture(url, scene) for the .env, the glTF loader for EXT_lights_image_based",
        engine_from_world=_UNITY_AXES,
        latlong_uv=_babylon_uv, sh_form=None, lux_per_unit=1.0,
        formats=("latlong", "babylon-env", "gltf-ibl"),
        verified="real Babylon.js 9.28.0 (npm) in headless Chromium "
                 "(tests/test_engines_browser.py)",
        notes=("Babylon's default scene is left-handed, y up, the camera looking along +z: "
               "camlight's +z (toward the user) is Babylon's -z",
               "Babylon's lights are not physically exposed by default: 1 unit per lux keeps "
               "them in the environment's units"),
        load=(("latlong", "scene.environmentTexture = new HDRCubeTexture(url, scene, 256) with "
                          "the .hdr (HDRCubeTexture reads Radiance files only)"),
              ("babylon-env", "scene.environmentTexture = new CubeTexture(url, scene) with the "
                              ".env (or CubeTexture.CreateFromPrefilteredData(url, scene)); "
                              "PBRMaterial reads its mips and its spherical polynomial"),
              ("gltf-ibl", "SceneLoader.AppendAsync(url, scene) with the babylonjs-loaders glTF "
                           "loader (EXT_lights_image_based): it sets scene.environmentTexture"),
              ("lights", "lights.json: a DirectionalLight with direction = -direction, "
                         "intensity = lux"))),
    EnginePreset(
        "godot", "Godot 4 (Forward+, Mobile, Compatibility)",
        "a PanoramaSkyMaterial in the WorldEnvironment's Sky for the lat-long",
        latlong_uv=_godot_uv, sh_form=None, lux_per_unit=1.0, formats=("latlong",),
        verified="numerically, against Godot 4's sky shader formula (sky.glsl: SKY_COORDS = "
                 "(atan(x, -z), acos(y)) / (2 pi, pi)); not run in Godot",
        notes=("Godot's world is camlight's: right-handed, y up, the camera looking along -z",
               "Godot's lights are not physically exposed unless the project enables physical "
               "light units: 1 energy per lux keeps them in the sky's units"),
        load=(("latlong", "WorldEnvironment > Environment > Background: Sky, Sky > "
                          "PanoramaSkyMaterial, Panorama: the .hdr or .exr (imported as "
                          "Texture2D), Energy Multiplier 1"),
              ("lights", "lights.json: a DirectionalLight3D looking along -direction, "
                         "light_energy = lux"))),
    EnginePreset(
        "unity", "Unity (Built-in and URP render pipelines)",
        "Skybox/Panoramic (lat-long) or a cubemap of six faces; SphericalHarmonicsL2 for "
        "ambient light and light probes",
        engine_from_world=_UNITY_AXES,
        latlong_uv=_unity_uv, sh_form="unity", lux_per_unit=1.0 / math.pi,
        formats=("cube-faces", "latlong", "sh-json"), face_ext="exr",
        verified="numerically: the lat-long against the Skybox/Panoramic shader's "
                 "ToRadialCoords, the SH against ShadeSH9 (UnityCG.cginc) evaluated from the "
                 "exported unity_SH* constants (tests/test_engines.py); not run in Unity",
        notes=("the viewer looks along +z: camlight's +z (toward the user) is Unity's -z",
               "SH in SphericalHarmonicsL2's order and scaling over Unity's axes: ShadeSH9 "
               "gives E/pi",
               "the Built-in and URP Lambert has no 1/pi: a directional light of intensity "
               "E/pi matches the sky's E (1/pi per unit)"),
        load=(("latlong", _UNITY_LATLONG),
              ("cube-faces", _UNITY_CUBE),
              ("sh-json", "SphericalHarmonicsL2 sh; sh[c, k] = engine.SphericalHarmonicsL2[c][k]"
                          "; RenderSettings.ambientMode = Custom, RenderSettings.ambientProbe = "
                          "sh (or a LightProbes' bakedProbes)"),
              ("lights", "lights.json: a Directional Light rotated to look along -direction, "
                         "Intensity = lux (1/pi per unit)"))),
    EnginePreset(
        "unity-hdrp", "Unity HDRP (physical light units)",
        "HDRI Sky (a cubemap of six faces) or a lat-long on Skybox/Panoramic",
        engine_from_world=_UNITY_AXES,
        latlong_uv=_unity_uv, sh_form=None, lux_per_unit=683.0,
        formats=("cube-faces", "latlong"), face_ext="exr",
        verified="numerically, as unity (the same axes, faces and lat-long formula); not run "
                 "in Unity",
        notes=("HDRP's units are physical: map radiance read as W/m^2/sr is 683 nits per unit; "
               "a directional light's Intensity in lux is 683 per unit of irradiance",
               "HDRP computes its ambient probe from the sky itself: no SH to set"),
        load=(("latlong", _UNITY_LATLONG),
              ("cube-faces", _UNITY_CUBE + "; on an HDRI Sky, Intensity Mode Multiplier 683 "
                             "(or Lux: the upper hemisphere's irradiance times 683)"),
              ("lights", "lights.json: a Directional Light looking along -direction, Intensity "
                         "(Lux) = lux"))),
    EnginePreset(
        "unreal", "Unreal Engine (left-handed, x forward, y right, z up)",
        "light directions and SH over Unreal's axes (JSON); maps: not offered",
        engine_from_world=((0.0, 0.0, -1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
        latlong_uv=None, sh_form="threejs", lux_per_unit=683.0, formats=("sh-json",),
        verified="numerically, against the documented axes; not run in Unreal",
        notes=("the viewer looks along +x: camlight's +z is Unreal's -x, +x is +y, +y is +z",
               "Unreal's long-lat cube import orientation is not verified here, so camlight "
               "writes no maps for it"),
        load=(("sh-json", "engine.coefficients over Unreal's axes (three.js basis): for a "
                          "custom material or Blueprint"),
              ("lights", "lights.json: a Directional Light looking along -direction"))),
)}


def get_engine(name: str) -> EnginePreset:
    """The preset of an engine name; an unknown name lists the valid ones.

    Parameters
    ----------
    name : str, a key of `ENGINES` ("three", "filament", "gltf", "blender", "godot",
        "unity", "unity-hdrp", "unreal").

    Returns
    -------
    EnginePreset : the registered preset.

    Raises
    ------
    UsageError
        For an unknown name; the message lists the registered ones.
    """
    return ENGINES[choose(name, ENGINES, "engine")]


def check_format(engine: EnginePreset, fmt: str) -> None:
    """Raise a UsageError when `engine` does not take `fmt` from `camlight export`.

    Parameters
    ----------
    engine : EnginePreset, the target engine.
    fmt : str, a `camlight export --format` name ("cube-faces", "latlong", "sh-json",
        "ggx-mips").

    Raises
    ------
    UsageError
        Where `fmt` is not in ``engine.formats``; the message lists the formats it takes.
    """
    if fmt not in engine.formats:
        offered = ", ".join(engine.formats) or "none: it takes lights (camlight lights --for)"
        raise UsageError(f"no checked loader of {engine.title} takes it; formats for "
                         f"{engine.name}: {offered}", param=("engine", "fmt"),
                         value=(engine.name, fmt))


def engine_directions(dirs_world: np.ndarray, engine: EnginePreset) -> np.ndarray:
    """Directions in camlight's world expressed in the engine's world.

    Parameters
    ----------
    dirs_world : array_like (..., 3), directions in camlight's world (+x right, +y up, +z
        toward the viewer).
    engine : EnginePreset, the target engine.

    Returns
    -------
    numpy.ndarray : (..., 3) float64, ``engine_from_world @ w`` for each direction w.
    """
    return np.asarray(dirs_world, dtype=np.float64) @ engine.matrix.T


def engine_cube_faces(envmap: EnvMap, engine: EnginePreset, size: int, ext: str = "exr"
                      ) -> dict[str, np.ndarray]:
    """The six faces {px..nz: (N, N, 3)} as `engine` reads them from files of type `ext`.

    The engine reads face texel w_tex (GL table) for its world direction u when
    w_tex = cube_sampling @ u, and u = engine_from_world @ w: texel w_tex holds
    L(w = engine_from_world^-1 cube_sampling^-1 w_tex). EXR faces for an engine whose loader
    hands back rows bottom-first are written bottom row first.

    Parameters
    ----------
    envmap : EnvMap, any projection (linear RGB radiance, camlight's world); an angular map is
        read with its rim extended (`rim_extended`).
    engine : EnginePreset, the target engine.
    size : int, the face size N in pixels.
    ext : str, the faces' file type ("exr" or "hdr"): only EXR faces are flipped for an
        engine with `exr_faces_bottom_first`.

    Returns
    -------
    dict of str to numpy.ndarray : {"px", "nx", "py", "ny", "pz", "nz": (N, N, 3) float32},
        GL face order and orientation in the engine's sampling, top row first (bottom row
        first for flipped EXR faces).
    """
    cube = get_projection("cube")
    dirs_tex, _ = cube.pixel_directions(6 * size, size)
    back = np.linalg.inv(np.asarray(engine.cube_sampling, dtype=np.float64) @ engine.matrix)
    data = _lookup(envmap, dirs_tex @ back.T)
    faces = {name: data[i * size:(i + 1) * size] for i, name in enumerate(FACE_NAMES)}
    if ext == "exr" and engine.exr_faces_bottom_first:
        faces = {k: np.ascontiguousarray(v[::-1]) for k, v in faces.items()}
    return faces


def engine_cube_manifest(engine: EnginePreset, size: int, ext: str = "exr") -> dict:
    """The manifest.json of a folder of `engine_cube_faces`: camlight's cube manifest
    (`camlight.export.describe_cube_export`) with the engine's record, and the faces'
    orientation as the engine's loaders read them.

    Parameters
    ----------
    engine : EnginePreset, the target engine.
    size : int, the face size N in pixels.
    ext : str, the faces' file type ("exr" or "hdr"); EXR faces of an engine with
        `exr_faces_bottom_first` are said to be stored bottom row first.

    Returns
    -------
    dict : JSON-ready {"generator", "faces", "size", "orientation", "world", "engine"
        (`EnginePreset.to_dict`)}.
    """
    return describe_cube_export(size, False, engine.to_dict(), orientation=(
        f"as {engine.title} reads them: {engine.loaders}"
        + ("; EXR faces bottom row first, as three.js's EXRLoader hands them back"
           if ext == "exr" and engine.exr_faces_bottom_first else "")))


def engine_latlong(envmap: EnvMap, engine: EnginePreset, height: int) -> np.ndarray:
    """The 2H x H lat-long image (H, 2H, 3), top row first, as `engine`'s own equirectangular
    formula reads it: pixel (i, j) holds L(w) for the camlight direction w whose engine
    direction has latlong_uv = ((j + 1/2) / 2H, (i + 1/2) / H).

    Parameters
    ----------
    envmap : EnvMap, any projection (linear RGB radiance, camlight's world).
    engine : EnginePreset, the target engine (with a `latlong_uv`).
    height : int, H, the image's rows.

    Returns
    -------
    numpy.ndarray : (H, 2 H, 3) float32 linear RGB, top row first.

    Raises
    ------
    UsageError
        For an engine without a verified lat-long input (``latlong_uv`` None).
    """
    if engine.latlong_uv is None:
        raise UsageError(f"no lat-long input is verified for {engine.title}", param="engine",
                         value=engine.name)
    width = 2 * height
    dirs_engine = _invert_uv(engine, height, width)
    return _lookup(envmap, dirs_engine @ np.linalg.inv(engine.matrix).T)


def engine_sh(coeffs: np.ndarray, engine: EnginePreset) -> dict:
    """Radiance SH (9, 3) (three.js basis, camlight's axes) in the engine's form and axes.

    Over the engine's axes the coefficients c' satisfy sum c'_k Y_k(u) = sum c_k Y_k(w),
    u = engine_from_world w (exact: the 9-dimensional space is closed under orthogonal maps,
    mirrors included; solved by least squares on 64 directions).

    Parameters
    ----------
    coeffs : array_like (9, 3), radiance SH in the three.js / WebXR basis and order over
        camlight's world axes, interleaved RGB.
    engine : EnginePreset, the target engine (with an `sh_form`).

    Returns
    -------
    dict : {"form": the engine's `sh_form`, "axes": the axes in words, "coefficients": (9, 3)
        float64 array in that form (`camlight.export.sh_forms`) over the engine's axes,
        "layouts": the form's own JSON layouts (Unity's: `export.forms.unity_sh_document`;
        {} for the others)}.

    Raises
    ------
    UsageError
        For an engine that takes no SH.
    """
    if engine.sh_form is None:
        raise UsageError(f"{engine.title} takes no SH", param="engine", value=engine.name)
    c = np.asarray(coeffs, dtype=np.float64).reshape(9, 3)
    m = engine.matrix
    if not np.allclose(m, np.eye(3)):
        rng = np.random.default_rng(0)
        w = rng.normal(size=(64, 3))
        w /= np.linalg.norm(w, axis=1, keepdims=True)
        c = np.linalg.lstsq(sh_basis(w @ m.T), sh_basis(w) @ c, rcond=None)[0]
    coefficients = sh_forms(c)[engine.sh_form]
    # Unity's own layouts: the C# array and the shader's float4s
    layouts = unity_sh_document(coefficients) if engine.sh_form == "unity" else {}
    return {"form": engine.sh_form, "axes": _axes_text(engine), "coefficients": coefficients,
            "layouts": layouts}


def engine_sh_json(envmap: EnvMap, engine: EnginePreset) -> dict:
    """The SH JSON document of a map for `engine`: camlight's (`camlight.export.sh_json`, all
    three forms over camlight's axes) with an "engine" entry holding the engine's form over its
    own axes (`engine_sh`).

    Parameters
    ----------
    envmap : EnvMap, any projection (linear RGB radiance, camlight's world).
    engine : EnginePreset, the target engine (with an `sh_form`).

    Returns
    -------
    dict : JSON-ready: `sh_json`'s document, and "engine": the preset's record
        (`EnginePreset.to_dict`) with "axes", "coefficients" (9 x 3 nested list) and "flat"
        (27, interleaved RGB); for Unity also "SphericalHarmonicsL2" and "shader_constants"
        (`camlight.export.forms.unity_sh_document`).

    Raises
    ------
    UsageError
        For an engine that takes no SH.
    """
    doc = sh_json(envmap)
    form = engine_sh(sh_project_envmap(envmap), engine)
    doc["engine"] = {**engine.to_dict(), "axes": form["axes"],
                     "coefficients": form["coefficients"].tolist(),
                     "flat": form["coefficients"].ravel().tolist()}
    doc["engine"].update(form["layouts"])
    return doc


def _axes_text(engine: EnginePreset) -> str:
    if np.array_equal(engine.matrix, np.eye(3)):
        return "camlight's world = the engine's: x right, y up, z toward the user"
    return f"{engine.title}: engine = engine_from_world @ camlight direction"


def _lookup(envmap: EnvMap, dirs_world: np.ndarray) -> np.ndarray:
    data = envmap.data
    if envmap.projection == "angular" and data.shape[0] == data.shape[1]:
        data = rim_extended(data)  # a bilinear read near -z must not blend in the corners' 0
    return sample_image(data, envmap.proj, dirs_world).astype(np.float32)


@functools.lru_cache(maxsize=8)
def _rim_source(n: int) -> np.ndarray:
    """For each pixel of an n x n angular map, the flat index of the pixel it takes: itself
    inside the disc, the rim pixel on the same radius outside it."""
    _, valid = get_projection("angular").pixel_directions(n, n)
    c = (np.arange(n) + 0.5) / n * 2 - 1
    x, y = np.meshgrid(c, -c)  # (x right, y up), as docs/conventions.md
    r = np.hypot(x, y)
    index = np.arange(n * n).reshape(n, n)
    for shrink in (1.0, 2.0, 3.0):  # the rim pixel on the radius, a little further in if needed
        k = np.where(r > 0, (1 - shrink / n) / np.maximum(r, 1e-12), 1.0)
        col = np.clip(np.round((x * k + 1) / 2 * n - 0.5).astype(int), 0, n - 1)
        row = np.clip(np.round((1 - y * k) / 2 * n - 0.5).astype(int), 0, n - 1)
        take = ~valid & (index == np.arange(n * n).reshape(n, n)) & valid[row, col]
        index = np.where(take, row * n + col, index)
    return index.ravel()


def rim_extended(angular: np.ndarray) -> np.ndarray:
    """An angular map (N, N, 3) whose pixels outside the disc repeat the rim's: a bilinear
    lookup near -z (the rim, behind the display) then reads the rim, not the zeros beyond it
    (in an engine's lat-long that was a dark spot at -z).

    Parameters
    ----------
    angular : numpy.ndarray (N, N, C), an angular map (centre +z, rim -z).

    Returns
    -------
    numpy.ndarray : (N, N, C), a copy: inside the disc the same, each pixel outside it the rim
        pixel on its radius.
    """
    n = angular.shape[0]
    return angular.reshape(-1, angular.shape[-1])[_rim_source(n)].reshape(angular.shape)


def _invert_uv(engine: EnginePreset, height: int, width: int) -> np.ndarray:
    """Engine-world directions (H, W, 3) of every pixel centre of an engine lat-long image,
    from the analytic inverse of its uv formula (tests check each round trip)."""
    return _INVERSES[engine.latlong_uv](_pixel_uv(height, width))
