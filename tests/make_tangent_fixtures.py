# Makes the MikkTSpace reference meshes in tests/data/tangents/: Blender 3.4 computes their
# tangents (Mesh.calc_tangents(), its MikkTSpace) and its glTF exporter writes them as TANGENT.
# test_tangents_gltf.cpp strips TANGENT, recomputes it and compares.
#
# CI never runs this (Blender is far too big to install there): the .glb files it writes are
# committed. To remake them (Debian 12: apt-get install -y blender):
#
#   blender -b --factory-startup --python tests/make_tangent_fixtures.py -- tests/data/tangents
#
# Every mesh is triangulated here, before export, so Blender's MikkTSpace runs on exactly the
# triangles that end up in the file (on quads it would split them its own way).
import math
import os
import sys

# Blender 3.4's glTF add-on still uses numpy.bool, which numpy 1.24 removed.
import numpy
numpy.bool = bool

import bmesh
import bpy

out_dir = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "tests/data/tangents"
os.makedirs(out_dir, exist_ok=True)


def clear_scene():
    bpy.ops.object.select_all(action="SELECT")
    bpy.ops.object.delete()
    for mesh in list(bpy.data.meshes):
        bpy.data.meshes.remove(mesh)


def triangulate(obj):
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    # BEAUTY / BEAUTY: the same split Blender's Triangulate modifier makes by default.
    bmesh.ops.triangulate(bm, faces=bm.faces[:], quad_method="BEAUTY", ngon_method="BEAUTY")
    bm.to_mesh(obj.data)
    bm.free()


def export(obj, name):
    bpy.ops.object.select_all(action="DESELECT")
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    path = os.path.join(out_dir, name + ".glb")
    bpy.ops.export_scene.gltf(filepath=path, export_format="GLB", use_selection=True, export_apply=True,
                              export_normals=True, export_tangents=True, export_texcoords=True,
                              export_materials="NONE", export_colors=False)
    print("wrote", path, len(obj.data.polygons), "triangles")


def uv_layer(obj):
    return obj.data.uv_layers.active.data


# 1. A UV sphere, smooth: the poles' fans, a seam, and curvature everywhere.
clear_scene()
bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=1.0, calc_uvs=True)
sphere = bpy.context.active_object
bpy.ops.object.shade_smooth()
triangulate(sphere)
export(sphere, "uv_sphere")

# 2. A bumpy plane whose UVs are mirrored across x = 0: the centre column's vertices have the
#    same uv on both sides, so MikkTSpace must keep the two handednesses in separate groups.
clear_scene()
bpy.ops.mesh.primitive_grid_add(x_subdivisions=12, y_subdivisions=9, size=2.0, calc_uvs=True)
plane = bpy.context.active_object
for v in plane.data.vertices:
    x, y = v.co.x, v.co.y
    v.co.z = 0.15 * math.sin(2.0 * x + 0.5) * math.cos(1.7 * y) + 0.05 * x * y
bpy.ops.object.shade_smooth()
triangulate(plane)
uvs = uv_layer(plane)
for poly in plane.data.polygons:
    for li in poly.loop_indices:
        co = plane.data.vertices[plane.data.loops[li].vertex_index].co
        # Slightly rotated and anisotropic so no axis is special; |x| mirrors the left half.
        u, v = 0.4 * abs(co.x), 0.3 * co.y + 0.05 * co.x
        uvs[li].uv = (0.5 + u * math.cos(0.3) - v * math.sin(0.3), 0.5 + u * math.sin(0.3) + v * math.cos(0.3))
export(plane, "mirrored_plane")

# 3. A cylinder, sides smooth and caps flat (auto smooth at 30 degrees, so split normals), with
#    Blender's UV layout: a seam down the side and the caps as separate islands.
clear_scene()
bpy.ops.mesh.primitive_cylinder_add(vertices=20, radius=0.6, depth=1.5, calc_uvs=True)
cylinder = bpy.context.active_object
bpy.ops.object.shade_smooth()
cylinder.data.use_auto_smooth = True
cylinder.data.auto_smooth_angle = math.radians(30.0)
triangulate(cylinder)
export(cylinder, "cylinder_seam")

# 4. A curved grid where some triangles have zero UV area: all three corners at one uv, two
#    corners at one uv, or three collinear uvs. Their neighbours must still match Blender.
clear_scene()
bpy.ops.mesh.primitive_grid_add(x_subdivisions=10, y_subdivisions=10, size=2.0, calc_uvs=True)
grid = bpy.context.active_object
for v in grid.data.vertices:
    v.co.z = 0.2 * math.cos(1.3 * v.co.x) * math.sin(0.9 * v.co.y + 0.3)
bpy.ops.object.shade_smooth()
triangulate(grid)
uvs = uv_layer(grid)
for poly in grid.data.polygons:
    loops = list(poly.loop_indices)
    kind = poly.index % 7
    if kind == 0:  # all three corners at the first corner's uv
        for li in loops[1:]:
            uvs[li].uv = uvs[loops[0]].uv.copy()
    elif kind == 3:  # two corners at one uv
        uvs[loops[2]].uv = uvs[loops[1]].uv.copy()
    elif kind == 5:  # collinear: the third corner at the midpoint of the other two
        a, b = uvs[loops[0]].uv.copy(), uvs[loops[1]].uv.copy()
        uvs[loops[2]].uv = (0.5 * (a.x + b.x), 0.5 * (a.y + b.y))
export(grid, "zero_area_uvs")
