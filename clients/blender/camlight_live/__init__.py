"""camlight live link: Blender's World lit by `camlight serve`, updated on a timer.

Install: Edit > Preferences > Add-ons > Install..., pick camlight_live.zip (built by
``python clients/blender/build_addon.py``), tick "camlight live link". Then Properties >
World > camlight: the server (``http://127.0.0.1:8765``) and its token, Connect.

What it sets:
- the World: an Environment Texture of the streamed glossy map (``/maps/glossy.hdr`` in the
  ``blender`` preset's lat-long: Blender's equirectangular mapping and z-up axes), strength 1:
  radiance in the camera's units, linear;
- optionally ("Add the dominant light"), a Sun lamp ``camlight_sun`` for the estimate's
  dominant light (``/latest.json``): pointing along it, colour its RGB, strength its irradiance
  E in the same units as the World (a World of strength 1 holds radiance in W/m^2/sr when a Sun
  of strength E gives E W/m^2: no 683 factor between the two). The World's map still holds that
  light (the glossy map is the room's whole light): the Sun adds shadows and a sharp highlight,
  and its energy on top, so lower "Sun share" (default 0) or keep it for shadows only;
- every "interval" seconds: the HTTP requests run on a worker thread, the World and the Sun are
  changed on Blender's main thread by a timer (bpy.app.timers), so the UI never waits on the
  network. "Update now" (``camlight.update_now``) does one update at once, also as a snapshot.

Only the standard library and bpy are used.
"""

bl_info = {
    "name": "camlight live link",
    "author": "camlight",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > World > camlight",
    "description": "The World lit live by camlight serve (a webcam as a light probe)",
    "category": "Lighting",
}

import json
import math
import os
import tempfile
import threading
import urllib.parse
import urllib.request

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty, StringProperty

#: camlight's world (x right, y up, z toward the viewer) -> Blender's (x right, y away, z up):
#: the `blender` preset's engine_from_world
BLENDER_FROM_CAMLIGHT = ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0))
IMAGE_NAME = "camlight_world"
SUN_NAME = "camlight_sun"

_state = {"running": False, "thread": None, "result": None, "error": None, "updates": 0,
          "frame": None}


def to_blender(direction):
    """A direction in camlight's world as Blender's (x, y, z)."""
    return tuple(sum(r[i] * direction[i] for i in range(3)) for r in BLENDER_FROM_CAMLIGHT)


def _settings(context=None):
    prefs = (context or bpy.context).preferences.addons[__name__].preferences
    return prefs.server.rstrip("/"), prefs.token


def _get(url, token):
    headers = {"Authorization": f"Bearer {token}"} if token else {}
    with urllib.request.urlopen(urllib.request.Request(url, headers=headers), timeout=10) as r:
        return r.read()


def fetch(server, token, size):
    """(the glossy map as .hdr bytes, the newest estimate's JSON): the network part of an
    update, safe on any thread."""
    query = urllib.parse.urlencode({"for": "blender", "layout": "latlong", "size": int(size)})
    hdr = _get(f"{server}/maps/glossy.hdr?{query}", token)
    latest = json.loads(_get(f"{server}/latest.json", token).decode("utf-8"))
    return hdr, latest


def _world_nodes(scene):
    world = scene.world or bpy.data.worlds.new("camlight")
    scene.world = world
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    env = nodes.get("camlight_environment")
    if env is None:
        env = nodes.new("ShaderNodeTexEnvironment")
        env.name = "camlight_environment"
        background = nodes.get("Background") or nodes.new("ShaderNodeBackground")
        output = nodes.get("World Output") or nodes.new("ShaderNodeOutputWorld")
        links.new(env.outputs["Color"], background.inputs["Color"])
        links.new(background.outputs["Background"], output.inputs["Surface"])
        background.inputs["Strength"].default_value = 1.0
    return env


def _linear(image):
    for name in ("Linear", "Linear Rec.709"):  # Blender 3.x, 4.x
        try:
            image.colorspace_settings.name = name
            return
        except TypeError:
            continue


def apply(scene, hdr, latest):
    """Set the World (and the Sun) from a fetched update; Blender's main thread only."""
    folder = os.path.join(tempfile.gettempdir(), f"camlight-blender-{os.getpid()}")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, "world.hdr")
    with open(path + ".tmp", "wb") as f:
        f.write(hdr)
    os.replace(path + ".tmp", path)
    image = bpy.data.images.get(IMAGE_NAME)
    if image is None:
        image = bpy.data.images.load(path)
        image.name = IMAGE_NAME
    else:
        image.filepath = path
        image.reload()
    _linear(image)
    _world_nodes(scene).image = image
    if scene.camlight.add_light and latest.get("dominant_light"):
        _set_sun(scene, latest["dominant_light"])
    elif SUN_NAME in bpy.data.objects:
        bpy.data.objects.remove(bpy.data.objects[SUN_NAME], do_unlink=True)
    _state["updates"] += 1
    _state["frame"] = latest.get("frame")


def _set_sun(scene, light):
    obj = bpy.data.objects.get(SUN_NAME)
    if obj is None:
        obj = bpy.data.objects.new(SUN_NAME, bpy.data.lights.new(SUN_NAME, "SUN"))
        scene.collection.objects.link(obj)
    rgb = [max(0.0, float(c)) for c in light["rgb"]]
    peak = max(max(rgb), 1e-12)
    obj.data.color = [c / peak for c in rgb]
    obj.data.energy = peak * scene.camlight.sun_share  # W/m^2 = the World's units
    d = to_blender(light["direction"])
    norm = math.sqrt(sum(c * c for c in d)) or 1.0
    # a Sun shines along its local -Z: local +Z points at the light
    from mathutils import Vector
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = Vector([c / norm for c in d]).to_track_quat("Z", "Y")


def _worker(server, token, size):
    try:
        _state["result"] = fetch(server, token, size)
        _state["error"] = None
    except Exception as exc:  # the server gone, a refused token: shown in the panel, retried
        _state["error"] = str(exc)


def _tick():
    if not _state["running"]:
        return None
    scene = bpy.context.scene
    thread = _state["thread"]
    if thread is None or not thread.is_alive():
        result, _state["result"] = _state["result"], None
        if result is not None:
            apply(scene, *result)
        server, token = _settings()
        _state["thread"] = threading.Thread(target=_worker, args=(server, token,
                                                                  scene.camlight.size),
                                            daemon=True)
        _state["thread"].start()
    return max(0.1, float(scene.camlight.interval))


class CamlightPreferences(bpy.types.AddonPreferences):
    bl_idname = __name__
    server: StringProperty(name="Server", default="http://127.0.0.1:8765",
                           description="camlight serve's address")
    token: StringProperty(name="Token", default="", subtype="PASSWORD",
                          description="camlight serve's token, if it has one")

    def draw(self, context):
        self.layout.prop(self, "server")
        self.layout.prop(self, "token")


class CamlightSettings(bpy.types.PropertyGroup):
    interval: FloatProperty(name="Interval", default=1.0, min=0.1, unit="TIME_ABSOLUTE",
                            description="seconds between updates")
    size: IntProperty(name="Rows", default=128, min=16, max=512,
                      description="rows of the World's lat-long map")
    add_light: BoolProperty(name="Add the dominant light", default=False,
                            description="a Sun lamp for the estimate's dominant light")
    sun_share: FloatProperty(name="Sun share", default=0.0, min=0.0, max=1.0,
                             description="the Sun's strength as a share of the light's "
                                         "irradiance (the World already holds the light)")


class CAMLIGHT_OT_connect(bpy.types.Operator):
    bl_idname = "camlight.connect"
    bl_label = "Connect"
    bl_description = "Update the World from camlight serve every interval"

    def execute(self, context):
        if not _state["running"]:
            _state["running"] = True
            bpy.app.timers.register(_tick, first_interval=0.0)
        return {"FINISHED"}


class CAMLIGHT_OT_disconnect(bpy.types.Operator):
    bl_idname = "camlight.disconnect"
    bl_label = "Disconnect"

    def execute(self, context):
        _state["running"] = False
        if bpy.app.timers.is_registered(_tick):
            bpy.app.timers.unregister(_tick)
        return {"FINISHED"}


class CAMLIGHT_OT_update_now(bpy.types.Operator):
    bl_idname = "camlight.update_now"
    bl_label = "Update now"
    bl_description = "One update at once (a snapshot of the lighting)"

    def execute(self, context):
        server, token = _settings(context)
        try:
            apply(context.scene, *fetch(server, token, context.scene.camlight.size))
        except Exception as exc:
            self.report({"ERROR"}, f"camlight: {exc}")
            return {"CANCELLED"}
        return {"FINISHED"}


class WORLD_PT_camlight(bpy.types.Panel):
    bl_label = "camlight"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "world"

    def draw(self, context):
        layout, settings = self.layout, context.scene.camlight
        layout.prop(context.preferences.addons[__name__].preferences, "server")
        row = layout.row()
        row.operator("camlight.disconnect" if _state["running"] else "camlight.connect")
        row.operator("camlight.update_now")
        layout.prop(settings, "interval")
        layout.prop(settings, "size")
        layout.prop(settings, "add_light")
        if settings.add_light:
            layout.prop(settings, "sun_share")
        status = _state["error"] or (f"{_state['updates']} updates, frame {_state['frame']}"
                                     if _state["updates"] else "not updated yet")
        layout.label(text=status)


CLASSES = (CamlightPreferences, CamlightSettings, CAMLIGHT_OT_connect, CAMLIGHT_OT_disconnect,
           CAMLIGHT_OT_update_now, WORLD_PT_camlight)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.camlight = bpy.props.PointerProperty(type=CamlightSettings)


def unregister():
    _state["running"] = False
    if bpy.app.timers.is_registered(_tick):
        bpy.app.timers.unregister(_tick)
    del bpy.types.Scene.camlight
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
