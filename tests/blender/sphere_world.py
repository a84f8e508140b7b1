"""Run inside Blender (blender -b --factory-startup --python this.py -- MAP OUT.exr SIZE):
a white diffuse sphere lit only by the world's Environment Texture (MAP, equirectangular, as a
Blender user loads one), seen by an orthographic camera on -Y looking +Y (Blender's front view:
image right = +X, up = +Z), rendered with Cycles on the CPU to a float EXR."""

import math
import sys

import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
map_path, out_path, size = argv[0], argv[1], int(argv[2])

scene = bpy.context.scene
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj, do_unlink=True)

world = bpy.data.worlds.new("camlight") if scene.world is None else scene.world
scene.world = world
world.use_nodes = True
nodes, links = world.node_tree.nodes, world.node_tree.links
nodes.clear()
env = nodes.new("ShaderNodeTexEnvironment")
env.image = bpy.data.images.load(map_path)
env.image.colorspace_settings.name = "Linear"  # radiance as stored (Blender 3.x's name)
background = nodes.new("ShaderNodeBackground")
output = nodes.new("ShaderNodeOutputWorld")
links.new(env.outputs["Color"], background.inputs["Color"])
links.new(background.outputs["Background"], output.inputs["Surface"])

bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=1.0)
sphere = bpy.context.active_object
bpy.ops.object.shade_smooth()
material = bpy.data.materials.new("white")
material.use_nodes = True
mnodes = material.node_tree.nodes
mnodes.clear()
diffuse = mnodes.new("ShaderNodeBsdfDiffuse")
diffuse.inputs["Color"].default_value = (1, 1, 1, 1)
mout = mnodes.new("ShaderNodeOutputMaterial")
material.node_tree.links.new(diffuse.outputs["BSDF"], mout.inputs["Surface"])
sphere.data.materials.append(material)

cam_data = bpy.data.cameras.new("cam")
cam_data.type = "ORTHO"
cam_data.ortho_scale = 2.0
cam = bpy.data.objects.new("cam", cam_data)
scene.collection.objects.link(cam)
cam.location = (0.0, -5.0, 0.0)
cam.rotation_euler = (math.pi / 2, 0.0, 0.0)  # local -Z onto +Y, local +Y onto +Z
scene.camera = cam

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 64
scene.cycles.use_denoising = False
scene.cycles.max_bounces = 1
scene.render.resolution_x = scene.render.resolution_y = size
scene.render.resolution_percentage = 100
scene.render.film_transparent = True
scene.view_settings.view_transform = "Standard"
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.filepath = out_path
bpy.ops.render.render(write_still=True)
