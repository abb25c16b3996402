#include "core/tangents.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "core/tangents_internal.h"

namespace vkdemo {
namespace {

using glm::dvec2;
using glm::dvec3;

// |sin| of the angle between a triangle's two edges below which they count as collinear:
// in UV space the 2×2 inverse would be meaningless, in object space the face has no plane.
constexpr double kUvCollinear = 1e-6;
constexpr double kPositionCollinear = 1e-7;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

// Interior angle at a of triangle (a, b, c); 0 (not NaN) when an edge has zero length.
double cornerAngle(const dvec3& a, const dvec3& b, const dvec3& c) {
  const dvec3 e1 = b - a, e2 = c - a;
  return std::atan2(glm::length(glm::cross(e1, e2)), glm::dot(e1, e2));
}

dvec3 projectOut(const dvec3& v, const dvec3& n) { return v - glm::dot(n, v) * n; }

struct FaceFrame {
  dvec3 t{0}, b{0}; // ∂p/∂s and ∂p/∂(up the image) = −∂p/∂t
  bool valid = false;
  bool noUvArea = false; // else, when not valid: no geometric area
};

FaceFrame faceFrame(const Vertex& v0, const Vertex& v1, const Vertex& v2) {
  FaceFrame f;
  const dvec3 q1 = dvec3(v1.position) - dvec3(v0.position);
  const dvec3 q2 = dvec3(v2.position) - dvec3(v0.position);
  // Second coordinate "up the image" = −t, so B comes out as SPEC.md's bitangent directly.
  const double ds1 = double(v1.uv.x) - v0.uv.x, dv1 = -(double(v1.uv.y) - v0.uv.y);
  const double ds2 = double(v2.uv.x) - v0.uv.x, dv2 = -(double(v2.uv.y) - v0.uv.y);
  const double det = ds1 * dv2 - ds2 * dv1;
  // Written as !(x > bound) so NaN inputs are rejected too.
  if (!(std::abs(det) > kUvCollinear * std::hypot(ds1, dv1) * std::hypot(ds2, dv2))) {
    f.noUvArea = true;
    return f;
  }
  if (!(glm::length(glm::cross(q1, q2)) > kPositionCollinear * glm::length(q1) * glm::length(q2)))
    return f;
  // (T B) = (q1 q2) · [[ds1 ds2] [dv1 dv2]]⁻¹
  f.t = (q1 * dv2 - q2 * dv1) / det;
  f.b = (q2 * ds1 - q1 * ds2) / det;
  f.valid = true;
  return f;
}

} // namespace

dvec3 anyPerpendicular(const dvec3& n) {
  const dvec3 a = std::abs(n.x) <= std::abs(n.y) && std::abs(n.x) <= std::abs(n.z) ? dvec3(1, 0, 0)
                  : std::abs(n.y) <= std::abs(n.z)                                ? dvec3(0, 1, 0)
                                                                                   : dvec3(0, 0, 1);
  return glm::normalize(a - glm::dot(n, a) * n);
}

std::vector<dvec3> usableNormals(const Mesh& mesh) {
  const auto& verts = mesh.vertices;
  const auto& idx = mesh.indices;
  const auto unit = [&](size_t v) {
    const dvec3 n(verts[v].normal);
    const double len = glm::length(n);
    return len > 0 && std::isfinite(len) ? n / len : dvec3(0);
  };
  const bool allUsable = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, verts.size(), 4096), true,
      [&](const tbb::blocked_range<size_t>& r, bool ok) {
        for (size_t v = r.begin(); v != r.end() && ok; ++v) ok = unit(v) != dvec3(0);
        return ok;
      },
      [](bool a, bool b) { return a && b; });
  if (allUsable) return {};
  std::vector<dvec3> normal(verts.size());
  for (size_t v = 0; v < verts.size(); ++v) normal[v] = unit(v);
  // Where a vertex's own normal is unusable (zero, NaN), the angle-weighted face normal; a
  // tangent must be ⟂ to something.
  const auto pos = [&](uint32_t v) { return dvec3(verts[v].position); };
  std::vector<dvec3> geometric(verts.size(), dvec3(0));
  for (size_t c0 = 0; c0 + 2 < idx.size(); c0 += 3) {
    const uint32_t* v = &idx[c0];
    const dvec3 n = glm::cross(pos(v[1]) - pos(v[0]), pos(v[2]) - pos(v[0]));
    const double len = glm::length(n);
    if (!(len > 0) || !std::isfinite(len)) continue;
    for (int k = 0; k < 3; ++k)
      geometric[v[k]] += cornerAngle(pos(v[k]), pos(v[(k + 1) % 3]), pos(v[(k + 2) % 3])) * (n / len);
  }
  for (size_t v = 0; v < verts.size(); ++v) {
    if (normal[v] != dvec3(0)) continue;
    const double glen = glm::length(geometric[v]);
    normal[v] = glen > 0 && std::isfinite(glen) ? geometric[v] / glen : dvec3(0, 0, 1);
  }
  return normal;
}

const char* toString(TangentMethod method) {
  return method == TangentMethod::MikkTSpace ? "mikktspace" : "average";
}

TangentReport computeTangents(Mesh& mesh, TangentMethod method) {
  const size_t nCorners = mesh.indices.size() / 3 * 3;
  const size_t nVertices = mesh.vertices.size();
  for (size_t c = 0; c < nCorners; ++c)
    if (mesh.indices[c] >= nVertices)
      throw std::invalid_argument("tangents: index " + std::to_string(mesh.indices[c]) + " at position " +
                                  std::to_string(c) + " is past the last of " + std::to_string(nVertices) +
                                  " vertices");
  if (nCorners > 0) {
    // Any triangle with UV area will do; usually the first one is.
    bool anyUvArea = false;
    for (size_t c = 0; c < nCorners && !anyUvArea; c += 3) {
      const glm::vec2 a = mesh.vertices[mesh.indices[c]].uv, b = mesh.vertices[mesh.indices[c + 1]].uv,
                      d = mesh.vertices[mesh.indices[c + 2]].uv;
      anyUvArea = (b.x - a.x) * (d.y - a.y) - (b.y - a.y) * (d.x - a.x) != 0.0f;
    }
    if (!anyUvArea)
      throw std::invalid_argument("tangents need texture coordinates: none of the " + std::to_string(nCorners / 3) +
                                  " triangles has any UV area (no TEXCOORD_0?)");
  }
  return method == TangentMethod::MikkTSpace ? computeMikkTSpaceTangents(mesh) : computeAverageTangents(mesh);
}

TangentReport computeAverageTangents(Mesh& mesh) {
  auto& verts = mesh.vertices;
  auto& idx = mesh.indices;
  const size_t nFaces = idx.size() / 3;
  const size_t nCorners = nFaces * 3;
  auto corner = [&](size_t f, int k) { return idx[f * 3 + size_t(k)]; };
  auto pos = [&](uint32_t v) { return dvec3(verts[v].position); };
  TangentReport report;
  std::vector<dvec3> normal = usableNormals(mesh);
  if (normal.empty())
    for (const Vertex& v : verts) normal.push_back(glm::normalize(dvec3(v.normal)));

  // Each corner's contribution: the face's T seen in the vertex's tangent plane, unit length,
  // weighted by the corner angle, and the handedness of the face's (T, B) around that normal.
  std::vector<FaceFrame> faces(nFaces);
  tbb::parallel_for(size_t(0), nFaces, [&](size_t f) {
    faces[f] = faceFrame(verts[corner(f, 0)], verts[corner(f, 1)], verts[corner(f, 2)]);
  });
  for (const FaceFrame& f : faces)
    if (!f.valid) ++(f.noUvArea ? report.zeroUvAreaTriangles : report.degenerateTriangles);
  std::vector<dvec3> cornerT(nCorners, dvec3(0));
  std::vector<double> cornerW(nCorners, 0);
  std::vector<int> cornerSign(nCorners, 0); // 0: no contribution
  tbb::parallel_for(size_t(0), nCorners, [&](size_t c) {
    const size_t f = c / 3;
    if (!faces[f].valid) return;
    const int k = int(c % 3);
    const uint32_t v = idx[c];
    const dvec3 n = normal[v];
    const dvec3 t = projectOut(faces[f].t, n), b = projectOut(faces[f].b, n);
    const double handed = glm::dot(glm::cross(t, b), n);
    // A face seen edge-on from this normal has no usable frame here.
    if (!(std::abs(handed) > 1e-6 * glm::length(t) * glm::length(b))) return;
    cornerSign[c] = handed > 0 ? 1 : -1;
    cornerW[c] = cornerAngle(pos(v), pos(corner(f, (k + 1) % 3)), pos(corner(f, (k + 2) % 3)));
    cornerT[c] = cornerW[c] * glm::normalize(t);
  });

  // Mirrored UVs: opposite-handed faces must not be averaged, so a vertex used by both gets a
  // copy; the sign with the larger total corner angle keeps the original (ties: +1).
  const size_t nOriginal = verts.size();
  std::vector<double> weightOf[2] = {std::vector<double>(nOriginal, 0), std::vector<double>(nOriginal, 0)};
  std::vector<int> countOf[2] = {std::vector<int>(nOriginal, 0), std::vector<int>(nOriginal, 0)};
  for (size_t c = 0; c < nCorners; ++c) {
    if (!cornerSign[c]) continue;
    const int s = cornerSign[c] > 0 ? 1 : 0;
    weightOf[s][idx[c]] += cornerW[c];
    ++countOf[s][idx[c]];
  }
  std::vector<int> sign(nOriginal, 0); // handedness of each vertex's group; 0: no contribution
  std::vector<uint32_t> copyOf(nOriginal, kNone);
  for (size_t v = 0; v < nOriginal; ++v) {
    if (countOf[1][v] && countOf[0][v]) {
      sign[v] = weightOf[1][v] >= weightOf[0][v] ? 1 : -1;
      copyOf[v] = uint32_t(verts.size());
      ++report.verticesAdded;
      verts.push_back(verts[v]);
      normal.push_back(normal[v]);
      sign.push_back(-sign[v]);
    } else {
      sign[v] = countOf[1][v] ? 1 : countOf[0][v] ? -1 : 0;
    }
  }
  for (size_t c = 0; c < nCorners; ++c)
    if (cornerSign[c] && cornerSign[c] != sign[idx[c]]) idx[c] = copyOf[idx[c]];

  // Combine per vertex and orthonormalise against N. Every contribution in a group has the same
  // handedness, so the group's sign is m = sign det(T' B' N) with B' = m·(N × T').
  const size_t nVerts = verts.size();
  std::vector<dvec3> sumT(nVerts, dvec3(0));
  std::vector<double> sumW(nVerts, 0);
  for (size_t c = 0; c < nCorners; ++c) {
    if (!cornerSign[c]) continue;
    sumT[idx[c]] += cornerT[c];
    sumW[idx[c]] += cornerW[c];
  }
  std::vector<dvec3> tangent(nVerts, dvec3(0));
  std::vector<char> resolved(nVerts, 0);
  for (size_t v = 0; v < nVerts; ++v) {
    const dvec3 t = projectOut(sumT[v], normal[v]);
    const double len = glm::length(t);
    // Contributions that cancel out (e.g. a cone tip) leave no direction worth keeping.
    if (len > 1e-6 * sumW[v]) {
      tangent[v] = t / len;
      resolved[v] = 1;
    }
  }

  // Vertices with no valid face borrow from resolved neighbours, spreading ring by ring so a
  // whole degenerate patch follows the frames around it.
  for (bool progress = true; progress;) {
    progress = false;
    std::vector<dvec3> borrowed(nVerts, dvec3(0));
    std::vector<int> borrowedSign(nVerts, 0);
    for (size_t f = 0; f < nFaces; ++f)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = corner(f, k);
        if (resolved[v]) continue;
        for (int j = 1; j < 3; ++j) {
          const uint32_t u = corner(f, (k + j) % 3);
          if (!resolved[u]) continue;
          borrowed[v] += tangent[u];
          borrowedSign[v] += sign[u];
        }
      }
    for (size_t v = 0; v < nVerts; ++v) {
      if (resolved[v]) continue;
      const dvec3 t = projectOut(borrowed[v], normal[v]);
      const double len = glm::length(t);
      if (!(len > 1e-6)) continue;
      tangent[v] = t / len;
      sign[v] = borrowedSign[v] >= 0 ? 1 : -1;
      resolved[v] = 1;
      progress = true;
    }
  }

  for (size_t v = 0; v < nVerts; ++v) {
    if (!resolved[v]) {
      tangent[v] = anyPerpendicular(normal[v]);
      sign[v] = 1;
    }
    verts[v].tangent = glm::vec4(glm::vec3(tangent[v]), sign[v] < 0 ? -1.0f : 1.0f);
  }
  for (size_t c = 0; c < nCorners; ++c) report.fallbackCorners += !resolved[idx[c]];
  return report;
}

} // namespace vkdemo
