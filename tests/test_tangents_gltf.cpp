// Tangents against frames made elsewhere: meshes Blender 3.4 exported with its MikkTSpace
// tangents (tests/make_tangent_fixtures.py), and Khronos' NormalTangentMirrorTest with its own.
// Each file's TANGENT is stripped, recomputed here and compared corner by corner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <cstdio>
#include <numeric>
#include <random>
#include <string>

#include "core/mesh/tangents.h"
#include "gltf_fixture.h"
#include "test_util.h"

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

const char* const kBlenderFixtures[] = {"uv_sphere", "mirrored_plane", "cylinder_seam", "zero_area_uvs"};

std::string blenderFixture(const std::string& name) { return std::string(VKDEMO_TEST_DATA) + "/tangents/" + name + ".glb"; }
std::string khronosMirrorTest() {
  return std::string(VKDEMO_SOURCE_DIR) + "/assets/gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.glb";
}

// A triangle has UV area where its uv edges are not collinear (|sin| of their angle > 1e-6):
// elsewhere no method defines a frame of its own, and the test does not ask for one.
bool hasUvArea(const Mesh& m, size_t f) {
  const glm::dvec2 a(m.vertices[m.indices[3 * f]].uv), b(m.vertices[m.indices[3 * f + 1]].uv),
      c(m.vertices[m.indices[3 * f + 2]].uv);
  const glm::dvec2 e1 = b - a, e2 = c - a;
  return std::abs(e1.x * e2.y - e1.y * e2.x) > 1e-6 * glm::length(e1) * glm::length(e2);
}

Mesh stripped(const Mesh& m) {
  Mesh out = m;
  for (Vertex& v : out.vertices) v.tangent = glm::vec4(0);
  return out;
}

// Finite, unit, ⟂ N, w = ±1 on every vertex.
void expectWellFormed(const Mesh& m) {
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    const Vertex& v = m.vertices[i];
    for (int k = 0; k < 4; ++k) ASSERT_TRUE(std::isfinite(v.tangent[k])) << "vertex " << i;
    ASSERT_NEAR(glm::length(glm::vec3(v.tangent)), 1.0f, 1e-5f) << "vertex " << i;
    ASSERT_NEAR(glm::dot(glm::vec3(v.tangent), glm::normalize(v.normal)), 0.0f, 1e-5f) << "vertex " << i;
    ASSERT_TRUE(v.tangent.w == 1.0f || v.tangent.w == -1.0f) << "vertex " << i;
  }
}

struct Agreement {
  AngleStats angle;
  size_t corners = 0, excluded = 0, signMismatches = 0, negative = 0;
};

// Recomputes `reference`'s tangents with `method` and compares every corner of UV area.
Agreement agreement(const FixturePrimitive& reference, TangentMethod method) {
  Mesh m = stripped(reference.mesh);
  computeTangents(m, method);
  expectWellFormed(m);
  Agreement a;
  std::vector<double> degrees;
  for (size_t c = 0; c < reference.mesh.indices.size() / 3 * 3; ++c) {
    if (!hasUvArea(reference.mesh, c / 3)) {
      ++a.excluded;
      continue;
    }
    const glm::vec4 want = reference.mesh.vertices[reference.mesh.indices[c]].tangent;
    const glm::vec4 got = m.vertices[m.indices[c]].tangent;
    degrees.push_back(angleDeg(glm::dvec3(want), glm::dvec3(got)));
    a.signMismatches += (want.w < 0) != (got.w < 0);
    a.negative += want.w < 0;
  }
  a.corners = degrees.size();
  a.angle = angleStats(degrees);
  return a;
}

void report(const std::string& name, TangentMethod method, const Agreement& a) {
  std::printf("[ info ] %-24s %-10s %5zu corners (%zu without uv area left out): mean %.2e deg, p99 %.2e deg, "
              "max %.2e deg, w differs on %zu\n",
              name.c_str(), toString(method), a.corners, a.excluded, a.angle.mean, a.angle.p99, a.angle.max,
              a.signMismatches);
  ::testing::Test::RecordProperty(name + "_" + toString(method) + "_mean_deg", std::to_string(a.angle.mean));
  ::testing::Test::RecordProperty(name + "_" + toString(method) + "_p99_deg", std::to_string(a.angle.p99));
}

// The bar of the issue: mean ≤ 0.01°, 99th percentile ≤ 0.05°, w equal everywhere.
bool meetsTheBar(const Agreement& a) { return a.angle.mean <= 0.01 && a.angle.p99 <= 0.05 && a.signMismatches == 0; }

} // namespace

TEST(TangentsGltf, MikkTSpaceMatchesBlender) {
  for (const char* name : kBlenderFixtures) {
    SCOPED_TRACE(name);
    const std::vector<FixturePrimitive> prims = loadFixturePrimitives(blenderFixture(name));
    ASSERT_EQ(prims.size(), 1u);
    ASSERT_TRUE(prims[0].hasTangents && prims[0].hasTexcoords) << "the fixture must carry Blender's tangents";
    const Agreement a = agreement(prims[0], TangentMethod::MikkTSpace);
    report(name, TangentMethod::MikkTSpace, a);
    ASSERT_GT(a.corners, 100u);
    EXPECT_LE(a.angle.mean, 0.01);
    EXPECT_LE(a.angle.p99, 0.05);
    EXPECT_EQ(a.signMismatches, 0u);
    // The fixtures test what they say they do.
    if (std::string(name) == "mirrored_plane") {
      EXPECT_GT(a.negative, 100u) << "both handednesses present";
    }
    if (std::string(name) == "zero_area_uvs") {
      EXPECT_GT(a.excluded, 50u) << "zero-area uv triangles present";
    }
  }
}

TEST(TangentsGltf, MikkTSpaceMatchesKhronosMirrorTest) {
  const std::vector<FixturePrimitive> prims = loadFixturePrimitives(khronosMirrorTest());
  for (const FixturePrimitive& p : prims) {
    ASSERT_TRUE(p.hasTangents && p.hasTexcoords);
    const Agreement a = agreement(p, TangentMethod::MikkTSpace);
    report("NormalTangentMirrorTest", TangentMethod::MikkTSpace, a);
    ASSERT_GT(a.corners, 1000u);
    EXPECT_TRUE(meetsTheBar(a));
    EXPECT_GT(a.negative, 100u) << "the model has mirrored uvs";
  }
}

// The seed's average is a fine frame but not MikkTSpace: the same comparison tells them apart.
TEST(TangentsGltf, AverageFailsTheMikkTSpaceBar) {
  const std::vector<FixturePrimitive> prims = loadFixturePrimitives(khronosMirrorTest());
  for (const FixturePrimitive& p : prims) {
    const Agreement mikk = agreement(p, TangentMethod::MikkTSpace);
    const Agreement average = agreement(p, TangentMethod::Average);
    report("NormalTangentMirrorTest", TangentMethod::Average, average);
    EXPECT_FALSE(meetsTheBar(average));
    EXPECT_GT(average.angle.mean, 10 * mikk.angle.mean);
    EXPECT_EQ(average.signMismatches, 0u) << "both methods agree on handedness";
  }
}

// Vertices are split only where frames require it: merge the file's vertices wherever position,
// normal and uv agree (undoing the exporter's splits by tangent), recompute, and the vertex count
// must come back to Blender's, with every corner of uv area matching as before.
TEST(TangentsGltf, MikkTSpaceSplitsWhereBlenderDid) {
  size_t totalAdded = 0;
  for (const char* name : kBlenderFixtures) {
    SCOPED_TRACE(name);
    const FixturePrimitive file = loadFixturePrimitives(blenderFixture(name))[0];
    Mesh merged;
    std::map<std::tuple<float, float, float, float, float, float, float, float>, uint32_t> index;
    for (uint32_t v : file.mesh.indices) {
      const Vertex& x = file.mesh.vertices[v];
      const auto key = std::tuple(x.position.x, x.position.y, x.position.z, x.normal.x, x.normal.y, x.normal.z, x.uv.x, x.uv.y);
      auto [it, added] = index.emplace(key, uint32_t(merged.vertices.size()));
      if (added) merged.vertices.push_back({x.position, x.normal, x.uv, glm::vec4(0)});
      merged.indices.push_back(it->second);
    }
    const size_t before = merged.vertices.size();
    const TangentReport report = computeTangents(merged);
    if (report.zeroUvAreaTriangles == 0) {
      EXPECT_EQ(merged.vertices.size(), file.mesh.vertices.size()) << before << " merged vertices";
    } else {
      // Where Blender leaves a zero-area corner at its placeholder (1, 0, 0), w = −1, which
      // needs a vertex of its own, this code copies the vertex's frame: fewer splits, never more.
      EXPECT_LE(merged.vertices.size(), file.mesh.vertices.size()) << before << " merged vertices";
      EXPECT_GT(merged.vertices.size(), before);
    }
    EXPECT_EQ(report.verticesAdded, merged.vertices.size() - before);
    totalAdded += report.verticesAdded;
    double worst = 0;
    for (size_t c = 0; c < merged.indices.size(); ++c)
      if (hasUvArea(file.mesh, c / 3))
        worst = std::max(worst, angleDeg(glm::dvec3(file.mesh.vertices[file.mesh.indices[c]].tangent),
                                         glm::dvec3(merged.vertices[merged.indices[c]].tangent)));
    EXPECT_LE(worst, 0.05);
  }
  EXPECT_GT(totalAdded, 0u) << "some fixture must need splits (the mirror line, the zero-area triangles)";
}

// Triangle order must not matter beyond rounding: shuffled, every corner keeps its frame.
TEST(TangentsGltf, MikkTSpaceIgnoresTriangleOrder) {
  std::vector<std::string> files;
  for (const char* name : kBlenderFixtures) files.push_back(blenderFixture(name));
  files.push_back(khronosMirrorTest());
  std::mt19937 rng(7);
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const Mesh base = stripped(loadFixturePrimitives(file)[0].mesh);
    Mesh inOrder = base;
    computeTangents(inOrder);
    const size_t nTriangles = base.indices.size() / 3;
    for (int trial = 0; trial < 3; ++trial) {
      std::vector<uint32_t> order(nTriangles);
      std::iota(order.begin(), order.end(), 0u);
      std::shuffle(order.begin(), order.end(), rng);
      Mesh shuffled = base;
      for (size_t f = 0; f < nTriangles; ++f)
        for (int k = 0; k < 3; ++k) shuffled.indices[3 * f + k] = base.indices[3 * order[f] + k];
      computeTangents(shuffled);
      double worst = 0;
      size_t signs = 0;
      for (size_t f = 0; f < nTriangles; ++f) {
        if (!hasUvArea(shuffled, f)) continue;
        for (int k = 0; k < 3; ++k) {
          const glm::vec4 a = inOrder.vertices[inOrder.indices[3 * order[f] + k]].tangent;
          const glm::vec4 b = shuffled.vertices[shuffled.indices[3 * f + k]].tangent;
          for (int i = 0; i < 3; ++i) worst = std::max(worst, double(std::abs(a[i] - b[i])));
          signs += a.w != b.w;
        }
      }
      EXPECT_LE(worst, 1e-5);
      EXPECT_EQ(signs, 0u);
      if (trial == 0) std::printf("[ info ] shuffled %s: largest component change %.2e\n", file.c_str(), worst);
    }
  }
}
