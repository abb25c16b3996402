# Makes tests/data/bake/: a normal map Blender 3.4 bakes (Cycles, type NORMAL, tangent space)
# from a smooth high-poly sphere onto a coarse low-poly one, and the low-poly as .glb with
# Blender's tangents and that map as its normalTexture. test_bake_transform.cpp renders the
# low-poly with the map under MikkTSpace's documented transform and under the seed's
# re-orthogonalising one, and measures which comes closer to the sphere's own normals.
#
# CI never runs this (Blender is far too big to install there): its outputs are committed. To
# remake them (Debian 12: apt-get install -y blender):
#
#   blender -b --factory-startup --python-exit-code 1 --python tests/make_bake_fixture.py -- tests/data/bake
#
# Both spheres have radius 1, so the low-poly's vertices lie on the high-poly and its faces
# inside; the bake's rays start on the cage (the low-poly pushed out along its smooth normals)
# and go back along them.
import json
import os
import struct
import sys
import zlib

# Blender 3.4's glTF add-on still uses numpy.bool, which numpy 1.24 removed.
import numpy
numpy.bool = bool

import bmesh
import bpy

out_dir = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "tests/data/bake"
os.makedirs(out_dir, exist_ok=True)
SIZE = (512, 256)
MAP_NAME = "sphere_normal.png"

bpy.ops.object.select_all(action="SELECT")
bpy.ops.object.delete()


def smooth_sphere(segments, rings, name):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=segments, ring_count=rings, radius=1.0, calc_uvs=True)
    obj = bpy.context.active_object
    obj.name = name
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    # Triangles before the bake, so Blender's MikkTSpace and the exported file see the same ones.
    bmesh.ops.triangulate(bm, faces=bm.faces[:], quad_method="BEAUTY", ngon_method="BEAUTY")
    bm.to_mesh(obj.data)
    bm.free()
    for p in obj.data.polygons:
        p.use_smooth = True
    return obj


high = smooth_sphere(256, 128, "high")
low = smooth_sphere(8, 4, "low")

# The bake target: a float image (no 8-bit rounding), non-colour data.
image = bpy.data.images.new("normal", width=SIZE[0], height=SIZE[1], alpha=False, float_buffer=True)
image.colorspace_settings.name = "Non-Color"
mat = bpy.data.materials.new("baked")
mat.use_nodes = True
node = mat.node_tree.nodes.new("ShaderNodeTexImage")
node.image = image
mat.node_tree.nodes.active = node  # the bake writes into the active image node
low.data.materials.append(mat)

scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 16  # averaged over each texel's area
scene.cycles.use_denoising = False
bake = scene.render.bake
bake.use_selected_to_active = True
bake.use_cage = False
bake.cage_extrusion = 0.25  # the low-poly's faces sink at most 1 - cos²(22.5°) = 0.146 below the sphere
bake.normal_space = "TANGENT"
bake.normal_r, bake.normal_g, bake.normal_b = "POS_X", "POS_Y", "POS_Z"  # OpenGL: +Y up the image
bake.margin = 16
bpy.ops.object.select_all(action="DESELECT")
high.select_set(True)
low.select_set(True)
bpy.context.view_layer.objects.active = low
bpy.ops.object.bake(type="NORMAL")

# A 16-bit PNG written here from the float pixels (Blender's own writers would pass them
# through colour management): c = round(65535·v), row 0 at the top (Blender's row 0 is the bottom).
w, h = SIZE
px = numpy.array(image.pixels[:], dtype=numpy.float64).reshape(h, w, 4)[::-1, :, :3]
q = numpy.clip(numpy.round(px * 65535.0), 0, 65535).astype(">u2")
raw = b"".join(b"\x00" + q[y].tobytes() for y in range(h))


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0)) +
       chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
with open(os.path.join(out_dir, MAP_NAME), "wb") as f:
    f.write(png)

# The low-poly with Blender's tangents, then the map attached as its normalTexture (the
# exporter would re-encode the image at 8 bits, so the file is edited instead).
bpy.ops.object.select_all(action="DESELECT")
low.select_set(True)
bpy.context.view_layer.objects.active = low
glb_path = os.path.join(out_dir, "sphere_low.glb")
bpy.ops.export_scene.gltf(filepath=glb_path, export_format="GLB", use_selection=True, export_apply=True,
                          export_normals=True, export_tangents=True, export_texcoords=True,
                          export_materials="NONE", export_colors=False)
data = open(glb_path, "rb").read()
json_length = struct.unpack_from("<I", data, 12)[0]
doc = json.loads(data[20:20 + json_length])
binary = data[20 + json_length:]
doc["images"] = [{"uri": MAP_NAME}]
doc["samplers"] = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 33071, "wrapT": 33071}]
doc["textures"] = [{"sampler": 0, "source": 0}]
doc["materials"] = [{"name": "baked", "normalTexture": {"index": 0},
                     "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0,
                                              "roughnessFactor": 1.0}}]
for mesh in doc["meshes"]:
    for prim in mesh["primitives"]:
        prim["material"] = 0
text = json.dumps(doc, separators=(",", ":")).encode()
text += b" " * (-len(text) % 4)
out = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + len(binary)) + struct.pack("<I4s", len(text), b"JSON") + text + binary
with open(glb_path, "wb") as f:
    f.write(out)
print("wrote", glb_path, len(low.data.polygons), "triangles, and", MAP_NAME, SIZE)
