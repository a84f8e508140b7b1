"""glTF 2.0 with ``EXT_lights_image_based`` (`--format gltf-ibl`): the irradiance SH and the
GGX-prefiltered specular cube of a map in one .glb / .gltf, as Babylon.js' glTF loader (the
extension's reader, npm ``babylonjs-loaders`` 9.28) reads it. Arrays and bytes in and out; no
file is opened here.

The extension (KhronosGroup/glTF, extensions/2.0/Vendor/EXT_lights_image_based) leaves the
scaling and the frame to its readers; Babylon's loader fixes them:

- ``irradianceCoefficients`` (9 x 3, order l00, l1-1, l10, l11, l2-2, l2-1, l20, l21, l22):
  irradiance SH in Babylon's Condon-Shortley-signed basis, A_l already in (the loader divides
  by pi and makes its spherical polynomial): `babylon_env.irradiance_harmonics`.
- ``specularImages`` [mip][face], faces +X -X +Y -Y +Z -Z: RGBD PNGs laid out as a .env's
  (`babylon_env.rgbd_pngs`); the loader sets lodGenerationScale = (mips - 1) / log2(size), so
  level k holds the GGX prefilter at alpha_k = 2^(k / scale) / size, the last level alpha 1
  (roughness 1). The chain stops at faces 16 (the extension's advice), or at the size itself.
- ``intensity`` 1 (Babylon multiplies the SH by it and reads NaN without it), ``rotation``
  the identity.
- The frame: Babylon puts a glTF file's nodes under a ``__root__`` node that turns glTF's
  right-handed frame into its left-handed one, (x, y, z) -> (-x, y, z), but sets the light as
  the scene's environment unturned. glTF's frame is camlight's world, so the faces and SH are
  written over ``BABYLON_FROM_GLTF``: the environment lands where the file's frame (and any
  glTF asset loaded beside it) lands.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from . import babylon_env

__all__ = ["BABYLON_FROM_GLTF", "LAST_FACE", "gltf_ibl_alphas", "gltf_ibl_document"]

#: where Babylon's glTF loader puts glTF's axes (its __root__ node: a half turn about y after
#: mirroring z): a glTF direction w is Babylon's BABYLON_FROM_GLTF @ w
BABYLON_FROM_GLTF = ((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
#: the face size of the last (roughness 1) level
LAST_FACE = 16


def gltf_ibl_alphas(size: int) -> list[float]:
    """The GGX alpha of every level the file holds, for Babylon's loader's law.

    Parameters
    ----------
    size : int, the face size of level 0, a power of two.

    Returns
    -------
    list of float : L = log2(size / min(size, 16)) + 1 values, alpha_k = 2^(k / s) / size with
        s = (L - 1) / log2(size) (level 0: 0; the last: 1).

    Examples
    --------
    >>> [round(a, 4) for a in gltf_ibl_alphas(64)]
    [0.0, 0.125, 1.0]
    """
    levels = int(math.log2(size // min(size, LAST_FACE))) + 1
    if levels == 1:
        return [0.0]
    scale = (levels - 1) / math.log2(size)
    return [0.0] + [2.0 ** (k / scale) / size for k in range(1, levels)]


def gltf_ibl_document(levels: Sequence[np.ndarray], harmonics: np.ndarray
                      ) -> tuple[dict, bytes, int]:
    """The glTF document and its binary buffer: one image-based light, one scene using it.

    Parameters
    ----------
    levels : sequence of numpy.ndarray (6, N_k, N_k, 3), the specular levels' linear RGB faces
        in the GL table over Babylon's axes, top row first.
    harmonics : numpy.ndarray (9, 3), `babylon_env.irradiance_harmonics` over the same axes.

    Returns
    -------
    doc : dict, the glTF JSON (its one buffer without a uri: the .glb's BIN chunk).
    binary : bytes, the buffer: the PNGs one after another, each 4-byte aligned.
    clipped : int, texels brighter than RGBD holds.
    """
    pngs, clipped = babylon_env.rgbd_pngs(levels)
    views, chunks, offset = [], [], 0
    for png in pngs:
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(png)})
        pad = (-len(png)) % 4
        chunks.append(png + b"\0" * pad)
        offset += len(png) + pad
    binary = b"".join(chunks)
    light = {"name": "camlight environment", "intensity": 1.0, "rotation": [0.0, 0.0, 0.0, 1.0],
             "irradianceCoefficients": np.asarray(harmonics, np.float64).tolist(),
             "specularImageSize": int(levels[0].shape[1]),
             "specularImages": [list(range(6 * k, 6 * k + 6)) for k in range(len(levels))]}
    doc = {
        "asset": {"version": "2.0", "generator": "camlight"},
        "extensionsUsed": ["EXT_lights_image_based"],
        "extensions": {"EXT_lights_image_based": {"lights": [light]}},
        "scene": 0,
        "scenes": [{"name": "camlight environment",
                    "extensions": {"EXT_lights_image_based": {"light": 0}}}],
        "images": [{"bufferView": i, "mimeType": "image/png"} for i in range(len(pngs))],
        "bufferViews": views,
        "buffers": [{"byteLength": len(binary)}],
    }
    return doc, binary, clipped
