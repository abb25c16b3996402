#include "core/mesh/shapes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/mesh/tangents.h"

namespace vkdemo {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void addVertex(Mesh& m, glm::vec3 p, glm::vec3 n, glm::vec2 uv) {
  m.vertices.push_back(Vertex{p, n, uv, glm::vec4(0)});
}

void addTriangle(Mesh& m, uint32_t a, uint32_t b, uint32_t c) {
  m.indices.insert(m.indices.end(), {a, b, c});
}

int repeatsAround(float radius, float tileWorldSize) {
  return std::max(1, int(std::lround(kTwoPi * radius / tileWorldSize)));
}

} // namespace

Mesh makeSlab(float sizeX, float sizeZ, int cellsX, int cellsZ, float tileWorldSize) {
  cellsX = std::max(1, cellsX);
  cellsZ = std::max(1, cellsZ);
  Mesh m;
  m.vertices.reserve(size_t(cellsX + 1) * size_t(cellsZ + 1));
  for (int j = 0; j <= cellsZ; ++j)
    for (int i = 0; i <= cellsX; ++i) {
      const float x = sizeX * (float(i) / float(cellsX) - 0.5f);
      const float z = sizeZ * (float(j) / float(cellsZ) - 0.5f);
      // t grows with +z, so "up the image" is −Z and the frame (+X, −Z, +Y) is right-handed.
      addVertex(m, {x, 0, z}, {0, 1, 0}, glm::vec2(x + 0.5f * sizeX, z + 0.5f * sizeZ) / tileWorldSize);
    }
  const auto at = [&](int i, int j) { return uint32_t(j * (cellsX + 1) + i); };
  for (int j = 0; j < cellsZ; ++j)
    for (int i = 0; i < cellsX; ++i) {
      addTriangle(m, at(i, j), at(i, j + 1), at(i + 1, j));
      addTriangle(m, at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
    }
  computeTangents(m);
  return m;
}

float cylinderSideRepeatSize(float radius, float tileWorldSize) {
  return float(kTwoPi * radius / repeatsAround(radius, tileWorldSize));
}

Mesh makeCylinder(float radius, float height, int segments, int rings, float tileWorldSize) {
  segments = std::max(3, segments);
  rings = std::max(1, rings);
  const int repeats = repeatsAround(radius, tileWorldSize);
  const float repeatSize = cylinderSideRepeatSize(radius, tileWorldSize);
  // One table of directions for side and cap, with the seam column reusing angle 0 exactly,
  // so coincident vertices are bit-identical and displacement cannot open a crack there.
  std::vector<glm::vec3> dir(size_t(segments) + 1);
  for (int k = 0; k < segments; ++k) {
    const double a = kTwoPi * k / segments;
    dir[size_t(k)] = glm::vec3(float(std::sin(a)), 0.0f, float(std::cos(a)));
  }
  dir[size_t(segments)] = dir[0];

  Mesh m;
  // Side: angle a gives p = (r sin a, y, r cos a), so increasing a (and u) runs toward +X at the
  // front (+Z): seen from outside with +Y up the image is upright. t = 0 at the rim, growing down.
  for (int j = 0; j <= rings; ++j) {
    const float y = height * float(j) / float(rings);
    for (int k = 0; k <= segments; ++k) {
      const float u = float(repeats) * float(k) / float(segments);
      addVertex(m, radius * dir[size_t(k)] + glm::vec3(0, y, 0), dir[size_t(k)],
                {u, (height - y) / repeatSize});
    }
  }
  const auto side = [&](int k, int j) { return uint32_t(j * (segments + 1) + k); };
  for (int j = 0; j < rings; ++j)
    for (int k = 0; k < segments; ++k) {
      addTriangle(m, side(k, j), side(k + 1, j), side(k, j + 1));
      addTriangle(m, side(k + 1, j), side(k + 1, j + 1), side(k, j + 1));
    }

  // Cap: centre plus concentric rings spaced about one side segment apart. Planar uv needs no
  // seam, so each ring has `segments` vertices.
  const int capRings = std::max(1, int(std::lround(segments / kTwoPi)));
  const auto capUv = [&](glm::vec3 p) { return glm::vec2(p.x + radius, p.z + radius) / tileWorldSize; };
  const uint32_t centre = uint32_t(m.vertices.size());
  addVertex(m, {0, height, 0}, {0, 1, 0}, capUv({0, height, 0}));
  for (int r = 1; r <= capRings; ++r) {
    const float rr = r == capRings ? radius : radius * float(r) / float(capRings);
    for (int k = 0; k < segments; ++k) {
      const glm::vec3 p = rr * dir[size_t(k)] + glm::vec3(0, height, 0);
      addVertex(m, p, {0, 1, 0}, capUv(p));
    }
  }
  const auto cap = [&](int r, int k) { return centre + 1 + uint32_t((r - 1) * segments + k % segments); };
  // Increasing angle is counter-clockwise seen from +Y.
  for (int k = 0; k < segments; ++k) addTriangle(m, centre, cap(1, k), cap(1, k + 1));
  for (int r = 1; r < capRings; ++r)
    for (int k = 0; k < segments; ++k) {
      addTriangle(m, cap(r, k), cap(r + 1, k), cap(r + 1, k + 1));
      addTriangle(m, cap(r, k), cap(r + 1, k + 1), cap(r, k + 1));
    }
  computeTangents(m);
  return m;
}

} // namespace vkdemo
