// Per-vertex tangent frames (SPEC.md §4), by two methods.
#pragma once

#include <cstddef>

#include "core/mesh/mesh.h"

namespace vkdemo {

enum class TangentMethod {
  // Mikkelsen's MikkTSpace, the frames glTF asks for and that Blender, bakers and engines
  // agree on (src/core/mesh/mikktspace.cpp). The default wherever tangents are made.
  MikkTSpace,
  // The lecture notes' own method: the per-face (T B) averaged per vertex, Gram-Schmidt.
  Average,
};

const char* toString(TangentMethod method);

// What computeTangents() did, for the caller to report.
struct TangentReport {
  size_t verticesAdded = 0;       // copies appended where one vertex needs several frames
  size_t degenerateTriangles = 0; // no geometric area (mikktspace: two corners at one position)
  size_t zeroUvAreaTriangles = 0; // no (or collinear) UV area: they take their neighbours' frames
  size_t fallbackCorners = 0;     // corners no usable face reached: a fixed T' ⟂ N, m = +1
};

// Fills every vertex's tangent (T' unit and ⟂ N, w = m = ±1, B' = m·cross(N, T') pointing "up
// the image", toward −t) from positions, normals and uvs. Normals are read, never changed.
// Vertices whose corners need different frames are split: copies are appended and indices
// redirected, nothing else changes. Indices past the last full triangle are ignored. The output
// is finite whatever the input (zero-area triangles, zero normals, NaN).
//
// Throws std::invalid_argument if an index is out of range, or if the mesh has triangles but
// none has UV area: tangents need texture coordinates (a mesh without TEXCOORD_0 has all its
// uvs at 0, and no frame can be made from it).
//
//  - MikkTSpace runs on (s, 1 − t), the v-up coordinates the algorithm is defined for, so its
//    bitangent sign is glTF's w as it stands.
//  - Average: per face, (T B) from the inverse of the 2×2 UV matrix with B = direction of
//    decreasing t; per vertex, the faces' T weighted by corner angle, then T' = T
//    orthonormalised against N, m = sign det(T' B' N). UV seams must already be split
//    vertices (they are in any indexed mesh); a vertex shared by faces of opposite handedness
//    (mirrored UVs) is split, the faces of the lighter sign (by corner angle) getting the copy.
//    Faces with zero UV or geometric area contribute nothing; a vertex left without any
//    contribution takes T' and m from its neighbours, or else a stable perpendicular, m = +1.
//    A zero normal is replaced, for this computation only, by the angle-weighted face normal.
TangentReport computeTangents(Mesh& mesh, TangentMethod method = TangentMethod::MikkTSpace);

} // namespace vkdemo
