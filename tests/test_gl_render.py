"""The GPU renderer on a real GL implementation (Mesa llvmpipe through EGL where there is no
GPU), against camlight's CPU code: the numpy sphere renderer, EnvMap.sample on angular and cube
maps, and the reference cube-face vectors."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest

from camlight.colour import linear_to_srgb, to_preview
from camlight.envmap import EnvMap
from camlight.errors import UsageError
from camlight.io import read_hdr_image
from camlight.projections.cube import FACE_NAMES, direction_to_face_st
from camlight.render import render_sphere, sphere_normals
from camlight.render.gl import Material, Renderer, pad_angular, sample_map
from camlight.render.meshes import builtin_mesh

from gl_support import TEST_DATA, constant_maps, gl_context, lamp_maps
from tolerances import F32_LONG_RTOL


@pytest.fixture(scope="module")
def ctx():
    context = gl_context()
    yield context
    context.release()


@pytest.fixture(scope="module")
def sphere_renderer(ctx):
    r = Renderer(256, 256, ctx=ctx)
    r.set_mesh(builtin_mesh("sphere"))
    yield r
    r.release()


@pytest.fixture(scope="module")
def panorama_small():
    """A real HDR panorama, reduced to 128x64 (area-averaged) to keep the test quick."""
    path = TEST_DATA / "envmaps" / "blender_studio.exr"
    data = read_hdr_image(path)
    return EnvMap(cv2.resize(data, (128, 64), interpolation=cv2.INTER_AREA), "latlong")


@pytest.fixture(scope="module")
def real_maps(panorama_small):
    """Diffuse-looking and glossy-looking angular maps with real structure (a blurred panorama)."""
    ang = panorama_small.convert("angular", 64).data
    blurred = cv2.GaussianBlur(ang, (0, 0), 3.0)
    _, valid = EnvMap(ang, "angular").directions()
    blurred[~valid] = 0.0
    return blurred.astype(np.float32), ang


# -- the GPU sphere equals the numpy sphere renderer -----------------------------------------

def test_sphere_matches_numpy_renderer(sphere_renderer, real_maps):
    diffuse, glossy = real_maps
    material = Material(albedo=(0.8, 0.6, 0.5), specular=(0.3, 0.3, 0.3), f0=1.0)  # no Fresnel
    sphere_renderer.set_maps(diffuse, glossy)
    expected, mask = render_sphere(diffuse, glossy, 256, albedo=material.albedo,
                                   specular=material.specular)
    k = 0.18 / float(expected[mask].mean())
    got = sphere_renderer.render(orthographic=True, material=material, exposure=k)
    mae = np.abs(got.astype(np.float64) - to_preview(expected, k)).mean()
    assert mae < 1.0, f"tone-mapped mean absolute error {mae:.3f}/255"
    linear, got_mask = sphere_renderer.render_linear(orthographic=True, material=material)
    inside = mask & got_mask
    assert (mask != got_mask).mean() < 0.002  # only silhouette pixels of the tessellation
    rel = np.abs(linear[inside] - expected[inside]).mean() / expected[inside].mean()
    assert rel < 2e-3


def test_fresnel_is_schlick_with_f0(sphere_renderer):
    """Constant maps D = G = 1: the shaded value is albedo + specular * F(n.v), with
    F = F0 + (1 - F0)(1 - n.v)^5 and n.v = n_z for the orthographic view from +z."""
    d, g = constant_maps(1.0)
    sphere_renderer.set_maps(d, g)
    f0 = 0.04
    linear, mask = sphere_renderer.render_linear(
        orthographic=True, material=Material((0.5, 0.5, 0.5), (1.0, 1.0, 1.0), f0))
    n, ref_mask = sphere_normals(256)
    fresnel = f0 + (1 - f0) * (1 - n[..., 2]) ** 5
    inner = mask & ref_mask & (n[..., 2] > 0.2)
    assert np.abs(linear[..., 1][inner] - (0.5 + fresnel[inner])).max() < 2e-3
    centre = linear[128, 128, 1]
    assert centre == pytest.approx(0.5 + f0, abs=1e-3)


@pytest.mark.parametrize("tonemap", ["clip", "reinhard", "aces"])
def test_tonemaps_and_srgb_encoding(sphere_renderer, tonemap):
    d, g = constant_maps(1.0)
    sphere_renderer.set_maps(d, g)
    k = 1.7
    got = sphere_renderer.render(orthographic=True, material=Material((0.6, 0.3, 0.1),
                                 (0, 0, 0)), exposure=k, tonemap=tonemap)
    x = np.array([0.6, 0.3, 0.1]) * k
    if tonemap == "reinhard":
        x = x / (1 + x)
    elif tonemap == "aces":
        x = np.clip((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0, 1)
    expected = np.round(linear_to_srgb(x.astype(np.float32)) * 255)
    assert np.abs(got[128, 128].astype(float) - expected).max() <= 1


def test_lamp_at_plus_x_lights_the_plus_x_side(ctx):
    """A lamp at the user's right (+x) must light the object's +x side: the right of the picture
    from the webcam's side (yaw 0), the left seen from behind (yaw 180). A flipped x convention
    in the GLSL lookup or the camera would swap them."""
    with Renderer(128, 128, ctx=ctx) as r:
        r.set_mesh(builtin_mesh("torus"))
        r.set_maps(*lamp_maps([1.0, 0.0, 0.0]))
        front, mask = r.render_linear(0.0, 0.0)
        back, back_mask = r.render_linear(math.pi, 0.0)
        top, _ = r.render_linear(0.0, 0.0, material=Material(specular=(0, 0, 0)))
        r.set_maps(*lamp_maps([0.0, 1.0, 0.0]))
        up, _ = r.render_linear(0.0, 0.0)
    y = front[..., 1]
    assert y[:, 64:].sum() > 3 * y[:, :64].sum()
    y = back[..., 1]
    assert y[:, :64].sum() > 3 * y[:, 64:].sum()
    y = up[..., 1]
    assert y[:64].sum() > 3 * y[64:].sum()  # a lamp at +y lights the top of the picture
    assert mask.mean() > 0.2 and back_mask.mean() > 0.2
    assert top.max() > 0


def test_msaa_picture_close_to_single_sample(ctx, real_maps):
    mesh = builtin_mesh("torus")
    pictures = []
    for samples in (0, 4):
        with Renderer(160, 120, ctx=ctx, samples=samples) as r:
            r.set_mesh(mesh)
            r.set_maps(*real_maps)
            pictures.append(r.render(0.3, 0.2, exposure=2.0).astype(float))
    assert pictures[0].shape == (120, 160, 3)
    assert np.abs(pictures[0] - pictures[1]).mean() < 2.0


def test_bad_arguments(ctx):
    with pytest.raises(UsageError, match="image size"):
        Renderer(0, 10, ctx=ctx)
    with Renderer(8, 8, ctx=ctx) as r:
        with pytest.raises(UsageError, match="set a mesh"):
            r.render()
        with pytest.raises(UsageError, match="square"):
            r.set_maps(np.zeros((4, 8, 3)), np.zeros((4, 8, 3)))
        with pytest.raises(UsageError, match="cube map"):
            r.set_maps(np.zeros((8, 8, 3)), np.zeros((8, 8, 3)), "cube")
        with pytest.raises(UsageError, match="choose one of"):
            r.set_maps(np.zeros((8, 8, 3)), np.zeros((8, 8, 3)), "latlong")


# -- the GLSL lookups equal camlight's CPU lookups ------------------------------------------

def _random_directions(count: int, seed: int) -> np.ndarray:
    d = np.random.default_rng(seed).normal(size=(count, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def test_angular_lookup_equals_cpu(ctx, panorama_small):
    ang = panorama_small.convert("angular", 64)
    dirs = _random_directions(4000, 1)
    dirs = np.concatenate([dirs, [[0, 0, 1], [0, 0, -1], [1, 0, 0], [0, -1, 0]]])
    got = sample_map(ctx, ang.data, "angular", dirs)
    # the renderer uploads the map with the texels outside the disc padded from its rim
    expected = EnvMap(pad_angular(ang.data), "angular").sample(dirs)
    rel = np.abs(got - expected).max(axis=1) / (np.abs(expected).max(axis=1) + 1e-3)
    assert rel.max() < 2e-3, f"worst direction {dirs[rel.argmax()]}"


def test_cube_faces_uploaded_to_gl_equal_cpu_lookup(ctx, panorama_small):
    """Faces exported by camlight (px nx py ny pz nz, top row first) in a GL cube texture,
    sampled in a shader, give EnvMap.sample on the cube map: the face convention is GL's."""
    cube = panorama_small.convert("cube", 16)
    dirs = _random_directions(4000, 2)
    expected = cube.sample(dirs)
    got = sample_map(ctx, cube.data, "cube", dirs, seamless=False)
    rel = np.abs(got - expected).max(axis=1) / (np.abs(expected).max(axis=1) + 1e-3)
    assert rel.max() < 2e-3, f"worst direction {dirs[rel.argmax()]}"
    # With seamless filtering (moderngl's default, the renderer's), only the half texel along
    # each face edge may differ, where GL blends across the seam and the CPU clamps.
    seamless = sample_map(ctx, cube.data, "cube", dirs)
    _, s, t = direction_to_face_st(dirs)
    interior = np.minimum(np.minimum(s, 1 - s), np.minimum(t, 1 - t)) * 16 > 0.5 + 1e-3
    rel = np.abs(seamless - expected).max(axis=1) / (np.abs(expected).max(axis=1) + 1e-3)
    assert rel[interior].max() < 2e-3
    assert interior.mean() > 0.8


def test_cube_gl_reference_vectors_hit_their_texel(ctx):
    """conventions_vectors.json "cube_gl": (face, row, col) -> direction through that texel's
    centre. Each texel of a cube texture holds its own (face, row, col); a GL nearest lookup at
    the direction must return it."""
    path = TEST_DATA / "conventions_vectors.json"
    vectors = json.loads(path.read_text())["cube_gl"]
    n = vectors[0]["size"]
    face, row, col = np.meshgrid(np.arange(6), np.arange(n), np.arange(n), indexing="ij")
    code = np.stack([face, row, col], axis=-1).reshape(6 * n, n, 3).astype(np.float32)
    dirs = np.array([v["direction"] for v in vectors])
    got = sample_map(ctx, code, "cube", dirs, nearest=True)
    expected = [[FACE_NAMES.index(v["face"]), v["row"], v["col"]] for v in vectors]
    np.testing.assert_array_equal(got, expected)


def test_cube_path_renders_like_angular_path(ctx, real_maps):
    """The same maps through cube textures and through angular textures light the sphere alike
    (up to the resampling into the cube; the smooth map as both, for a fair comparison)."""
    diffuse, glossy = real_maps[0], real_maps[0]
    d_cube = EnvMap(diffuse, "angular").convert("cube", 32).data
    g_cube = EnvMap(glossy, "angular").convert("cube", 32).data
    with Renderer(96, 96, ctx=ctx) as r:
        r.set_mesh(builtin_mesh("sphere"))
        r.set_maps(diffuse, glossy)
        a, mask = r.render_linear(orthographic=True, material=Material(f0=1.0))
        r.set_maps(d_cube, g_cube, "cube")
        c, _ = r.render_linear(orthographic=True, material=Material(f0=1.0))
    rel = np.abs(a[mask] - c[mask]).mean() / a[mask].mean()
    assert rel < 0.02


def test_update_maps_keeps_a_cube_renderer_on_cube_maps(ctx):
    """A cube texture is not rewritten in place: update_maps uploads the new faces as a cube
    again (the picture equals set_maps with them), not as an angular map."""
    from camlight.projections import get_projection

    dirs, _ = get_projection("cube").pixel_directions(6 * 8, 8)
    first = (0.5 + 0.5 * dirs).astype(np.float32)
    second = (0.5 - 0.25 * dirs).astype(np.float32)
    with Renderer(48, 48, ctx=ctx) as r:
        r.set_mesh(builtin_mesh("sphere"))
        r.set_maps(first, first, "cube")
        old, mask = r.render_linear(orthographic=True)
        r.update_maps(second, second)
        updated, _ = r.render_linear(orthographic=True)
        r.set_maps(second, second, "cube")
        fresh, _ = r.render_linear(orthographic=True)
    np.testing.assert_array_equal(updated, fresh)
    assert np.abs(updated[mask] - old[mask]).mean() > 0.1


def test_albedo_texture_orientation(ctx):
    """uv follow OBJ's convention (v = 0 at the image's bottom row); texture row 0 is the top."""
    from camlight.render.meshes import Mesh

    s = builtin_mesh("sphere")
    uv = np.stack([np.where(s.positions[:, 0] > 0, 0.75, 0.25),
                   np.where(s.positions[:, 1] > 0, 0.75, 0.25)], axis=-1)
    texture = np.array([[[1, 0, 0], [0, 1, 0]],      # row 0 (top): red | green
                        [[0, 0, 1], [1, 1, 0]]], np.float32)  # bottom: blue | yellow
    mesh = Mesh(s.positions, s.normals, s.faces, uv=uv, texture=texture)
    d, g = constant_maps(1.0)
    with Renderer(64, 64, ctx=ctx) as r:
        r.set_mesh(mesh)
        r.set_maps(d, g)
        image, _ = r.render_linear(orthographic=True, material=Material((1, 1, 1), (0, 0, 0)))
    # texture colours read back from a GL render (atol 1e-3: the GPU's float32 and filtering)
    np.testing.assert_allclose(image[16, 16], [1, 0, 0], atol=1e-3)   # top left
    np.testing.assert_allclose(image[16, 47], [0, 1, 0], atol=1e-3)   # top right (+x)
    np.testing.assert_allclose(image[47, 16], [0, 0, 1], atol=1e-3)
    np.testing.assert_allclose(image[47, 47], [1, 1, 0], atol=1e-3)


def test_no_gl_says_what_to_install():
    from camlight.render.gl import GLUnavailableError, create_context

    with pytest.raises(GLUnavailableError, match="apt-get install libegl1 libegl-mesa0"):
        create_context(backend="no-such-backend")


@pytest.mark.parametrize("size", [(101, 37), (37, 101)])
def test_odd_sizes_and_aspect(ctx, size):
    """Rows are read back unpadded whatever the width; the sphere stays round and centred in a
    wide or tall picture and fits it (perspective view of the unit sphere)."""
    width, height = size
    d, g = constant_maps(1.0)
    with Renderer(width, height, ctx=ctx) as r:
        r.set_mesh(builtin_mesh("sphere"))
        r.set_maps(d, g)
        picture = r.render(material=Material((1, 1, 1), (0, 0, 0)))
        _, mask = r.render_linear()
    assert picture.shape == (height, width, 3)
    rows, cols = np.nonzero(mask)
    extent_x, extent_y = cols.max() - cols.min() + 1, rows.max() - rows.min() + 1
    assert abs(extent_x - extent_y) <= 2
    assert min(width, height) * 0.8 < extent_x <= min(width, height)
    assert abs(cols.mean() - (width - 1) / 2) < 1 and abs(rows.mean() - (height - 1) / 2) < 1
    assert (picture[mask] == picture[mask][0]).all()  # constant maps, albedo 1: uniform


@pytest.mark.parametrize("yaw_deg", [180.0, 0.0])
def test_uniform_glossy_map_reflects_evenly_up_to_minus_z(ctx, yaw_deg):
    """A uniform glossy map (0 outside the angular disc, as camlight writes it) on a mirror
    sphere (f0 1, no diffuse) gives that radiance at every pixel, also where the reflection
    reaches -z: every direction there maps to the disc's rim, and a bilinear lookup that mixed
    in the texels outside the disc showed as a dark star-shaped speck (seen at yaw 180)."""
    _, glossy = constant_maps(2.0, 64)
    with Renderer(192, 192, ctx=ctx) as r:
        r.set_mesh(builtin_mesh("sphere"))
        r.set_maps(np.zeros_like(glossy), glossy)
        out, mask = r.render_linear(math.radians(yaw_deg), 0.0, orthographic=True,
                                    material=Material(albedo=(0, 0, 0), f0=1.0))
    assert mask.sum() > 0.7 * mask.size * math.pi / 4
    np.testing.assert_allclose(out[mask], 2.0, rtol=F32_LONG_RTOL)
