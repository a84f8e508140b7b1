"""Maps on the GPU: each projection's texture and GLSL lookup (`_MapKind`, `_MAP_KINDS`,
`MAP_PROJECTIONS`), the angular map's padding (`pad_angular`), cube textures, and GL's
sampler read back at given directions (`sample_map`)."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import UsageError
from ..projections import get_projection
from .gl_context import _make_current

__all__ = ["MAP_PROJECTIONS", "pad_angular", "sample_map"]


@functools.lru_cache(maxsize=8)
def _angular_fill_index(n: int) -> np.ndarray:
    """(n * n,) flat index of the texel each texel of an n x n angular map is read from: itself
    inside the disc, the nearest texel inside it outside. See `pad_angular`."""
    import cv2

    _, valid = get_projection("angular").pixel_directions(n, n)
    if valid.all() or not valid.any():
        return np.arange(n * n)
    _, labels = cv2.distanceTransformWithLabels((~valid).astype(np.uint8), cv2.DIST_L2, 5,
                                                labelType=cv2.DIST_LABEL_PIXEL)
    inside = np.flatnonzero(valid.ravel())   # labels number the zero (valid) pixels in scan order
    return inside[labels.ravel() - 1]


def pad_angular(data: np.ndarray) -> np.ndarray:
    """An angular map (N, N, 3) with the texels outside the unit disc set to the nearest texel
    inside it.

    Near -z every direction maps to the disc's rim, where a bilinear lookup mixes the rim's
    texels with those outside it; camlight writes 0 there, which showed as a dark star-shaped
    speck where reflections reach -z. Padded, the lookup reads rim values only.

    Parameters
    ----------
    data : numpy.ndarray (N, N, 3), an angular map (centre +z, rim -z).

    Returns
    -------
    numpy.ndarray : (N, N, 3), C-contiguous, a copy: the disc's texels as they are.
    """
    n = data.shape[0]
    return np.ascontiguousarray(data.reshape(-1, 3)[_angular_fill_index(n)].reshape(n, n, 3))


def _map_array(value, what: str) -> np.ndarray:
    data = getattr(value, "data", value)  # an EnvMap or an array
    data = np.ascontiguousarray(data, dtype=np.float32)
    if data.ndim != 3 or data.shape[2] != 3 or not np.isfinite(data).all():
        raise UsageError(f"{what} map: expected finite linear RGB (H, W, 3), got shape "
                         f"{data.shape}")
    return data


def _texture_2d(ctx, data: np.ndarray):
    """A float RGB 2D texture of an (H, W, 3) image, bilinear, clamped at its edges."""
    import moderngl

    h, w = data.shape[:2]
    tex = ctx.texture((w, h), 3, np.ascontiguousarray(data, np.float32).tobytes(), dtype="f4")
    tex.repeat_x = tex.repeat_y = False
    tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
    return tex


@dataclass(frozen=True)
class _MapKind:
    """How the renderer holds and reads the maps of one projection.

    `sampler` is the GLSL sampler type, `functions` the GLSL the lookup needs, `lookup` the
    GLSL expression of `map` and the unit world direction `w` that gives the map's RGB there;
    `texture(ctx, data)` uploads an (H, W, 3) float32 map, `check(data, what)` refuses a shape
    the upload cannot take, and `texels(data)`, where given, is what `Renderer.update_maps`
    writes into the texture in place (else the maps are uploaded anew).
    """

    sampler: str
    functions: str
    lookup: str
    texture: Callable
    check: Callable | None = None
    texels: Callable | None = None

    def glsl(self, uniforms: tuple[str, ...]) -> str:
        """The uniforms' declarations and `vec3 lookup(<sampler> map, vec3 w)`."""
        return ("".join(f"uniform {self.sampler} {name};\n" for name in uniforms)
                + self.functions
                + f"vec3 lookup({self.sampler} map, vec3 w) {{ return {self.lookup}; }}\n")


def _angular_texture(ctx, data: np.ndarray):
    return _texture_2d(ctx, pad_angular(data) if data.shape[0] == data.shape[1] else data)


def _check_square(data: np.ndarray, what: str) -> None:
    if data.shape[0] != data.shape[1]:
        raise UsageError(f"{what} map: an angular map is square, got "
                         f"{data.shape[1]}x{data.shape[0]}")


_ANGULAR_UV = """\
// camlight.projections.angular direction_to_uv: theta = pi r from +z, image right = +x.
vec2 angular_uv(vec3 w) {
    float rho = length(w.xy);
    float r = atan(rho, w.z) / PI;
    vec2 cs = rho > 1e-30 ? w.xy / rho : vec2(1.0, 0.0);
    vec2 xy = r * cs;
    return vec2((xy.x + 1.0) * 0.5, (1.0 - xy.y) * 0.5);
}
"""

#: the GL map of each projection the renderer takes (MAP_PROJECTIONS)
_MAP_KINDS = {
    "angular": _MapKind(sampler="sampler2D", functions=_ANGULAR_UV,
                        lookup="texture(map, angular_uv(w)).rgb", texture=_angular_texture,
                        check=_check_square, texels=pad_angular),
    "cube": _MapKind(sampler="samplerCube", functions="", lookup="texture(map, w).rgb",
                     texture=lambda ctx, data: cube_texture(ctx, data)),
}
MAP_PROJECTIONS = tuple(_MAP_KINDS)


def _map_kind(projection: str) -> _MapKind:
    if projection not in _MAP_KINDS:
        raise UsageError(f"unknown map projection {projection!r}; choose one of "
                         f"{', '.join(MAP_PROJECTIONS)}")
    return _MAP_KINDS[projection]


def cube_texture(ctx, faces: np.ndarray):
    """A GL cube texture (float RGB, bilinear) from camlight's stacked faces
    (6N, N, 3), order px nx py ny pz nz, each face's top row first."""
    import moderngl

    faces = np.ascontiguousarray(faces, dtype=np.float32)
    n = faces.shape[1]
    if faces.shape != (6 * n, n, 3):
        raise UsageError(f"a cube map is (6N, N, 3), faces stacked; got {faces.shape}")
    tex = ctx.texture_cube((n, n), 3, faces.tobytes(), dtype="f4")
    tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
    return tex


_GL_TEXTURE_CUBE_MAP_SEAMLESS = 0x884F

_SAMPLE_VERTEX = """
#version 330
in vec2 in_xy;
void main() { gl_Position = vec4(in_xy, 0.0, 1.0); }
"""

_SAMPLE_FRAGMENT = """
#version 330
uniform sampler2D u_directions;
out vec4 f_colour;
void main() {
    vec3 w = texelFetch(u_directions, ivec2(gl_FragCoord.xy), 0).xyz;
    f_colour = vec4(lookup(u_map, w), 1.0);
}
"""


def sample_map(ctx, data: np.ndarray, projection: str, dirs: np.ndarray,
               nearest: bool = False, seamless: bool = True) -> np.ndarray:
    """Look a map up on the GPU at directions (..., 3) with the renderer's own GLSL lookup
    (`texture` on the angular texture or the cube texture): (..., 3) float32.

    The GL counterpart of `EnvMap.sample`, for checking the conventions against a real GL
    implementation. `nearest` switches the texture filter to GL_NEAREST; `seamless` False turns
    GL_TEXTURE_CUBE_MAP_SEAMLESS off for this lookup (moderngl's default is on).

    Parameters
    ----------
    ctx : moderngl.Context, made current for the lookup.
    data : array (H, W, 3) or EnvMap, finite linear RGB map in `projection`.
    projection : str, one of `MAP_PROJECTIONS` ("angular", or "cube" (6N, N, 3) GL faces).
    dirs : array_like (..., 3), unit directions, world frame.
    nearest : bool, GL_NEAREST instead of bilinear filtering.
    seamless : bool, keep seamless cube filtering on (False: each face clamps at its edges).

    Returns
    -------
    numpy.ndarray : (..., 3) float32 linear RGB, as GL's sampler read it.
    """
    _make_current(ctx)
    return _sample_map(ctx, data, projection, dirs, nearest, seamless)


def _sample_map(ctx, data, projection, dirs, nearest, seamless):
    import moderngl

    dirs = np.asarray(dirs, dtype=np.float32)
    flat = dirs.reshape(-1, 3)
    count = flat.shape[0]
    width = min(count, 1024)
    height = -(-count // width)
    padded = np.zeros((height * width, 3), np.float32)
    padded[:count] = flat
    padded[count:] = (0.0, 0.0, 1.0)
    data = _map_array(data, "sampled")
    kind = _map_kind(projection)
    tex = kind.texture(ctx, data)
    header = "const float PI = 3.14159265358979323846;\n" + kind.glsl(("u_map",))
    filt = moderngl.NEAREST if nearest else moderngl.LINEAR
    tex.filter = (filt, filt)
    source = _SAMPLE_FRAGMENT.replace("out vec4 f_colour;", header + "out vec4 f_colour;")
    prog = ctx.program(vertex_shader=_SAMPLE_VERTEX, fragment_shader=source)
    dir_tex = ctx.texture((width, height), 3, padded.tobytes(), dtype="f4")
    dir_tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
    quad = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], np.float32).tobytes())
    vao = ctx.vertex_array(prog, [(quad, "2f", "in_xy")])
    out = ctx.texture((width, height), 4, dtype="f4")
    fbo = ctx.framebuffer([out])
    if not seamless:
        ctx.disable_direct(_GL_TEXTURE_CUBE_MAP_SEAMLESS)
    try:
        prog["u_map"].value = 0
        prog["u_directions"].value = 1
        tex.use(0)
        dir_tex.use(1)
        fbo.use()
        ctx.viewport = (0, 0, width, height)
        ctx.disable(moderngl.DEPTH_TEST)
        vao.render(moderngl.TRIANGLES)
        rgba = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32)
    finally:
        ctx.enable_direct(_GL_TEXTURE_CUBE_MAP_SEAMLESS)
        for obj in (fbo, out, vao, quad, dir_tex, prog, tex):
            obj.release()
    return rgba.reshape(-1, 4)[:count, :3].reshape(dirs.shape[:-1] + (3,)).copy()
