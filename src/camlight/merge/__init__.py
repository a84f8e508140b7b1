"""The one radiance-merge module: 8-bit codes to linear radiance with a trust weight, and the
weighted merge of several observations of the same pixel or direction taken at different
exposures. HDR bracketing merges the frames of one view at known exposures
(`merge_exposures`); the room capture accumulates many frames per direction at gains it
estimates (`RadianceAccumulator`, `relative_gain`). Both use the same response, weights and
clipping rule, so a lamp is recovered the same way whichever path saw it.

Model (docs/hdr.md). A camera records, per channel, the code z = f(k · L) of the radiance L,
where k is the frame's gain relative to the reference (the EV 0 frame of a bracket, the home
frame of a room capture: k = 2^EV, times a white-balance factor per channel) and f the response
(sRGB unless calibrated). Each observation estimates L by f⁻¹(z) / k, with the trust w(z): 1 for
well-exposed codes, ramping to 0 at the clipped top (z ≥ ``high``) and the near-black bottom
(z ≤ ``low``), where clipping and quantization destroy the information. The merge is the
weighted mean

    L = Σᵢ w(zᵢ) f⁻¹(zᵢ) / kᵢ  /  Σᵢ w(zᵢ)

(Debevec and Malik 1997, "Recovering High Dynamic Range Radiance Maps from Photographs", eq. 6,
taken in linear units). Where no observation is trusted the value is a bound, not a
measurement: if any observation clipped, L is at least the largest f⁻¹(zᵢ)/kᵢ among the clipped
ones (the darkest exposure's value), kept and marked ``clipped``; otherwise (all near black) the
most exposed observation's value is kept.

Also here: EV stops (`parse_ev`, `gains_from_ev`: k = 2^EV, darkest first), the merge that
keeps the newest frame where the exposures disagree (`merge_with_motion`, for live
bracketing), and the response curve from a bracket (`calibrate_response`, Debevec-Malik through
OpenCV; `read_response` / `write_response`). See docs/hdr.md.

Shapes: codes (..., 3) uint8, RGB; linear values float32 (..., 3); weights (..., 3); gains are
scalars or (3,) per channel.

One concern a module, each name re-exported here: `trust` (the trust ramp and clipping
rule), `curve` (`Response` and its file), `exposures` (the bracket merge), `motion` (with
motion), `stage` (`BracketMerge`), `ev` (EV stops), `calibrate` (the response from a
bracket), `accumulate` (`RadianceAccumulator`, `relative_gain`); `_kernels` the compiled
passes.
"""

from __future__ import annotations

# every name the module merge.py had, __all__'s and the private ones tests and benchmarks reach
# (_numba_kernel, _KERNELS, _as_codes, _as_gains, _merge_numba, _merge_opencv), so that
# `from camlight.merge import X` and `merge.X` are unchanged
from .trust import CLIP_CODE, DARK_CODE, trust_table, trust_weights, _as_codes, _as_gains
from .curve import ANCHOR_CODE, Response, read_response, response_document, write_response
from ._kernels import _KERNELS, _numba_kernel
from .exposures import MergedFrame, merge_exposures, _merge_numba, _merge_opencv
from .ev import gains_from_ev, parse_ev
from .motion import merge_with_motion
from .stage import BracketMerge
from .calibrate import calibrate_response
from .accumulate import RadianceAccumulator, relative_gain

__all__ = [
    "BracketMerge",
    "CLIP_CODE",
    "DARK_CODE",
    "MergedFrame",
    "RadianceAccumulator",
    "Response",
    "calibrate_response",
    "gains_from_ev",
    "merge_exposures",
    "merge_with_motion",
    "parse_ev",
    "read_response",
    "relative_gain",
    "response_document",
    "trust_table",
    "trust_weights",
    "write_response",
]
