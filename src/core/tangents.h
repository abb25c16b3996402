// Per-vertex tangent frames (SPEC.md §4).
#pragma once

#include "core/mesh.h"

namespace vkdemo {

// Fills every vertex's tangent (T', m) from positions, normals and uvs; normals are read, never
// changed. Per face, (T B) comes from the inverse of the 2×2 UV matrix, with B = direction of
// decreasing t ("up the image"). Per vertex, the adjacent faces' T are combined weighted by
// corner angle, then T' = T orthonormalised against N, and m = sign det(T' B' N).
//
// Robustness:
//  - UV seams must already be split vertices; each side then gets its own frame.
//  - A vertex shared by faces of opposite handedness (mirrored UVs) is split: the faces of the
//    lighter sign (by corner angle) get an appended copy of the vertex, so indices change.
//  - Faces with zero UV area, collinear UVs or zero geometric area contribute nothing. A vertex
//    left without any contribution takes T' and m from its neighbours' frames, or else a stable
//    perpendicular to N with m = +1.
//  - A zero-length normal is replaced, for this computation only, by the angle-weighted face
//    normal (or +Z if that is zero too). Output is always finite, unit and ⟂ N.
// Indices past the last full triangle are ignored; all indices must be < vertices.size().
void computeTangents(Mesh& mesh);

} // namespace vkdemo
