"""Meshes: the generated built-ins and files read through trimesh (no GL needed)."""

from __future__ import annotations

import numpy as np
import pytest

from camlight.errors import InputError, UsageError
from camlight.render.meshes import BUILTINS, Mesh, builtin_mesh, load_mesh
from tolerances import F32_ATOL, F32_CHAIN_ATOL

trimesh = pytest.importorskip("trimesh", reason="pip install 'camlight[gl]' (trimesh)")


def _signed_volume(mesh: Mesh) -> float:
    p0, p1, p2 = (mesh.positions[mesh.faces[:, k]].astype(np.float64) for k in range(3))
    return float(np.einsum("ij,ij->i", p0, np.cross(p1, p2)).sum() / 6.0)


@pytest.mark.parametrize("name", sorted(BUILTINS))
def test_builtins_closed_outward_and_unit_normals(name):
    mesh = builtin_mesh(name)
    assert mesh.name == name
    n = np.linalg.norm(mesh.normals, axis=1)
    np.testing.assert_allclose(n, 1.0, atol=F32_CHAIN_ATOL)
    assert _signed_volume(mesh) > 0  # counter-clockwise seen from outside
    # vertex normals agree with the winding of every triangle
    p0, p1, p2 = (mesh.positions[mesh.faces[:, k]] for k in range(3))
    face_n = np.cross(p1 - p0, p2 - p0)
    assert (np.einsum("ij,ij->i", face_n, mesh.normals[mesh.faces].sum(axis=1)) > 0).all()
    tm = trimesh.Trimesh(mesh.positions, mesh.faces, process=True)
    assert tm.is_watertight and tm.is_winding_consistent


def test_builtin_sizes_and_exact_sphere():
    knot = builtin_mesh("knot")
    assert knot.triangle_count >= 40_000  # the paper's 40K-polygon model
    sphere = builtin_mesh("sphere")
    np.testing.assert_allclose(np.linalg.norm(sphere.positions, axis=1), 1.0, atol=F32_ATOL)
    np.testing.assert_allclose(sphere.normals, sphere.positions, atol=F32_ATOL)
    # The torus volume 2 pi^2 R r^2 (R = 1, r = 0.4), to the tessellation's accuracy.
    assert _signed_volume(builtin_mesh("torus")) == pytest.approx(2 * np.pi**2 * 0.16, rel=2e-3)
    a, b = builtin_mesh("knot"), builtin_mesh("knot")
    np.testing.assert_array_equal(a.positions, b.positions)  # deterministic


def test_normalized_fits_the_unit_sphere():
    mesh = builtin_mesh("torus")
    moved = Mesh(mesh.positions * 3.0 + [5, -2, 1], mesh.normals, mesh.faces)
    norm = moved.normalized()
    centre = 0.5 * (norm.positions.min(0) + norm.positions.max(0))
    np.testing.assert_allclose(centre, 0.0, atol=F32_ATOL)
    assert np.linalg.norm(norm.positions, axis=1).max() == pytest.approx(1.0, abs=F32_ATOL)


@pytest.mark.parametrize("ext", ["obj", "ply", "stl", "glb", "off"])
def test_files_round_trip_through_trimesh(tmp_path, ext):
    source = builtin_mesh("torus")
    tm = trimesh.Trimesh(source.positions, source.faces, vertex_normals=source.normals,
                         process=False)
    path = tmp_path / f"torus.{ext}"
    tm.export(path)
    mesh = load_mesh(path)
    assert mesh.triangle_count == source.triangle_count
    np.testing.assert_allclose(np.sort(mesh.positions, axis=0), np.sort(source.positions, axis=0),
                               atol=F32_CHAIN_ATOL)
    assert _signed_volume(mesh) > 0
    # Normals (from the file or recomputed by trimesh) point outward like the built-in's.
    c = 0.5 * (mesh.positions.min(0) + mesh.positions.max(0))
    ring = mesh.positions - c
    ring[:, 1] = 0.0
    ring /= np.linalg.norm(ring, axis=1, keepdims=True)
    tube_out = mesh.positions - c - ring
    assert (np.einsum("ij,ij->i", tube_out, mesh.normals) > 0).mean() > 0.99


def test_vertex_colours_are_decoded_from_srgb(tmp_path):
    source = builtin_mesh("sphere")
    colours = np.tile(np.array([[255, 128, 0, 255]], np.uint8), (len(source.positions), 1))
    tm = trimesh.Trimesh(source.positions, source.faces, vertex_colors=colours, process=False)
    path = tmp_path / "red.ply"
    tm.export(path)
    mesh = load_mesh(path)
    assert mesh.colours is not None
    np.testing.assert_allclose(mesh.colours[0], [1.0, 0.2158605, 0.0], atol=1e-4)


def test_bad_mesh_inputs(tmp_path):
    with pytest.raises(InputError, match="no such mesh file"):
        load_mesh(tmp_path / "missing.obj")
    with pytest.raises(UsageError, match="builtin:sphere"):
        load_mesh("builtin:teapot")
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(InputError, match="unsupported mesh type"):
        load_mesh(tmp_path / "notes.txt")
    (tmp_path / "broken.glb").write_bytes(b"glTF\x02\x00\x00\x00garbage")
    with pytest.raises(InputError, match="broken.glb"):
        load_mesh(tmp_path / "broken.glb")
    (tmp_path / "empty.obj").write_text("# nothing\n")
    with pytest.raises(InputError, match="empty.obj"):
        load_mesh(tmp_path / "empty.obj")
    with pytest.raises(InputError, match="refers to vertex"):
        Mesh(np.zeros((3, 3)), np.ones((3, 3)), [[0, 1, 5]])
