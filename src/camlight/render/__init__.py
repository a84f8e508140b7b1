"""Rendering objects lit by camlight's maps: a numpy sphere renderer (previews, tests), a GPU
renderer (moderngl; headless through EGL), meshes, and the live preview window; and the
pictures camlight draws for a person (`camlight.render.figures`, imported on its own: it
draws what the evaluation computes), with their text labels (`camlight.render.labels`).

moderngl, trimesh and glfw (the `gl` extra) are imported only when used. docs/rendering.md.
"""

from .gl import (GL_INSTALL_HINT, GLUnavailableError, Material, Renderer, TONEMAPS,
                 create_context, render_mesh, sample_map)
from .meshes import BUILTINS, Mesh, builtin_mesh, load_mesh
from .sphere import render_sphere, sphere_normals
from .window import KEY_EVENTS, PreviewWindow

__all__ = [
    "BUILTINS",
    "GL_INSTALL_HINT",
    "GLUnavailableError",
    "KEY_EVENTS",
    "Material",
    "Mesh",
    "PreviewWindow",
    "Renderer",
    "TONEMAPS",
    "builtin_mesh",
    "create_context",
    "load_mesh",
    "render_mesh",
    "render_sphere",
    "sample_map",
    "sphere_normals",
]
