// Shared by the two tangent methods (tangents.cpp, mikktspace.cpp); not part of the API.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/mesh/tangents.h"

namespace vkdemo {

TangentReport computeAverageTangents(Mesh& mesh);
TangentReport computeMikkTSpaceTangents(Mesh& mesh);

// Unit vector ⟂ n (n unit), from the axis least aligned with n, so the projection is well
// conditioned and the result does not flicker between nearby normals.
glm::dvec3 anyPerpendicular(const glm::dvec3& n);

// Per vertex, the unit normal used for the frames: the vertex's own, or the angle-weighted face
// normal where the vertex's is zero or not finite (+Z if that is unusable too). Empty when
// every vertex's own normal is usable: then it is normalize(vertex.normal).
std::vector<glm::dvec3> usableNormals(const Mesh& mesh);

// Corners grouped by a vertex key, each group in corner order: group k is
// list[start[k] .. start[k + 1]). Counted and placed in one sequential pass each, which keeps
// every group in corner order without sorting (and beats atomic counters on two cores).
struct CornerLists {
  std::vector<uint32_t> start, list;
};

template <class KeyOf> CornerLists cornersByKey(size_t nCorners, size_t nKeys, KeyOf keyOf) {
  CornerLists l;
  l.start.assign(nKeys + 1, 0);
  for (size_t c = 0; c < nCorners; ++c) ++l.start[keyOf(c) + 1];
  for (size_t k = 0; k < nKeys; ++k) l.start[k + 1] += l.start[k];
  l.list.resize(nCorners);
  // Placing moves start[k] to k's end, which is k + 1's start: shifted back afterwards.
  for (size_t c = 0; c < nCorners; ++c) l.list[l.start[keyOf(c)]++] = uint32_t(c);
  for (size_t k = nKeys; k > 0; --k) l.start[k] = l.start[k - 1];
  l.start[0] = 0;
  return l;
}

} // namespace vkdemo
