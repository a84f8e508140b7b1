"""camlight.render.figures: the one module that draws pictures for a person.

It draws what the maths modules compute and none of them imports it; it needs no ``gl`` extra
(moderngl, glfw and trimesh are refused here, in a fresh interpreter); each picture has the
shape its docstring gives.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np

from camlight.projections import get_projection
from camlight.render import figures

#: the modules whose pictures figures draws: none of them may import it
MATHS = ("camlight.evaluation", "camlight.bracket_eval", "camlight.room.evaluation",
         "camlight.dataset", "camlight.combine", "camlight.lights")


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=120)


def test_figures_need_no_gl_extra():
    run = _run("""
        import sys
        class Refuse:
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in ("moderngl", "glfw", "trimesh"):
                    raise ImportError(f"{name} refused")
        sys.meta_path.insert(0, Refuse())
        import numpy as np
        from camlight.render.figures import spheres_picture
        maps = np.ones((8, 8, 3), np.float32)
        assert spheres_picture(maps, maps, 16).shape == (16, 32, 3)
    """)
    assert run.returncode == 0, run.stderr


def test_the_maths_modules_do_not_import_the_figures():
    run = _run(f"""
        import importlib, sys
        for name in {MATHS!r}:
            importlib.import_module(name)
        assert "camlight.render.figures" not in sys.modules
    """)
    assert run.returncode == 0, run.stderr


def _angular(rng, n: int) -> np.ndarray:
    _, valid = get_projection("angular").pixel_directions(n, n)
    return rng.gamma(2.0, 0.3, (n, n, 3)).astype(np.float32) * valid[..., None]


def test_panorama_figure_rows_and_columns(rng):
    n, cell = 16, 32
    maps = {"truth": (_angular(rng, n), _angular(rng, n)),
            "average": (_angular(rng, n), _angular(rng, n), rng.random((n, n)))}
    img = figures.panorama_figure(maps, ["average", "not there"], cell)
    assert img.dtype == np.uint8
    assert img.shape == (30 + 2 * cell, 150 + 6 * cell, 3)  # title, truth, one estimate


def test_preview_sheet_one_row_per_sample(rng):
    n, cell = 16, 40
    sample = {"meta": {"panorama": "p", "view": 0, "panorama_yaw_deg": 0.0, "pitch_deg": 0.0,
                       "roll_deg": 0.0, "fov_x_deg": 62.0, "key": 0.18, "noise_std": 0.0},
              "frame": np.zeros((30, 40, 3), np.uint8), "diffuse": _angular(rng, n),
              "glossy": _angular(rng, n), "alpha": np.zeros((n, n), np.float32)}
    img = figures.preview_sheet([sample, sample], cell)
    assert img.shape[0] == 24 + 2 * cell and img.dtype == np.uint8


def test_sweep_methods_figure_draws_a_bar_per_sweep_and_config():
    configs = {"prior": {"si_rmse_diffuse": 0.3, "si_rmse_glossy": 0.6, "light_angle_deg": 40},
               "room[loo]": {"si_rmse_diffuse": 0.08, "si_rmse_glossy": 0.2,
                             "light_angle_deg": 9},
               "room-true-rotations[loo]": {"si_rmse_diffuse": 0.07, "si_rmse_glossy": 0.19,
                                            "light_angle_deg": 7}}
    rows = [("prior", "single frame"), ("room[loo]", "room"), ("room[none]", "missing")]
    pic = figures.sweep_methods_figure({"LDR": {"configs": configs},
                                        "bracketed": {"configs": {"prior": configs["prior"]}}},
                                       rows, row_px=20, panel_px=200)
    assert pic.dtype == np.uint8 and pic.shape == (46 + 40 + 3 * 20, 300 + 3 * 230 + 10, 3)
    for colour, bars in (((70, 110, 190), 2), ((230, 130, 30), 1)):
        rows_with = {int(y) for y, x in zip(*np.nonzero((pic == colour).all(axis=-1)))
                     if 300 < x < 300 + 200}
        # LDR: the prior's and the room's bar in the first panel; bracketed: the prior's only
        spans = (np.diff(sorted(rows_with)) > 1).sum() + 1 if rows_with else 0
        assert spans == bars


def test_camera_effects_figure_puts_frames_side_by_side(rng):
    from camlight.render.figures import camera_effects_figure
    a = rng.integers(0, 256, (30, 40, 3), dtype=np.uint8)
    b = np.zeros_like(a)
    pic = camera_effects_figure([("perfect", a), ("realistic", b)], width=80)
    assert pic.dtype == np.uint8 and pic.shape == (60, 80 + 2 + 80, 3)
    # the frames are enlarged by whole pixels (nearest): a frame's pixel is a 2 x 2 block
    assert np.array_equal(pic[40:, :80], np.repeat(np.repeat(a, 2, 0), 2, 1)[40:])
    assert np.all(pic[40:, 82:] == 0)


def test_response_curves_figure_draws_each_curve_where_it_lies():
    """A straight line g(z) = z / 255 in red runs along the linear panel's diagonal: at code
    128 the red pixels sit half way up the plot; the legend names the labelled curves only."""
    from camlight.render.figures import response_curves_figure
    line = np.arange(256) / 255.0
    pic = response_curves_figure([("line", line, (255, 0, 0), 2), ("", line ** 2, (0, 0, 255), 1)],
                                 width=900, height=420)
    assert pic.dtype == np.uint8 and pic.shape == (420, 900, 3)
    red = (pic[..., 0] > 200) & (pic[..., 1] < 80) & (pic[..., 2] < 80)
    x = 60 + round(128 / 255 * (450 - 60 - 15))  # the linear panel's code 128
    rows = np.flatnonzero(red[:350, x])
    assert rows.size and abs(rows.mean() - (30 + (1 - 128 / 255) * (420 - 30 - 70))) < 3
    blue = (pic[..., 2] > 200) & (pic[..., 0] < 80)
    assert blue[:360].any() and not blue[380:].any()  # drawn, but no legend entry
