"""The tests' numeric tolerances, each named once with what it covers and why it has its size.

A test imports the names it needs (``from tolerances import F32_RTOL``, as it imports
``conftest``: pytest puts tests/ on the path) and writes ``rtol=F32_RTOL``, ``atol=F32_ATOL``,
``pytest.approx(x, rel=F32_RTOL)`` or ``**F32``. A name says what is compared, so that two
tests comparing the same kind of thing use the same bound, and a reader can see whether a
bound is round-off (a wrong formula is off by far more) or a real approximation (quadrature,
resampling, noise, 8-bit codes).

A tolerance that belongs to one test alone (a Monte Carlo bound at its sample count, a
quadrature at its map size, a measured margin) stays inline where it is used, with a comment
saying why; one whose value happens to equal a name's here but means something else carries
``# own tolerance: ...`` on its line. tests/test_tolerances.py keeps it that way: every name
is used, and no test writes a named value inline for ``rtol``, ``atol``, ``rel`` or ``abs``.

Machine epsilon, for the sizes below: float64 2.2e-16, float32 1.2e-7.
"""

from __future__ import annotations

# -- float64 round-off -----------------------------------------------------------------------

#: float64 values of order one computed two ways in a few steps (a unit norm, an axis turned
#: by a quarter turn, a coefficient a rotation leaves alone, a zero that comes out as 1e-17):
#: a few thousand ulp of 1.0; any mistake in a formula is many orders larger.
F64_ATOL = 1e-12

#: float64 after a longer chain: sums of a map's power over thousands of pixels split into
#: regions and added back, angles taken out of a matrix and the matrix rebuilt, trigonometry
#: and its inverse, a rotation's band matrices. Round-off grows to ~1e-13 relative; 1e-9 is
#: far above it and far below any real error.
F64_CHAIN_RTOL = 1e-9

#: the absolute form of F64_CHAIN_RTOL, for values of order one (pixel positions, matrix
#: entries, degrees, SH values).
F64_CHAIN_ATOL = 1e-9

#: an absolute floor beside a relative tolerance, where some expected values are exactly zero
#: (pixels no lobe reaches, SH coefficients zero by symmetry): only what is below it counts as
#: zero; every non-zero value compared is far larger, so the rtol beside it does the testing.
ZERO_FLOOR_ATOL = 1e-9

# -- float32 round-off -----------------------------------------------------------------------

#: float32 results of a short computation: a weighted sum of maps, the sRGB table against its
#: formula, a constant (white furnace) through a filter whose weights sum to one or through an
#: engine's resampling, a constant fill, a map written to a float32 file and read back. A few
#: float32 ulp (eps 1.2e-7).
F32_RTOL = 1e-6

#: the absolute form of F32_RTOL, for float32 values of order one (linear radiance in 0..1,
#: unit normals, mesh positions, blend weights): about eight ulp of 1.0.
F32_ATOL = 1e-6

#: float32 through a chain of steps or a sum over thousands of pixels: a resampling between
#: projections, the exact (brute-force) filter's quadrature (float32 within a chunk,
#: docs/filtering.md), GGX mips, a map through a file and the command line. The error of a
#: float32 sum grows with the number of terms; 1e-5 covers the map sizes the tests use.
F32_CHAIN_RTOL = 1e-5

#: the absolute form of F32_CHAIN_RTOL, for float32 values of order one after such a chain
#: (an engine's cube faces sampled back, an SH coefficient exported by the command line, a mesh
#: through an OBJ or PLY file, normals normalized in float32, the angular map shown next to the
#: one the filter read).
F32_CHAIN_ATOL = 1e-5

#: an absolute floor beside F32_CHAIN_RTOL or F32_LONG_RTOL, for float32 maps whose values run
#: from ~1e-3 to ~10 with a few near zero: about one float32 ulp at 1.0.
F32_FLOOR_ATOL = 1e-7

#: float32 through a long path: a whole estimate (frame -> angular map -> filter -> fill), a
#: GPU shader (its own float32 and texture filtering), the SH projection of a constant map by
#: float32 sums over ~1e4-1e5 pixels, the exact filter against its closed form for one bright
#: pixel, a training set's stored maps against their recomputation, the command line run twice
#: at exposures 100 x apart.
F32_LONG_RTOL = 1e-4

#: float32 maps compared as a whole, zeros included: F32_CHAIN_RTOL with F32_ATOL as the
#: floor (``np.testing.assert_allclose(a, b, **F32)``).
F32 = dict(rtol=F32_CHAIN_RTOL, atol=F32_ATOL)

# -- reference values written with a few digits ------------------------------------------------

#: against independently computed or published values written to a fixed number of decimals:
#: tests/data/conventions_vectors.json (9 decimals), the SH basis constants and the sRGB
#: standard's 0.214041 (6 decimals). The reference's own rounding is at most 5e-7.
REFERENCE_ATOL = 1e-6

#: the relative form, for published factors with six significant digits (ARCore's SH factors;
#: the basis constants, squared and summed over a band): at most 5e-6 of a value.
REFERENCE_RTOL = 1e-5

# -- saved geometry and JSON records -----------------------------------------------------------

#: pixel positions from a camera rebuilt from its saved settings (degrees in a dict or in
#: estimate.json, back to radians): a millionth of a pixel.
PIXEL_ATOL = 1e-6

#: numbers read back from a JSON record or file, glTF included (the live records keep 7
#: decimals, live.py): the rounding is at most 5e-8, a little more after arithmetic on the
#: rounded values.
JSON_ATOL = 1e-6

#: the SH coefficients of a studio record (served by the hub, 7 decimals) against the
#: library's own estimate of the same frame: float32 round-off of coefficients up to ~1 and
#: the record's rounding.
RECORD_SH_ATOL = 2e-6

#: the same with fixed maps added (a constant map, a lamp at weight 2) or an engine's form
#: taken from the download: coefficients several times larger, so ten times the bound.
RECORD_SH_ADDED_ATOL = 2e-5

# -- approximations with a stated size -----------------------------------------------------------

#: the fast filter's alpha against the exact reference's: the fast one is computed exactly per
#: camera in float64 (docs/filtering.md, "Mean removed"), the reference sums in float32 within
#: a chunk; 1e-5 of a value in 0..1.
FAST_ALPHA_ATOL = 1e-5

#: a map's power (EnvMap.energy, the integral of L over the sphere) kept across a conversion to
#: another projection or size, a combination or a median cut: area-correct resampling keeps it
#: within 1 % (the pixels' footprints differ at seams and edges).
ENERGY_RTOL = 0.01

#: an exposure gain measured from 8-bit codes (a bracket's frames against the reference frame,
#: half a code of noise, a person walking through): within 2 %.
GAIN_RTOL = 0.02

# -- 8-bit codes read back from a browser --------------------------------------------------------

#: the page's background (0x202020 = 32), averaged over a corner of a screenshot of the page,
#: in 8-bit codes: three codes.
BACKGROUND_CODES_ATOL = 3

#: a map panel drawn by the studio page (float16 textures, the browser's sRGB encoding and its
#: rounding) against the library's own 8-bit preview of the same map: two codes.
PANEL_CODES_ATOL = 2

# -- directions ---------------------------------------------------------------------------------

#: the direction of a light found in a map or in a render (the dominant light of a sky, the
#: bright side of a sphere an engine lit) against where it is, in degrees: a lat-long pixel is
#: 0.7-1.4 degrees at the sizes the tests use.
LIGHT_DIRECTION_DEG = 2.0

#: a value stored as a half float (IEEE binary16: KTX2 RGBA16F) and read back: 11 significant
#: bits, relative rounding at most 2^-11 (well inside the 0.5 % the exports promise)
HALF_RTOL = 2.0 ** -11

# -- Ultra HDR (gain-map JPEG) exports ----------------------------------------------------------

#: the diffuse irradiance of an Ultra HDR export as its reader decodes it, against the map's, at
#: every normal: 2% (the issue's target; the 8-bit gain map's quantization and JPEG error).
ULTRAHDR_IRRADIANCE_RTOL = 0.02

#: the brightest direction of a decoded Ultra HDR (its texels, or a sphere it lit) against the
#: map's, in degrees (the issue's target; a texel of the 64-row test map is 2.8 degrees, so
#: this holds only where the centroid of the bright texels is kept).
ULTRAHDR_DIRECTION_DEG = 1.0

#: a camera's inverse response fitted from a simulated bracketed sweep against the curve it
#: was simulated with, RMS over [0, 1] in linear units (1 = the brightest code): measured
#: 0.0015 on the test sweep, a median of 0.008 on the 19 panoramas' bracketed sweeps
#: (docs/camera.md, "The response curve");
#: assuming sRGB instead is off by 0.11, and a fit that ignores the exposure ratios finds no
#: curve better than sRGB.
RESPONSE_RMS = 0.025

#: an estimate (diffuse map, SH) from 8-bit frames encoded by a known non-sRGB response curve
#: and decoded by that curve's table, against the estimate of the true linear frame, relative
#: to the map's brightest value: only the 8-bit quantization is left, averaged over each lobe
#: (measured 2e-4 on the test frame); decoding the same codes as sRGB is off by 0.67.
LIVE_RESPONSE_RTOL = 0.004
