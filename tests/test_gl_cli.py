"""`camlight render`: real files in, a PNG out; bad input gives one line and no file."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

import camlight.cli as cli
from camlight.io import write_hdr_image

from gl_support import gl_context, lamp_maps
from tolerances import F32, F32_RTOL


@pytest.fixture(scope="module")
def gl():
    ctx = gl_context()
    ctx.release()


@pytest.fixture
def maps_dir(tmp_path):
    folder = tmp_path / "maps"
    diffuse, glossy = lamp_maps([1.0, 0.2, 0.3], ambient=0.05)
    write_hdr_image(folder / "diffuse.exr", diffuse)
    write_hdr_image(folder / "glossy.exr", glossy)
    return folder


def _run(capsys, *argv):
    code = cli.main(["render", *map(str, argv)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_render_writes_the_picture(gl, tmp_path, maps_dir, capsys):
    out = tmp_path / "pics" / "torus.png"
    code, stdout, err = _run(capsys, "--mesh", "builtin:torus", "--maps", maps_dir,
                             "--size", "160x120", "--yaw", "0", "--pitch", "0", "--out", out)
    assert code == 0, err
    assert "wrote" in err and stdout == ""       # a message: stderr, as every command
    image = cv2.imread(str(out))[..., ::-1]
    assert image.shape == (120, 160, 3)
    lum = image.astype(float).mean(axis=2)
    lum -= lum[0, 0]  # the background
    assert lum[:, 80:].mean() > 1.5 * lum[:, :80].mean()  # the lamp is at +x, the right


def test_render_writes_linear_radiance_as_exr(gl, tmp_path, maps_dir, capsys):
    """-o IMG.exr: the linear radiance the PNG is exposed and tone mapped from."""
    from camlight.io import read_hdr_image
    from camlight.render.gl import Material, Renderer
    from camlight.render.meshes import builtin_mesh

    out = tmp_path / "torus.exr"
    code, _, err = _run(capsys, "--mesh", "builtin:torus", "--maps", maps_dir, "--size",
                        "160x120", "--yaw", "0", "--pitch", "0", "--background", "0.25",
                        "--samples", "0", "-o", out)
    assert code == 0, err
    image = read_hdr_image(out)
    assert image.shape == (120, 160, 3) and image.dtype == np.float32
    np.testing.assert_allclose(image[0, 0], 0.25, rtol=F32_RTOL)   # the background, not exposed
    diffuse, glossy = read_hdr_image(maps_dir / "diffuse.exr"), read_hdr_image(maps_dir / "glossy.exr")
    with Renderer(160, 120) as r:
        r.set_mesh(builtin_mesh("torus"))
        r.set_maps(diffuse, glossy)
        expected, _ = r.render_linear(0.0, 0.0, material=Material((0.8,) * 3, (1.0,) * 3, 0.04),
                                      fov_y_rad=math.radians(30), background=(0.25,) * 3)
    np.testing.assert_allclose(image, expected, **F32)


def test_render_what_demo_writes(gl, tmp_path, capsys):
    """The maps folder that `camlight demo` (= convert on a simulated frame) writes renders."""
    folder = tmp_path / "demo"
    assert cli.main(["demo", "--out", str(folder), "--seed", "0", "--angular-size", "150",
                     "--samples", "8", "--size", "32"]) == 0
    out = tmp_path / "knot.png"
    code, _, err = _run(capsys, "--mesh", "builtin:knot", "--maps", folder, "--size", "128x96",
                        "--out", out)
    assert code == 0, err
    image = cv2.imread(str(out))
    assert image.shape == (96, 128, 3)
    assert image.std() > 10  # an object on the background, not a blank picture


def test_render_cube_projection_and_a_mesh_file(gl, tmp_path, maps_dir, capsys):
    trimesh = pytest.importorskip("trimesh")
    from camlight.render.meshes import builtin_mesh

    m = builtin_mesh("torus")
    path = tmp_path / "torus.glb"
    trimesh.Trimesh(m.positions, m.faces, process=False).export(path)
    pictures = []
    for projection in ("angular", "cube"):
        out = tmp_path / f"{projection}.png"
        code, _, err = _run(capsys, "--mesh", path, "--maps", maps_dir, "--size", "96x96",
                            "--projection", projection, "--samples", "0", "--out", out)
        assert code == 0, err
        pictures.append(cv2.imread(str(out)).astype(float))
    assert np.abs(pictures[0] - pictures[1]).mean() < 3.0


@pytest.mark.parametrize("case", ["missing mesh", "bad builtin", "missing maps", "no glossy",
                                  "bad size", "zero size", "bad exposure", "not png", "bad f0"])
def test_bad_input_one_line_nonzero_no_file(tmp_path, maps_dir, capsys, case):
    out = tmp_path / "out.png"
    args = {"--mesh": "builtin:sphere", "--maps": maps_dir, "--size": "32x32", "--out": out}
    extra = []
    if case == "missing mesh":
        args["--mesh"] = tmp_path / "nope.obj"
    elif case == "bad builtin":
        args["--mesh"] = "builtin:teapot"
    elif case == "missing maps":
        args["--maps"] = tmp_path / "nowhere"
    elif case == "no glossy":
        (maps_dir / "glossy.exr").unlink()
    elif case == "bad size":
        args["--size"] = "large"
    elif case == "zero size":
        args["--size"] = "0x10"
    elif case == "bad exposure":
        extra = ["--exposure", "-2"]
    elif case == "not png":
        args["--out"] = out = tmp_path / "out.jpg"
    elif case == "bad f0":
        extra = ["--f0", "1.5"]
    argv = [x for kv in args.items() for x in kv] + extra
    try:
        code, _, err = _run(capsys, *argv)
    except SystemExit as exc:  # argparse's usage errors
        code, err = exc.code, capsys.readouterr().err
    assert code != 0
    lines = [line for line in err.splitlines() if line.strip()]
    assert lines and "error" in lines[0] and "Traceback" not in err
    assert len(lines) <= 2  # the message (+ argparse's "see --help" hint)
    assert not out.exists()
    assert not list(tmp_path.glob("*.png")) and not list(tmp_path.glob(".out*"))
