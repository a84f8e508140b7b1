"""Babylon.js' prefiltered environment, the ``.env`` file (`--format babylon-env`): its
container, its RGBD pixels, its roughness law and its irradiance, as Babylon 9.28 writes and
reads them (``EnvironmentTextureTools``: ``CreateEnvTextureAsync`` / ``GetEnvInfo`` /
``UploadEnvLevelsAsync``; ``rgbdEncode`` / ``rgbdDecode``; ``HDRFiltering``;
``SphericalPolynomial.updateFromHarmonics``). Arrays and bytes in and out; no file is
opened here (`camlight.export.formats` writes the bytes through `io.atomic_write`).

Container (version 2)
    8 magic bytes ``86 16 87 96 f6 d6 96 36``; a JSON manifest in ASCII ended by one NUL byte,
    ``{"version": 2, "width": N, "imageType": "image/png", "irradiance": {x, y, z, xx, yy,
    zz, yz, zx, xy: [r, g, b]}, "specular": {"mipmaps": [{"length", "position"}, ...],
    "lodGenerationScale": 0.8}}``; then the PNG images one after another, positions counted
    from the byte after the NUL. Babylon insists on a power-of-two N and on every level down
    to 1 x 1: 6 (log2 N + 1) images, level by level, faces +X -X +Y -Y +Z -Z in each.

Faces
    The GL cube-map table over Babylon's own world (left-handed, y up; camlight's +z, toward
    the user, is Babylon's -z: the `babylon` preset's ``engine_from_world``), as Babylon's own
    ``CubeMapToSphericalPolynomialTools`` reads a face (its ``FileFaces``), stored in the PNG
    **bottom row first** (what ``CreateEnvTextureAsync`` writes and its loader undoes;
    measured against Babylon's own writer, tests/test_export_babylon.py).

RGBD
    Each texel, linear RGB c with m = max(c): D = min(1, floor(max(255 / m, 1)) / 255),
    (R, G, B) = (c D)^(1/2.2) and A = D, as 8-bit codes; read back as (R, G, B)^2.2 / A.
    The range is 0 .. 255 (brighter texels clip: `rgbd_encode` counts them); texels whose
    brightest channel is 1 or more keep it within 2.2 x 0.5 / 255 / 0.73 = 0.59 % (0.43 % at
    most places), darker ones within half a code of their 2.2 power (absolute, D = 1).

Roughness law
    Babylon's shader reads lod = lodGenerationScale log2(N alpha_G) (``getLodFromAlphaG``;
    alpha_G = roughness^2, the GGX alpha), so level k holds the GGX prefilter at
    alpha_k = 2^(k / 0.8) / N (level 0: the map itself), as Babylon's ``HDRFiltering`` makes it.

Irradiance
    Babylon's spherical polynomial, from the SH of the map over Babylon's axes as Babylon builds
    them: Condon-Shortley-signed radiance SH, times A_l / pi (``convertIncidentRadianceTo
    Irradiance``, ``convertIrradianceToLambertianRadiance``), then ``updateFromHarmonics``'s
    constants. Babylon's shader turns it back into those harmonics (``preScaledHarmonics``),
    which evaluate to the diffuse map D(n) = E(n) / pi over Babylon's axes.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence

import cv2
import numpy as np

from ..errors import UsageError
from ..sh import IRRADIANCE_FACTORS, sh_rotate

__all__ = [
    "ENV_MAGIC",
    "LOD_GENERATION_SCALE",
    "POLYNOMIAL_TERMS",
    "RGBD_MAX",
    "babylon_alphas",
    "env_bytes",
    "irradiance_harmonics",
    "read_env",
    "read_rgbd_png",
    "rgbd_decode",
    "rgbd_encode",
    "rgbd_pngs",
    "spherical_polynomial",
]

#: the first 8 bytes of every .env file (environmentTextureTools' MagicBytes)
ENV_MAGIC = bytes([0x86, 0x16, 0x87, 0x96, 0xF6, 0xD6, 0x96, 0x36])
#: Babylon's lodGenerationScale (HDRFiltering's, and GetEnvInfo's default)
LOD_GENERATION_SCALE = 0.8
#: the brightest value RGBD holds (rgbdMaxRange)
RGBD_MAX = 255.0
#: the spherical polynomial's terms, in the manifest's order
POLYNOMIAL_TERMS = ("x", "y", "z", "xx", "yy", "zz", "yz", "zx", "xy")

_GAMMA = 2.2  # Babylon's LinearEncodePowerApprox
#: Condon-Shortley signs of Babylon's SH basis (SH3ylmBasisConstants) against camlight's
_CS_SIGNS = np.array([1, -1, 1, -1, 1, -1, 1, -1, 1], dtype=np.float64)


def babylon_alphas(size: int) -> list[float]:
    """The GGX alpha of every level of a Babylon mip chain of faces `size`.

    Parameters
    ----------
    size : int, the face size N of level 0, a power of two.

    Returns
    -------
    list of float : log2(N) + 1 values, alpha_k = 2^(k / 0.8) / N, level 0 (the map itself) 0.

    Raises
    ------
    UsageError
        For a size that is not a power of two.

    Examples
    --------
    >>> [round(a, 3) for a in babylon_alphas(4)]
    [0.0, 0.595, 1.414]
    """
    _check_size(size)
    return [0.0] + [2.0 ** (k / LOD_GENERATION_SCALE) / size
                    for k in range(1, int(math.log2(size)) + 1)]


def _check_size(size: int) -> None:
    if size < 1 or size & (size - 1):
        raise UsageError("a Babylon .env needs a power-of-two face size", param="size",
                         value=size)


def spherical_polynomial(coeffs: np.ndarray, engine_from_world: np.ndarray) -> dict:
    """Babylon's spherical polynomial of a map (module docstring), as the manifest stores it.

    Parameters
    ----------
    coeffs : array_like (9, 3), radiance SH in camlight's basis (three.js order, no
        Condon-Shortley signs) over camlight's world axes.
    engine_from_world : array_like (3, 3), Babylon's axes in camlight's (a Babylon direction is
        ``engine_from_world @ w``); orthogonal, a mirror allowed.

    Returns
    -------
    dict : {"x", "y", "z", "xx", "yy", "zz", "yz", "zx", "xy": [r, g, b]} (float).
    """
    h = irradiance_harmonics(coeffs, engine_from_world) / math.pi
    l00, l1_1, l10, l11, l2_2, l2_1, l20, l21, l22 = h
    # SphericalPolynomial.updateFromHarmonics, its constants as Babylon writes them
    poly = {
        "x": -1.02333 * l11, "y": -1.02333 * l1_1, "z": 1.02333 * l10,
        "xx": 0.886277 * l00 - 0.247708 * l20 + 0.429043 * l22,
        "yy": 0.886277 * l00 - 0.247708 * l20 - 0.429043 * l22,
        "zz": 0.886277 * l00 + 0.495417 * l20,
        "yz": -0.858086 * l2_1, "zx": -0.858086 * l21, "xy": 0.858086 * l2_2,
    }
    return {k: (poly[k] / math.pi).tolist() for k in POLYNOMIAL_TERMS}


def irradiance_harmonics(coeffs: np.ndarray, engine_from_world: np.ndarray) -> np.ndarray:
    """Irradiance SH in Babylon's basis over Babylon's axes: Condon-Shortley signed, A_l in
    (``SphericalHarmonics`` after ``convertIncidentRadianceToIrradiance``; what glTF's
    ``EXT_lights_image_based`` stores as ``irradianceCoefficients``).

    Parameters
    ----------
    coeffs : array_like (9, 3), radiance SH in camlight's basis over camlight's world axes.
    engine_from_world : array_like (3, 3), Babylon's axes in camlight's (orthogonal).

    Returns
    -------
    numpy.ndarray (9, 3) float64, in the order l00, l1-1, l10, l11, l2-2, l2-1, l20, l21, l22.
    """
    m = np.asarray(engine_from_world, dtype=np.float64)
    # over Babylon's axes: L_b(u) = L(m^T u)
    return sh_rotate(coeffs, m) * _CS_SIGNS[:, None] * IRRADIANCE_FACTORS[:, None]


def rgbd_encode(rgb: np.ndarray) -> tuple[np.ndarray, int]:
    """Babylon's RGBD 8-bit encoding of linear RGB texels (``toRGBD``; module docstring).

    Parameters
    ----------
    rgb : numpy.ndarray (..., 3), linear RGB, >= 0.

    Returns
    -------
    rgba : numpy.ndarray (..., 4) uint8, R G B gamma-2.2 codes of c D and A = 255 D.
    clipped : int, the texels brighter than `RGBD_MAX` (their channels clip at it).

    Examples
    --------
    >>> rgbd_encode(np.array([[1.0, 0.5, 0.0]]))[0].tolist()
    [[255, 186, 0, 255]]
    """
    c = np.maximum(np.asarray(rgb, dtype=np.float64), 0.0)
    m = np.maximum(c.max(axis=-1, keepdims=True), 1e-7)
    d = np.clip(np.floor(np.maximum(RGBD_MAX / m, 1.0)) / 255.0, 0.0, 1.0)
    codes = np.clip(c * d, 0.0, 1.0) ** (1.0 / _GAMMA)
    rgba = np.concatenate([codes, d], axis=-1) * 255.0
    return np.rint(rgba).astype(np.uint8), int(np.count_nonzero(m[..., 0] > RGBD_MAX))


def rgbd_decode(rgba: np.ndarray) -> np.ndarray:
    """Linear RGB of RGBD codes, as Babylon's ``fromRGBD`` reads them: (R, G, B)^2.2 / A.

    Parameters
    ----------
    rgba : numpy.ndarray (..., 4) uint8, RGBD codes.

    Returns
    -------
    numpy.ndarray (..., 3) float32 linear RGB.
    """
    x = np.asarray(rgba, dtype=np.float64) / 255.0
    return (x[..., :3] ** _GAMMA / np.maximum(x[..., 3:], 1.0 / 255.0)).astype(np.float32)


def env_bytes(levels: Sequence[np.ndarray], polynomial: dict) -> tuple[bytes, int]:
    """A complete .env file: the manifest and the RGBD PNG faces of every level.

    Parameters
    ----------
    levels : sequence of numpy.ndarray, log2(N) + 1 arrays (6, N_k, N_k, 3), N_k = N / 2^k,
        linear RGB faces +X -X +Y -Y +Z -Z in the GL table over Babylon's axes, top row
        first (the rows are turned bottom first here, as Babylon stores them).
    polynomial : dict, `spherical_polynomial`'s terms.

    Returns
    -------
    data : bytes, the file.
    clipped : int, texels brighter than RGBD holds (`rgbd_encode`), over all levels.

    Raises
    ------
    ValueError
        For levels that are not a full power-of-two chain of six square faces.
    """
    n = int(levels[0].shape[1]) if len(levels) else 0
    expect = [(6, n >> k, n >> k, 3) for k in range(int(math.log2(n)) + 1)] if n >= 1 and not (
        n & (n - 1)) else None
    if expect is None or [tuple(a.shape) for a in levels] != expect:
        raise ValueError("levels: expected faces (6, N / 2^k, N / 2^k, 3) for k = 0 .. log2 N, "
                         f"N a power of two; got {[tuple(a.shape) for a in levels]}")
    images, clipped = rgbd_pngs(levels)
    mipmaps, position = [], 0
    for image in images:
        mipmaps.append({"length": len(image), "position": position})
        position += len(image)
    manifest = {"version": 2, "width": n, "imageType": "image/png", "irradiance": polynomial,
                "specular": {"mipmaps": mipmaps, "lodGenerationScale": LOD_GENERATION_SCALE}}
    header = json.dumps(manifest, separators=(",", ":")).encode("ascii")
    return ENV_MAGIC + header + b"\0" + b"".join(images), clipped


def rgbd_pngs(levels: Sequence[np.ndarray]) -> tuple[list[bytes], int]:
    """Every face of every level as an RGBD PNG, bottom row first, as Babylon stores them.

    Parameters
    ----------
    levels : sequence of numpy.ndarray (6, N_k, N_k, 3), linear RGB faces top row first.

    Returns
    -------
    images : list of bytes, the PNG files, level by level, faces in order.
    clipped : int, texels brighter than RGBD holds (`rgbd_encode`).
    """
    images, clipped = [], 0
    for faces in levels:
        for face in faces:
            rgba, over = rgbd_encode(face[::-1])  # bottom row first
            clipped += over
            ok, png = cv2.imencode(".png", np.ascontiguousarray(rgba[..., [2, 1, 0, 3]]))
            if not ok:  # pragma: no cover - OpenCV encodes any uint8 BGRA image
                raise RuntimeError("OpenCV could not encode a PNG face")
            images.append(png.tobytes())
    return images, clipped


def read_rgbd_png(png: bytes, size: int) -> np.ndarray:
    """One RGBD PNG face back as linear RGB, top row first (Babylon's ``fromRGBD``).

    Parameters
    ----------
    png : bytes, the PNG file.
    size : int, the face size it must have.

    Returns
    -------
    numpy.ndarray (size, size, 3) float32.

    Raises
    ------
    ValueError
        For an image that is not an RGBA PNG of that size.
    """
    bgra = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_UNCHANGED)
    if bgra is None or bgra.shape != (size, size, 4):
        raise ValueError(f"not an RGBA PNG of {size} x {size}")
    return rgbd_decode(bgra[::-1, :, [2, 1, 0, 3]])


def read_env(data: bytes) -> tuple[dict, list[np.ndarray]]:
    """Read a .env file back, as Babylon's ``GetEnvInfo`` and ``rgbdDecode`` do (for tests and
    checks; camlight does not import .env files).

    Parameters
    ----------
    data : bytes, the file.

    Returns
    -------
    manifest : dict, the JSON manifest.
    levels : list of numpy.ndarray, per level (6, N_k, N_k, 3) float32 linear RGB decoded
        from RGBD, faces top row first (as `env_bytes` takes them).

    Raises
    ------
    ValueError
        Where the magic bytes, the manifest or an image is not what a .env holds.
    """
    if data[:8] != ENV_MAGIC:
        raise ValueError("not a Babylon .env: the magic bytes differ")
    end = data.find(b"\0", 8)
    if end < 0:
        raise ValueError("not a Babylon .env: the manifest has no end")
    manifest = json.loads(data[8:end].decode("ascii"))
    base, n = end + 1, int(manifest["width"])
    images = manifest["specular"]["mipmaps"]
    if len(images) != 6 * (round(math.log2(n)) + 1):
        raise ValueError(f"a .env of width {n} holds {6 * (round(math.log2(n)) + 1)} images, "
                         f"this one {len(images)}")
    levels = []
    for k in range(len(images) // 6):
        faces = []
        for f in range(6):
            entry = images[6 * k + f]
            start = base + entry["position"]
            try:
                faces.append(read_rgbd_png(data[start:start + entry["length"]], n >> k))
            except ValueError as e:
                raise ValueError(f"image {6 * k + f}: {e}") from None
        levels.append(np.stack(faces))
    return manifest, levels
