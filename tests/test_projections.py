"""What each projection owns besides uv <-> direction (projections/_base.py): its size and
shape rule, the size it stands for in another projection, the pixels round a great circle,
the exact mirror in x, the seams of a cv2.remap read, and the cube's face layouts; each
against an oracle that does not use the method under test (brute-force direction lookups,
the CPU bilinear sampler)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from camlight.envmap import EnvMap, sample_image
from camlight.projections import (FACE_NAMES, PROJECTIONS, faces_to_strip, get_projection,
                                  strip_to_faces)

NAMES = sorted(PROJECTIONS)


def _pixel_of(proj, dirs, h, w):
    """Nearest pixel (row, col) of directions, from direction_to_uv alone."""
    uv = proj.direction_to_uv(dirs)
    return (np.clip(np.floor(uv[..., 1] * h).astype(int), 0, h - 1),
            np.clip(np.floor(uv[..., 0] * w).astype(int), 0, w - 1))


@pytest.mark.parametrize("name", NAMES)
def test_size_of_inverts_shape_for_and_fits_only_those_shapes(name):
    proj = get_projection(name)
    for size in (1, 2, 7, 16, 33):
        h, w = proj.shape_for(size)
        assert proj.size_of(h, w) == size
        assert proj.fits(h, w)
        assert not proj.fits(h + 1, w) and not proj.fits(h, w + 1)
        assert EnvMap(np.zeros((h, w, 3), np.float32), name).size == size
    assert get_projection("cube").size_of(96, 16) == 16   # the face size, not the height


@pytest.mark.parametrize("name", NAMES)
def test_great_circle_pixels_counts_the_pixels_a_circle_crosses(name):
    """Brute force: walk the great circle y = 0 (through +z, the centre of every map: the
    lat-long's equator, the disks' horizontal diameter, the cube's four side faces) in fine
    steps and count the distinct pixels it lands in."""
    proj = get_projection(name)
    for size in (8, 24):
        h, w = proj.shape_for(size)
        a = (np.arange(200_000) + 0.5) / 200_000 * 2 * np.pi
        dirs = np.stack([np.sin(a), np.zeros_like(a), np.cos(a)], axis=-1)
        rows, cols = _pixel_of(proj, dirs, h, w)
        assert len(set(zip(rows.tolist(), cols.tolist()))) == proj.great_circle_pixels(h, w)


def test_nominal_height_and_size_for_height():
    """A cube of faces N stands for 2 N rows: the lat-long whose rows per radian are a face's
    pixels per radian along the equator (four faces round it, half of them in a lat-long's
    height); everything else for its own height. size_for_height inverts it."""
    for name in NAMES:
        proj = get_projection(name)
        for size in (1, 5, 32):
            h, w = proj.shape_for(size)
            assert proj.size_for_height(proj.nominal_height(h, w)) == size
            if name != "cube":
                assert proj.nominal_height(h, w) == h
    cube = get_projection("cube")
    assert cube.nominal_height(6 * 32, 32) == cube.great_circle_pixels(6 * 32, 32) // 2 == 64
    assert cube.size_for_height(1) == 1 and cube.size_for_height(129) == 64


@pytest.mark.parametrize("name", NAMES)
def test_mirror_x_is_the_map_of_minus_x(name, rng):
    """mirror_x(data) at direction w holds data at (-x, y, z), texel for texel (looked up by
    nearest pixel of direction_to_uv), for an RGB map and a (H, W) mask alike; twice is
    identity."""
    proj = get_projection(name)
    h, w = proj.shape_for(20)
    data = rng.random((h, w, 3)).astype(np.float32)
    mask = rng.random((h, w)) > 0.5
    mirrored, mirrored_mask = proj.mirror_x(data), proj.mirror_x(mask)
    assert mirrored.shape == data.shape and mirrored_mask.shape == mask.shape
    dirs, valid = proj.pixel_directions(h, w)
    rr, cc = np.indices((h, w))
    r_self, c_self = _pixel_of(proj, dirs, h, w)
    valid &= (r_self == rr) & (c_self == cc)   # pixels that read back as themselves
    rows, cols = _pixel_of(proj, dirs[valid] * [-1, 1, 1], h, w)
    assert valid.mean() > 0.7
    np.testing.assert_array_equal(mirrored[valid], data[rows, cols])
    np.testing.assert_array_equal(mirrored_mask[valid], mask[rows, cols])
    np.testing.assert_array_equal(proj.mirror_x(mirrored), data)


def _seam_directions(name: str, rng) -> np.ndarray:
    d = rng.normal(size=(3000, 3))
    extra = []
    if name == "latlong":   # across the azimuth seam at -z, and near the poles
        a = np.linspace(-0.2, 0.2, 101)
        extra.append(np.stack([np.sin(np.pi + a), 0.3 * np.ones_like(a), np.cos(np.pi + a)], -1))
        extra.append([[0.01, 1, 0.02], [-0.02, -1, 0.01]])
    if name == "cube":      # along every edge between faces
        t = np.linspace(-1, 1, 41)
        for i in range(3):
            for s1 in (-1, 1):
                for s2 in (-1, 1):
                    e = np.zeros((t.size, 3))
                    e[:, i] = t
                    e[:, (i + 1) % 3] = s1
                    e[:, (i + 2) % 3] = s2 * (1 + 1e-3)
                    extra.append(e)
    d = np.concatenate([d] + [np.asarray(e, dtype=np.float64) for e in extra])
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


@pytest.mark.parametrize("name", NAMES)
def test_remap_pixels_read_like_the_cpu_bilinear_sampler(name, rng):
    """cv2.remap at remap_pixels, on the source padded by remap_pad wrapped columns, gives
    EnvMap.sample (sample_image with the projection's clamp_pixel) at the same directions,
    across the lat-long's azimuth seam and the cube's face edges. cv2.remap rounds the
    bilinear weights to 1/32, hence the tolerance on this [0, 1) noise map."""
    proj = get_projection(name)
    h, w = proj.shape_for(24)
    data = rng.random((h, w, 3)).astype(np.float32)
    dirs = _seam_directions(name, rng)
    x, y = proj.remap_pixels(proj.direction_to_uv(dirs), h, w)
    pad = proj.remap_pad
    src = np.concatenate([data[:, w - pad:], data, data[:, :pad]], axis=1) if pad else data
    got = cv2.remap(src, x.astype(np.float32)[None], y.astype(np.float32)[None],
                    cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)[0]
    expected = sample_image(data, proj, dirs)
    err = np.abs(got - expected).max(axis=-1)
    assert err.max() < 0.05 and err.mean() < 0.01, f"worst at {dirs[err.argmax()]}"


def test_cube_face_views_and_strip():
    """strip_to_faces gives views named by FACE_NAMES; each face holds the directions whose
    major axis is its own (a brute-force check of the names against pixel_directions);
    faces_to_strip puts them back."""
    cube = get_projection("cube")
    n = 8
    dirs, _ = cube.pixel_directions(*cube.shape_for(n))
    faces = strip_to_faces(dirs)
    assert list(faces) == list(FACE_NAMES)
    for name, face in faces.items():
        assert face.shape == (n, n, 3) and np.shares_memory(face, dirs)
        axis = "xyz".index(name[1])
        sign = 1 if name[0] == "p" else -1
        assert np.all(np.argmax(np.abs(face), axis=-1) == axis)
        assert np.all(np.sign(face[..., axis]) == sign)
    np.testing.assert_array_equal(faces_to_strip(faces), dirs)


def test_as_projection_reuses_a_map_already_there():
    m = EnvMap(np.ones((6 * 8, 8, 3), np.float32), "cube")
    assert m.as_projection("cube") is m and m.as_projection("cube", 8) is m
    assert m.as_projection("cube", 4).shape == (24, 4)
    ll = m.as_projection("latlong", 16)
    assert ll.projection == "latlong" and ll.shape == (16, 32)
