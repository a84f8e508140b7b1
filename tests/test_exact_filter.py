"""The block-exact filter as a registered strategy (`--filter exact`): the same numbers whether
built for its map size or on its first map, its integrals against the per-pixel reference, and
the white furnace."""

from __future__ import annotations

import numpy as np
import pytest

from camlight.camera import Camera
from camlight.errors import InputError, UsageError
from camlight.filtering import FILTERS, ExactFilter, ReferenceFilter, make_filter
from camlight.pipeline import Pipeline, Settings

from tolerances import F32_CHAIN_ATOL, F32_CHAIN_RTOL


def _scene(m: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    angular = rng.uniform(0.0, 2.0, (m, m, 3)).astype(np.float32)
    known = np.zeros((m, m), np.float32)
    known[: m // 2] = 1.0  # the upper half of the angular map seen
    return angular, known


def test_registered_and_built_lazily_gives_the_same_bits_as_built_for_its_size():
    assert FILTERS["exact"] is ExactFilter
    angular, known = _scene(120)
    eager = ExactFilter(16, 32.0, angular_size=120).filter(angular, known)
    lazy = make_filter("exact", output_size=16, glossy_exponent=32.0).filter(angular, known)
    for field in ("p_diffuse", "alpha_diffuse", "p_glossy", "alpha_glossy"):
        np.testing.assert_array_equal(getattr(lazy, field), getattr(eager, field))


def test_against_the_per_pixel_reference_and_the_white_furnace():
    """On a smooth 600 x 600 map, half seen (a bright lobe toward +x+y and a gradient), the
    lobes agree with the reference's per-pixel quadrature to 0.5% (the stated bound of 5 x 5
    blocks of 600); a white, fully known map gives 1 and alpha 0 everywhere."""
    from camlight.projections import get_projection

    m = 600
    dirs, valid = get_projection("angular").pixel_directions(m, m)
    lobe = np.maximum(dirs @ np.array([0.6, 0.64, 0.48]), 0.0) ** 8
    angular = (0.2 + 0.1 * dirs[..., 1:2] + 3.0 * lobe[..., None] * [1.0, 0.8, 0.6])
    angular = (angular * valid[..., None]).astype(np.float32)
    known = (valid & (dirs[..., 1] > -0.2)).astype(np.float32)
    exact = ExactFilter(16, 32.0).filter(angular, known)
    ref = ReferenceFilter(16, glossy_exponent=32.0).filter(angular, known)
    for lobe_name in ("diffuse", "glossy"):  # 5e-3: the block rule's stated bound
        seen = getattr(ref, f"alpha_{lobe_name}") < 0.9
        np.testing.assert_allclose(getattr(exact, f"p_{lobe_name}")[seen],
                                   getattr(ref, f"p_{lobe_name}")[seen], rtol=5e-3)
        np.testing.assert_allclose(getattr(exact, f"alpha_{lobe_name}"),
                                   getattr(ref, f"alpha_{lobe_name}"), atol=5e-3)
    white = ExactFilter(16, 32.0).filter(np.ones((120, 120, 3), np.float32),
                                         np.ones((120, 120), np.float32))
    inside = np.linalg.norm(np.indices((16, 16)) - 7.5, axis=0) < 7
    np.testing.assert_allclose(white.p_diffuse[inside], 1.0, rtol=F32_CHAIN_RTOL)
    np.testing.assert_allclose(white.alpha_diffuse[inside], 0.0, atol=F32_CHAIN_ATOL)


def test_a_size_its_block_does_not_divide():
    """Refused, one line naming the parameter: built for that size at once, built lazily on
    its first map (a smaller block would multiply the weights' memory: 25 x at block 1)."""
    with pytest.raises(UsageError, match="multiple of 5, got 96") as built:
        ExactFilter(16, angular_size=96)
    assert built.value.param == "angular_size"
    with pytest.raises(UsageError, match="multiple of 5, got 96"):
        ExactFilter(16).filter(*_scene(96))
    with pytest.raises(UsageError, match="got 0"):
        ExactFilter(16, angular_size=0)
    four = ExactFilter(16, angular_size=96, block=4)
    assert four.filter(*_scene(96)).p_glossy.shape == (16, 16, 3)
    with pytest.raises(InputError, match="expected 96"):
        four.filter(*_scene(120))


def test_a_pipeline_names_it():
    """Settings(filter="exact") runs the frame through it (the same maps as passing the object)."""
    camera = Camera.from_degrees(80, 60, 62, 48)
    frame = np.random.default_rng(3).uniform(0, 1, (60, 80, 3)).astype(np.float32)
    settings = Settings(angular_size=120, output_size=16, filter="exact")
    named = Pipeline(camera, settings).process(frame)
    given = Pipeline(camera, settings, filter=ExactFilter(16, 32.0, 120)).process(frame)
    np.testing.assert_array_equal(named.diffuse, given.diffuse)
    np.testing.assert_array_equal(named.glossy, given.glossy)


def test_settings_refuse_a_size_the_exact_filter_cannot_read_before_any_work(tmp_path):
    """Settings(filter="exact") with a size 5 does not divide fails where it is made, so that
    the command line says so (naming its flag) before it writes anything."""
    from camlight.cli import main

    with pytest.raises(UsageError, match="multiple of 5, got 598"):
        Settings(filter="exact", angular_size=598)
    Settings(filter="exact", angular_size=600)
    frame = tmp_path / "frame.png"
    import cv2
    cv2.imwrite(str(frame), np.full((48, 64, 3), 128, np.uint8))
    out = tmp_path / "out"
    assert main(["live", "--source", str(frame), "--fov", "62x48", "--filter", "exact",
                 "--angular-size", "598", "--frames", "1", "-q", "-o", str(out)]) == 2
    assert not out.exists()


def test_blocks_of_one_pixel_are_the_per_pixel_reference_but_for_the_lobe_norm():
    """With b = 1 the block filter sums what the brute-force reference sums: the same P to
    float32 rounding. alpha differs by the quadrature's error in the lobe's total (the
    reference divides by the analytic norm, this filter by the pixels' own sum of the lobe):
    measured 8e-5 diffuse and 1.2e-3 glossy at 120 x 120, hence 2e-3 here."""
    angular, known = _scene(120)
    blocks = ExactFilter(16, 32.0, block=1).filter(angular, known)
    ref = ReferenceFilter(16, glossy_exponent=32.0).filter(angular, known)
    inside = np.linalg.norm(np.indices((16, 16)) - 7.5, axis=0) < 7
    for lobe_name in ("diffuse", "glossy"):
        seen = inside & (getattr(ref, f"alpha_{lobe_name}") < 0.9)
        np.testing.assert_allclose(getattr(blocks, f"p_{lobe_name}")[seen],
                                   getattr(ref, f"p_{lobe_name}")[seen], rtol=F32_CHAIN_RTOL)
        np.testing.assert_allclose(getattr(blocks, f"alpha_{lobe_name}"),
                                   getattr(ref, f"alpha_{lobe_name}"), atol=2e-3)


def test_every_registered_filter_says_what_it_computes_in_the_help(capsys):
    """--filter's help names each registered filter with its summary (the block filter's says
    it is exact over pixel blocks, the fast one's that it is noise-free: no two different
    things both called plainly exact)."""
    import re

    from camlight.cli import main

    with pytest.raises(SystemExit):
        main(["convert", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for name, cls in FILTERS.items():
        assert re.sub(r"\s", "", f"{name}: {cls.summary}") in re.sub(r"\s", "", text), name
    assert "over" in FILTERS["exact"].summary and "exact" not in FILTERS["fast"].summary
