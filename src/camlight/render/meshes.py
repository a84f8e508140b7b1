"""Triangle meshes for the GPU renderer: files loaded with trimesh, and generated built-ins.

A `Mesh` holds float32 vertex positions and unit normals (V, 3), uint32 triangles (F, 3) wound
counter-clockwise seen from outside, and optional per-vertex linear RGB albedo (V, 3) and
texture coordinates (V, 2) with an albedo texture (H, W, 3) linear RGB, row 0 = top; uv follow
trimesh's (OBJ's) convention, v = 0 at the bottom row of the image.

Built-ins (`builtin:NAME`), generated deterministically, no file shipped:

- ``sphere``: a UV sphere of radius 1, 256 x 128 segments (65K triangles), with the exact normals
  n = p. Used against the numpy sphere renderer.
- ``torus``: major radius 1, minor radius 0.4, axis +y, 192 x 96 segments.
- ``knot``: a (2, 3) torus knot tube with a ridged cross-section, 320 x 64 segments: 40,960
  triangles, the "40K-polygon" model of the paper's Figure 1 (a face there), for benchmarks.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..colour import srgb_to_linear
from ..errors import InputError, UsageError

__all__ = ["BUILTINS", "MESH_EXTENSIONS", "Mesh", "builtin_mesh", "load_mesh"]

#: File types `load_mesh` reads (through trimesh).
MESH_EXTENSIONS = (".obj", ".ply", ".stl", ".gltf", ".glb", ".off")


@dataclass(frozen=True, eq=False)
class Mesh:
    """An indexed triangle mesh with per-vertex normals (and optionally colours / uv + texture).

    Attributes
    ----------
    positions : (V, 3) float32 vertex positions (object space; the renderer's world frame once
        placed: +x right, +y up, +z toward the viewer).
    normals : (V, 3) float32 unit vertex normals.
    faces : (F, 3) uint32 vertex indices, counter-clockwise seen from outside.
    colours : (V, 3) float32 linear RGB albedo per vertex, or None.
    uv : (V, 2) float32 texture coordinates (v = 0 at the image's bottom row), or None.
    texture : (H, W, 3) float32 linear RGB albedo texture, row 0 = top, or None (uv and
        texture are kept only together).
    name : for messages.
    closed : a closed surface wound counter-clockwise seen from outside: back faces may be
        culled.

    Raises
    ------
    InputError
        On construction, for arrays of the wrong shape, an index past the last vertex, or NaN
        or infinite vertex data.
    """

    positions: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    colours: np.ndarray | None = None
    uv: np.ndarray | None = None
    texture: np.ndarray | None = None
    name: str = "mesh"
    #: a closed surface wound counter-clockwise seen from outside: back faces may be culled
    closed: bool = False

    def __post_init__(self) -> None:
        p = np.ascontiguousarray(self.positions, dtype=np.float32)
        n = np.ascontiguousarray(self.normals, dtype=np.float32)
        f = np.ascontiguousarray(self.faces, dtype=np.uint32)
        if p.ndim != 2 or p.shape[1] != 3 or n.shape != p.shape:
            raise InputError(f"mesh {self.name}: positions and normals must be (V, 3), "
                             f"got {p.shape} and {n.shape}")
        if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] == 0:
            raise InputError(f"mesh {self.name}: expected triangles (F, 3), got {f.shape}")
        if f.max() >= p.shape[0]:
            raise InputError(f"mesh {self.name}: a triangle refers to vertex {f.max()} "
                             f"of {p.shape[0]}")
        if not (np.isfinite(p).all() and np.isfinite(n).all()):
            raise InputError(f"mesh {self.name}: NaN or infinite vertex data")
        object.__setattr__(self, "positions", p)
        object.__setattr__(self, "normals", n)
        object.__setattr__(self, "faces", f)
        for key, width in (("colours", 3), ("uv", 2)):
            value = getattr(self, key)
            if value is not None:
                value = np.ascontiguousarray(value, dtype=np.float32)
                if value.shape != (p.shape[0], width):
                    raise InputError(f"mesh {self.name}: {key} must be (V, {width}), "
                                     f"got {value.shape}")
                object.__setattr__(self, key, value)
        if (self.texture is None) != (self.uv is None):
            object.__setattr__(self, "texture", None)
            object.__setattr__(self, "uv", None)

    @property
    def triangle_count(self) -> int:
        """F, the number of triangles."""
        return int(self.faces.shape[0])

    def normalized(self) -> "Mesh":
        """The mesh moved so that its bounding-box centre is the origin, scaled to fit the
        unit sphere (the largest vertex distance from the centre becomes 1).

        Returns
        -------
        Mesh : a new mesh (normals, faces and albedo unchanged).

        Raises
        ------
        InputError
            If every vertex is at one point.
        """
        centre = 0.5 * (self.positions.min(axis=0) + self.positions.max(axis=0))
        p = self.positions - centre
        radius = float(np.sqrt((p * p).sum(axis=1).max()))
        if radius <= 0:
            raise InputError(f"mesh {self.name}: all vertices are at one point")
        return replace(self, positions=p / radius)


# -- built-ins -------------------------------------------------------------------------------

def _grid_faces(n_u: int, n_v: int, wrap_v: bool) -> np.ndarray:
    """Two triangles per cell of a (n_u, n_v + (0 if wrap_v else 1)) vertex grid, u wrapping."""
    rows_v = n_v if wrap_v else n_v + 1
    i, j = np.meshgrid(np.arange(n_u), np.arange(n_v), indexing="ij")
    i1 = (i + 1) % n_u
    j1 = (j + 1) % rows_v if wrap_v else j + 1
    a = i * rows_v + j
    b = i1 * rows_v + j
    c = i1 * rows_v + j1
    d = i * rows_v + j1
    return np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                           np.stack([a, c, d], -1).reshape(-1, 3)])


def _orient_outward(positions: np.ndarray, normals: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Flip every triangle whose winding disagrees with its vertex normals (CCW = front)."""
    p0, p1, p2 = (positions[faces[:, k]] for k in range(3))
    face_n = np.cross(p1 - p0, p2 - p0)
    flip = (face_n * normals[faces].sum(axis=1)).sum(axis=1) < 0
    faces = faces.copy()
    faces[flip] = faces[flip][:, ::-1]
    return faces


def _sphere(n_u: int = 256, n_v: int = 128) -> Mesh:
    phi = 2.0 * np.pi * np.arange(n_u) / n_u
    theta = np.pi * np.arange(n_v + 1) / n_v
    ph, th = np.meshgrid(phi, theta, indexing="ij")
    p = np.stack([np.sin(th) * np.sin(ph), np.cos(th), np.sin(th) * np.cos(ph)], -1).reshape(-1, 3)
    faces = _grid_faces(n_u, n_v, wrap_v=False)
    p0, p1, p2 = (p[faces[:, k]] for k in range(3))
    keep = np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1) > 1e-12  # drop the pole slivers
    faces = _orient_outward(p, p, faces[keep])
    return Mesh(p, p, faces, name="sphere", closed=True)


def _tube(centre: np.ndarray, tangent_hint: np.ndarray, radius_fn, n_v: int, name: str) -> Mesh:
    """A closed tube swept along a closed curve `centre` (n_u, 3) with a (Frenet-free) frame."""
    n_u = centre.shape[0]
    tangent = np.roll(centre, -1, axis=0) - np.roll(centre, 1, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    # A rotation-minimizing frame by parallel transport, closed up by spreading the twist.
    normal = np.empty_like(centre)
    ref = tangent_hint - tangent[0] * (tangent_hint @ tangent[0])
    normal[0] = ref / np.linalg.norm(ref)
    for k in range(1, n_u):
        v = normal[k - 1] - tangent[k] * (normal[k - 1] @ tangent[k])
        normal[k] = v / np.linalg.norm(v)
    closing = normal[-1] - tangent[0] * (normal[-1] @ tangent[0])
    closing /= np.linalg.norm(closing)
    twist = np.arctan2(np.cross(closing, normal[0]) @ tangent[0], closing @ normal[0])
    binormal = np.cross(tangent, normal)
    angle_u = twist * np.arange(n_u) / n_u
    cu, su = np.cos(angle_u)[:, None], np.sin(angle_u)[:, None]
    normal, binormal = cu * normal + su * binormal, -su * normal + cu * binormal
    a = 2.0 * np.pi * np.arange(n_v) / n_v
    radius = radius_fn(a)                                   # (n_v,) cross-section radius
    d_radius = np.gradient(np.concatenate([radius[-1:], radius, radius[:1]]))[1:-1] / (
        2.0 * np.pi / n_v)
    ca, sa = np.cos(a), np.sin(a)
    radial = ca[None, :, None] * normal[:, None, :] + sa[None, :, None] * binormal[:, None, :]
    around = -sa[None, :, None] * normal[:, None, :] + ca[None, :, None] * binormal[:, None, :]
    p = centre[:, None, :] + radius[None, :, None] * radial
    # Normal of the cross-section curve r(a) (radial, around): r * radial - r' * around.
    n = radius[None, :, None] * radial - d_radius[None, :, None] * around
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    p = p.reshape(-1, 3)
    n = n.reshape(-1, 3)
    faces = _orient_outward(p, n, _grid_faces(n_u, n_v, wrap_v=True))
    return Mesh(p, n, faces, name=name, closed=True)


def _torus(n_u: int = 192, n_v: int = 96) -> Mesh:
    t = 2.0 * np.pi * np.arange(n_u) / n_u
    centre = np.stack([np.cos(t), np.zeros_like(t), np.sin(t)], -1)
    return _tube(centre, np.array([0.0, 1.0, 0.0]), lambda a: np.full_like(a, 0.4), n_v, "torus")


def _knot(n_u: int = 320, n_v: int = 64) -> Mesh:
    t = 2.0 * np.pi * np.arange(n_u) / n_u
    p_, q_ = 2, 3
    r = 1.0 + 0.45 * np.cos(q_ * t)
    centre = np.stack([r * np.cos(p_ * t), 0.45 * np.sin(q_ * t) * 1.6, r * np.sin(p_ * t)], -1)
    return _tube(centre, np.array([0.0, 1.0, 0.0]),
                 lambda a: 0.28 * (1.0 + 0.08 * np.cos(6.0 * a)), n_v, "knot")


#: name -> generator of the built-in meshes (`builtin:NAME`).
BUILTINS = {"sphere": _sphere, "torus": _torus, "knot": _knot}


def builtin_mesh(name: str) -> Mesh:
    """One of the generated meshes in `BUILTINS`, by name.

    Parameters
    ----------
    name : "sphere", "torus" or "knot" (without the ``builtin:`` prefix).

    Returns
    -------
    Mesh : generated afresh, closed, with exact or analytic normals.

    Raises
    ------
    UsageError
        For another name (the message lists the built-ins).

    Examples
    --------
    >>> builtin_mesh("knot").triangle_count
    40960
    """
    if name not in BUILTINS:
        raise UsageError(f"unknown built-in mesh {name!r}; choose one of "
                         f"{', '.join('builtin:' + k for k in BUILTINS)}")
    return BUILTINS[name]()


# -- files -----------------------------------------------------------------------------------

def load_mesh(source: str | os.PathLike) -> Mesh:
    """A mesh from `builtin:NAME` or a file (OBJ, PLY, STL, glTF, GLB, OFF) read by trimesh.

    Scenes (glTF) are flattened with their node transforms. Normals come from the file where it
    has them, else trimesh's area-weighted vertex normals (an STL's triangles are first joined at
    shared vertices, so it is shaded smooth). Vertex colours and a base-colour
    texture (with uv) are kept as albedo, decoded from sRGB to linear.

    Parameters
    ----------
    source : ``builtin:NAME`` or a path with one of MESH_EXTENSIONS.

    Returns
    -------
    Mesh : in the file's own units and placement (see `Mesh.normalized`).

    Raises
    ------
    InputError
        For a missing, unsupported, corrupt or empty file, or without trimesh installed.
    UsageError
        For an unknown ``builtin:`` name.
    """
    text = os.fspath(source)
    if text.startswith("builtin:"):
        return builtin_mesh(text.split(":", 1)[1])
    path = Path(text)
    if not path.exists():
        raise InputError(f"{path}: no such mesh file (or use builtin:"
                         f"{'|builtin:'.join(BUILTINS)})")
    if not path.is_file():
        raise InputError(f"{path}: not a file")
    ext = path.suffix.lower()
    if ext not in MESH_EXTENSIONS:
        raise InputError(f"{path}: unsupported mesh type {ext or '(none)'!r}; expected one of "
                         f"{', '.join(MESH_EXTENSIONS)}")
    try:
        import trimesh
    except ImportError:  # pragma: no cover - trimesh is in the gl extra
        raise InputError("loading mesh files needs trimesh: pip install 'camlight[gl]'") from None
    if ext == ".stl":
        _check_stl(path)
    try:
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many kinds for a corrupt file
        raise InputError(f"{path}: not a readable mesh ({type(exc).__name__}: {exc})") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise InputError(f"{path}: contains no triangles")
    if ext == ".stl":  # STL stores each triangle on its own: share vertices for smooth normals
        loaded.merge_vertices()
    return _from_trimesh(loaded, path.stem)


def _check_stl(path: Path) -> None:
    """A binary STL holds 84 + 50 n bytes for the n triangles its header states; one that does
    not, and is no ASCII STL either ("solid ..."), is refused here with what is wrong (trimesh
    would try it as text and fail on a missing text-encoding module)."""
    import struct

    size = path.stat().st_size
    with open(path, "rb") as f:
        head = f.read(84)
    if len(head) == 84:
        (count,) = struct.unpack("<I", head[80:84])
        if size == 84 + 50 * count:
            return
    else:
        count = None
    if head[:5].lower() == b"solid" and b"\0" not in head[:80]:
        return  # ASCII STL
    if count is None:
        raise InputError(f"{path}: not an STL file ({size} bytes, less than a binary STL's "
                         "header)")
    raise InputError(f"{path}: a binary STL whose header states {count} triangles "
                     f"({84 + 50 * count} bytes) but the file holds {size} bytes: truncated or "
                     "corrupt")


def _from_trimesh(tm, name: str) -> Mesh:
    positions = np.asarray(tm.vertices, dtype=np.float64)
    normals = np.asarray(tm.vertex_normals, dtype=np.float64)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.where(length > 0, normals / np.maximum(length, 1e-30), [0.0, 0.0, 1.0])
    colours = uv = texture = None
    visual = tm.visual
    kind = getattr(visual, "kind", None)
    if kind == "vertex":
        rgba = np.asarray(visual.vertex_colors, dtype=np.float32)[:, :3] / 255.0
        colours = srgb_to_linear(rgba)
    elif kind == "texture" and getattr(visual, "uv", None) is not None:
        image = _material_image(visual.material)
        if image is not None and len(visual.uv) == len(positions):
            uv = np.asarray(visual.uv, dtype=np.float32)
            texture = srgb_to_linear(np.asarray(image.convert("RGB"), dtype=np.float32) / 255.0)
    try:
        closed = bool(tm.is_watertight and tm.is_winding_consistent and tm.volume > 0)
    except Exception:  # degenerate geometry: treat as open, draw both sides
        closed = False
    return Mesh(positions, normals, np.asarray(tm.faces), colours=colours, uv=uv,
                texture=texture, name=name, closed=closed)


def _material_image(material):
    for attr in ("baseColorTexture", "image"):
        image = getattr(material, attr, None)
        if image is not None:
            return image
    return None
