"""The GPU renderer's GLSL: the vertex and fragment shaders (the shading of `camlight.render.gl`'s
docstring), the sRGB encoding generated from `camlight.colour`'s constants
(`SRGB_ENCODE_GLSL`), and the tone-mapping operators (`TONEMAPS`)."""

from __future__ import annotations

from typing import Literal

from ..colour import (SRGB_ENCODE_THRESHOLD, SRGB_EXPONENT, SRGB_LINEAR_SLOPE, SRGB_OFFSET,
                      SRGB_SCALE)
from ..errors import UsageError

__all__ = ["SRGB_ENCODE_GLSL", "TONEMAPS"]


TONEMAPS = ("clip", "reinhard", "aces")
Tonemap = Literal["clip", "reinhard", "aces"]


_VERTEX = """
#version 330
uniform mat4 u_clip_from_world;
in vec3 in_position;
in vec3 in_normal;
in vec3 in_colour;
in vec2 in_uv;
out vec3 v_position;
out vec3 v_normal;
out vec3 v_colour;
out vec2 v_uv;
void main() {
    v_position = in_position;
    v_normal = in_normal;
    v_colour = in_colour;
    v_uv = in_uv;
    gl_Position = u_clip_from_world * vec4(in_position, 1.0);
}
"""

#: camlight.colour's sRGB encoding of a clamped vec3 x, as GLSL (generated from its constants)
SRGB_ENCODE_GLSL = (f"mix({SRGB_LINEAR_SLOPE!r} * x, {SRGB_SCALE!r} * pow(x, vec3(1.0 / "
                    f"{SRGB_EXPONENT!r})) - {SRGB_OFFSET!r}, step({SRGB_ENCODE_THRESHOLD!r}, x))")

_FRAGMENT = """
#version 330
const float PI = 3.14159265358979323846;
{maps}uniform sampler2D u_albedo_texture;
uniform vec3 u_albedo;
uniform vec3 u_specular;
uniform float u_f0;
uniform bool u_orthographic;
uniform vec3 u_eye;          // camera position (perspective) or direction toward it (ortho)
uniform float u_exposure;
uniform int u_output;        // 0 linear, 1 clip, 2 reinhard, 3 aces (then sRGB encoded)
in vec3 v_position;
in vec3 v_normal;
in vec3 v_colour;
in vec2 v_uv;
out vec4 f_colour;

vec3 srgb_encode(vec3 x) {{
    x = clamp(x, 0.0, 1.0);
    return {srgb_encode};
}}

void main() {{
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;          // open meshes: light the inside as seen
    vec3 v = u_orthographic ? normalize(u_eye) : normalize(u_eye - v_position);
    vec3 r = 2.0 * dot(n, v) * n - v;
    float c = 1.0 - max(dot(n, v), 0.0);
    float fresnel = u_f0 + (1.0 - u_f0) * (c * c) * (c * c) * c;
    vec3 albedo = u_albedo * v_colour * texture(u_albedo_texture, vec2(v_uv.x, 1.0 - v_uv.y)).rgb;
    vec3 radiance = albedo * lookup(u_diffuse, n) + u_specular * fresnel * lookup(u_glossy, r);
    if (u_output == 0) {{
        f_colour = vec4(radiance, 1.0);
        return;
    }}
    vec3 x = max(radiance * u_exposure, 0.0);
    if (u_output == 2) x = x / (1.0 + x);
    if (u_output == 3) x = clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
    f_colour = vec4(srgb_encode(x), 1.0);
}}
"""


def _tonemap_code(tonemap: str) -> int:
    if tonemap not in TONEMAPS:
        raise UsageError(f"unknown tone mapping {tonemap!r}; choose one of {', '.join(TONEMAPS)}")
    return 1 + TONEMAPS.index(tonemap)
