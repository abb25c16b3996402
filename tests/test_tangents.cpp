// computeTangents() against analytic frames (SPEC.md §4; uv follows glTF, t grows down).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <ostream>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "core/mesh/tangents.h"

using namespace vkdemo;

namespace {

constexpr float kEps = 1e-5f;

// Angle between unit vectors; atan2 keeps precision near 0 where acos(dot) has none in float.
float angle(glm::vec3 a, glm::vec3 b) { return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)); }

glm::vec3 T(const Vertex& v) { return glm::vec3(v.tangent); }
glm::vec3 bitangent(const Vertex& v) { return v.tangent.w * glm::cross(v.normal, T(v)); }

void expectVec(glm::vec3 got, glm::vec3 want, float tol, const std::string& what) {
  EXPECT_LT(glm::length(got - want), tol) << what << ": got (" << got.x << ", " << got.y << ", " << got.z
                                          << ") want (" << want.x << ", " << want.y << ", " << want.z << ")";
}

// Finite, unit, ⟂ normal (when the normal is usable), w exactly ±1.
void expectWellFormed(const Mesh& m) {
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    const Vertex& v = m.vertices[i];
    for (int k = 0; k < 4; ++k) ASSERT_TRUE(std::isfinite(v.tangent[k])) << "vertex " << i;
    EXPECT_NEAR(glm::length(T(v)), 1.0f, kEps) << "vertex " << i;
    EXPECT_TRUE(v.tangent.w == 1.0f || v.tangent.w == -1.0f) << "vertex " << i;
    if (glm::length(v.normal) > 0.5f) {
      EXPECT_NEAR(glm::dot(T(v), glm::normalize(v.normal)), 0.0f, kEps) << "vertex " << i;
    }
  }
}

// An n×n grid over [0,1]² of a plane through `origin` spanned by X = axisX, Z = axisZ (normal
// = cross(axisZ, axisX)), interior vertices jittered and diagonals alternating so corner
// angles vary; uv from `uvOf(x, z)`.
template <class UvOf>
Mesh jitteredPlane(int n, glm::vec3 axisX, glm::vec3 axisZ, UvOf uvOf) {
  Mesh m;
  const glm::vec3 normal = glm::normalize(glm::cross(axisZ, axisX));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      float x = float(i) / n, z = float(j) / n;
      if (i > 0 && i < n && j > 0 && j < n) {
        x += 0.3f / n * std::sin(float(7 * i + 3 * j));
        z += 0.3f / n * std::cos(float(5 * i + 11 * j));
      }
      m.vertices.push_back({x * axisX + z * axisZ, normal, uvOf(x, z), glm::vec4(0)});
    }
  const auto at = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      // Counter-clockwise around `normal` either way.
      if ((i + j) % 2) m.indices.insert(m.indices.end(), {at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)});
      else m.indices.insert(m.indices.end(), {at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i + 1, j)});
    }
  return m;
}

} // namespace

// gtest prints parameters through this (found by argument-dependent lookup).
namespace vkdemo {
void PrintTo(TangentMethod method, std::ostream* os) { *os << toString(method); }
} // namespace vkdemo

namespace {

// Every test that both methods must pass runs once per method.
class TangentMethods : public ::testing::TestWithParam<TangentMethod> {};
INSTANTIATE_TEST_SUITE_P(Both, TangentMethods, ::testing::Values(TangentMethod::MikkTSpace, TangentMethod::Average),
                         [](const auto& info) { return std::string(toString(info.param)); });

// MikkTSpace computes face tangents in float, as its reference does: ~1e-6 off the exact frame.
float frameTolerance(TangentMethod m) { return m == TangentMethod::MikkTSpace ? 1e-5f : 1e-6f; }

struct AffineCase {
  const char* name;
  glm::mat2 M; // (s, t) = M·(x, z) + offset; glm::mat2 is column-major
  glm::vec2 offset;
  float m;     // handedness worked out by hand
};

} // namespace

// On a plane, (s, t) affine in (x, z) gives one exact (T, B) everywhere: T = ∂p/∂s and
// B = −∂p/∂t from the inverse of M. Every vertex must reproduce it, whatever the corner angles.
TEST_P(TangentMethods, PlaneWithAffineUvsMatchesAnalyticFrame) {
  const float c = std::cos(0.5236f), s = std::sin(0.5236f);
  const AffineCase cases[] = {
      {"identity", glm::mat2(1, 0, 0, 1), {0, 0}, +1},
      {"rotated 30deg scaled 2", 2.0f * glm::mat2(c, s, -s, c), {0.3f, -0.7f}, +1},
      {"anisotropic", glm::mat2(3, 0, 0, 0.5f), {10, 20}, +1},
      {"skewed", glm::mat2(1, 0, 0.7f, 1), {0, 0}, +1},
      {"mirrored s", glm::mat2(-1, 0, 0, 1), {1, 0}, -1},
      {"mirrored t", glm::mat2(1, 0, 0, -1), {0, 1}, -1},
      {"rotated and mirrored", glm::mat2(c, s, s, -c), {0, 0}, -1},
      {"skewed and mirrored", glm::mat2(0.5f, 0.2f, 1.5f, -0.8f), {100.25f, -3}, -1},
  };
  // The plane itself is tilted, so no axis is special.
  const glm::mat3 R = glm::mat3(glm::rotate(glm::mat4(1), 0.7f, glm::normalize(glm::vec3(1, 2, 0.5f))));
  const glm::vec3 ax = R * glm::vec3(1, 0, 0), az = R * glm::vec3(0, 0, 1), n = R * glm::vec3(0, 1, 0);
  for (const AffineCase& k : cases) {
    SCOPED_TRACE(k.name);
    Mesh m = jitteredPlane(6, ax, az, [&](float x, float z) { return k.M * glm::vec2(x, z) + k.offset; });
    const size_t count = m.vertices.size();
    computeTangents(m, GetParam());
    ASSERT_EQ(m.vertices.size(), count) << "no split expected on a single-handed plane";
    const glm::mat2 inv = glm::inverse(k.M);
    const glm::vec3 tWant = inv[0][0] * ax + inv[0][1] * az;    // ∂p/∂s
    const glm::vec3 bWant = -(inv[1][0] * ax + inv[1][1] * az); // −∂p/∂t
    ASSERT_FLOAT_EQ(glm::sign(glm::dot(glm::cross(tWant, bWant), n)), k.m) << "hand-worked m disagrees with the formula";
    expectWellFormed(m);
    for (const Vertex& v : m.vertices) {
      // 1e-4: float uvs such as 20 + 0.5z carry ~2e-5 relative error into the 2×2 inverse.
      expectVec(T(v), glm::normalize(tWant), 1e-4f, "T'");
      EXPECT_EQ(v.tangent.w, k.m);
      // B' is B orthonormalised: same side of T' as B.
      EXPECT_GT(glm::dot(bitangent(v), bWant), 0.0f);
    }
  }
}

// On a curved surface the per-vertex frame must still turn uv motion into world motion: per
// face, +u moves along +T' and "up the image" (−t) along +B'. Conformal uvs so both are tested.
TEST_P(TangentMethods, FrameReconstructsFaceUvDerivatives) {
  for (float mirror : {1.0f, -1.0f}) {
    SCOPED_TRACE(mirror > 0 ? "direct" : "mirrored");
    Mesh m;
    const int n = 32;
    const auto surface = [](float x, float y) { return glm::vec3(x, y, 0.15f * std::sin(3 * x) * std::cos(2 * y)); };
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const float x = float(i) / n, y = float(j) / n;
        const glm::vec3 dx = (surface(x + 1e-3f, y) - surface(x - 1e-3f, y));
        const glm::vec3 dy = (surface(x, y + 1e-3f) - surface(x, y - 1e-3f));
        // uv rotated by 0.4 rad, scaled 3, mirrored in s on the second pass.
        const float a = 0.4f;
        const glm::vec2 uv(mirror * 3 * (std::cos(a) * x - std::sin(a) * y), 3 * (std::sin(a) * x + std::cos(a) * y));
        m.vertices.push_back({surface(x, y), glm::normalize(glm::cross(dx, dy)), uv, glm::vec4(0)});
      }
    const auto at = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
    computeTangents(m, GetParam());
    expectWellFormed(m);
    float worstT = 0, worstB = 0;
    for (size_t f = 0; f < m.indices.size(); f += 3) {
      const Vertex* v[3] = {&m.vertices[m.indices[f]], &m.vertices[m.indices[f + 1]], &m.vertices[m.indices[f + 2]]};
      // Solve p(uv) affine on the face: world step for a uv step, by Cramer's rule.
      const glm::vec2 e1 = v[1]->uv - v[0]->uv, e2 = v[2]->uv - v[0]->uv;
      const glm::vec3 q1 = v[1]->position - v[0]->position, q2 = v[2]->position - v[0]->position;
      const float det = e1.x * e2.y - e2.x * e1.y;
      const auto worldStep = [&](glm::vec2 d) {
        const float a = (d.x * e2.y - e2.x * d.y) / det, b = (e1.x * d.y - d.x * e1.y) / det;
        return glm::normalize(a * q1 + b * q2);
      };
      const glm::vec3 alongU = worldStep({1, 0}), upImage = worldStep({0, -1});
      for (const Vertex* c : v) {
        EXPECT_EQ(c->tangent.w, -mirror);
        worstT = std::max(worstT, angle(T(*c), alongU));
        worstB = std::max(worstB, angle(bitangent(*c), upImage));
      }
    }
    // What remains is curvature: a face tilts against its corners' normals (3.8° at worst here).
    EXPECT_LT(glm::degrees(worstT), 5.0f);
    EXPECT_LT(glm::degrees(worstB), 5.0f);
    RecordProperty(mirror > 0 ? "worst_deg_direct" : "worst_deg_mirrored", std::to_string(glm::degrees(std::max(worstT, worstB))));
    std::printf("[ info ] %s: worst angle T' %.3f deg, B' %.3f deg\n", mirror > 0 ? "direct" : "mirrored",
                glm::degrees(worstT), glm::degrees(worstB));
  }
}

// Two charts meeting along an edge with split vertices (a uv seam): each side keeps its own
// exact frame; averaging across would give the diagonal.
TEST_P(TangentMethods, SeamSidesKeepTheirOwnFrames) {
  Mesh m;
  const glm::vec3 up(0, 1, 0);
  // Left quad x ∈ [0,1]: uv = (x, z). Right quad x ∈ [1,2]: uv = (z, 5 − x), a chart turned 90°.
  const auto left = [](float x, float z) { return glm::vec2(x, z); };
  const auto right = [](float x, float z) { return glm::vec2(z, 5 - x); };
  for (int side = 0; side < 2; ++side)
    for (float z : {0.0f, 1.0f})
      for (float x : {float(side), float(side + 1)})
        m.vertices.push_back({{x, 0, z}, up, side ? right(x, z) : left(x, z), glm::vec4(0)});
  for (uint32_t b : {0u, 4u}) m.indices.insert(m.indices.end(), {b, b + 2, b + 1, b + 1, b + 2, b + 3});
  computeTangents(m, GetParam());
  ASSERT_EQ(m.vertices.size(), 8u);
  expectWellFormed(m);
  for (size_t i = 0; i < 8; ++i) {
    // Right chart: ∂p/∂s = +Z, up the image (−t) = +X, and (Z, X, Y) is right-handed.
    expectVec(T(m.vertices[i]), i < 4 ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1), frameTolerance(GetParam()), "T' vertex " + std::to_string(i));
    expectVec(bitangent(m.vertices[i]), i < 4 ? glm::vec3(0, 0, -1) : glm::vec3(1, 0, 0), frameTolerance(GetParam()), "B' vertex " + std::to_string(i));
    EXPECT_EQ(m.vertices[i].tangent.w, 1.0f);
  }
}

// A strip whose right half mirrors s around the middle column: that column's vertices are
// shared by faces of both handedness and must be split, each side getting its exact frame.
TEST_P(TangentMethods, MirroredHalfSplitsSharedVertices) {
  const int n = 8; // cells per half along x (2n rows along z)
  Mesh m = jitteredPlane(2 * n, {1, 0, 0}, {0, 0, 1}, [](float x, float z) {
    return glm::vec2(x <= 0.5f ? x : 1 - x, z); // continuous at x = ½, mirrored beyond
  });
  // Pin the middle column exactly on x = ½ (the jitter moved it) so the mirror line is exact.
  for (Vertex& v : m.vertices)
    if (std::abs(v.position.x - 0.5f) < 0.3f / (2 * n)) v.position.x = 0.5f, v.uv.x = 0.5f;
  const Mesh before = m;
  computeTangents(m, GetParam());
  expectWellFormed(m);
  const size_t middle = 2 * n + 1; // vertices on x = ½
  ASSERT_EQ(m.vertices.size(), before.vertices.size() + middle);
  ASSERT_EQ(m.indices.size(), before.indices.size());
  std::set<float> signs;
  for (size_t f = 0; f < m.indices.size(); f += 3) {
    glm::vec3 centroid(0);
    for (int k = 0; k < 3; ++k) {
      // Splitting only redirects corners to copies: the triangle's geometry is unchanged.
      const Vertex& now = m.vertices[m.indices[f + k]];
      const Vertex& was = before.vertices[before.indices[f + k]];
      EXPECT_EQ(now.position, was.position);
      EXPECT_EQ(now.uv, was.uv);
      centroid += now.position / 3.0f;
    }
    const bool mirrored = centroid.x > 0.5f;
    for (int k = 0; k < 3; ++k) {
      const Vertex& v = m.vertices[m.indices[f + k]];
      expectVec(T(v), mirrored ? glm::vec3(-1, 0, 0) : glm::vec3(1, 0, 0), frameTolerance(GetParam()), "T' face " + std::to_string(f / 3));
      expectVec(bitangent(v), glm::vec3(0, 0, -1), frameTolerance(GetParam()), "B' face " + std::to_string(f / 3));
      EXPECT_EQ(v.tangent.w, mirrored ? -1.0f : 1.0f);
      signs.insert(v.tangent.w);
    }
  }
  EXPECT_EQ(signs.size(), 2u);
}

// Zero-area and collinear uvs have no inverse: no NaN, unit, ⟂ N, m = +1 when nothing to borrow.
// A valid triangle elsewhere gives the mesh some UV area (else it is an error, below).
TEST_P(TangentMethods, DegenerateUvTriangleIsFiniteUnitAndPerpendicular) {
  const glm::vec3 n = glm::normalize(glm::vec3(1, 2, 3));
  const glm::vec3 a = glm::normalize(glm::cross(n, glm::vec3(0, 0, 1))), b = glm::cross(n, a);
  const glm::vec2 uvSets[][3] = {{{0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}}, // zero area, one point
                                 {{0, 0}, {1, 1}, {2, 2}},                   // collinear
                                 {{0, 0}, {1, 0}, {1, 0}}};                  // two equal
  for (const auto& uvs : uvSets) {
    Mesh m;
    const glm::vec3 far(10, 0, 0);
    m.vertices = {{{0, 0, 0}, n, uvs[0], {}}, {a, n, uvs[1], {}}, {b, n, uvs[2], {}},
                  {far, n, {0, 0}, {}}, {far + a, n, {1, 0}, {}}, {far + b, n, {0, 1}, {}}};
    m.indices = {0, 1, 2, 3, 4, 5};
    const TangentReport report = computeTangents(m, GetParam());
    expectWellFormed(m);
    EXPECT_EQ(report.zeroUvAreaTriangles, 1u);
    EXPECT_EQ(report.fallbackCorners, 3u);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(m.vertices[i].tangent.w, 1.0f);
  }
}

// Without texture coordinates (a glTF primitive without TEXCOORD_0 loads with every uv at 0) no
// frame can be made: one clear error, for a single triangle and for a whole mesh.
TEST_P(TangentMethods, NoUvAreaAnywhereIsAnError) {
  Mesh m;
  m.vertices = {{{0, 0, 0}, {0, 0, 1}, {0, 0}, {}}, {{1, 0, 0}, {0, 0, 1}, {0, 0}, {}}, {{0, 1, 0}, {0, 0, 1}, {0, 0}, {}}};
  m.indices = {0, 1, 2};
  for (int copies : {1, 50}) {
    Mesh many = m;
    for (int i = 1; i < copies; ++i) many.indices.insert(many.indices.end(), {0, 1, 2});
    try {
      computeTangents(many, GetParam());
      ADD_FAILURE() << "no error for a mesh without uv area";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("tangents need texture coordinates"), std::string::npos) << e.what();
    }
  }
  m.indices = {0, 1, 3};
  EXPECT_THROW(computeTangents(m, GetParam()), std::invalid_argument) << "index past the last vertex";
}

// A single triangle is a whole mesh: its exact frame, unit, ⟂ N, no split.
TEST_P(TangentMethods, SingleTriangle) {
  Mesh m;
  const glm::vec3 n(0, 0, 1);
  m.vertices = {{{0, 0, 0}, n, {0.25f, 0.75f}, {}}, {{2, 0, 0}, n, {0.75f, 0.75f}, {}}, {{0, 1, 0}, n, {0.25f, 0.5f}, {}}};
  m.indices = {0, 1, 2};
  const TangentReport report = computeTangents(m, GetParam());
  ASSERT_EQ(m.vertices.size(), 3u);
  EXPECT_EQ(report.verticesAdded, 0u);
  expectWellFormed(m);
  for (const Vertex& v : m.vertices) {
    expectVec(T(v), {1, 0, 0}, frameTolerance(GetParam()), "T'");
    expectVec(bitangent(v), {0, 1, 0}, frameTolerance(GetParam()), "B' (t decreases toward +y)");
    EXPECT_EQ(v.tangent.w, 1.0f);
  }
}

// A vertex whose only face has collinear uvs follows its valid neighbours (frame and m).
TEST(Tangents, DegenerateFaceBorrowsNeighbourFrame) {
  for (float mirror : {1.0f, -1.0f}) {
    Mesh m;
    const glm::vec3 up(0, 1, 0);
    // A valid quad on x ∈ [0,1], uv = (±x, z); then a flap vertex at x = 1.5 whose uv lies on
    // the line through its neighbours' uvs.
    m.vertices = {{{0, 0, 0}, up, {0, 0}, {}}, {{1, 0, 0}, up, {mirror, 0}, {}},
                  {{0, 0, 1}, up, {0, 1}, {}}, {{1, 0, 1}, up, {mirror, 1}, {}},
                  {{1.5f, 0, 0.5f}, up, {mirror, 0.5f}, {}}};
    m.indices = {0, 2, 1, 1, 2, 3, 1, 3, 4};
    computeTangents(m, TangentMethod::Average);
    expectWellFormed(m);
    expectVec(T(m.vertices[4]), {mirror, 0, 0}, 1e-6f, "borrowed T'");
    EXPECT_EQ(m.vertices[4].tangent.w, mirror);
  }
}

// Zero normals, coincident or collinear positions: frames stay finite, unit and ⟂ the
// geometric normal where one exists.
TEST_P(TangentMethods, ZeroNormalsAndDegenerateTrianglesNeverNaN) {
  Mesh m;
  const glm::vec3 zero(0);
  m.vertices = {
      // Valid triangle in the XY plane (geometric normal +Z) with zero normals.
      {{0, 0, 0}, zero, {0, 0}, {}}, {{1, 0, 0}, zero, {1, 0}, {}}, {{0, 1, 0}, zero, {0, -1}, {}},
      // All three at one point.
      {{2, 2, 2}, zero, {0, 0}, {}}, {{2, 2, 2}, {0, 1, 0}, {1, 0}, {}}, {{2, 2, 2}, zero, {0, 1}, {}},
      // Collinear positions.
      {{0, 0, 5}, {1, 0, 0}, {0, 0}, {}}, {{1, 1, 5}, zero, {1, 0}, {}}, {{2, 2, 5}, {0, 0, 1}, {0, 1}, {}},
  };
  m.indices = {0, 1, 2, 3, 4, 5, 6, 7, 8, 0, 0, 1, /* trailing partial triangle: */ 1, 2};
  computeTangents(m, GetParam());
  expectWellFormed(m);
  for (int i = 0; i < 3; ++i) {
    expectVec(T(m.vertices[i]), {1, 0, 0}, frameTolerance(GetParam()), "zero normal, valid face");
    EXPECT_EQ(m.vertices[i].tangent.w, 1.0f); // (X, up the image = +Y, +Z) is right-handed
  }
  Mesh empty;
  computeTangents(empty, GetParam());
  EXPECT_TRUE(empty.vertices.empty());
}

// Per vertex, the faces' T are weighted by their corner angles: a 30° and a 120° corner with
// different uv maps give normalize(α₁T̂₁ + α₂T̂₂), not the plain mean. Flat, so both methods
// must agree with it exactly.
TEST_P(TangentMethods, FacesAreWeightedByCornerAngle) {
  const glm::vec3 n(0, 0, 1);
  const float a1 = glm::radians(30.0f), a2 = glm::radians(150.0f);
  const glm::vec3 c(0), p1(1, 0, 0), p2(std::cos(a1), std::sin(a1), 0), p3(std::cos(a2), std::sin(a2), 0);
  // Shared vertices, so the uv map is continuous but bends at p2: each face has its own T.
  const glm::vec2 uc(0.5f, 0.5f), u1(0.9f, 0.5f), u2(0.9f, 0.1f), u3(0.1f, 0.45f); // faces 24° apart
  Mesh m;
  m.vertices = {{c, n, uc, {}}, {p1, n, u1, {}}, {p2, n, u2, {}}, {p3, n, u3, {}}};
  m.indices = {0, 1, 2, 0, 2, 3};
  // T of a face = ∂p/∂s: the first column of (q1 q2)·[[Δs1 Δs2] [Δt1 Δt2]]⁻¹.
  const auto faceT = [](glm::vec3 p0, glm::vec3 pa, glm::vec3 pb, glm::vec2 t0, glm::vec2 ta, glm::vec2 tb) {
    const glm::mat2 inv = glm::inverse(glm::mat2(ta - t0, tb - t0));
    return glm::normalize(inv[0][0] * (pa - p0) + inv[0][1] * (pb - p0));
  };
  const glm::vec3 t1 = faceT(c, p1, p2, uc, u1, u2), t2 = faceT(c, p2, p3, uc, u2, u3);
  ASSERT_GT(angle(t1, t2), glm::radians(10.0f)) << "the two faces must disagree for the test to mean anything";
  const glm::vec3 want = glm::normalize(a1 * t1 + (a2 - a1) * t2);
  computeTangents(m, GetParam());
  expectVec(T(m.vertices[0]), want, frameTolerance(GetParam()), "T' at the shared corner");
  ASSERT_GT(glm::length(want - glm::normalize(t1 + t2)), 10 * frameTolerance(GetParam())) << "weights must matter here";
}

// Average: where mirrored faces meet, the side with the larger total corner angle keeps the
// vertex and the other gets the copy, whatever the triangle order. Four quarter fans around a
// centre, three of one handedness (270°) and one of the other (90°), that one listed first.
TEST(Tangents, AverageHeavierHandednessKeepsTheVertex) {
  const glm::vec3 n(0, 0, 1);
  Mesh m;
  // uv ≈ (x, y): t grows along +y, so "up the image" is −y and m = −1; the quarter from
  // (0,−1) to (1,0) is folded back over its neighbour, so it alone has m = +1.
  m.vertices = {{{0, 0, 0}, n, {0, 0}, {}}, {{1, 0, 0}, n, {1, 0.3f}, {}}, {{0, 1, 0}, n, {0, 1}, {}},
                {{-1, 0, 0}, n, {-1, 0}, {}}, {{0, -1, 0}, n, {-1, -0.2f}, {}}};
  m.indices = {0, 4, 1, 0, 1, 2, 0, 2, 3, 0, 3, 4};
  const TangentReport report = computeTangents(m, TangentMethod::Average);
  expectWellFormed(m);
  // The centre and both ends of the fold: copies in vertex order, the centre's first.
  ASSERT_EQ(report.verticesAdded, 3u);
  EXPECT_EQ(m.vertices[0].tangent.w, -1.0f) << "the 270° side keeps the original";
  EXPECT_EQ(m.indices[0], 5u) << "the 90° face's corner moves to the copy";
  EXPECT_EQ(m.vertices[5].tangent.w, 1.0f);
  for (size_t c : {3u, 6u, 9u}) EXPECT_EQ(m.indices[c], 0u);
}

// A disc of many segments: the centre's fan is large enough (64 corners) to be searched through
// sorted lists rather than directly. Planar uvs, so every frame is exact, the centre's too.
TEST_P(TangentMethods, LargeFanAtTheCentreOfADisc) {
  const int segments = 64;
  const glm::vec3 n(0, 0, 1);
  Mesh m;
  m.vertices.push_back({{0, 0, 0}, n, {0.5f, 0.5f}, {}});
  for (int i = 0; i < segments; ++i) {
    const float a = 2 * 3.14159265f * float(i) / segments;
    const glm::vec3 p(std::cos(a), std::sin(a), 0);
    m.vertices.push_back({p, n, glm::vec2(0.5f + 0.5f * p.x, 0.5f - 0.5f * p.y), {}}); // t down = −y
  }
  for (int i = 0; i < segments; ++i) m.indices.insert(m.indices.end(), {0u, uint32_t(1 + i), uint32_t(1 + (i + 1) % segments)});
  const TangentReport report = computeTangents(m, GetParam());
  EXPECT_EQ(report.verticesAdded, 0u);
  expectWellFormed(m);
  for (const Vertex& v : m.vertices) {
    expectVec(T(v), {1, 0, 0}, frameTolerance(GetParam()), "T'");
    EXPECT_EQ(v.tangent.w, 1.0f);
  }
}

// Three faces on one edge (non-manifold) and a face with two corners at one position: frames
// stay well formed, and the two regular faces' corners keep the exact frame.
TEST_P(TangentMethods, NonManifoldEdgeAndCoincidentCorners) {
  const glm::vec3 n(0, 0, 1);
  Mesh m;
  const auto add = [&](glm::vec3 p) {
    m.vertices.push_back({p, n, glm::vec2(p.x, -p.y), {}});
    return uint32_t(m.vertices.size() - 1);
  };
  const uint32_t a = add({0, 0, 0}), b = add({1, 0, 0}), c = add({0.5f, 1, 0}), d = add({0.5f, -1, 0});
  const uint32_t e = add({0.5f, 0.5f, 0.0f});
  m.indices = {a, b, c, b, a, d, a, b, e, /* two corners at one position: */ a, b, b};
  computeTangents(m, GetParam());
  expectWellFormed(m);
  for (size_t k = 0; k < 6; ++k) expectVec(T(m.vertices[m.indices[k]]), {1, 0, 0}, frameTolerance(GetParam()), "T'");
}
