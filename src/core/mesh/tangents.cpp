#include "core/mesh/tangents.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_reduce.h>

#include "core/mesh/tangents_internal.h"

namespace vkdemo {
namespace {

using glm::dvec2;
using glm::dvec3;

// |sin| of the angle between a triangle's two edges below which they count as collinear:
// in UV space the 2×2 inverse would be meaningless, in object space the face has no plane.
constexpr double kUvCollinear = 1e-6;
constexpr double kPositionCollinear = 1e-7;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

// Interior angle at a of triangle (a, b, c); 0 (not NaN) when an edge has zero length. acos
// loses digits near 0 and π, which a weight can afford, and is much cheaper than atan2
// (docs/benchmarks.md, "The methods alone").
double cornerAngle(const dvec3& a, const dvec3& b, const dvec3& c) {
  const dvec3 e1 = b - a, e2 = c - a;
  const double lengths = std::sqrt(glm::dot(e1, e1) * glm::dot(e2, e2));
  return lengths > 0 ? std::acos(std::clamp(glm::dot(e1, e2) / lengths, -1.0, 1.0)) : 0.0;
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
  // Written as !(x > bound) so NaN inputs are rejected too; squared, to spare the roots.
  if (!(det * det > kUvCollinear * kUvCollinear * (ds1 * ds1 + dv1 * dv1) * (ds2 * ds2 + dv2 * dv2))) {
    f.noUvArea = true;
    return f;
  }
  const dvec3 area = glm::cross(q1, q2);
  if (!(glm::dot(area, area) > kPositionCollinear * kPositionCollinear * glm::dot(q1, q1) * glm::dot(q2, q2)))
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
  // Corners and vertices (copies included) are numbered in 32 bits.
  if (nCorners >= UINT32_MAX / 2 || nVertices >= UINT32_MAX / 2)
    throw std::invalid_argument("tangents: a mesh of " + std::to_string(nCorners / 3) + " triangles and " +
                                std::to_string(nVertices) + " vertices is too large (2^31 at most)");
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
  const size_t nOriginal = verts.size(), nFaces = idx.size() / 3, nCorners = nFaces * 3;
  const auto pos = [&](uint32_t v) { return dvec3(verts[v].position); };
  const auto frameOf = [&](size_t f) { return faceFrame(verts[idx[3 * f]], verts[idx[3 * f + 1]], verts[idx[3 * f + 2]]); };
  TangentReport report;
  const std::vector<dvec3> normals = usableNormals(mesh);
  // Copies (appended below) share their original's normal.
  std::vector<uint32_t> originalOf;
  const auto normal = [&](uint32_t v) {
    if (v >= nOriginal) v = originalOf[v - nOriginal];
    return normals.empty() ? glm::normalize(dvec3(verts[v].normal)) : normals[v];
  };

  // Per vertex, from its own corners: each corner's face T seen in the vertex's tangent plane,
  // unit, weighted by the corner angle, summed apart by the handedness of the face's (T, B)
  // around that normal. Mirrored UVs: opposite-handed faces must not be averaged, so a vertex
  // used by both gets a copy; the sign with the larger total corner angle keeps the original
  // (ties: +1). Every contribution to a frame has one handedness, so its sign is
  // m = sign det(T' B' N) with B' = m·(N × T').
  const CornerLists lists = cornersByKey(nCorners, nOriginal, [&](size_t c) { return idx[c]; });
  struct Split {
    uint32_t vertex;
    glm::vec4 copyFrame; // w = 0: no frame of its own
  };
  tbb::enumerable_thread_specific<std::vector<Split>> splitsTls;
  tbb::enumerable_thread_specific<std::vector<std::pair<uint32_t, uint32_t>>> movedTls; // (vertex, corner)
  tbb::enumerable_thread_specific<std::vector<uint32_t>> unresolvedTls;
  tbb::enumerable_thread_specific<std::pair<size_t, size_t>> invalidTls; // (no uv area, no area)
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nOriginal, 1024), [&](const tbb::blocked_range<size_t>& r) {
    auto& splits = splitsTls.local();
    auto& moved = movedTls.local();
    auto& unresolved = unresolvedTls.local();
    auto& invalid = invalidTls.local();
    std::vector<int8_t> cornerSign;
    for (size_t vi = r.begin(); vi != r.end(); ++vi) {
      const uint32_t v = uint32_t(vi), begin = lists.start[v], end = lists.start[v + 1];
      const dvec3 n = normal(v);
      dvec3 sum[2] = {dvec3(0), dvec3(0)};
      double weight[2] = {0, 0};
      int count[2] = {0, 0};
      cornerSign.assign(end - begin, 0);
      for (uint32_t i = begin; i < end; ++i) {
        const uint32_t c = lists.list[i];
        const FaceFrame frame = frameOf(c / 3);
        if (!frame.valid) {
          if (c % 3 == 0) ++(frame.noUvArea ? invalid.first : invalid.second); // each face once
          continue;
        }
        const dvec3 t = projectOut(frame.t, n), b = projectOut(frame.b, n);
        const double handed = glm::dot(glm::cross(t, b), n);
        // A face seen edge-on from this normal has no usable frame here.
        if (!(handed * handed > 1e-12 * glm::dot(t, t) * glm::dot(b, b))) continue;
        const int s = handed > 0 ? 1 : 0;
        const double w = cornerAngle(pos(v), pos(idx[c / 3 * 3 + (c + 1) % 3]), pos(idx[c / 3 * 3 + (c + 2) % 3]));
        sum[s] += w * glm::normalize(t);
        weight[s] += w;
        ++count[s];
        cornerSign[i - begin] = int8_t(s ? 1 : -1);
      }
      const int keep = count[1] && count[0] ? (weight[1] >= weight[0] ? 1 : 0) : count[1] ? 1 : 0;
      // Contributions that cancel out (e.g. a cone tip) leave no direction worth keeping.
      const auto frameFrom = [&](int s) {
        const dvec3 t = projectOut(sum[s], n);
        const double len = glm::length(t);
        return len > 1e-6 * weight[s] ? glm::vec4(glm::vec3(t / len), s ? 1.0f : -1.0f) : glm::vec4(0);
      };
      verts[v].tangent = frameFrom(keep);
      if (verts[v].tangent.w == 0) unresolved.push_back(v);
      if (count[1] && count[0]) {
        splits.push_back({v, frameFrom(1 - keep)});
        for (uint32_t i = begin; i < end; ++i)
          if (cornerSign[i - begin] == (keep ? -1 : 1)) moved.push_back({v, lists.list[i]});
      }
    }
  });

  for (const auto& [noUv, noArea] : invalidTls) report.zeroUvAreaTriangles += noUv, report.degenerateTriangles += noArea;

  // Copies in vertex order, so the output does not depend on the threads.
  std::vector<Split> splits;
  for (const auto& s : splitsTls) splits.insert(splits.end(), s.begin(), s.end());
  std::sort(splits.begin(), splits.end(), [](const Split& a, const Split& b) { return a.vertex < b.vertex; });
  std::vector<uint32_t> unresolved;
  for (const auto& u : unresolvedTls) unresolved.insert(unresolved.end(), u.begin(), u.end());
  for (const Split& s : splits) {
    Vertex copy = verts[s.vertex];
    copy.tangent = s.copyFrame;
    if (s.copyFrame.w == 0) unresolved.push_back(uint32_t(verts.size()));
    verts.push_back(copy);
    originalOf.push_back(s.vertex);
  }
  report.verticesAdded = splits.size();
  for (const auto& m : movedTls)
    for (const auto& [v, c] : m) {
      const auto it = std::lower_bound(splits.begin(), splits.end(), v, [](const Split& s, uint32_t x) { return s.vertex < x; });
      idx[c] = uint32_t(nOriginal + size_t(it - splits.begin()));
    }
  if (unresolved.empty()) return report;

  // Vertices with no valid face borrow from resolved neighbours, spreading ring by ring so a
  // whole degenerate patch follows the frames around it.
  const size_t nVerts = verts.size();
  std::vector<char> resolved(nVerts, 1);
  for (uint32_t v : unresolved) resolved[v] = 0;
  for (bool progress = true; progress;) {
    progress = false;
    std::vector<dvec3> borrowed(nVerts, dvec3(0));
    std::vector<float> borrowedSign(nVerts, 0);
    for (size_t f = 0; f < nFaces; ++f)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = idx[3 * f + k];
        if (resolved[v]) continue;
        for (int j = 1; j < 3; ++j) {
          const uint32_t u = idx[3 * f + (k + j) % 3];
          if (!resolved[u]) continue;
          borrowed[v] += dvec3(glm::vec3(verts[u].tangent));
          borrowedSign[v] += verts[u].tangent.w;
        }
      }
    std::vector<uint32_t> now;
    for (uint32_t v : unresolved) {
      const dvec3 t = projectOut(borrowed[v], normal(v));
      const double len = glm::length(t);
      if (!(len > 1e-6)) continue;
      verts[v].tangent = glm::vec4(glm::vec3(t / len), borrowedSign[v] >= 0 ? 1.0f : -1.0f);
      now.push_back(v);
      progress = true;
    }
    // All of a ring at once: this ring's frames come from the previous rings only.
    for (uint32_t v : now) resolved[v] = 1;
  }
  for (uint32_t v : unresolved)
    if (!resolved[v]) verts[v].tangent = glm::vec4(glm::vec3(anyPerpendicular(normal(v))), 1.0f);
  for (size_t c = 0; c < nCorners; ++c) report.fallbackCorners += !resolved[idx[c]];
  return report;
}

} // namespace vkdemo
