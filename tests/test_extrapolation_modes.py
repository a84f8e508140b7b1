"""camlight's own extrapolation modes (elevation, prior): white furnace, the structure they
promise, left-right equivariance, leave-one-out, and the paper's modes left as they were."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from camlight import evaluation as ev
from camlight.capture import default_webcam, simulate_webcam
from camlight.envmap import EnvMap
from camlight.io import read_hdr_image
from camlight.extrapolation import (ELEVATION_BINS, FEATURES, Extrapolation, LightingPrior,
                                    elevation_profile, frame_features, parse_extrapolation,
                                    shipped_prior)
from camlight.pipeline import Pipeline, Settings
from camlight.projections import get_projection

from conftest import TEST_DATA
from tolerances import F32_ATOL, F32_CHAIN_RTOL, F32_LONG_RTOL

M, N = 300, 32
ENVMAPS = TEST_DATA / "envmaps"
FILTER = None


def _filter():
    global FILTER
    if FILTER is None:
        FILTER = ev.ExactFilter(N, 32.0, angular_size=M, block=3)
    return FILTER


def _seen(angular_rgb):
    """The webcam's known mask on an M x M angular map, and the map with the unseen zeroed."""
    pipe = Pipeline(default_webcam(), Settings(angular_size=M, output_size=N, samples=1))
    known = pipe.known
    out = angular_rgb.copy()
    out[~known] = 0.0
    return out, known


def _final(mode, angular_rgb, known, **kw):
    res = _filter().filter(angular_rgb, known)
    return Extrapolation(mode, **kw).apply(res, angular_rgb, known)


def test_parse_and_registry():
    assert str(parse_extrapolation("elevation")) == "elevation"
    assert parse_extrapolation("prior").mode == "prior"
    assert not parse_extrapolation("prior").prefill
    with pytest.raises(ValueError, match="elevation"):
        parse_extrapolation("sideways")


def test_elevation_white_furnace_and_profile():
    const = np.full((M, M, 3), 0.4, np.float32)
    ang, known = _seen(const)
    d, g = _final("elevation", ang, known)
    valid = get_projection("angular").pixel_directions(N, N)[1]
    assert np.allclose(d[valid], 0.4, rtol=F32_LONG_RTOL)
    assert np.allclose(g[valid], 0.4, rtol=F32_LONG_RTOL)
    # a sky that depends on elevation only: bins inside the frame are read back, bins above and
    # below repeat the highest and lowest seen ones
    dirs = get_projection("angular").pixel_directions(M, M)[0]
    sky = np.repeat((1.0 + dirs[..., 1:2]), 3, axis=-1).astype(np.float32)
    ang, known = _seen(sky)
    profile = elevation_profile(ang, known)[:, 0]
    centres = -90 + (np.arange(ELEVATION_BINS) + 0.5) * 180 / ELEVATION_BINS
    inside = np.abs(centres) < 20
    # each elevation bin averages its band of the sky
    assert np.allclose(profile[inside], 1 + np.sin(np.radians(centres[inside])), atol=0.03)
    # the frame's corners reach about +-24 degrees: above and below, the extreme seen bins
    assert np.all(profile[centres > 30] == profile.max()) and profile.max() > 1.35
    assert np.all(profile[centres < -30] == profile.min()) and profile.min() < 0.65
    d, _ = _final("elevation", ang, known)
    out_dirs = get_projection("angular").pixel_directions(N, N)[0]
    up = valid & (out_dirs[..., 1] > 0.9)
    down = valid & (out_dirs[..., 1] < -0.9)
    assert d[up, 0].mean() > 1.2 > 0.8 > d[down, 0].mean()


def test_frame_features_do_not_depend_on_the_scale():
    rng = np.random.default_rng(3)
    img = rng.uniform(0.0, 1.0, (M, M, 3)).astype(np.float32)
    ang, known = _seen(img)
    mu, mean_rgb, f = frame_features(ang, known)
    mu2, _, f2 = frame_features(4.0 * ang, known)
    assert mu2 == pytest.approx(4 * mu, rel=F32_CHAIN_RTOL)
    assert np.allclose(f, f2, atol=F32_ATOL) and f[0] == 1.0


def _mirror(img):
    """Left-right mirror of an angular map (x -> -x is a column flip)."""
    return np.ascontiguousarray(img[:, ::-1])


def test_prior_is_left_right_equivariant_and_loo_refits():
    prior = shipped_prior()
    assert len(prior.names) >= 2 and prior.weights.shape == (9, len(FEATURES))
    rng = np.random.default_rng(4)
    dirs = get_projection("angular").pixel_directions(M, M)[0]
    lamp = (dirs @ np.array([0.3, 0.2, 0.93]) > 0.98)[..., None] * 20.0
    img = (0.2 + 0.05 * rng.uniform(size=(M, M, 3)) + lamp).astype(np.float32)
    ang, known = _seen(img)
    d, g = _final("prior", ang, known)
    ang_m, known_m = _mirror(ang), _mirror(known)
    d_m, g_m = _final("prior", ang_m, known_m)
    # own tolerance: left-right equivariance of the prior's maps, to 2 % (and 1e-3 of the peak)
    assert np.allclose(_mirror(d_m), d, rtol=0.02,  # own tolerance: as above
                       atol=1e-3 * d.max())
    # the lamp at +x: the predicted fill lights +x more than -x
    valid = get_projection("angular").pixel_directions(N, N)[1]
    assert np.all(d[valid] >= 0)
    out_dirs = get_projection("angular").pixel_directions(N, N)[0]
    assert d[valid & (out_dirs[..., 0] > 0.9)].mean() > d[valid & (out_dirs[..., 0] < -0.9)].mean()
    # leave-one-out equals solving the normal equations of the others
    loo = prior.without(0)
    keep = prior.stats["panorama"] != 0
    ref = LightingPrior.solve({k: v[keep] for k, v in prior.stats.items()}, prior.ridge,
                              prior.iters)
    assert np.allclose(loo.weights, ref.weights) and prior.names[0] not in loo.names
    assert not np.allclose(loo.weights, prior.weights)


def test_prior_rows_of_shipped_panoramas_are_scored_leave_one_out():
    files = [ENVMAPS / "pmndrs_lobby.exr"]
    res = ev.evaluate(files, yaws_rad=[0.0], configs=[ev.Config("prior"), ev.Config("border")],
                      settings=Settings(output_size=N, angular_size=M), truth_rows=32,
                      keep_maps=False)
    rows = {r["config"]: r for r in res.rows}
    assert rows["prior"]["prior_loo"] and not rows["border"]["prior_loo"]


def test_paper_modes_unchanged():
    """average, constant and border give what the paper's formula says (the new fields are
    inert for them)."""
    rng = np.random.default_rng(5)
    img = rng.uniform(0.0, 1.0, (M, M, 3)).astype(np.float32)
    ang, known = _seen(img)
    res = _filter().filter(ang, known)
    d, _ = Extrapolation("constant", {"rgb": (0.1, 0.2, 0.3)}).apply(res, ang, known)
    a = res.alpha_diffuse[..., None]
    valid = get_projection("angular").pixel_directions(N, N)[1]
    expect = (1 - a) * res.p_diffuse + a * np.array([0.1, 0.2, 0.3], np.float32)
    assert np.allclose(d[valid], expect[valid], atol=F32_ATOL)
    d, _ = Extrapolation("average").apply(res, ang, known)
    expect = (1 - a) * res.p_diffuse + a * res.centre_p
    assert np.allclose(d[valid], expect[valid], atol=F32_ATOL)
    assert Extrapolation("border").prefill and not Extrapolation("elevation").prefill


@pytest.mark.parametrize("mode", ["elevation", "prior"])
def test_directional_modes_live_in_the_pipeline(mode):
    """Pipeline.process (the fast filter, the live path) gives the maps of Extrapolation.apply on
    the evaluation's exact filter: P, alpha and X(d) agree."""
    pano = EnvMap(read_hdr_image(ENVMAPS / "pmndrs_lobby.exr"), "latlong")
    cam = default_webcam()
    frame = simulate_webcam(pano, cam, yaw_rad=0.5)
    settings = Settings(angular_size=M, output_size=N, extrapolation=Extrapolation(mode))
    live = Pipeline(cam, settings).process(frame.linear)
    ref_pipe = Pipeline(cam, replace(settings, filter="montecarlo", samples=1))
    angular, known = ref_pipe.angular_map(frame.linear)
    d, g = Extrapolation(mode).apply(_filter().filter(angular, known), angular, known)
    valid = get_projection("angular").pixel_directions(N, N)[1]
    assert np.max(np.abs(live.diffuse - d)[valid]) < 0.01 * d.max()
    assert np.max(np.abs(live.glossy - g)[valid]) < 0.03 * g.max()


def test_the_mode_names_are_the_registrys():
    """EXTRAPOLATIONS is the fills camlight registers (derived), the ExtrapolationName Literal
    (which cannot be derived) is the same names in the same order, and the command line's help
    lists them from the registry too."""
    from typing import get_args

    from camlight.cli._common import extrapolation_choices
    from camlight.extrapolation import EXTRAPOLATIONS, FILLS, ExtrapolationName

    shipped = tuple(n for n, cls in FILLS.items()
                    if cls.__module__.startswith("camlight.extrapolation."))
    assert get_args(ExtrapolationName) == EXTRAPOLATIONS == shipped
    assert extrapolation_choices().split(", ") == [
        f"{n}:{FILLS[n].parameter}" if FILLS[n].parameter else n for n in EXTRAPOLATIONS]
    assert "constant:R,G,B" in extrapolation_choices()
