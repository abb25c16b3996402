#include "bake_fixture.h"

#include "core/gltf/gltf_writer.h"

#include <cmath>
#include <numbers>

namespace vkdemo::test {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kAmplitude = 0.02, kWavelength = 0.5;

void addVertex(Mesh& m, glm::dvec3 p, glm::dvec3 n, glm::dvec2 uv) {
  Vertex v{};
  v.position = glm::vec3(p);
  v.normal = glm::vec3(n);
  v.uv = glm::vec2(uv);
  m.indices.push_back(uint32_t(m.vertices.size()));
  m.vertices.push_back(v);
}

glm::dvec3 spherePoint(double lon, double lat) { // lat from +Y (0) to −Y (π)
  return {std::sin(lat) * std::cos(lon), std::cos(lat), -std::sin(lat) * std::sin(lon)};
}

} // namespace

void writeMeshGlb(const std::string& path, const Mesh& mesh, bool uvs, bool tangents) {
  GltfBuilder builder("vkdemo tests");
  builder.addNode(builder.addMesh(mesh, builder.addMaterial({}), {.texcoord0 = uvs, .tangent = tangents}));
  tinygltf::Model model = builder.finish();
  writeGltfModel(model, path);
}

double flatCaseHeight(double x, double y) {
  return kAmplitude * std::sin(2 * kPi * x / kWavelength) * std::sin(2 * kPi * y / kWavelength);
}

glm::dvec3 flatCaseNormal(double x, double y) {
  const double k = 2 * kPi / kWavelength;
  const double dx = kAmplitude * k * std::cos(k * x) * std::sin(k * y), dy = kAmplitude * k * std::sin(k * x) * std::cos(k * y);
  return glm::normalize(glm::dvec3(-dx, -dy, 1.0));
}

// Not bench bake's grid (src/cli/bench/bench_bake.cpp), a relief of the same kind with another
// amplitude and wavelength: the tests' own, an independent reference for the bake they check.
Mesh displacedGrid(int n) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = double(i) / n, y = double(j) / n;
      Vertex v{};
      v.position = glm::vec3(glm::dvec3(x, y, flatCaseHeight(x, y)));
      v.normal = glm::vec3(flatCaseNormal(x, y));
      v.uv = glm::vec2(float(x), float(1 - y));
      m.vertices.push_back(v);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  return m;
}

Mesh flatLowPoly(bool mirrored) {
  Mesh m;
  const glm::dvec3 up(0, 0, 1);
  auto quad = [&](double x0, double x1, double s0, double s1) {
    const glm::dvec3 p00(x0, 0, 0), p10(x1, 0, 0), p01(x0, 1, 0), p11(x1, 1, 0);
    // Counter-clockwise seen from +Z.
    addVertex(m, p00, up, {s0, 1}), addVertex(m, p10, up, {s1, 1}), addVertex(m, p11, up, {s1, 0});
    addVertex(m, p00, up, {s0, 1}), addVertex(m, p11, up, {s1, 0}), addVertex(m, p01, up, {s0, 0});
  };
  if (mirrored) quad(0, 0.5, 0, 0.45), quad(0.5, 1, 1, 0.55);
  else quad(0, 1, 0, 1);
  return m;
}

Mesh smoothSphere(int segments, int rings) {
  Mesh m;
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i <= segments; ++i) {
      const glm::dvec3 p = spherePoint(2 * kPi * i / segments, kPi * j / rings);
      Vertex v{};
      v.position = glm::vec3(p);
      v.normal = glm::vec3(p);
      v.uv = glm::vec2(float(i) / segments, float(j) / rings);
      m.vertices.push_back(v);
    }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      const uint32_t a = uint32_t(j * (segments + 1) + i), b = a + 1, c = a + uint32_t(segments + 1), d = c + 1;
      if (j > 0) m.indices.insert(m.indices.end(), {a, c, b});
      if (j < rings - 1) m.indices.insert(m.indices.end(), {b, c, d});
    }
  return m;
}

Mesh facetedSphere(int segments, int rings) {
  Mesh m;
  const double inset = 0.15;
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      const double lon0 = 2 * kPi * i / segments, lon1 = 2 * kPi * (i + 1) / segments;
      const double lat0 = kPi * j / rings, lat1 = kPi * (j + 1) / rings;
      const glm::dvec3 a = spherePoint(lon0, lat0), b = spherePoint(lon1, lat0), c = spherePoint(lon0, lat1),
                       d = spherePoint(lon1, lat1);
      // The cell's island, inset on every side.
      const double s0 = (i + inset) / segments, s1 = (i + 1 - inset) / segments;
      const double t0 = (j + inset) / rings, t1 = (j + 1 - inset) / rings, sm = 0.5 * (s0 + s1);
      if (j == 0) { // north pole: a = b
        const glm::dvec3 n = glm::normalize(glm::cross(c - a, d - a));
        addVertex(m, a, n, {sm, t0}), addVertex(m, c, n, {s0, t1}), addVertex(m, d, n, {s1, t1});
      } else if (j == rings - 1) { // south pole: c = d
        const glm::dvec3 n = glm::normalize(glm::cross(c - a, b - a));
        addVertex(m, a, n, {s0, t0}), addVertex(m, c, n, {sm, t1}), addVertex(m, b, n, {s1, t0});
      } else {
        const glm::dvec3 n = glm::normalize(glm::cross(c - a, d - a));
        addVertex(m, a, n, {s0, t0}), addVertex(m, c, n, {s0, t1}), addVertex(m, d, n, {s1, t1});
        addVertex(m, a, n, {s0, t0}), addVertex(m, d, n, {s1, t1}), addVertex(m, b, n, {s1, t0});
      }
    }
  return m;
}

Mesh scaled(const Mesh& mesh, float factor) {
  Mesh out = mesh;
  for (Vertex& v : out.vertices) v.position *= factor;
  return out;
}

} // namespace vkdemo::test
