"""Run inside Blender (blender -b --factory-startup --python this.py -- ADDON.zip SERVER OUT.json):
install the camlight live link add-on from its zip as a user does (Preferences > Add-ons >
Install, then enable), point it at SERVER, update once by the timer's own path and once more,
and write what the World holds to OUT.json: the brightest direction of the World's map as
Blender maps it (the Environment Texture's equirectangular mapping, Blender's axes), the
updates counted, the Sun's strength and direction."""

import json
import math
import sys

import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
zip_path, server, out_path = argv[0], argv[1], argv[2]

bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
bpy.ops.preferences.addon_enable(module="camlight_live")
import camlight_live  # noqa: E402  (installed just now)

prefs = bpy.context.preferences.addons["camlight_live"].preferences
prefs.server = server
scene = bpy.context.scene
scene.camlight.size = 128
scene.camlight.add_light = True
scene.camlight.sun_share = 1.0

# the timer's path: a fetch on a worker thread, applied by the next tick on this thread
# (a background Blender runs no event loop, so the ticks are called here)
bpy.ops.camlight.connect()
state = camlight_live._state
for _ in range(200):
    camlight_live._tick()
    if state["thread"] is not None:
        state["thread"].join(timeout=30)
    if state["updates"] >= 2:
        break
bpy.ops.camlight.disconnect()
assert state["updates"] >= 2, state

image = bpy.data.images[camlight_live.IMAGE_NAME]
w, h = image.size
pixels = list(image.pixels[:])  # RGBA floats, rows bottom first
best = None
level = []
lum = [0.2126 * pixels[4 * i] + 0.7152 * pixels[4 * i + 1] + 0.0722 * pixels[4 * i + 2]
       for i in range(w * h)]
lo, hi = min(lum), max(lum)
cx = cy = cz = 0.0
for i, y in enumerate(lum):
    if y < lo + 0.9 * (hi - lo):
        continue
    row_from_bottom, col = divmod(i, w)
    # Cycles' equirectangular mapping: u = 0.5 - atan2(d.y, d.x) / 2pi,
    # v (from the bottom) = 0.5 + asin(d.z) / pi; the pixel centre's direction, weighted by its
    # solid angle (cos of the elevation)
    u, v = (col + 0.5) / w, (row_from_bottom + 0.5) / h
    phi, elev = (0.5 - u) * 2 * math.pi, (v - 0.5) * math.pi
    weight = math.cos(elev) * y
    cx += weight * math.cos(elev) * math.cos(phi)
    cy += weight * math.cos(elev) * math.sin(phi)
    cz += weight * math.sin(elev)
norm = math.sqrt(cx * cx + cy * cy + cz * cz)
sun = bpy.data.objects.get(camlight_live.SUN_NAME)
sun_dir = None
if sun is not None:
    sun_dir = list(sun.matrix_world.to_3x3() @ __import__("mathutils").Vector((0, 0, 1)))
env = scene.world.node_tree.nodes["camlight_environment"]
with open(out_path, "w") as f:
    json.dump({"brightest_blender": [cx / norm, cy / norm, cz / norm], "size": [w, h],
               "updates": state["updates"], "frame": state["frame"],
               "world_image": env.image.name, "colorspace": image.colorspace_settings.name,
               "sun_energy": sun.data.energy if sun else None, "sun_direction": sun_dir}, f)
