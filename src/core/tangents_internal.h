// Shared by the two tangent methods (tangents.cpp, mikktspace.cpp); not part of the API.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/tangents.h"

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
// list[start[k] .. start[k + 1]). Counted and placed in parallel, then each group sorted.
struct CornerLists {
  std::vector<uint32_t> start, list;
};

template <class KeyOf> CornerLists cornersByKey(size_t nCorners, size_t nKeys, KeyOf keyOf) {
  CornerLists l;
  l.start.assign(nKeys + 1, 0);
  const auto each = [&](size_t n, size_t grain, auto body) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) body(i);
    });
  };
  each(nCorners, 8192, [&](size_t c) {
    std::atomic_ref<uint32_t>(l.start[keyOf(c) + 1]).fetch_add(1, std::memory_order_relaxed);
  });
  for (size_t k = 0; k < nKeys; ++k) l.start[k + 1] += l.start[k];
  l.list.resize(nCorners);
  // Placing moves start[k] to k's end, which is k + 1's start: shifted back afterwards.
  each(nCorners, 8192, [&](size_t c) {
    l.list[std::atomic_ref<uint32_t>(l.start[keyOf(c)]).fetch_add(1, std::memory_order_relaxed)] = uint32_t(c);
  });
  for (size_t k = nKeys; k > 0; --k) l.start[k] = l.start[k - 1];
  l.start[0] = 0;
  each(nKeys, 1024, [&](size_t k) { std::sort(l.list.begin() + l.start[k], l.list.begin() + l.start[k + 1]); });
  return l;
}

} // namespace vkdemo
