"""glTF 2.0 with KHR_lights_punctual: directional lights in camlight's world frame, which is
glTF's, each node turned by `quaternion_from_z`. See `camlight.export.forms`."""

from __future__ import annotations

import numpy as np

__all__ = ["LUX_PER_UNIT", "gltf_document", "quaternion_from_z"]


#: lux per map irradiance unit: 683 lm/W reads map radiance as W m^-2 sr^-1 (Blender's glTF
#: importer divides a sun's lux by the same 683 to get its strength in W/m^2)
LUX_PER_UNIT = 683.0


def quaternion_from_z(direction: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of the shortest rotation taking +z onto `direction`, so
    that a node's -Z axis (where a glTF directional light shines) points along -direction.

    Parameters
    ----------
    direction : array_like (3,), a direction (normalized here), camlight's world frame = glTF's.

    Returns
    -------
    numpy.ndarray : (4,) float64 unit quaternion (x, y, z, w), glTF's order; a half turn about
        +x for direction -z.
    """
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    if d[2] < -1 + 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    q = np.array([-d[1], d[0], 0.0, 1.0 + d[2]])
    return q / np.linalg.norm(q)


def gltf_document(lights, lux_per_unit: float = LUX_PER_UNIT, extras: dict | None = None
                  ) -> dict:
    """A glTF 2.0 scene with one KHR_lights_punctual directional light (and node) per light.

    Each light (anything with `direction` (3,) toward the light and `rgb` (3,) irradiance):
    color = rgb / max(rgb) (linear, max 1), intensity = lux_per_unit max(rgb) lux, so that
    color x intensity = lux_per_unit rgb. The node's rotation turns its -Z axis onto -direction:
    the light travels from the light toward the object at the origin. glTF's frame (right-handed,
    +Y up, an asset's front facing +Z) is camlight's world frame: no axis change.

    Parameters
    ----------
    lights : iterable of lights (`Light`, `DominantLight` or alike), each with `direction` (3,)
        (unit, world frame, toward the light) and `rgb` (3,) (irradiance: map radiance x sr);
        an optional `name`.
    lux_per_unit : float, lux per map irradiance unit (683 reads radiance as W m^-2 sr^-1).
    extras : dict or None, put under the scene's "extras".

    Returns
    -------
    dict : the glTF 2.0 JSON document (asset, KHR_lights_punctual lights, one scene, one node
        per light).
    """
    gl_lights, nodes = [], []
    for i, light in enumerate(lights):
        rgb = np.maximum(np.asarray(light.rgb, dtype=np.float64), 0.0)
        peak = float(rgb.max())
        color = (rgb / peak).tolist() if peak > 0 else [1.0, 1.0, 1.0]
        name = getattr(light, "name", None) or f"camlight_light_{i:03d}"
        gl_lights.append({"type": "directional", "name": name, "color": color,
                          "intensity": float(lux_per_unit * peak)})
        nodes.append({"name": name, "rotation": quaternion_from_z(light.direction).tolist(),
                      "extensions": {"KHR_lights_punctual": {"light": i}}})
    doc = {
        "asset": {"version": "2.0", "generator": "camlight"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": gl_lights}},
        "scene": 0,
        "scenes": [{"name": "camlight lights", "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
    }
    if extras:
        doc["scenes"][0]["extras"] = extras
    return doc
