// Built-in shapes: geometry, uv footprint and the tangent frames computeTangents() gives them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/mesh/shapes.h"

using namespace vkdemo;

namespace {

// Angle between unit vectors; atan2 keeps precision near 0 where acos(dot) has none in float.
float angle(glm::vec3 a, glm::vec3 b) { return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)); }

glm::vec3 T(const Vertex& v) { return glm::vec3(v.tangent); }
glm::vec3 bitangent(const Vertex& v) { return v.tangent.w * glm::cross(v.normal, T(v)); }

// Per face: world displacement per unit s and per unit t (the columns of ∂p/∂(s,t)).
struct FaceJacobian {
  glm::vec3 dpds, dpdt;
};
FaceJacobian jacobian(const Mesh& m, size_t f) {
  const Vertex &a = m.vertices[m.indices[f]], &b = m.vertices[m.indices[f + 1]], &c = m.vertices[m.indices[f + 2]];
  const glm::vec2 e1 = b.uv - a.uv, e2 = c.uv - a.uv;
  const glm::vec3 q1 = b.position - a.position, q2 = c.position - a.position;
  const float det = e1.x * e2.y - e2.x * e1.y;
  return {(q1 * e2.y - q2 * e1.y) / det, (q2 * e1.x - q1 * e2.x) / det};
}

void expectCounterClockwiseOutward(const Mesh& m) {
  for (size_t f = 0; f < m.indices.size(); f += 3) {
    const Vertex &a = m.vertices[m.indices[f]], &b = m.vertices[m.indices[f + 1]], &c = m.vertices[m.indices[f + 2]];
    const glm::vec3 n = glm::cross(b.position - a.position, c.position - a.position);
    EXPECT_GT(glm::dot(n, a.normal + b.normal + c.normal), 0.0f) << "face " << f / 3;
  }
}

// Every vertex's frame is unit, ⟂ N, w = ±1, and turns per-face uv motion into world motion.
void expectFramesFollowUv(const Mesh& m, float maxDegrees) {
  float worst = 0;
  for (const Vertex& v : m.vertices) {
    ASSERT_NEAR(glm::length(T(v)), 1.0f, 1e-5f);
    ASSERT_NEAR(glm::dot(T(v), v.normal), 0.0f, 1e-5f);
  }
  for (size_t f = 0; f < m.indices.size(); f += 3) {
    const FaceJacobian j = jacobian(m, f);
    for (int k = 0; k < 3; ++k) {
      const Vertex& v = m.vertices[m.indices[f + k]];
      worst = std::max(worst, angle(T(v), glm::normalize(j.dpds)));
      worst = std::max(worst, angle(bitangent(v), glm::normalize(-j.dpdt)));
    }
  }
  EXPECT_LT(glm::degrees(worst), maxDegrees);
}

} // namespace

TEST(Shapes, SlabGeometryAndExactFootprint) {
  const float tile = 0.75f;
  const Mesh m = makeSlab(4, 3, 16, 12, tile);
  ASSERT_EQ(m.vertices.size(), 17u * 13u);
  ASSERT_EQ(m.indices.size(), 16u * 12u * 6u);
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const Vertex& v : m.vertices) {
    lo = glm::min(lo, v.position);
    hi = glm::max(hi, v.position);
    EXPECT_EQ(v.normal, glm::vec3(0, 1, 0));
    // Upright seen from +Y: T' = +X, up the image = −Z, right-handed.
    EXPECT_LT(glm::length(T(v) - glm::vec3(1, 0, 0)), 1e-6f);
    EXPECT_EQ(v.tangent.w, 1.0f);
    EXPECT_LT(glm::length(bitangent(v) - glm::vec3(0, 0, -1)), 1e-6f);
  }
  EXPECT_EQ(lo, glm::vec3(-2, 0, -1.5f));
  EXPECT_EQ(hi, glm::vec3(2, 0, 1.5f));
  expectCounterClockwiseOutward(m);
  for (size_t f = 0; f < m.indices.size(); f += 3) {
    const FaceJacobian j = jacobian(m, f);
    EXPECT_NEAR(glm::length(j.dpds), tile, 1e-5f);
    EXPECT_NEAR(glm::length(j.dpdt), tile, 1e-5f);
    EXPECT_NEAR(glm::dot(j.dpds, j.dpdt), 0.0f, 1e-5f);
  }
  expectFramesFollowUv(m, 1e-3f);
}

// Side: T' along the circumference toward increasing u, B' = +Y (t grows down the side), m = +1.
// Cap: like the slab.
TEST(Shapes, CylinderTangentsAreAnalytic) {
  const Mesh m = makeCylinder(0.6f, 1.5f, 48, 10, 0.5f);
  size_t sideCount = 0, capCount = 0;
  for (const Vertex& v : m.vertices) {
    EXPECT_EQ(v.tangent.w, 1.0f);
    if (v.normal.y == 0.0f) {
      ++sideCount;
      const float a = std::atan2(v.position.x, v.position.z);
      EXPECT_LT(glm::length(v.normal - glm::vec3(std::sin(a), 0, std::cos(a))), 1e-6f);
      EXPECT_LT(glm::length(T(v) - glm::vec3(std::cos(a), 0, -std::sin(a))), 1e-5f);
      EXPECT_LT(glm::length(bitangent(v) - glm::vec3(0, 1, 0)), 1e-5f);
    } else {
      ++capCount;
      EXPECT_EQ(v.normal, glm::vec3(0, 1, 0));
      EXPECT_FLOAT_EQ(v.position.y, 1.5f);
      // Cap uvs come from float sin/cos positions: ~1e-6 noise in the 2×2 inverse.
      EXPECT_LT(glm::length(T(v) - glm::vec3(1, 0, 0)), 1e-5f);
      EXPECT_LT(glm::length(bitangent(v) - glm::vec3(0, 0, -1)), 1e-5f);
    }
  }
  // No mirrored faces, so computeTangents added nothing: side (segments+1)(rings+1), cap
  // 1 + capRings·segments with capRings = round(48/2π) = 8.
  EXPECT_EQ(sideCount, 49u * 11u);
  EXPECT_EQ(capCount, 1u + 8u * 48u);
  expectCounterClockwiseOutward(m);
  expectFramesFollowUv(m, 3.8f); // chord vs tangent: half a segment, 3.75°
}

// The seam is a column of split vertices (u = 0 and u = n at the same place), both correct.
TEST(Shapes, CylinderSeamIsSplitAndTiles) {
  const float radius = 0.6f, tile = 0.5f;
  const Mesh m = makeCylinder(radius, 1.5f, 48, 10, tile);
  const float repeats = std::round(2 * std::numbers::pi_v<float> * radius / tile); // 8
  int atZero = 0, atEnd = 0;
  for (const Vertex& v : m.vertices) {
    if (v.normal.y != 0.0f || v.position.x != 0.0f || v.position.z < 0) continue;
    EXPECT_TRUE(v.uv.x == 0.0f || v.uv.x == repeats) << v.uv.x;
    (v.uv.x == 0.0f ? atZero : atEnd)++;
    EXPECT_LT(glm::length(T(v) - glm::vec3(1, 0, 0)), 1e-6f);
  }
  EXPECT_EQ(atZero, 11);
  EXPECT_EQ(atEnd, 11);
  // Rim: cap's outer ring and side's top row coincide bit for bit (no crack from rounding).
  size_t matched = 0;
  for (const Vertex& c : m.vertices)
    if (c.normal.y == 1.0f && std::abs(glm::length(glm::vec2(c.position.x, c.position.z)) - radius) < 1e-4f)
      for (const Vertex& s : m.vertices)
        if (s.normal.y == 0.0f && s.position == c.position) ++matched;
  EXPECT_EQ(matched, 48u + 1u); // the seam position is matched by both seam vertices
}

// Texel footprint: |∂p/∂u| ≈ |∂p/∂v| ≈ tileWorldSize. Cap exact; side square up to the chord
// factor and off tileWorldSize by C/(n·tile) (documented in shapes.h).
TEST(Shapes, CylinderFootprint) {
  const int segments = 64;
  for (float radius : {0.6f, 0.5f, float(6 * 0.5 / (2 * std::numbers::pi))}) {
    const float tile = 0.5f;
    const Mesh m = makeCylinder(radius, 1.2f, segments, 8, tile);
    const float circumference = 2 * std::numbers::pi_v<float> * radius;
    const float repeats = std::max(1.0f, std::round(circumference / tile));
    const float scale = circumference / (repeats * tile);
    EXPECT_FLOAT_EQ(cylinderSideRepeatSize(radius, tile), circumference / repeats);
    EXPECT_LE(std::abs(scale - 1), 0.5f / repeats + 1e-6f);
    const float dphi = 2 * std::numbers::pi_v<float> / segments;
    const float chord = 2 * std::sin(dphi / 2) / dphi; // chord / arc, 1 − dφ²/24
    float worstAniso = 0;
    for (size_t f = 0; f < m.indices.size(); f += 3) {
      const FaceJacobian j = jacobian(m, f);
      const float du = glm::length(j.dpds), dv = glm::length(j.dpdt);
      const bool cap = m.vertices[m.indices[f]].normal.y == 1.0f;
      if (cap) {
        EXPECT_NEAR(du, tile, 1e-5f);
        EXPECT_NEAR(dv, tile, 1e-5f);
      } else {
        EXPECT_NEAR(du, tile * scale * chord, 1e-4f * tile);
        EXPECT_NEAR(dv, tile * scale, 1e-4f * tile);
        worstAniso = std::max(worstAniso, std::abs(du / dv - 1));
      }
    }
    EXPECT_LT(worstAniso, dphi * dphi / 24 + 1e-5f);
    std::printf("[ info ] r=%.4f: n=%g repeats, side |dp/dv|/tile - 1 = %+.4f, |du|/|dv| - 1 = %.2e\n", radius, repeats,
                scale - 1, worstAniso);
  }
}
