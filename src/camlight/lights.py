"""Point lights from an environment map: median cut, the dominant light, ambient SH.

Paper section 6.3 (the captured lighting as a lighting-design tool, after Cohen and Debevec
2001); docs/lighting-design.md.

Median cut (Debevec 2005, "A Median Cut Algorithm for Light Probe Sampling"), on a lat-long map
with per-pixel solid angles Omega_ij (docs/conventions.md):

1. The whole map is one region, given N lights.
2. A region given k >= 2 lights is cut along its longer side -- the height is (rows) pi / H, the
   width (cols) 2 pi / W cos(latitude of its centre) -- at the row or column that splits its
   luminance energy sum Y(L) Omega in the ratio floor(k/2) : ceil(k/2); the halves get floor(k/2)
   and ceil(k/2) lights. For N a power of two this is Debevec's "cut every region in two".
3. Each final region becomes one light: direction = the energy-weighted mean direction
   normalize(sum Y Omega w) (the region's centre where it holds no energy), rgb = sum L Omega
   (the region's radiant power per unit area: irradiance a surface facing it receives, in map
   units times sr), solid_angle = sum Omega.

Every pixel lies in exactly one region, so the lights' rgb add up to the map's integral
sum L Omega exactly (in float64). A region of one pixel cannot be cut: it keeps all the lights it
was given as one light, so very small maps may give fewer than N lights.

The dominant light is the compact source carrying the most power (a sun, a lamp, a window's
brightest part): among candidate directions (the median-cut lights and the brightest pixel), the
one whose cone of half-angle `cone_rad` holds the most luminance power; then refined to the
power-weighted mean direction of the radiance in excess of the background (the median radiance
in the ring cone_rad .. 2 cone_rad around it). Its rgb is that excess, integrated over the cone:
E_d = int_cone max(L - L_bg, 0) d omega, the irradiance it gives a surface facing it; intensity
is the luminance of E_d. A directional light of colour E_d along d has SH coefficients
E_d Y_k(d), so the ambient SH with the dominant light removed (as ARCore's Environmental HDR
reports it) is  ambient_k = L_k - E_d Y_k(d): ambient + dominant reproduces the map's SH.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._checks import as_directions, expect_type
from .colour import LUMA_WEIGHTS
from .envmap import EnvMap
from .errors import InputError, UsageError
from .projections import get_projection
from .sh import sh_basis, sh_project_envmap

__all__ = [
    "DominantLight",
    "Light",
    "LightingDesign",
    "ambient_sh",
    "brightest_direction",
    "dominant_light",
    "extract_lights",
    "median_cut",
    "to_latlong",
]

#: the default half-angle of the dominant light's cone
DEFAULT_CONE_RAD = math.radians(10.0)


@dataclass(frozen=True, eq=False)
class Light:
    """One median-cut light: unit `direction` (3,) toward it (world frame), `rgb` (3,) power
    sum L Omega, `solid_angle` sr, and its `region` (row0, row1, col0, col1) on the lat-long grid
    of shape `grid` (H, W), half-open.

    Attributes
    ----------
    direction : numpy.ndarray (3,) float64, unit vector from the object toward the light, world
        frame (+x right, +y up, +z toward the viewer): the region's energy-weighted mean
        direction (its centre where it holds no energy).
    rgb : numpy.ndarray (3,) float64, sum of L Omega over the region: linear RGB map radiance
        times steradians (the irradiance a surface facing it receives).
    solid_angle : float, the region's solid angle in steradians.
    region : tuple of int, (row0, row1, col0, col1) on the lat-long grid, half-open.
    grid : tuple of int, (H, W) of the lat-long map the region lies on.
    """

    direction: np.ndarray
    rgb: np.ndarray
    solid_angle: float
    region: tuple[int, int, int, int]
    grid: tuple[int, int]

    def to_dict(self) -> dict:
        """The light as JSON-ready floats.

        Returns
        -------
        dict : {"direction": [x, y, z] (unit, world frame), "rgb": [r, g, b],
            "solid_angle": sr}.
        """
        return {"direction": [float(v) for v in self.direction],
                "rgb": [float(v) for v in self.rgb], "solid_angle": float(self.solid_angle)}


@dataclass(frozen=True, eq=False)
class DominantLight:
    """The dominant light: unit `direction` (3,) toward it, `rgb` (3,) its irradiance on a surface
    facing it (map units x sr), `intensity` = luminance of `rgb`, `cone_rad` its cone.

    Attributes
    ----------
    direction : numpy.ndarray (3,) float64, unit vector toward the light, world frame.
    rgb : numpy.ndarray (3,) float64, E_d: the radiance above the background integrated over
        the cone (linear RGB map radiance times steradians).
    intensity : float, the luminance of `rgb` (Rec. 709 weights, `colour.LUMA_WEIGHTS`).
    cone_rad : float, the cone's half-angle in radians.
    """

    direction: np.ndarray
    rgb: np.ndarray
    intensity: float
    cone_rad: float

    def to_dict(self) -> dict:
        """The light as JSON-ready floats.

        Returns
        -------
        dict : {"direction": [x, y, z] (unit, world frame), "rgb": [r, g, b],
            "intensity": luminance}.
        """
        return {"direction": [float(v) for v in self.direction],
                "rgb": [float(v) for v in self.rgb], "intensity": float(self.intensity)}


@dataclass(frozen=True, eq=False)
class LightingDesign:
    """What `camlight lights` reports: the median-cut lights, the dominant light, the ambient SH
    (9, 3) with the dominant light removed, and the map's integral (3,) sum L Omega.

    Attributes
    ----------
    lights : list of Light, the median-cut lights in region order (top-left first).
    dominant : DominantLight, the compact source carrying the most power.
    ambient_sh : numpy.ndarray (9, 3), radiance SH (three.js / WebXR basis and order, world
        axes, interleaved RGB) with the dominant light removed.
    integral : numpy.ndarray (3,) float64, the map's sum L Omega (RGB, radiance times sr).
    """

    lights: list[Light]
    dominant: DominantLight
    ambient_sh: np.ndarray
    integral: np.ndarray

    def to_dict(self) -> dict:
        """The design as JSON-ready lists (the base of what ``camlight lights --json`` writes).

        Returns
        -------
        dict : {"lights": [Light.to_dict ...], "dominant": DominantLight.to_dict,
            "ambient_sh": (9, 3) nested list, "integral": [r, g, b], "about": the frame and
            units in words}.
        """
        return {
            "lights": [light.to_dict() for light in self.lights],
            "dominant": self.dominant.to_dict(),
            "ambient_sh": np.asarray(self.ambient_sh, dtype=float).tolist(),
            "integral": [float(v) for v in self.integral],
            "about": "world frame: x right, y up, z toward the user (camlight help conventions); "
                     "directions point from the object toward the light; rgb are sum L * Omega "
                     "(map radiance x sr); ambient_sh: three.js/WebXR basis and order, radiance, "
                     "the dominant light removed",
        }


def to_latlong(envmap: EnvMap, height: int | None = None) -> EnvMap:
    """The map as lat-long: as it is when it already is one (and `height` is None or its own),
    else resampled area-correctly (EnvMap.convert).

    Parameters
    ----------
    envmap : the map, any projection.
    height : rows of the lat-long result (default: the map's own for a lat-long; otherwise the
        lat-long of about the source's resolution, half its `Projection.great_circle_pixels`:
        2 N for a cube of faces N, half the width of a disk; at least 64).

    Returns
    -------
    EnvMap, lat-long (height, 2 height, 3).
    """
    if height is None and envmap.projection == "latlong":
        return envmap
    if height is None:
        height = max(64, envmap.proj.great_circle_pixels(*envmap.shape) // 2)
    return envmap.as_projection("latlong", int(height))


# -- median cut ------------------------------------------------------------------------------

def _sat(values: np.ndarray) -> np.ndarray:
    """Summed-area table with a zero first row and column: S[i, j] = sum values[:i, :j]."""
    h, w = values.shape[:2]
    out = np.zeros((h + 1, w + 1) + values.shape[2:], dtype=np.float64)
    out[1:, 1:] = values.cumsum(axis=0).cumsum(axis=1)
    return out


def _region_sum(sat: np.ndarray, r0, r1, c0, c1):
    return sat[r1, c1] - sat[r0, c1] - sat[r1, c0] + sat[r0, c0]


class _Tables:
    def __init__(self, latlong: EnvMap):
        data = latlong.data.astype(np.float64)
        h, w = latlong.shape
        omega = latlong.solid_angles()
        dirs, _ = latlong.directions()
        energy = (data @ LUMA_WEIGHTS.astype(np.float64)) * omega
        self.h, self.w = h, w
        self.energy = _sat(energy)
        self.rgb = _sat(data * omega[..., None])
        self.omega = _sat(omega)
        self.dir = _sat(dirs * energy[..., None])
        self.proj = latlong.proj

    def cut(self, r0, r1, c0, c1, fraction: float) -> tuple[str, int] | None:
        """Where to cut a region so that `fraction` of its energy falls before the cut."""
        rows, cols = r1 - r0, c1 - c0
        if rows == 1 and cols == 1:
            return None
        lat = math.pi * (0.5 - 0.5 * (r0 + r1) / self.h)
        height = rows * math.pi / self.h
        width = cols * 2 * math.pi / self.w * math.cos(lat)
        axis = "rows" if (cols == 1 or (rows > 1 and height >= width)) else "cols"
        if axis == "rows":
            ks = np.arange(r0 + 1, r1)
            before = (self.energy[ks, c1] - self.energy[r0, c1] - self.energy[ks, c0]
                      + self.energy[r0, c0])
        else:
            ks = np.arange(c0 + 1, c1)
            before = (self.energy[r1, ks] - self.energy[r0, ks] - self.energy[r1, c0]
                      + self.energy[r0, c0])
        total = _region_sum(self.energy, r0, r1, c0, c1)
        if total > 0:
            best = int(np.argmin(np.abs(before - fraction * total)))
        else:  # no energy: cut geometrically
            best = int(round(fraction * (ks.size + 1))) - 1
            best = min(max(best, 0), ks.size - 1)
        return axis, int(ks[best])

    def light(self, r0, r1, c0, c1) -> Light:
        energy = _region_sum(self.energy, r0, r1, c0, c1)
        vec = _region_sum(self.dir, r0, r1, c0, c1)
        norm = float(np.linalg.norm(vec))
        if energy > 0 and norm > 1e-9 * energy:
            direction = vec / norm
        else:
            uv = np.array([0.5 * (c0 + c1) / self.w, 0.5 * (r0 + r1) / self.h])
            direction = self.proj.uv_to_direction(uv)[0]
        return Light(direction=np.asarray(direction, dtype=np.float64),
                     rgb=_region_sum(self.rgb, r0, r1, c0, c1),
                     solid_angle=float(_region_sum(self.omega, r0, r1, c0, c1)),
                     region=(int(r0), int(r1), int(c0), int(c1)), grid=(self.h, self.w))


def median_cut(envmap: EnvMap, count: int = 16, height: int | None = None) -> list[Light]:
    """Debevec's median cut into `count` lights (see the module docstring).

    The map is taken as lat-long (resampled with `to_latlong` if it is another projection or
    `height` asks for another size).

    Parameters
    ----------
    envmap : EnvMap, any projection (linear RGB radiance).
    count : int, the number of lights N >= 1 (a one-pixel region keeps all it was given, so a
        very small map may give fewer).
    height : int or None, rows of the lat-long map cut (default: `to_latlong`'s).

    Returns
    -------
    list of Light : in region order (top-left first); their rgb sum to the map's integral.

    Raises
    ------
    UsageError
        For a `count` that is not a whole number >= 1.
    """
    if int(count) != count or count < 1:
        raise UsageError(f"the number of lights must be a whole number >= 1, got {count}")
    tables = _Tables(to_latlong(envmap, height))
    stack = [(0, tables.h, 0, tables.w, int(count))]
    done: list[tuple[int, int, int, int]] = []
    while stack:
        r0, r1, c0, c1, k = stack.pop()
        cut = tables.cut(r0, r1, c0, c1, (k // 2) / k) if k > 1 else None
        if cut is None:
            done.append((r0, r1, c0, c1))
            continue
        axis, at = cut
        if axis == "rows":
            stack += [(at, r1, c0, c1, k - k // 2), (r0, at, c0, c1, k // 2)]
        else:
            stack += [(r0, r1, at, c1, k - k // 2), (r0, r1, c0, at, k // 2)]
    done.sort()
    return [tables.light(*region) for region in done]


# -- the dominant light ----------------------------------------------------------------------

def brightest_direction(glossy: np.ndarray, dirs: np.ndarray, valid: np.ndarray) -> dict:
    """The brightest direction of a glossy map (the radiance filtered by the Phong lobe, a
    smoothed radiance estimate) and its linear RGB radiance there: the live JSON lines'
    ``dominant_light`` (cheap, every frame; `dominant_light` is the full analysis of a map).

    Parameters
    ----------
    glossy : (N, N, 3) linear RGB angular map.
    dirs, valid : (N, N, 3) world unit directions of its pixels and (N, N) the disk mask.

    Returns
    -------
    dict : {"direction": [x, y, z] (unit, world frame, rounded to 6 decimals), "rgb":
        [r, g, b] (the glossy map's linear RGB there, 7 decimals)}, at the valid pixel of
        highest luminance (Rec. 709 weights).
    """
    y = np.where(valid, np.asarray(glossy, np.float32) @ LUMA_WEIGHTS, -np.inf)
    i = int(np.argmax(y))
    row, col = divmod(i, glossy.shape[1])
    return {"direction": [round(float(c), 6) for c in dirs[row, col]],
            "rgb": [round(float(c), 7) for c in glossy[row, col]]}


def dominant_light(envmap: EnvMap, cone_rad: float = DEFAULT_CONE_RAD,
                   height: int | None = None) -> DominantLight:
    """The compact source carrying the most power (see the module docstring).

    Parameters
    ----------
    envmap : EnvMap, any projection (taken as lat-long with `to_latlong`).
    cone_rad : float, the cone's half-angle in radians, in (0, pi / 4); the background is the
        median radiance in the ring `cone_rad` .. 2 `cone_rad`.
    height : int or None, rows of the lat-long map analysed (default: `to_latlong`'s).

    Returns
    -------
    DominantLight : direction (world frame), rgb E_d (radiance times sr), its luminance and the
        cone; for a black map, direction +y and zero rgb.

    Raises
    ------
    UsageError
        For a cone outside (0, 45) degrees.
    """
    if not (0 < cone_rad < math.pi / 4):
        raise UsageError(f"the dominant light's cone half-angle must be in (0, 45) degrees, "
                         f"got {math.degrees(cone_rad):g}")
    latlong = to_latlong(envmap, height)
    dirs, _ = latlong.directions()
    dirs = dirs.reshape(-1, 3)
    omega = latlong.solid_angles().ravel()
    rgb = latlong.data.reshape(-1, 3).astype(np.float64)
    lum = rgb @ LUMA_WEIGHTS.astype(np.float64)
    power = lum * omega
    if not np.any(power > 0):
        return DominantLight(np.array([0.0, 1.0, 0.0]), np.zeros(3), 0.0, float(cone_rad))
    cos_cone = math.cos(cone_rad)
    cos_ring = math.cos(2 * cone_rad)
    luma = LUMA_WEIGHTS.astype(np.float64)

    def excess_in_cone(direction):
        """Radiance above the ring's median inside the cone: (mask, excess (M, 3))."""
        cosines = dirs @ direction
        inside = cosines >= cos_cone
        ring = (cosines < cos_cone) & (cosines >= cos_ring)
        background = np.median(rgb[ring], axis=0) if np.any(ring) else np.zeros(3)
        return inside, np.maximum(rgb[inside] - background, 0.0)

    candidates = np.asarray([light.direction for light in median_cut(latlong, 32)]
                            + [dirs[int(np.argmax(lum))]])
    cone_power = np.array([power[dirs @ c >= cos_cone].sum() for c in candidates])
    direction = candidates[int(np.argmax(cone_power))]
    for _ in range(4):  # move to the power-weighted mean direction of the excess
        inside, excess = excess_in_cone(direction)
        vec = ((excess @ luma) * omega[inside]) @ dirs[inside]
        norm = float(np.linalg.norm(vec))
        if norm <= 0:
            break
        moved = float(np.dot(vec / norm, direction))
        direction = vec / norm
        if moved > math.cos(1e-6):
            break
    inside, excess = excess_in_cone(direction)
    light_rgb = excess.T @ omega[inside]
    return DominantLight(np.asarray(direction, dtype=np.float64), light_rgb,
                         float(light_rgb @ luma), float(cone_rad))


def ambient_sh(envmap: EnvMap, dominant: DominantLight) -> np.ndarray:
    """Radiance SH of the map with the dominant light removed: L_k - E_d Y_k(d).

    Parameters
    ----------
    envmap : EnvMap, any projection.
    dominant : DominantLight, from `dominant_light` of the same map.

    Returns
    -------
    numpy.ndarray : (9, 3) float64 radiance SH coefficients, three.js / WebXR basis and order
        over camlight's world axes, interleaved RGB.
    """
    coeffs = sh_project_envmap(envmap)
    return coeffs - np.outer(sh_basis(as_directions(dominant.direction)), dominant.rgb)


def extract_lights(envmap: EnvMap, count: int = 16, cone_rad: float = DEFAULT_CONE_RAD
                   ) -> LightingDesign:
    """Median-cut lights, the dominant light and the ambient SH of one map.

    Parameters
    ----------
    envmap : EnvMap, any projection (linear RGB radiance).
    count : int, the number of median-cut lights.
    cone_rad : float, the dominant light's cone half-angle in radians.

    Returns
    -------
    LightingDesign : the lights, the dominant light, the ambient SH (9, 3) and the map's
        integral (3,).

    Raises
    ------
    UsageError
        Where `envmap` is not an EnvMap, `count` is not a whole number >= 1 or the cone is out
        of range.
    InputError
        For a black map (no positive radiance).
    """
    expect_type(envmap, EnvMap, "envmap", "wrap an array as EnvMap(data, 'latlong') or read a "
                "file with camlight.combine.load_envmap")
    latlong = to_latlong(envmap)
    if not np.any(latlong.data > 0):
        raise InputError("the map is black: there are no lights to extract")
    lights = median_cut(latlong, count)
    dominant = dominant_light(latlong, cone_rad)
    return LightingDesign(lights=lights, dominant=dominant,
                          ambient_sh=ambient_sh(envmap, dominant), integral=envmap.energy())


def direction_to_latlong_pixel(direction: np.ndarray, height: int, width: int
                               ) -> tuple[float, float]:
    """(row, col) pixel coordinates (continuous, centres at +1/2) of a direction on a lat-long
    map of height x width: for previews."""
    uv = get_projection("latlong").direction_to_uv(as_directions(direction))
    return float(uv[1] * height), float(uv[0] * width)
