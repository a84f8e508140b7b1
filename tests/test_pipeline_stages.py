"""The pipeline's one line (project -> filter -> fill -> blend + SH) and its plug points: the
fast filter's sample points feed the fills the very radiance the angular map holds, a new
registered fill and a frame stage plug in without touching the core, a given filter replaces
the named one, and with_fill shares the camera's precomputation."""

from __future__ import annotations

import numpy as np
import pytest

from camlight import Estimate, Pipeline, Settings
from camlight.camera import Camera
from camlight.errors import UsageError
from camlight.extrapolation import (EXTRAPOLATIONS, FILLS, Extrapolation, Fill, Seen,
                                    frame_features, register_fill, sample_features)
from camlight.filtering import MonteCarloFilter, exact_filter
from camlight.envmap import EnvMap
from tolerances import F32_CHAIN_RTOL, F32_FLOOR_ATOL, F32_RTOL

CAM = Camera.from_degrees(80, 60, 62, 48)
SMALL = dict(angular_size=120, output_size=16)


def scene(seed=0):
    """A frame with a bright patch upper right and a gradient: nothing about it is uniform."""
    rng = np.random.default_rng(seed)
    h, w = CAM.height, CAM.width
    y, x = np.mgrid[0:h, 0:w]
    frame = (0.05 + 0.2 * x / w)[..., None] * np.array([1.0, 0.8, 0.6])
    frame[5:20, 55:75] = [3.0, 2.5, 2.0]
    frame += rng.uniform(0, 0.01, frame.shape)
    return frame.astype(np.float32)


#: every fill camlight ships but constant (which reads no sample)
@pytest.mark.parametrize("mode", [m for m in EXTRAPOLATIONS if m != "constant"])
def test_fast_path_equals_the_map_path_of_the_same_filter(mode):
    """The fast pipeline's fills read the operator's sample points; the result must be the
    fill of the 600-style angular map it would have built (the old path), to float rounding."""
    pipe = Pipeline(CAM, Settings(extrapolation=Extrapolation(mode), **SMALL))
    frame = scene()
    est = pipe.process(frame)
    assert isinstance(est, Estimate) and pipe.fast
    angular, mask = pipe.angular_map(frame)
    filtered = pipe.filter_projected(pipe.project(frame))
    ext = Extrapolation(mode, glossy_exponent=pipe.settings.glossy_exponent)
    d, g = ext.apply(filtered, angular, mask)
    scale = float(np.abs(d).max())
    # "to float rounding" (the docstring), as a fraction of each map's peak
    np.testing.assert_allclose(est.diffuse, d, atol=2e-6 * scale)  # own tolerance: above
    np.testing.assert_allclose(est.glossy, g,
                               atol=2e-6 * float(np.abs(g).max()))  # own tolerance: above


def test_sample_features_match_the_map_features():
    pipe = Pipeline(CAM, Settings(**SMALL))
    frame = scene(1)
    seen = pipe.project(frame).seen
    mu, rgb, f = sample_features(seen)
    mu_m, rgb_m, f_m = frame_features(pipe.shown_angular(frame), pipe.known)
    assert mu == pytest.approx(mu_m, rel=F32_RTOL)
    np.testing.assert_allclose(rgb, rgb_m, rtol=F32_RTOL)
    np.testing.assert_allclose(f, f_m, rtol=F32_CHAIN_RTOL, atol=F32_FLOOR_ATOL)
    assert abs(f[1]) > 0.05  # the patch is off-centre: the feature is not trivially 0


class _SkyFill(Fill):
    """X(d) = sky colour above the horizon, ground colour below (a per-direction fill)."""

    name = "test-sky"

    def values(self, seen, filtered):
        n = seen.geometry.output_size
        # the memo: what a fill precomputes once per camera
        up = seen.geometry.memo("test-sky-up", lambda: _up(n))
        x = np.where(up[..., None], [0.9, 0.9, 1.0], [0.1, 0.05, 0.0]).astype(np.float32)
        return x, x


def _up(n):
    from camlight.projections import get_projection
    dirs, _ = get_projection("angular").pixel_directions(n, n)
    return dirs[..., 1] > 0


def test_a_registered_fill_plugs_in_without_touching_the_core():
    with pytest.raises(UsageError, match="expected one of"):
        Extrapolation("test-sky")
    register_fill(_SkyFill)
    try:
        pipe = Pipeline(CAM, Settings(extrapolation=Extrapolation("test-sky"), **SMALL))
        assert isinstance(pipe.fill, _SkyFill)
        est = pipe.process(scene(), maps_only=True)
        f = est.filtered
        up = _up(16)
        unseen = f.alpha_diffuse > 0.999
        seen_all = (f.alpha_diffuse == 0) & (est.alpha >= 0)
        # where the lobe sees nothing the fill is the answer; where it sees all, P is
        assert unseen.any()
        sky, ground = est.diffuse[unseen & up], est.diffuse[unseen & ~up]
        assert sky.size and ground.size
        np.testing.assert_allclose(sky, np.broadcast_to([0.9, 0.9, 1.0], sky.shape), atol=2e-3)
        np.testing.assert_allclose(ground, np.broadcast_to([0.1, 0.05, 0.0], ground.shape),
                                   atol=2e-3)
        if seen_all.any():
            np.testing.assert_allclose(est.diffuse[seen_all], f.p_diffuse[seen_all], rtol=F32_RTOL)
        # the same fill as an instance, without the registry naming it
        other = Pipeline(CAM, Settings(**SMALL), fill=_SkyFill()).process(scene(),
                                                                         maps_only=True)
        np.testing.assert_array_equal(other.diffuse, est.diffuse)
    finally:
        FILLS.pop("test-sky")


def test_a_frame_stage_runs_before_projection():
    """An HDR-merge-like stage: a bracket of two exposures -> one linear frame."""
    frame = scene(2)

    def merge(bracket):
        (low, k_low), (high, k_high) = bracket
        return 0.5 * (low / k_low + high / k_high)

    staged = Pipeline(CAM, Settings(**SMALL), frame_stages=(merge,))
    plain = Pipeline(CAM, Settings(**SMALL))
    a = staged.process([(frame * 0.5, 0.5), (frame * 2.0, 2.0)])
    b = plain.process(frame)
    np.testing.assert_allclose(a.diffuse, b.diffuse, rtol=F32_CHAIN_RTOL)
    np.testing.assert_allclose(a.sh_radiance, b.sh_radiance, rtol=F32_CHAIN_RTOL)


def test_a_given_filter_replaces_the_named_one():
    mc = MonteCarloFilter(output_size=16, samples=8)
    pipe = Pipeline(CAM, Settings(**SMALL), filter=mc)  # Settings names "fast"
    assert pipe.filter is mc and pipe.operator is None and not pipe.fast
    est = pipe.process(scene(), rng=np.random.default_rng(0), maps_only=True)
    assert est.diffuse.shape == (16, 16, 3) and np.isfinite(est.diffuse).all()


def test_map_filter_path_matches_exact_filter_and_blend():
    """The map path's project -> filter -> estimate is exact_filter + the blend."""
    from camlight.filtering import ReferenceFilter
    pipe = Pipeline(CAM, Settings(extrapolation=Extrapolation("average"), **SMALL),
                    filter=ReferenceFilter(output_size=16))
    frame = scene(3)
    est = pipe.process(frame, maps_only=True)
    angular, mask = pipe.angular_map(frame)
    res = exact_filter(EnvMap(angular, "angular"), 16, 32.0, known=mask)
    x = res.centre_p
    want = x + (1 - res.alpha_diffuse[..., None]) * (res.p_diffuse - x)
    valid = res.alpha_diffuse >= 0
    np.testing.assert_allclose(est.diffuse[valid], want[valid], rtol=F32_CHAIN_RTOL,
                               atol=F32_FLOOR_ATOL)


def test_with_fill_shares_the_projection_or_rebuilds_it():
    pipe = Pipeline(CAM, Settings(**SMALL))
    avg = pipe.with_fill(Extrapolation("average").fill())
    assert avg.operator is pipe.operator and avg.geometry is pipe.geometry
    assert avg.fill.name == "average" and pipe.fill.name == "prior"
    border = pipe.with_fill(Extrapolation("border").fill())
    assert border.fill.prefill and border.operator is not pipe.operator
    assert float(border.process(scene(), maps_only=True).alpha.max()) == 0.0
    projected = pipe.project(scene())
    with pytest.raises(UsageError, match="with_fill"):
        pipe.estimate(projected, pipe.filter_projected(projected),
                      fill=Extrapolation("border").fill())


def test_seen_mean_is_lazy_and_the_papers_fallback():
    pipe = Pipeline(CAM, Settings(**SMALL))
    frame = scene(4)
    seen = pipe.project(frame).seen
    assert isinstance(seen, Seen)
    angular = pipe.shown_angular(frame)
    np.testing.assert_allclose(seen.mean, angular[pipe.known].mean(axis=0),
                               rtol=2e-2)  # own tolerance: samples, not pixels
