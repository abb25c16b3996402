# Blender's Cycles normal bake of the same files `vkdemo bench bake` bakes, for its timing and
# accuracy table. Run by the benchmark as
#   blender -b --factory-startup --python bench/blender_bake.py -- HIGH.glb LOW.glb OUT.exr SIZE EXTRUSION MAX_DISTANCE
# The whole process (start, import, bake, save) is what the benchmark times.
import sys

import numpy

numpy.bool = bool  # Blender 3.4's glTF importer still uses numpy.bool, gone from numpy 1.24
import bpy

high_path, low_path, out_path, size, extrusion, max_distance = sys.argv[sys.argv.index("--") + 1:]
size = int(size)

bpy.ops.wm.read_factory_settings(use_empty=True)


def load(path):
    bpy.ops.import_scene.gltf(filepath=path)
    return next(o for o in bpy.context.selected_objects if o.type == "MESH")


high = load(high_path)
low = load(low_path)

scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 1
scene.render.bake.margin = 16
scene.render.bake.margin_type = "EXTEND"

image = bpy.data.images.new("bake", size, size, float_buffer=True)
image.colorspace_settings.name = "Non-Color"
material = bpy.data.materials.new("bake")
material.use_nodes = True
node = material.node_tree.nodes.new("ShaderNodeTexImage")
node.image = image
material.node_tree.nodes.active = node
low.data.materials.clear()
low.data.materials.append(material)

bpy.ops.object.select_all(action="DESELECT")
high.select_set(True)
low.select_set(True)
bpy.context.view_layer.objects.active = low
bpy.ops.object.bake(type="NORMAL", normal_space="TANGENT", use_selected_to_active=True,
                    cage_extrusion=float(extrusion), max_ray_distance=float(max_distance))

image.filepath_raw = out_path
image.file_format = "OPEN_EXR"
image.save()
