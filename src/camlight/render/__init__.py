"""Rendering objects lit by camlight's maps: a numpy sphere renderer (previews, tests)."""

from .sphere import render_sphere, sphere_normals

__all__ = ["render_sphere", "sphere_normals"]
