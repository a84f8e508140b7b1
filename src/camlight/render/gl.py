"""A GPU renderer (moderngl, OpenGL 3.3 core): meshes lit by camlight's diffuse and glossy maps.

Shading, per fragment, with the unit normal n, the unit vector v toward the viewer and the
reflected view direction r = 2 (n.v) n - v (the maps' conventions: docs/conventions.md):

    L_out = albedo * D(n) + specular * F(n.v) * G(r)
    F(c)  = F0 + (1 - F0) (1 - max(c, 0))^5           (Schlick 1994)

D and G are the diffuse and glossy maps (docs/conventions.md: D(n) = (1/pi) int L max(0, n.w) dw, G the
normalized Phong lobe), so a white Lambertian surface (albedo 1) reflects exactly D(n). F0 is
the reflectance at normal incidence: 0.04 for a dielectric (plastic, skin: the default), the
metal's colour for a metal, and F0 = 1 switches the Fresnel factor off (F = 1), which gives
exactly the numpy sphere renderer's `albedo * D(n) + specular * G(r)`.

The maps are uploaded as float textures and looked up with bilinear filtering:

- ``angular`` (the default; what `convert` and `live` write): the GLSL lookup is exactly
  `camlight.projections.angular`'s direction_to_uv, r = atan2(|w_xy|, w_z) / pi,
  (x, y) = r w_xy / |w_xy|, (u, v) = ((x + 1) / 2, (1 - y) / 2), with the image's row 0 at v = 0.
- ``cube``: the six faces (6N, N, 3) stacked in the order +X, -X, +Y, -Y, +Z, -Z, each in the
  GL orientation, uploaded into a GL cube texture and sampled with `texture(samplerCube, w)`.
  moderngl turns seamless cube filtering on (GL_TEXTURE_CUBE_MAP_SEAMLESS), so within half a
  texel of a face's edge GL blends across the seam where camlight's CPU `EnvMap.sample` clamps
  within the face; everywhere else (and everywhere with seamless filtering off) the two agree.

Each projection's texture and GLSL lookup is one `_MapKind` in `_MAP_KINDS` (`MAP_PROJECTIONS`
names them): the renderer and `sample_map` ask it, and branch on no projection's name.

Camera: an orbit around the object at the origin (normalized to the unit sphere), yaw about +y
(yaw > 0 moves the camera from +z toward +x, as `rotation_y`), pitch up toward +y, perspective
with a vertical field of view (30 degrees by default) and the object filling the frame; or an
orthographic view of the square [-1, 1]^2 (used against the numpy sphere renderer). Image right
is the camera's right; at yaw 0 that is +x, the user's right.

Output: linear radiance (`render_linear`, float32) or a picture (`render`, uint8 RGB): exposure,
then a tone-mapping operator from `TONEMAPS` (``clip``: none; ``reinhard``: x / (1 + x);
``aces``: Narkowicz's 2015 fit of the ACES filmic curve), then the sRGB encoding.

Headless contexts use EGL (`create_context`): Mesa's llvmpipe where there is no GPU.

Split by concern, each name re-exported here: `gl_context` (contexts, `GLUnavailableError`),
`_gl_shaders` (the GLSL, `TONEMAPS`), `gl_maps` (map textures and lookups, `sample_map`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..colour import linear_to_srgb
from ..errors import UsageError
from .meshes import Mesh
# every name gl.py had, __all__'s and those tests read (_FRAGMENT), so no caller changes
from .gl_context import GL_INSTALL_HINT, GLUnavailableError, _make_current, create_context
from .gl_maps import (MAP_PROJECTIONS, _map_array, _map_kind, _texture_2d, pad_angular,
                      sample_map)
from ._gl_shaders import (_FRAGMENT, _VERTEX, SRGB_ENCODE_GLSL, TONEMAPS, Tonemap,
                         _tonemap_code)

__all__ = [
    "GLUnavailableError",
    "GL_INSTALL_HINT",
    "MAP_PROJECTIONS",
    "Material",
    "Renderer",
    "SRGB_ENCODE_GLSL",
    "TONEMAPS",
    "create_context",
    "orbit_view",
    "pad_angular",
    "perspective",
    "render_mesh",
    "sample_map",
]


@dataclass(frozen=True)
class Material:
    """Surface reflectance: linear RGB albedo and specular weight, Schlick's F0 (see module).

    Attributes
    ----------
    albedo : tuple of float, linear RGB diffuse reflectance (each >= 0; 1 reflects exactly
        D(n)), multiplied by the mesh's vertex colours and texture.
    specular : tuple of float, linear RGB weight of the glossy term (each >= 0).
    f0 : float, Schlick's reflectance at normal incidence in [0, 1] (0.04 a dielectric; 1 turns
        the Fresnel factor off).

    Raises
    ------
    UsageError
        For values out of range or not finite.
    """

    albedo: tuple[float, float, float] = (0.8, 0.8, 0.8)
    specular: tuple[float, float, float] = (1.0, 1.0, 1.0)
    f0: float = 0.04

    def __post_init__(self) -> None:
        for key in ("albedo", "specular"):
            value = tuple(float(c) for c in getattr(self, key))
            if len(value) != 3 or not all(math.isfinite(c) and c >= 0 for c in value):
                raise UsageError(f"{key} must be three finite numbers >= 0, got {value}")
            object.__setattr__(self, key, value)
        if not (0.0 <= float(self.f0) <= 1.0):
            raise UsageError(f"f0 must be in [0, 1], got {self.f0}")


# -- camera matrices (row-major numpy; transposed when written to GL) -------------------------

def perspective(fov_y_rad: float, aspect: float, near: float, far: float) -> np.ndarray:
    """The GL perspective projection (clip space from view space, looking along -z).

    Parameters
    ----------
    fov_y_rad : float, the vertical field of view in radians, in (0, pi).
    aspect : float, width / height of the image.
    near, far : float, the clip planes' distances along -z (view units), 0 < near < far.

    Returns
    -------
    numpy.ndarray : (4, 4) float64, row-major (transpose before writing it to GL), acting on
        column vectors: clip = P @ (x, y, z, 1).
    """
    f = 1.0 / math.tan(fov_y_rad / 2.0)
    return np.array([[f / aspect, 0, 0, 0], [0, f, 0, 0],
                     [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
                     [0, 0, -1, 0]], dtype=np.float64)


def orbit_view(yaw_rad: float, pitch_rad: float, distance: float) -> tuple[np.ndarray, np.ndarray]:
    """(view matrix, camera position) of a camera at `distance` looking at the origin, up +y.

    The position is distance * (sin yaw cos pitch, sin pitch, cos yaw cos pitch).

    Parameters
    ----------
    yaw_rad : float, radians about +y; > 0 moves the camera from +z toward +x.
    pitch_rad : float, radians; > 0 raises the camera toward +y (straight above or below, the
        up hint becomes -z or +z).
    distance : float, from the origin, in world units (> 0).

    Returns
    -------
    view : (4, 4) float64, row-major, view from world: the camera looks along its -z at the
        origin, its +x is the image's right, +y up.
    eye : (3,) float64, the camera's position in the world frame.
    """
    eye = distance * np.array([math.sin(yaw_rad) * math.cos(pitch_rad), math.sin(pitch_rad),
                               math.cos(yaw_rad) * math.cos(pitch_rad)])
    back = eye / np.linalg.norm(eye)                          # camera +z, away from the object
    up_hint = np.array([0.0, 1.0, 0.0])
    if abs(back @ up_hint) > 0.999:
        up_hint = np.array([0.0, 0.0, -1.0 if back[1] > 0 else 1.0])
    right = np.cross(up_hint, back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = right, up, back
    view[:3, 3] = -view[:3, :3] @ eye
    return view, eye


def _encode_background(rgb_display) -> np.ndarray:
    return linear_to_srgb(np.asarray(rgb_display, dtype=np.float32))


def _in_context(method):
    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        _make_current(self.ctx)
        return method(self, *args, **kwargs)
    return wrapper


class Renderer:
    """Renders one mesh lit by a diffuse and a glossy map into an offscreen image.

    >>> r = Renderer(512, 512)                            # doctest: +SKIP
    >>> r.set_mesh(load_mesh("builtin:knot")); r.set_maps(diffuse, glossy)
    >>> image = r.render(yaw_rad=0.5)                     # (512, 512, 3) uint8, sRGB

    `ctx` may be an existing moderngl context (a window's); by default a headless EGL one.
    `samples` > 0 renders the pictures of `render` with that many MSAA samples.

    Parameters
    ----------
    width, height : int, the image size in pixels, 1 .. 16384 (and the driver's limit).
    ctx : moderngl.Context or None, a context to render in (not released by `release`);
        None creates a headless one (`create_context`), released with the renderer.
    samples : int, MSAA samples of the pictures (`render`, `draw_picture`); 0 none.

    Raises
    ------
    UsageError
        For a size or a sample count this driver cannot render.
    GLUnavailableError
        Where no context can be created.
    """

    def __init__(self, width: int, height: int, ctx=None, samples: int = 0) -> None:
        width, height = int(width), int(height)
        if width < 1 or height < 1 or width > 16384 or height > 16384:
            raise UsageError(f"image size must be 1..16384 pixels a side, got {width}x{height}")
        self.width, self.height = width, height
        self.ctx = ctx if ctx is not None else create_context()
        self._own_ctx = ctx is None
        self.samples = int(samples)
        try:
            self._check_limits()
        except BaseException:
            if self._own_ctx:
                self.ctx.release()
            raise
        self._programs = {}
        self._vao = None
        self._buffers = []
        self._maps = None
        self._projection = "angular"
        self._albedo_texture = self._texture_2d(np.ones((1, 1, 3), np.float32))
        self._fbos = {}
        self.mesh: Mesh | None = None

    def _check_limits(self) -> None:
        """Refuse what this GL driver cannot do, naming its limit (llvmpipe: 4 MSAA samples,
        8192 or 16384 pixels a side), before a framebuffer fails with a bare GL error."""
        info = self.ctx.info
        renderer = info.get("GL_RENDERER", "this GL driver")
        side = min(int(info.get("GL_MAX_TEXTURE_SIZE", 16384) or 16384),
                   int(info.get("GL_MAX_RENDERBUFFER_SIZE", 16384) or 16384))
        viewport = info.get("GL_MAX_VIEWPORT_DIMS") or (side, side)
        side = min(side, int(viewport[0]), int(viewport[1]))
        if self.width > side or self.height > side:
            raise UsageError(f"{renderer} renders at most {side} pixels a side",
                             param=("width", "height"), value=(self.width, self.height))
        max_samples = int(info.get("GL_MAX_SAMPLES", 0) or 0)
        if self.samples > max_samples:
            raise UsageError(f"{renderer} supports at most {max_samples} MSAA samples",
                             param="samples", value=self.samples)

    # -- resources --------------------------------------------------------------------------
    def _texture_2d(self, data: np.ndarray):
        return _texture_2d(self.ctx, data)

    def _program(self, projection: str):
        if projection not in self._programs:
            maps = _map_kind(projection).glsl(("u_diffuse", "u_glossy"))
            self._programs[projection] = self.ctx.program(
                vertex_shader=_VERTEX,
                fragment_shader=_FRAGMENT.format(maps=maps, srgb_encode=SRGB_ENCODE_GLSL))
        return self._programs[projection]

    @_in_context
    def set_maps(self, diffuse, glossy, projection: str = "angular") -> None:
        """Upload the diffuse and glossy maps (arrays (H, W, 3) or EnvMaps) in `projection`:
        ``angular`` (N, N, 3) or ``cube`` (6N, N, 3) faces px nx py ny pz nz stacked.

        Parameters
        ----------
        diffuse : array (H, W, 3) or EnvMap, finite linear RGB D(n), indexed by the normal.
        glossy : array (H, W, 3) or EnvMap, finite linear RGB G(r), indexed by the reflected
            view direction.
        projection : str, one of `MAP_PROJECTIONS`: "angular" (N, N, 3), or "cube" (6N, N, 3)
            faces in GL order and orientation (docs/conventions.md).

        Raises
        ------
        UsageError
            For maps of the wrong shape, not finite, or an unknown projection.
        """
        kind = _map_kind(projection)
        textures = []
        for value, what in ((diffuse, "diffuse"), (glossy, "glossy")):
            data = _map_array(value, what)
            if kind.check is not None:
                kind.check(data, what)
            textures.append(kind.texture(self.ctx, data))
        self._release_maps()
        self._maps = tuple(textures)
        self._projection = projection
        self._vao = None  # the program may change

    @_in_context
    def update_maps(self, diffuse, glossy) -> None:
        """Replace the maps' texels in place (same shapes as before): cheap, for live use.
        Maps of another shape, or of a projection whose texture is not rewritten in place
        (the cube), are uploaded anew in the same projection.

        Parameters
        ----------
        diffuse, glossy : arrays (H, W, 3) or EnvMaps, finite linear RGB, in the projection
            of the last `set_maps`.
        """
        kind = _map_kind(self._projection)
        if self._maps is None or kind.texels is None:
            self.set_maps(diffuse, glossy, self._projection)
            return
        for tex, value, what in zip(self._maps, (diffuse, glossy), ("diffuse", "glossy")):
            data = _map_array(value, what)
            if (data.shape[1], data.shape[0]) != tex.size:
                self.set_maps(diffuse, glossy, self._projection)
                return
            tex.write(kind.texels(data).tobytes())

    @_in_context
    def set_mesh(self, mesh: Mesh) -> None:
        """Upload a mesh, normalized to the unit sphere around the origin.

        Parameters
        ----------
        mesh : Mesh, positions and normals in the world frame (+y up); its vertex colours, uv
            and texture, where it has them, multiply the material's albedo.
        """
        mesh = mesh.normalized()
        v = mesh.positions.shape[0]
        colours = mesh.colours if mesh.colours is not None else np.ones((v, 3), np.float32)
        uv = mesh.uv if mesh.uv is not None else np.zeros((v, 2), np.float32)
        vertices = np.concatenate([mesh.positions, mesh.normals, colours, uv], axis=1)
        for buf in self._buffers:
            buf.release()
        self._buffers = [self.ctx.buffer(np.ascontiguousarray(vertices, np.float32).tobytes()),
                         self.ctx.buffer(mesh.faces.tobytes())]
        self._albedo_texture.release()
        self._albedo_texture = self._texture_2d(
            mesh.texture if mesh.texture is not None else np.ones((1, 1, 3), np.float32))
        self.mesh = mesh
        self._vao = None

    def _vertex_array(self):
        if self._vao is None:
            prog = self._program(self._projection)
            vbo, ibo = self._buffers
            self._vao = self.ctx.vertex_array(
                prog, [(vbo, "3f 3f 3f 2f", "in_position", "in_normal", "in_colour", "in_uv")],
                index_buffer=ibo, index_element_size=4)
        return self._vao

    def _framebuffer(self, kind: str):
        if kind not in self._fbos:
            ctx, size = self.ctx, (self.width, self.height)
            if kind == "linear":
                fbo = ctx.framebuffer([ctx.texture(size, 4, dtype="f4")],
                                      ctx.depth_renderbuffer(size))
            elif kind == "msaa":
                fbo = ctx.framebuffer([ctx.renderbuffer(size, 4, samples=self.samples)],
                                      ctx.depth_renderbuffer(size, samples=self.samples))
            else:
                fbo = ctx.framebuffer([ctx.texture(size, 4)], ctx.depth_renderbuffer(size))
            self._fbos[kind] = fbo
        return self._fbos[kind]

    @property
    def picture_texture(self):
        """The RGBA8 texture that the last `draw_picture` / `render` filled (sRGB-encoded)."""
        return self._framebuffer("picture").color_attachments[0]

    # -- drawing ----------------------------------------------------------------------------
    def _draw(self, fbo, yaw_rad, pitch_rad, material, exposure, output, fov_y_rad,
              orthographic, clear):
        if self.mesh is None or self._maps is None:
            raise UsageError("set a mesh and the maps before rendering")
        import moderngl

        material = material or Material()
        aspect = self.width / self.height
        if orthographic:
            _, eye = orbit_view(yaw_rad, pitch_rad, 1.0)
            view, _ = orbit_view(yaw_rad, pitch_rad, 3.0)
            sx, sy = (1.0 / aspect, 1.0) if aspect >= 1 else (1.0, aspect)
            proj = np.diag([sx, sy, -1.0, 1.0])
            proj[2, 3] = -3.0   # the object's view z in [-4, -2] -> clip z in [1, -1]
        else:
            fov_x = 2 * math.atan(math.tan(fov_y_rad / 2) * aspect)
            distance = 1.05 / math.sin(min(fov_y_rad, fov_x) / 2)
            view, eye = orbit_view(yaw_rad, pitch_rad, distance)
            proj = perspective(fov_y_rad, aspect, max(distance - 1.5, 0.05), distance + 1.5)
        prog = self._program(self._projection)
        prog["u_clip_from_world"].write((proj @ view).T.astype("f4").tobytes())
        prog["u_eye"].value = tuple(float(c) for c in eye)
        prog["u_orthographic"].value = bool(orthographic)
        prog["u_albedo"].value = material.albedo
        prog["u_specular"].value = material.specular
        prog["u_f0"].value = float(material.f0)
        prog["u_exposure"].value = float(exposure)
        prog["u_output"].value = output
        prog["u_diffuse"].value = 0
        prog["u_glossy"].value = 1
        prog["u_albedo_texture"].value = 2
        self._maps[0].use(0)
        self._maps[1].use(1)
        self._albedo_texture.use(2)
        fbo.use()
        self.ctx.viewport = (0, 0, self.width, self.height)
        fbo.clear(*clear, 0.0, depth=1.0)
        self.ctx.enable(moderngl.DEPTH_TEST)
        if self.mesh.closed:  # only front faces can be seen: half the fragments (llvmpipe)
            self.ctx.front_face = "ccw"
            self.ctx.cull_face = "back"
            self.ctx.enable(moderngl.CULL_FACE)
        else:
            self.ctx.disable(moderngl.CULL_FACE)
        self._vertex_array().render(moderngl.TRIANGLES)

    @_in_context
    def render_linear(self, yaw_rad: float = 0.0, pitch_rad: float = 0.0, *,
                      material: Material | None = None, fov_y_rad: float = math.radians(30),
                      orthographic: bool = False, background=(0.0, 0.0, 0.0)
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Linear radiance (H, W, 3) float32, row 0 at the top, and the object's mask (H, W).

        Parameters
        ----------
        yaw_rad, pitch_rad : float, the camera's orbit in radians: yaw about +y (> 0 moves it
            from +z toward +x), pitch up toward +y (`orbit_view`).
        material : Material or None, the surface (default `Material()`).
        fov_y_rad : float, the perspective's vertical field of view in radians; the object
            (the unit sphere) fills the frame.
        orthographic : bool, an orthographic view instead, [-1, 1] across the shorter side.
        background : sequence of 3 floats, linear RGB behind the object.

        Returns
        -------
        image : (H, W, 3) float32 linear RGB radiance, row 0 at the top, image right the
            camera's right (+x at yaw 0).
        mask : (H, W) bool, the object's pixels.

        Raises
        ------
        UsageError
            Before `set_mesh` and `set_maps`.
        """
        fbo = self._framebuffer("linear")
        self._draw(fbo, yaw_rad, pitch_rad, material, 1.0, 0, fov_y_rad, orthographic,
                   tuple(float(c) for c in background))
        rgba = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32)
        rgba = rgba.reshape(self.height, self.width, 4)[::-1]
        return np.ascontiguousarray(rgba[..., :3]), rgba[..., 3] > 0.5

    @_in_context
    def draw_picture(self, yaw_rad: float = 0.0, pitch_rad: float = 0.0, *,
                     material: Material | None = None, exposure: float = 1.0,
                     tonemap: Tonemap = "clip", fov_y_rad: float = math.radians(30),
                     orthographic: bool = False, background=(0.0, 0.0, 0.0)) -> None:
        """Draw the tone-mapped picture into `picture_texture` without reading it back.

        `background` is the linear display colour behind the object (not exposed or tone
        mapped), sRGB-encoded like the rest.

        Parameters
        ----------
        yaw_rad, pitch_rad : float, the camera's orbit in radians: yaw about +y (> 0 moves it
            from +z toward +x), pitch up toward +y (`orbit_view`).
        material : Material or None, the surface (default `Material()`).
        exposure : float, > 0, the scale applied to radiance before tone mapping.
        tonemap : str, one of `TONEMAPS` ("clip", "reinhard", "aces").
        fov_y_rad : float, the perspective's vertical field of view in radians; the object
            (the unit sphere) fills the frame.
        orthographic : bool, an orthographic view instead, [-1, 1] across the shorter side.
        background : sequence of 3 floats, linear display RGB behind the object.

        Raises
        ------
        UsageError
            For an exposure that is not finite and > 0, an unknown tonemap, or before
            `set_mesh` and `set_maps`.
        """
        code = _tonemap_code(tonemap)
        if not (math.isfinite(exposure) and exposure > 0):
            raise UsageError(f"exposure must be a finite number > 0, got {exposure}")
        clear = tuple(float(c) for c in _encode_background(background))
        target = self._framebuffer("picture")
        if self.samples > 0:
            msaa = self._framebuffer("msaa")
            self._draw(msaa, yaw_rad, pitch_rad, material, exposure, code, fov_y_rad,
                       orthographic, clear)
            self.ctx.copy_framebuffer(target, msaa)
        else:
            self._draw(target, yaw_rad, pitch_rad, material, exposure, code, fov_y_rad,
                       orthographic, clear)

    @_in_context
    def render(self, yaw_rad: float = 0.0, pitch_rad: float = 0.0, **kwargs) -> np.ndarray:
        """The picture (H, W, 3) uint8, sRGB-encoded, row 0 at the top (see `draw_picture`).

        Parameters
        ----------
        yaw_rad, pitch_rad : float, the camera's orbit in radians (`orbit_view`).
        **kwargs
            `draw_picture`'s keywords: material, exposure, tonemap, fov_y_rad, orthographic,
            background.

        Returns
        -------
        numpy.ndarray : (H, W, 3) uint8 sRGB, RGB order, row 0 at the top.
        """
        self.draw_picture(yaw_rad, pitch_rad, **kwargs)
        data = self._framebuffer("picture").read(components=3)
        return np.frombuffer(data, np.uint8).reshape(self.height, self.width, 3)[::-1].copy()

    def _release_maps(self) -> None:
        if self._maps:
            for tex in self._maps:
                tex.release()
        self._maps = None

    def release(self) -> None:
        """Free the GL objects (and the context, if this renderer created it)."""
        _make_current(self.ctx)
        self._release_objects()
        if self._own_ctx:
            self.ctx.release()

    def _release_objects(self) -> None:
        self._release_maps()
        for buf in self._buffers:
            buf.release()
        self._buffers = []
        for fbo in self._fbos.values():
            for att in (*fbo.color_attachments, fbo.depth_attachment):
                if att is not None:
                    att.release()
            fbo.release()
        self._fbos = {}
        for prog in self._programs.values():
            prog.release()
        self._programs = {}
        self._albedo_texture.release()

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def render_mesh(mesh: Mesh, diffuse, glossy, width: int = 1024, height: int = 768,
                yaw_rad: float = 0.0, pitch_rad: float = 0.0, projection: str = "angular",
                **kwargs) -> np.ndarray:
    """One picture (uint8 sRGB) of `mesh` lit by the maps, in a headless context.

    Parameters
    ----------
    mesh : Mesh, the object (normalized to the unit sphere).
    diffuse, glossy : arrays or EnvMaps, linear RGB maps in `projection` (`Renderer.set_maps`).
    width, height : int, the picture's size in pixels.
    yaw_rad, pitch_rad : float, the camera's orbit in radians (`orbit_view`).
    projection : str, the maps' projection, one of `MAP_PROJECTIONS`.
    **kwargs
        ``samples`` (MSAA, for the `Renderer`) and `Renderer.draw_picture`'s keywords.

    Returns
    -------
    numpy.ndarray : (height, width, 3) uint8 sRGB, row 0 at the top.
    """
    samples = kwargs.pop("samples", 0)
    with Renderer(width, height, samples=samples) as r:
        r.set_mesh(mesh)
        r.set_maps(diffuse, glossy, projection)
        return r.render(yaw_rad, pitch_rad, **kwargs)
