"""Spherical harmonics out: the basis against its formulas, white furnace, one bright direction
against the analytic basis, rotation consistency, and the estimate's radiance/irradiance pair."""

from __future__ import annotations

import math

import numpy as np
import pytest

from camlight.camera import Camera
from camlight.envmap import EnvMap, rotation_y
from camlight.extrapolation import Extrapolation
from camlight.pipeline import Pipeline, Settings
from camlight.projections import get_projection
from camlight.sh import (IRRADIANCE_FACTORS, sh_basis, sh_evaluate, sh_irradiance, sh_project,
                         sh_project_envmap, sh_rotate)
from tolerances import (F32_LONG_RTOL, F32_RTOL, F64_ATOL, F64_CHAIN_ATOL, REFERENCE_ATOL,
                        REFERENCE_RTOL)

ANG = get_projection("angular")
BLACK = Extrapolation("constant", {"rgb": (0.0, 0.0, 0.0)})


def test_basis_values_and_order():
    """three.js order: Y0; 0.488603 (y, z, x); 1.092548 xy, yz; 0.315392 (3z^2 - 1); xz;
    0.546274 (x^2 - y^2)."""
    s = 1 / math.sqrt(3)
    expect = {
        (0, 0, 1): [0.282095, 0, 0.488603, 0, 0, 0, 0.630784, 0, 0],
        (1, 0, 0): [0.282095, 0, 0, 0.488603, 0, 0, -0.315392, 0, 0.546274],
        (0, 1, 0): [0.282095, 0.488603, 0, 0, 0, 0, -0.315392, 0, -0.546274],
        (s, s, s): [0.282095, 0.488603 * s, 0.488603 * s, 0.488603 * s, 1.092548 / 3,
                    1.092548 / 3, 0, 1.092548 / 3, 0],
    }
    for d, y in expect.items():
        np.testing.assert_allclose(sh_basis(np.array(d, float)), y, atol=REFERENCE_ATOL)
    assert sh_basis(np.zeros((4, 5, 3)) + [0, 0, 1]).shape == (4, 5, 9)


@pytest.mark.parametrize("projection,size", [("latlong", 64), ("cube", 32), ("angular", 128)])
def test_white_furnace(projection, size):
    h, w = get_projection(projection).shape_for(size)
    env = EnvMap(np.full((h, w, 3), 0.6, np.float32), projection)
    c = sh_project_envmap(env)
    np.testing.assert_allclose(c[0], 2 * math.sqrt(math.pi) * 0.6, rtol=F32_LONG_RTOL)
    np.testing.assert_allclose(c[1:], 0, atol=1e-3)  # pixel-centre quadrature of Y_2m
    # irradiance of a constant L0 is pi L0 everywhere: E(n) = sum E_lm Y_lm(n)
    e = sh_evaluate(sh_irradiance(c), np.array([[0.3, -0.4, 0.866]]))
    np.testing.assert_allclose(e, math.pi * 0.6, rtol=F32_LONG_RTOL)


def test_pipeline_white_furnace_and_irradiance_pair():
    cam = Camera.from_degrees(80, 60, 62, 48)
    est = Pipeline(cam, Settings(angular_size=120, output_size=48,
                                 extrapolation=Extrapolation("average"))).process(
        np.full((60, 80, 3), 0.25, np.float32))
    # the estimate's SH: a quadrature over its 48 x 48 diffuse map, coarser than the maps above
    np.testing.assert_allclose(est.sh_radiance[0], 2 * math.sqrt(math.pi) * 0.25, rtol=2e-3)
    np.testing.assert_allclose(est.sh_radiance[1:], 0, atol=2e-3)
    assert est.sh_radiance.shape == (9, 3) and est.sh_irradiance.shape == (9, 3)
    np.testing.assert_allclose(est.sh_irradiance, est.sh_radiance * IRRADIANCE_FACTORS[:, None])


def test_one_bright_direction_gives_the_basis():
    """One small light of power Phi (radiance x solid angle) from w0: L_lm = Phi Y_lm(w0). The
    estimate's SH comes through its diffuse map, D = Phi max(0, n.w0) / pi."""
    proj = get_projection("latlong")
    h, w = 64, 128
    dirs, _ = proj.pixel_directions(h, w)
    data = np.zeros((h, w, 3), np.float32)
    data[20, 45] = (3.0, 1.0, 0.5)
    phi = data[20, 45] * proj.solid_angles(h, w)[20, 45]
    c = sh_project_envmap(EnvMap(data))
    np.testing.assert_allclose(c, np.outer(sh_basis(dirs[20, 45]), phi), rtol=F32_RTOL,
                               atol=F64_ATOL)

    # through the pipeline: a bright patch in the frame, seen at the raw frame's left (+x)
    cam = Camera.from_degrees(160, 120, 62, 48)
    frame = np.zeros((120, 160, 3), np.float32)
    frame[50:60, 20:30] = (4.0, 2.0, 1.0)
    est = Pipeline(cam, Settings(angular_size=300, output_size=64, extrapolation=BLACK)
                   ).process(frame)
    a = est.angular
    omega = a.solid_angles()
    power = np.einsum("hw,hwc->c", omega, a.data)
    d_ang, _ = a.directions()
    lum = a.data.sum(axis=-1) * omega
    w0 = (d_ang * lum[..., None]).sum(axis=(0, 1))
    w0 /= np.linalg.norm(w0)
    assert w0[0] > 0.3  # the user's right
    expect = np.outer(sh_basis(w0), power)
    np.testing.assert_allclose(est.sh_radiance, expect, atol=0.01 * expect[0].max())


def test_rotation_consistency():
    rng = np.random.default_rng(4)
    c = rng.normal(size=(9, 3))
    r = rotation_y(0.7) @ np.array([[1, 0, 0], [0, math.cos(0.3), -math.sin(0.3)],
                                    [0, math.sin(0.3), math.cos(0.3)]])
    dirs = rng.normal(size=(50, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    # L'(w) = L(R^T w): evaluating the turned coefficients at w is the original at R^T w
    np.testing.assert_allclose(sh_evaluate(sh_rotate(c, r), dirs), sh_evaluate(c, dirs @ r),
                               atol=F64_CHAIN_ATOL)
    # bands do not mix; band 0 is invariant; the rotation preserves each band's energy (to the
    # six digits of the basis constants)
    turned = sh_rotate(c, r)
    np.testing.assert_allclose(turned[0], c[0], atol=F64_ATOL)
    for band in (slice(1, 4), slice(4, 9)):
        np.testing.assert_allclose((turned[band] ** 2).sum(0), (c[band] ** 2).sum(0),
                                   rtol=REFERENCE_RTOL)
    # a map turned by EnvMap.rotated projects onto the turned coefficients (atol 5e-3: the
    # turned map is resampled, and each side is a pixel-centre quadrature)
    proj = get_projection("latlong")
    d, _ = proj.pixel_directions(64, 128)
    data = (1.0 + 0.5 * d[..., 0] - 0.3 * d[..., 1] * d[..., 2] + 0.2 * d[..., 2] ** 2)
    env = EnvMap(np.repeat(data[..., None], 3, -1).astype(np.float32))
    np.testing.assert_allclose(sh_project_envmap(env.rotated(0.9)),
                               sh_rotate(sh_project_envmap(env), rotation_y(0.9)), atol=5e-3)


def test_pipeline_rotation_consistency():
    """Turning the camera by a yaw turns the estimate's SH by the same rotation (to ~2 %: the
    angular map samples the frame's sharp patches differently off its centre)."""
    frame = np.zeros((120, 160, 3), np.float32)
    frame[30:70, 20:60] = (1.0, 0.8, 0.6)
    frame[80:110, 100:150] = (0.2, 0.4, 0.9)
    s = Settings(angular_size=300, output_size=64, extrapolation=BLACK)
    base = Pipeline(Camera.from_degrees(160, 120, 62, 48), s).process(frame)
    turned = Pipeline(Camera.from_degrees(160, 120, 62, 48, yaw_deg=50), s).process(frame)
    expect = sh_rotate(base.sh_radiance, rotation_y(math.radians(50)))
    np.testing.assert_allclose(turned.sh_radiance, expect, atol=0.03 * abs(expect[0]).max())
    assert not np.allclose(turned.sh_radiance, base.sh_radiance, atol=0.05 * expect[0].max())


def test_project_checks_shapes():
    with pytest.raises(ValueError):
        sh_rotate(np.zeros((9, 3)), np.eye(2))
    c = sh_project(np.array([[0, 0, 1.0]]), np.array([[1.0, 1, 1]]), np.array([2.0]))
    np.testing.assert_allclose(c[:, 0], 2 * sh_basis(np.array([0, 0, 1.0])))
