"""Extrapolation of the directions the camera never sees (paper section 5).

Every mode gives the final filtered maps as final(d) = (1 - alpha(d)) P(d) + alpha(d) X(d),
computed as X + (1 - alpha) (P - X) so that P = X gives X exactly (white furnace); the blend
is the pipeline's (`camlight.filtering.kernels.blend`). Each mode is a small registered `Fill`
(`FILLS`, `register_fill`) that gives X from the frame's seen samples (`Seen`: the radiance
the filter read at the seen directions, with their `SeenGeometry`), so that the fast filter's
sample points serve the fills as they are and no angular map is built. `Extrapolation`
is the spec `Settings` carries, a mode and that fill's own options
(``Extrapolation("constant", {"rgb": (0.5, 0.5, 0.5)})``), which the fill declares
(`Fill.options`, `FillOption`) and reads; `Extrapolation.fill()` makes its Fill. Modes:

- ``average`` (the paper's choice): X = L_avg, the P of the diffuse lobe about +z (the centre of
  the virtual mirror ball). If the camera saw nothing of that lobe, the mean of the known
  directions' radiance.
- ``constant`` (paper figure 3b): X = a user-given colour, ``constant:R,G,B``.
- ``border`` (paper figure 3a, "no extrapolation"): before filtering, every unknown direction
  takes the frame's border pixel nearest in image space (radial clamp from the image centre);
  the filled map is then filtered with nothing unknown (alpha = 0).

camlight's own modes give X a value per output direction, X(d), the lobe integral of a fill
radiance F(w) over the whole sphere, so that final(d) = X(d) + (1 - alpha(d)) (P(d) - X(d)).
(Exactly, the unknown part of the lobe integrates F over the unknown directions only; using the
whole lobe's mean of F is exact where alpha is 0 or 1 and F is smooth, and keeps X(d) a
per-direction post-filter that needs no pass over the angular map.)

- ``elevation``: F depends on elevation only. The seen directions are binned by elevation
  (5 degree bins, solid-angle weighted mean RGB); bins above and below the frame repeat the
  highest and lowest seen bin. Real rooms and skies are bright above and dark below, and look
  alike in every azimuth far more than they look like the frame's edge stretched behind.
- ``prior``: F is an order-2 spherical harmonic expansion of luminance, predicted from the frame
  by a linear model learned from real panoramas (camlight/data/lighting_prior.npz; how it was
  made: docs/evaluation.md), coloured by the frame's mean chromaticity:
  F(w) = mu c_rgb sum_j t_j Y_j(w), t = W f, with mu the seen directions' mean luminance and f
  nine resolution-, scale- and aperture-independent features of how the seen luminance is spread over
  the frame (:func:`frame_features`). Its lobe integrals are analytic: band l is scaled by
  1, 2/3, 1/4 for the diffuse lobe and 1, (s+1)/(s+2), s/(s+3) for the Phong lobe.

``prior`` is camlight's default: on real panoramas through a simulated webcam it has the lowest
diffuse error of all modes, scored leave-one-out (docs/evaluation.md). ``average`` remains the
paper's reference mode.

One concern a module, each name re-exported here: `base` (`Fill`, `FILLS`, `register_fill`,
`Extrapolation`), `options` (`FillOption`, `FillOptions`: what a fill takes), `seen` (what a
fill reads), `_lobes` (the lobe operators the directional fills share), `paper` (``average``,
``constant``, ``border``), `elevation`, `prior_fill` and `prior` (the learned model with its
file), `modes` (`EXTRAPOLATIONS`, `parse_extrapolation`).
"""

from __future__ import annotations

# the built-in fills register in FILLS in the order their modules are imported: average,
# constant, border (paper), elevation, prior (prior_fill); EXTRAPOLATIONS (modes) keeps it
from .base import Extrapolation, ExtrapolationName, FILLS, Fill, register_fill
from .options import FillOption, FillOptions
from .seen import Seen, SeenGeometry
from ._lobes import ELEVATION_BINS, _sh_operator
from .paper import AverageFill, BorderFill, ConstantFill
from .elevation import ElevationFill, elevation_profile, sample_elevation_profile
from .prior import (FEATURES, LUMINANCE_WEIGHTS, LUMINANCE_WEIGHTS_32, LightingPrior, PRIOR_FLOOR,
    frame_features, read_prior, sample_features, shipped_prior, write_prior, _upper_triangles)
from .prior_fill import PriorFill
from .modes import EXTRAPOLATIONS, fill_capabilities, parse_extrapolation

__all__ = ["EXTRAPOLATIONS", "FILLS", "AverageFill", "BorderFill", "ConstantFill",
           "ElevationFill", "Extrapolation", "ExtrapolationName", "Fill", "FillOption",
           "FillOptions", "LightingPrior",
           "PriorFill", "Seen", "SeenGeometry", "elevation_profile", "fill_capabilities",
           "frame_features",
           "parse_extrapolation", "read_prior", "register_fill", "sample_elevation_profile",
           "sample_features", "shipped_prior", "write_prior"]
