"""Plausibility measured against real ground truth (docs/evaluation.md;
the paper's figure 4, measured instead of shown).

For every panorama E (a full-sphere HDR lat-long capture) and yaw:

1. Truth: E turned by the yaw (``EnvMap.rotated``), exposed by k; its diffuse and glossy maps
   computed exactly by brute force (:func:`exact_lobe_maps`) on an area-correct downsampled
   copy of E (256 x 128 lat-long by default, see ``TRUTH_ROWS``; docs/evaluation.md shows that
   this has converged).
2. Camera: :func:`camlight.capture.simulate_webcam` (800 x 600, 62 x 48 degrees, pinhole, 2 x 2
   supersampled, exposure k to mean luminance 0.18, 8-bit sRGB; optionally the unclipped float
   variant), optionally fed to a pipeline that believes in a widened equidistant camera (paper
   section 6.4).
3. The pipeline in each extrapolation mode, with an exact (noise-free) filter.
4. Metrics on luminance Y over the normals n a viewer at +z sees (n_z >= 0) of the N x N
   angular output map, each pixel weighted by its solid angle Omega (equal weight per direction
   of the sphere):

       rel_rmse = sqrt(sum Omega (Y_est - Y_true)^2 / sum Omega Y_true^2)
       si_rmse  = same with Y_est replaced by s Y_est, s = sum Omega Y_est Y_true /
                  sum Omega Y_est^2 (the best scalar fit: a webcam cannot know absolute scale)

   for the diffuse map and the glossy map, and ``light_angle_deg``: the angle between the
   dominant light directions of estimate and truth, a dominant direction being that of the
   first moment of the diffuse map's luminance over the whole sphere,
   normalize(sum Omega Y(n) n). Because D is the radiance convolved with the clamped cosine,
   this is the direction of the radiance's own first moment (its SH band-1 vector): the
   direction a renderer would give a single key light.

One step a module, every name re-exported here: truth.py (the exact lobe maps and the
metrics), panoramas.py (finding and reading the panoramas), protocol.py (`evaluate`),
prior_fit.py (`fit_prior`, the learned prior's training).
"""

from __future__ import annotations

# every name the module evaluation.py had, __all__'s and those other modules and tests import
# (ExactFilter, PANORAMA_SUFFIXES, _extrapolations, _Runner), so that no caller changes
from ..filtering.exact import ExactFilter
from ..filtering.kernels import lobe_kernel
from .panoramas import PANORAMA_SUFFIXES, PanoramaTruth, find_panoramas, load_panorama
from .prior_fit import file_digest, fit_prior
from .protocol import Config, EvalResult, _extrapolations, _Runner, evaluate
from .truth import (METRICS, TRUTH_ROWS, TruthOperator, dominant_direction, error_map,
                    exact_lobe_maps, metrics, truth_operator)

__all__ = [
    "Config", "EvalResult", "METRICS", "PanoramaTruth", "TRUTH_ROWS",
    "TruthOperator", "dominant_direction", "error_map", "evaluate", "exact_lobe_maps",
    "file_digest", "find_panoramas", "fit_prior", "load_panorama", "lobe_kernel", "metrics",
    "truth_operator",
]
