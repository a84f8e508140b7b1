"""Shared pieces of the GL tests: a headless context (or a skip that says what to install) and
small maps computed exactly from their definitions."""

from __future__ import annotations


import numpy as np
import pytest

from camlight.projections import get_projection

from conftest import TEST_DATA  # noqa: F401 - re-exported: conftest is the one place that finds it


def gl_context():
    """A headless EGL context, or pytest.skip with the install command."""
    from camlight.render.gl import GLUnavailableError, create_context

    try:
        return create_context()
    except GLUnavailableError as exc:
        pytest.skip(str(exc))


def angular_directions(n: int = 64):
    return get_projection("angular").pixel_directions(n, n)


def lamp_maps(direction, n: int = 64, colour=(1.0, 1.0, 1.0), ambient: float = 0.0,
              exponent: float = 32.0):
    """Diffuse and glossy angular maps (n, n, 3) of a small distant lamp at `direction`, plus a
    constant `ambient`; 0 outside the disk.

    A lamp of radiance L and solid angle Omega with L Omega = pi gives exactly
    D(n) = (1/pi) L Omega max(0, n.l) = max(0, n.l). The glossy map has the Phong lobe's shape
    max(0, r.l)^s, scaled to a peak of 1 (not the (s+1)/2 of the normalized lobe).
    """
    d, valid = angular_directions(n)
    l = np.asarray(direction, dtype=np.float64)
    l = l / np.linalg.norm(l)
    c = d @ l
    colour = np.asarray(colour, dtype=np.float32)
    diffuse = (np.maximum(c, 0.0)[..., None] * colour + ambient).astype(np.float32)
    glossy = (np.maximum(c, 0.0)[..., None] ** exponent * colour + ambient).astype(np.float32)
    diffuse[~valid] = 0.0
    glossy[~valid] = 0.0
    return diffuse, glossy


def constant_maps(value, n: int = 16):
    d, valid = angular_directions(n)
    m = np.zeros((n, n, 3), np.float32)
    m[valid] = value
    return m, m.copy()
