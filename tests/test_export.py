"""Engine exports: GL cube faces against the reference vectors, --flip-x, the cross, SH forms
against direct integration, the GGX mip chain against brute force, and `camlight export`."""

from __future__ import annotations

import ast
import json
import math
import shutil
from pathlib import Path

import numpy as np

import pytest

from camlight import export as ex
from camlight.cli import main
from camlight.envmap import EnvMap
from camlight.io import read_hdr_image, write_hdr_image
from camlight.projections import FACE_NAMES, get_projection
from camlight.sh import sh_project_envmap

from conftest import APARTMENT, TEST_DATA
from tolerances import ENERGY_RTOL, F32_CHAIN_RTOL, REFERENCE_RTOL

ROOT = Path(__file__).resolve().parents[1]

#: ARCore's Environmental HDR sample (hello_ar_java, `sphericalHarmonicFactors`), typed in as
#: published: ambient coefficient * factor = what its shader sums with the polynomials
ARCORE_SAMPLE_FACTORS = np.array([0.282095, -0.325735, 0.325735, -0.325735, 0.273137,
                                  -0.273137, 0.078848, -0.273137, 0.136569])


def linear_radiance(dirs):
    """L(w) = (1 + x / 2, 1 + y / 2, 1 + z / 2): every component tells the direction apart."""
    return (1.0 + 0.5 * np.asarray(dirs)).astype(np.float32)


def band_limited_radiance(dirs):
    """Positive radiance made only of SH bands 0..2, so SH reconstructs it exactly."""
    x, y, z = (np.asarray(dirs)[..., i] for i in range(3))
    r = 1 + 0.5 * x + 0.3 * x * y
    g = 1 + 0.4 * y + 0.2 * (3 * z * z - 1)
    b = 1 + 0.3 * z + 0.25 * (x * x - y * y) + 0.2 * y * z
    return np.stack([r, g, b], axis=-1).astype(np.float32)


def analytic_map(fn, height=256) -> EnvMap:
    dirs, _ = get_projection("latlong").pixel_directions(height, 2 * height)
    return EnvMap(fn(dirs))


@pytest.fixture(scope="module")
def linear_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("export") / "linear.exr"
    write_hdr_image(path, analytic_map(linear_radiance).data)
    return path


@pytest.fixture(scope="module")
def vectors():
    return json.loads((TEST_DATA / "conventions_vectors.json").read_text())


# -- cube faces -------------------------------------------------------------------------------

@pytest.mark.parametrize("flip", [False, True], ids=["gl", "flip-x"])
def test_exported_faces_follow_the_gl_table(linear_file, tmp_path, vectors, flip):
    """Each written face file, at the reference vectors' (row, col), holds L of their direction
    (DESIGN.md's GL table, computed independently); with --flip-x it holds L(-x, y, z)."""
    out = tmp_path / "faces"
    args = ["export", str(linear_file), "--format", "cube-faces", "--out", str(out),
            "--size", "64"] + (["--flip-x"] if flip else [])
    assert main(args) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [f"{n}.exr" for n in FACE_NAMES] + ["manifest.json"])
    faces = {name: read_hdr_image(out / f"{name}.exr") for name in FACE_NAMES}
    entries = [e for e in vectors["cube_gl"] if e["size"] == 64]
    assert len(entries) >= 18
    for e in entries:
        d = np.array(e["direction"])
        if flip:
            d = d * [-1, 1, 1]
        # the analytic map's pixels, resampled onto the face
        np.testing.assert_allclose(faces[e["face"]][e["row"], e["col"]], linear_radiance(d),
                                   atol=2e-3, err_msg=str(e))


def test_hdr_faces_and_manifest(linear_file, tmp_path):
    out = tmp_path / "hdr"
    assert main(["export", str(linear_file), "--format", "cube-faces", "--out", str(out),
                 "--size", "16", "--ext", "hdr"]) == 0
    px = read_hdr_image(out / "px.hdr")
    assert px.shape == (16, 16, 3)
    assert px[8, 8, 0] > 1.4  # +X face centre: 1 + x / 2 ~ 1.5 (RGBE keeps ~1 %)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["faces"] == list(FACE_NAMES) and manifest["size"] == 16


@pytest.mark.parametrize("projection,size", [("latlong", 32), ("angular", 48), ("cube", 16),
                                             ("mirrorball", 40)])
def test_flip_x_is_an_exact_mirror(projection, size, rng):
    proj = get_projection(projection)
    h, w = proj.shape_for(size)
    envmap = EnvMap(rng.random((h, w, 3)).astype(np.float32), projection)
    flipped = ex.flip_x(envmap)
    dirs, valid = envmap.directions()

    def pixel_of(d):
        uv = proj.direction_to_uv(d)
        return (np.clip((uv[..., 1] * h).astype(int), 0, h - 1),
                np.clip((uv[..., 0] * w).astype(int), 0, w - 1))

    # the mirror ball's rim pixels whose centre lies outside the disk take the direction of
    # the nearest rim point, which may read back in a neighbour: compare the others
    r_self, c_self = pixel_of(dirs)
    rr, cc = np.indices((h, w))
    valid &= (r_self == rr) & (c_self == cc)
    rows, cols = pixel_of(dirs[valid] * [-1, 1, 1])
    np.testing.assert_array_equal(flipped.data[valid], envmap.data[rows, cols])


def test_cross_layout_seams_and_round_trip():
    envmap = analytic_map(linear_radiance, 128)
    faces = ex.cube_faces(envmap, 32)
    cross = ex.faces_to_cross(faces)
    assert cross.shape == (96, 128, 3)
    n = 32
    for name, (r, c) in ex.CROSS_CELLS.items():
        np.testing.assert_array_equal(cross[r * n:(r + 1) * n, c * n:(c + 1) * n], faces[name])
    assert np.all(cross[:n, :n] == 0)  # empty cells are black
    # the cross is continuous across every seam: neighbours differ by about one texel's step
    step = 0.5 * (math.pi / 2) / n
    for r0, c0, r1, c1 in [(n + 5, 2 * n - 1, n + 5, 2 * n), (n + 5, n - 1, n + 5, n),
                           (n + 5, 3 * n - 1, n + 5, 3 * n), (n - 1, n + 5, n, n + 5),
                           (2 * n - 1, n + 5, 2 * n, n + 5)]:
        assert np.abs(cross[r0, c0] - cross[r1, c1]).max() < 2 * step
    back = ex.cross_to_faces(cross)
    for name in FACE_NAMES:
        np.testing.assert_array_equal(back[name], faces[name])


def test_cross_file_loads_back_as_a_cube(linear_file, tmp_path):
    from camlight.combine import load_envmap

    out = tmp_path / "cross.exr"
    assert main(["export", str(linear_file), "--format", "cross", "--out", str(out),
                 "--size", "16"]) == 0
    cube = load_envmap(out)
    assert cube.projection == "cube" and cube.shape == (96, 16)
    d = np.array([[0.3, -0.2, 0.9]]) / np.linalg.norm([0.3, -0.2, 0.9])
    np.testing.assert_allclose(cube.sample(d), linear_radiance(d), atol=0.01)  # a 16 px cube


# -- spherical harmonics ------------------------------------------------------------------------

def direct_diffuse(envmap: EnvMap, normals) -> np.ndarray:
    """D(n) = 1/pi int L(w) max(0, n.w) dw, summed over every pixel."""
    dirs, _ = envmap.directions()
    w = envmap.solid_angles()
    cos = np.maximum(np.einsum("hwc,nc->nhw", dirs, normals), 0.0)
    return np.einsum("nhw,hw,hwc->nc", cos, w, envmap.data.astype(np.float64)) / math.pi


def threejs_irradiance(coeffs, n):
    """three.js `shGetIrradianceAt` (lights_pars_begin.glsl), constants as it types them."""
    x, y, z = n[..., 0:1], n[..., 1:2], n[..., 2:3]
    c = coeffs
    return (c[0] * 0.886227 + c[1] * 2.0 * 0.511664 * y + c[2] * 2.0 * 0.511664 * z
            + c[3] * 2.0 * 0.511664 * x + c[4] * 2.0 * 0.429043 * x * y
            + c[5] * 2.0 * 0.429043 * y * z + c[6] * (0.743125 * z * z - 0.247708)
            + c[7] * 2.0 * 0.429043 * x * z + c[8] * 0.429043 * (x * x - y * y))


def test_sh_forms_against_direct_integration(rng):
    envmap = analytic_map(band_limited_radiance, 128)
    forms = ex.sh_forms(sh_project_envmap(envmap))
    normals = rng.normal(size=(40, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    reference = direct_diffuse(envmap, normals)
    # below, 2e-4: the shaders' six-digit constants and the SH projection's quadrature of the
    # 128 px map, against the direct sum over its pixels
    # three.js: radiance coefficients; its shader gives irradiance E = pi D
    np.testing.assert_allclose(threejs_irradiance(forms["threejs"], normals) / math.pi,
                               reference, rtol=2e-4)
    # and they reconstruct the (band-limited) radiance itself
    from camlight.sh import sh_evaluate
    np.testing.assert_allclose(sh_evaluate(forms["threejs"], normals),
                               band_limited_radiance(normals), rtol=2e-4)
    # Filament's pre-scaled form: D(n) = sum_k F_k p_k(n), nothing else
    np.testing.assert_allclose(ex.sh_polynomials(normals) @ forms["filament"], reference,
                               rtol=2e-4)
    # ARCore's sample multiplies its raw ambient coefficients by its factors to get the same
    np.testing.assert_allclose(forms["arcore_raw"] * ARCORE_SAMPLE_FACTORS[:, None],
                               forms["filament"], rtol=REFERENCE_RTOL)  # its factors have 6 digits


def test_sh_white_furnace():
    # (pixel-centre quadrature of the 256-row lat-long leaves ~3e-6 in the band-2 terms)
    forms = ex.sh_forms(sh_project_envmap(EnvMap(np.full((256, 512, 3), 0.5, np.float32))))
    assert forms["threejs"][0, 0] == pytest.approx(2 * math.sqrt(math.pi) * 0.5, rel=F32_CHAIN_RTOL)
    # a constant L0 reflects D = L0: the pre-scaled L00 is L0 itself
    assert forms["filament"][0, 0] == pytest.approx(0.5, rel=F32_CHAIN_RTOL)
    assert np.abs(forms["filament"][1:]).max() < 1e-5


def test_sh_json_file(linear_file, tmp_path):
    out = tmp_path / "sh.json"
    assert main(["export", str(linear_file), "--format", "sh-json", "--out", str(out),
                 "--preview", str(tmp_path / "sh.png")]) == 0
    doc = json.loads(out.read_text())
    for form in ("threejs", "filament", "arcore_raw"):
        assert np.asarray(doc[form]["coefficients"]).shape == (9, 3)
        assert len(doc[form]["flat"]) == 27
    # L(w) = 1 + w / 2: D(+x) = 1 + (1/2)(2/3) = 4/3 in red (cosine-weighted mean of x is 2/3)
    d = ex.sh_polynomials(np.array([1.0, 0, 0])) @ np.asarray(doc["filament"]["coefficients"])
    assert d[0] == pytest.approx(1 + 1 / 3, rel=1e-3)
    assert (tmp_path / "sh.png").is_file()


# -- GGX mips -----------------------------------------------------------------------------------

def test_ggx_roughness_table():
    assert ex.ggx_roughness(5) == [(0.0, 0.0), (0.25, 0.0625), (0.5, 0.25), (0.75, 0.5625),
                                   (1.0, 1.0)]


def test_ggx_white_furnace():
    mips = ex.ggx_prefilter(EnvMap(np.full((32, 64, 3), 0.7, np.float32)), 32, samples=32)
    assert [m.shape[1] for m in mips] == [32, 16, 8, 4]
    for level in mips:
        np.testing.assert_allclose(level.data, 0.7, rtol=F32_CHAIN_RTOL)


def test_ggx_levels_match_brute_force(rng):
    """Every level against the GGX integral summed over every pixel of the source lat-long."""
    envmap = EnvMap(read_hdr_image(APARTMENT))
    size = 64
    mips = ex.ggx_prefilter(envmap, size, samples=256)
    rough = ex.ggx_roughness(len(mips))
    dirs, _ = envmap.directions()
    omega = envmap.solid_angles()
    np.testing.assert_array_equal(mips[0].data, envmap.convert("cube", size).data)
    for k in range(1, len(mips)):
        alpha = rough[k][1]
        level_dirs, _ = mips[k].directions()
        flat_dirs = level_dirs.reshape(-1, 3)
        flat = mips[k].data.reshape(-1, 3)
        picks = rng.choice(len(flat), 24, replace=False)
        errors = []
        for i in picks:
            n = flat_dirs[i]
            cos_l = dirs @ n
            h = dirs + n
            h /= np.linalg.norm(h, axis=-1, keepdims=True)
            w = ex.ggx_d(h @ n, alpha) * np.maximum(cos_l, 0) * omega
            ref = np.einsum("hw,hwc->c", w, envmap.data) / w.sum()
            errors.append(np.abs(flat[i] - ref) / np.maximum(ref, 1e-3))
        errors = np.array(errors)
        # exact levels within ~1 %; the importance-sampled level within 5 % (mean 1 %)
        assert errors.max() < 0.05, (k, errors.max())
        assert errors.mean() < 0.01, (k, errors.mean())


def test_ggx_cli_folder(linear_file, tmp_path):
    out = tmp_path / "ggx"
    assert main(["export", str(linear_file), "--format", "ggx-mips", "--out", str(out),
                 "--size", "16", "--levels", "3", "--preview", str(tmp_path / "g.png")]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert [lv["size"] for lv in manifest["levels"]] == [16, 8, 4]
    assert [lv["roughness"] for lv in manifest["levels"]] == [0.0, 0.5, 1.0]
    for k in range(3):
        for name in FACE_NAMES:
            assert read_hdr_image(out / f"m{k}_{name}.exr").shape == (16 >> k, 16 >> k, 3)
    # the roughest level of a linear map still increases toward +x on the +X face
    px = read_hdr_image(out / "m2_px.exr")
    nx = read_hdr_image(out / "m2_nx.exr")
    assert px[..., 0].mean() > nx[..., 0].mean() + 0.2


# -- the command: formats and bad input ---------------------------------------------------------

def test_latlong_and_angular_exports_keep_energy(linear_file, tmp_path):
    source = EnvMap(read_hdr_image(linear_file))
    for fmt, size in (("angular", 128), ("latlong", 64)):
        out = tmp_path / f"{fmt}.exr"
        assert main(["export", str(linear_file), "--format", fmt, "--out", str(out),
                     "--size", str(size)]) == 0
        data = read_hdr_image(out)
        envmap = EnvMap(data, fmt)
        np.testing.assert_allclose(envmap.energy(), source.energy(), rtol=ENERGY_RTOL)


def test_bad_export_arguments_write_nothing(linear_file, tmp_path, capsys):
    cases = [
        ["--format", "cross", "--out", str(tmp_path / "a.json")],
        ["--format", "sh-json", "--out", str(tmp_path / "b.exr")],
        ["--format", "ggx-mips", "--out", str(tmp_path / "c"), "--size", "24"],
        ["--format", "ggx-mips", "--out", str(tmp_path / "d"), "--size", "16", "--levels",
         "9"],
        ["--format", "latlong", "--out", str(tmp_path / "e.exr"), "--projection", "cube"],
    ]
    for extra in cases:
        capsys.readouterr()
        rc = main(["export", str(linear_file)] + extra)
        assert rc in (1, 2), extra
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "error" in err, err
    assert main(["export", str(tmp_path / "none.exr"), "--format", "latlong", "--out",
                 str(tmp_path / "f.exr")]) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_write_directory_is_all_or_nothing(tmp_path):
    manifest = '{"generator": "camlight export"}'
    out = tmp_path / "faces"
    ex.write_directory(out, lambda d: ((d / "manifest.json").write_text(manifest),
                                       (d / "m0_px.exr").write_text("a")))

    def fail(d):
        (d / "m0_px.exr").write_text("half")
        raise RuntimeError("disk full")
    with pytest.raises(RuntimeError):
        ex.write_directory(out, fail)
    assert sorted(p.name for p in out.iterdir()) == ["m0_px.exr", "manifest.json"]
    assert (out / "m0_px.exr").read_text() == "a"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["faces"]  # no temporary left

    def fill(d):
        (d / "manifest.json").write_text(manifest)
        (d / "px.exr").write_text("new")
    ex.write_directory(out, fill)  # an earlier export: its files the new one lacks go
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "px.exr"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["faces"]
    # a folder of someone's other files is never touched, not even with a manifest.json
    for extra in ({"keep.jpg": "x"}, {"manifest.json": '{"project": 1}', "keep.jpg": "x"},
                  {"manifest.json": manifest, "keep.jpg": "x"}):
        other = tmp_path / "project"
        shutil.rmtree(other, ignore_errors=True)
        other.mkdir()
        for name, text in extra.items():
            (other / name).write_text(text)
        with pytest.raises(ValueError, match="other files|did not write"):
            ex.write_directory(other, lambda d: (d / "px.exr").write_text("x"))
        assert {p.name: p.read_text() for p in other.iterdir()} == extra


def test_write_directory_through_a_symlink_keeps_the_link(tmp_path):
    """--out LINK writes into the folder the link names (staged inside it: a mount point or a
    link to another disk works), and the link stays a link."""
    target = tmp_path / "disk" / "faces"
    target.mkdir(parents=True)
    link = tmp_path / "faces"
    link.symlink_to(target)
    ex.write_directory(link, lambda d: (d / "manifest.json").write_text(
        '{"generator": "camlight export"}'))
    assert link.is_symlink() and (target / "manifest.json").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["disk", "faces"]


def test_exported_faces_in_a_real_gl_cube_sampler(linear_file, tmp_path, vectors):
    """The written px..nz files uploaded as they are to a GL cube texture (moderngl, headless
    EGL) and sampled with the reference directions return L of those directions."""
    moderngl = pytest.importorskip("moderngl")
    try:
        ctx = moderngl.create_standalone_context(backend="egl")
    except Exception as exc:  # no EGL driver here: the numpy tests above still hold
        pytest.skip(f"no headless GL context: {exc}")
    out = tmp_path / "faces"
    assert main(["export", str(linear_file), "--format", "cube-faces", "--out", str(out),
                 "--size", "32"]) == 0
    faces = b"".join(np.ascontiguousarray(read_hdr_image(out / f"{n}.exr")).tobytes()
                     for n in FACE_NAMES)
    tex = ctx.texture_cube((32, 32), 3, faces, dtype="f4")
    tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
    dirs = np.array([e["direction"] for e in vectors["cube_gl"]], dtype=np.float32)
    prog = ctx.program(
        vertex_shader="""#version 330
            in vec2 pos; void main() { gl_Position = vec4(pos, 0.0, 1.0); }""",
        fragment_shader=f"""#version 330
            uniform samplerCube env; uniform vec3 dirs[{len(dirs)}]; out vec4 colour;
            void main() {{ colour = vec4(texture(env, dirs[int(gl_FragCoord.x)]).rgb, 1.0); }}""")
    prog["dirs"].value = [tuple(d) for d in dirs]
    tex.use(0)
    prog["env"].value = 0
    vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], dtype="f4").tobytes())
    vao = ctx.simple_vertex_array(prog, vbo, "pos")
    fbo = ctx.framebuffer([ctx.renderbuffer((len(dirs), 1), 4, dtype="f4")])
    fbo.use()
    vao.render(moderngl.TRIANGLES)
    got = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype=np.float32).reshape(-1, 4)
    ctx.release()
    # the GPU's own sampling of the cube texture
    np.testing.assert_allclose(got[:, :3], linear_radiance(dirs), atol=5e-3)


def test_ggx_filament_roughness_mapping():
    """Filament's shaders look up lod = (L - 1) r (2 - r): the levels' r must satisfy it."""
    rough = ex.ggx_roughness(5, "filament")
    for k, (r, alpha) in enumerate(rough):
        assert r * (2 - r) == pytest.approx(k / 4)
        assert alpha == pytest.approx(r * r)
    with pytest.raises(ValueError, match="roughness mapping"):
        ex.ggx_roughness(5, "pmrem")


#: modules whose import would mean file I/O in the export maths
FILE_IO = {"camlight.io", "os", "pathlib", "json", "shutil", "tempfile", "struct", "io"}
#: file I/O the library offers its users beside its objects, which the export maths never
#: calls: EnvMap.write, EnvMap.read and the panorama loader (a local import of camlight.io
#: each); and the one function on the maths' path that imports os: envmap's compiled cube
#: pull, which reads CAMLIGHT_NO_NUMBA from the environment (numba keeps the compiled kernel
#: in its own cache; no export file is touched)
_USER_IO = {("camlight.envmap", "write"), ("camlight.envmap", "read"),
            ("camlight.envmap", "read_panorama"), ("camlight.envmap", "_compiled_pull")}


def _imports_of(module: str) -> set[str]:
    """The modules a camlight module's source imports (relative imports resolved; for
    ``from PKG import NAME``, PKG.NAME where that is a module of camlight)."""
    src = ROOT / "src" / Path(*module.split("."))
    path = src / "__init__.py" if src.is_dir() else src.with_suffix(".py")
    package = module if src.is_dir() else module.rpartition(".")[0]
    found = set()
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped = {id(n) for f in ast.walk(tree) if isinstance(f, ast.FunctionDef)
               and (module, f.name) in _USER_IO for n in ast.walk(f)}
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(parent + ([base] if base else []))
            found.add(base)
            for alias in node.names:
                name = f"{base}.{alias.name}"
                sub = ROOT / "src" / Path(*name.split("."))
                if sub.is_dir() or sub.with_suffix(".py").is_file():
                    found.add(name)
    return found


def test_the_export_maths_touches_no_file():
    """export.forms and every camlight module it imports, transitively, import no file I/O:
    the writers are export.files's (camlight's own package __init__, which Python runs first
    for any submodule, is not followed: it is the whole library's front door)."""
    seen, todo = set(), ["camlight.export.forms"]
    while todo:
        module = todo.pop()
        if module in seen:
            continue
        seen.add(module)
        for name in _imports_of(module):
            if name.split(".")[0] == "camlight" and name != "camlight":
                todo.append(name)
            else:
                seen.add(name)
    assert {"camlight.envmap", "camlight.sh", "camlight.projections.cube"} <= seen
    assert not seen & FILE_IO, sorted(seen & FILE_IO)
    assert {"camlight.io", "camlight.export.forms"} <= _imports_of("camlight.export.files")
