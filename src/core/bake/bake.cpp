#include "core/bake/bake.h"

#include <embree3/rtcore.h>

#include <glm/gtc/matrix_inverse.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace vkdemo {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

constexpr uint32_t kNone = ~0u;

// UV rasterisation works on integers: vertices and sample points snapped to 1/65536 texel, so
// the edge functions are exact and an edge shared by two triangles gives both the same values,
// with opposite signs: the top-left rule then gives each sample on it to exactly one of them.
constexpr double kSubTexel = 65536.0;
using Wide = __int128;

int64_t toFixed(double texels) {
  // Far outside the image nothing is sampled; the clamp only keeps the products in range.
  return int64_t(std::llround(std::clamp(texels, -1e9, 1e9) * kSubTexel));
}

struct FixedPoint {
  int64_t x, y;
};

// (b − a) × (p − a), exact. Triangles are ordered so that their interior is positive.
Wide edge(FixedPoint a, FixedPoint b, FixedPoint p) {
  return Wide(b.x - a.x) * Wide(p.y - a.y) - Wide(b.y - a.y) * Wide(p.x - a.x);
}

// Top-left rule for an edge a→b whose interior side is positive (y grows down the image): a
// sample exactly on the edge belongs to the triangle only for a left edge (going up) or a top
// edge (horizontal, going right). The same edge seen from its other triangle runs the other way,
// so exactly one of the two owns it.
bool ownsEdge(FixedPoint a, FixedPoint b) {
  int64_t dx = b.x - a.x, dy = b.y - a.y;
  return dy < 0 || (dy == 0 && dx > 0);
}

struct EmbreeScene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  EmbreeScene() = default;
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;
  ~EmbreeScene() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

void checkEmbree(RTCDevice device, const char* what) {
  RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE) throw std::runtime_error(std::string("Embree: ") + what + " failed (error " + std::to_string(int(error)) + ")");
}

void buildEmbreeScene(EmbreeScene& e, const Mesh& high) {
  e.device = rtcNewDevice(nullptr);
  if (!e.device) throw std::runtime_error("Embree: cannot create a device (rtcNewDevice)");
  e.scene = rtcNewScene(e.device);
  RTCGeometry geometry = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  const size_t triangles = high.indices.size() / 3;
  // Embree's own buffers: they come with the padding its vector loads read past the last vertex.
  auto* positions = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                 3 * sizeof(float), high.vertices.size()));
  auto* indices = static_cast<uint32_t*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), triangles));
  checkEmbree(e.device, "allocating the detailed mesh's buffers");
  tbb::parallel_for(size_t(0), high.vertices.size(), [&](size_t i) {
    std::memcpy(positions + 3 * i, &high.vertices[i].position, 3 * sizeof(float));
  });
  std::memcpy(indices, high.indices.data(), triangles * 3 * sizeof(uint32_t));
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(e.scene, geometry);
  rtcReleaseGeometry(geometry);
  // Morton-code build: faster to build than the default, and the rays here are coherent enough
  // not to pay it back in traversal (docs/benchmarks.md, "Baking: `vkdemo bench bake`").
  rtcSetSceneBuildQuality(e.scene, RTC_BUILD_QUALITY_LOW);
  rtcCommitScene(e.scene);
  checkEmbree(e.device, "building the detailed mesh's BVH");
}

glm::dvec3 position(const Mesh& m, uint32_t tri, glm::dvec3 bary) {
  const uint32_t* idx = &m.indices[3 * size_t(tri)];
  return bary.x * glm::dvec3(m.vertices[idx[0]].position) + bary.y * glm::dvec3(m.vertices[idx[1]].position) +
         bary.z * glm::dvec3(m.vertices[idx[2]].position);
}

template <class Vec> glm::dvec3 interpolate(const std::vector<Vec>& values, const uint32_t* idx, glm::dvec3 bary) {
  return bary.x * glm::dvec3(values[idx[0]]) + bary.y * glm::dvec3(values[idx[1]]) + bary.z * glm::dvec3(values[idx[2]]);
}

// A run of samples of one triangle, handed over together so that their rays go to Embree as one
// coherent stream.
struct Sample {
  size_t texel;
  glm::dvec3 barycentric;
};
constexpr int kRun = 64;

// Visits every sample point (i + ox, j + oy) that a triangle of `mesh` covers in uv space, as
// visit(triangle, samples, count) with up to kRun samples of one row, in parallel: over
// triangles, and over rows within a large one. `claimed` (one byte a texel) keeps a second triangle off a sample already taken
// (overlapping islands); those are counted in `overlapping`.
template <class Visit>
void forEachSample(const Mesh& mesh, int width, int height, double ox, double oy, std::vector<uint8_t>& claimed,
                   std::atomic<size_t>& overlapping, const Visit& visit) {
  const int64_t offX = std::llround(ox * kSubTexel), offY = std::llround(oy * kSubTexel);
  const size_t triangles = mesh.indices.size() / 3;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, triangles, 16), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t t = range.begin(); t != range.end(); ++t) {
      FixedPoint v[3];
      double minX = HUGE_VAL, maxX = -HUGE_VAL, minY = HUGE_VAL, maxY = -HUGE_VAL;
      bool finite = true;
      for (int c = 0; c < 3; ++c) {
        const glm::vec2 uv = mesh.vertices[mesh.indices[3 * t + c]].uv;
        const double x = double(uv.x) * width, y = double(uv.y) * height;
        finite = finite && std::isfinite(x) && std::isfinite(y);
        v[c] = {toFixed(x), toFixed(y)};
        minX = std::min(minX, x), maxX = std::max(maxX, x), minY = std::min(minY, y), maxY = std::max(maxY, y);
      }
      // The stored corner order may wind either way (mirrored islands wind the other way):
      // `flip` swaps corners 1 and 2 so that the interior is positive.
      Wide area = edge(v[0], v[1], v[2]);
      if (!finite || area == 0) continue; // no uv area: no texel belongs to it
      const bool flip = area < 0;
      if (flip) std::swap(v[1], v[2]), area = -area;
      const bool own0 = ownsEdge(v[1], v[2]), own1 = ownsEdge(v[2], v[0]), own2 = ownsEdge(v[0], v[1]);
      // Texel (i, j) samples at (i + ox, j + oy); the box is clamped to the image before rounding.
      auto first = [](double lo, double off, int n) { return int(std::ceil(std::clamp(lo - off, -1.0, double(n)))); };
      auto last = [](double hi, double off, int n) { return int(std::floor(std::clamp(hi - off, -1.0, double(n)))); };
      const int i0 = std::max(0, first(minX, ox, width)), i1 = std::min(width - 1, last(maxX, ox, width));
      const int j0 = std::max(0, first(minY, oy, height)), j1 = std::min(height - 1, last(maxY, oy, height));
      if (i0 > i1 || j0 > j1) continue;
      const double invArea = 1.0 / double(area);
      auto rows = [&](const tbb::blocked_range<int>& js) {
        size_t overlaps = 0;
        Sample run[kRun];
        int count = 0;
        for (int j = js.begin(); j != js.end(); ++j) {
          const int64_t py = int64_t(j) * int64_t(kSubTexel) + offY;
          for (int i = i0; i <= i1; ++i) {
            const FixedPoint p{int64_t(i) * int64_t(kSubTexel) + offX, py};
            const Wide e0 = edge(v[1], v[2], p), e1 = edge(v[2], v[0], p), e2 = edge(v[0], v[1], p);
            if (e0 < 0 || e1 < 0 || e2 < 0) continue;
            if ((e0 == 0 && !own0) || (e1 == 0 && !own1) || (e2 == 0 && !own2)) continue;
            const size_t k = size_t(j) * width + i;
            if (std::atomic_ref<uint8_t>(claimed[k]).exchange(1, std::memory_order_relaxed)) {
              ++overlaps;
              continue;
            }
            glm::dvec3 b(double(e0) * invArea, double(e1) * invArea, double(e2) * invArea);
            if (flip) std::swap(b.y, b.z); // back to the stored corner order
            run[count++] = {k, b};
            if (count == kRun) visit(uint32_t(t), run, count), count = 0;
          }
          if (count) visit(uint32_t(t), run, count), count = 0;
        }
        if (overlaps) overlapping.fetch_add(overlaps, std::memory_order_relaxed);
      };
      // Triangles of any size: a large one (a two-triangle plane) is split by rows.
      tbb::parallel_for(tbb::blocked_range<int>(j0, j1 + 1, 8), rows);
    }
  });
}

// One round of dilation: every unwritten texel next to a written one takes the mean of its
// written neighbours (8-neighbourhood). Reads `written` as it was before the round.
void dilate(BakeResult& r) {
  const int w = r.width, h = r.height;
  std::vector<uint8_t> before = r.written;
  tbb::parallel_for(0, h, [&](int j) {
    for (int i = 0; i < w; ++i) {
      const size_t k = size_t(j) * w + i;
      if (before[k]) continue;
      glm::vec3 n(0.0f);
      float height = 0.0f;
      int count = 0;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int x = i + di, y = j + dj;
          if (x < 0 || y < 0 || x >= w || y >= h) continue;
          const size_t q = size_t(y) * w + x;
          if (!before[q]) continue;
          n += r.normals[q];
          height += r.heights[q];
          ++count;
        }
      if (!count) continue;
      const float len = glm::length(n);
      r.normals[k] = len > 0 ? n / len : r.normals[k];
      r.heights[k] = height / float(count);
      r.written[k] = 1;
    }
  });
}

} // namespace

Mesh worldMesh(const Scene& scene) {
  Mesh out;
  for (const SceneObject& o : scene.objects) {
    const glm::mat3 m3(o.model);
    const glm::mat3 normalMatrix = glm::inverseTranspose(m3);
    const float handedness = glm::determinant(m3) < 0.0f ? -1.0f : 1.0f;
    const uint32_t base = uint32_t(out.vertices.size());
    for (Vertex v : o.mesh.vertices) {
      v.position = glm::vec3(o.model * glm::vec4(v.position, 1.0f));
      const glm::vec3 n = normalMatrix * v.normal, t = m3 * glm::vec3(v.tangent);
      v.normal = glm::length(n) > 0.0f ? glm::normalize(n) : n;
      v.tangent = glm::vec4(glm::length(t) > 0.0f ? glm::normalize(t) : t, v.tangent.w * handedness);
      out.vertices.push_back(v);
    }
    const size_t full = o.mesh.indices.size() / 3 * 3;
    for (size_t i = 0; i < full; ++i) out.indices.push_back(base + o.mesh.indices[i]);
  }
  return out;
}

std::vector<glm::vec3> smoothedNormals(const Mesh& mesh) {
  // Vertices at one position share a class: its smallest vertex index.
  struct PositionHash {
    size_t operator()(const glm::vec3& p) const {
      uint32_t b[3];
      std::memcpy(b, &p, sizeof b);
      return (size_t(b[0]) * 73856093u) ^ (size_t(b[1]) * 19349663u) ^ (size_t(b[2]) * 83492791u);
    }
  };
  std::unordered_map<glm::vec3, uint32_t, PositionHash> first;
  std::vector<uint32_t> cls(mesh.vertices.size());
  for (uint32_t i = 0; i < mesh.vertices.size(); ++i) cls[i] = first.emplace(mesh.vertices[i].position, i).first->second;
  std::vector<glm::dvec3> sum(mesh.vertices.size(), glm::dvec3(0.0));
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t* idx = &mesh.indices[t];
    glm::dvec3 p[3];
    for (int c = 0; c < 3; ++c) p[c] = glm::dvec3(mesh.vertices[idx[c]].position);
    const glm::dvec3 face = glm::cross(p[1] - p[0], p[2] - p[0]);
    const double area2 = glm::length(face);
    if (!(area2 > 0)) continue;
    for (int c = 0; c < 3; ++c) {
      const glm::dvec3 e1 = p[(c + 1) % 3] - p[c], e2 = p[(c + 2) % 3] - p[c];
      const double angle = std::atan2(glm::length(glm::cross(e1, e2)), glm::dot(e1, e2));
      sum[cls[idx[c]]] += angle * face / area2;
    }
  }
  std::vector<glm::vec3> out(mesh.vertices.size());
  for (size_t i = 0; i < out.size(); ++i) {
    const glm::dvec3 n = sum[cls[i]];
    const double len = glm::length(n);
    out[i] = len > 0 ? glm::vec3(n / len) : mesh.vertices[i].normal;
  }
  return out;
}

TangentFrame interpolatedFrame(const Mesh& mesh, uint32_t triangle, glm::dvec3 bary) {
  const uint32_t* idx = &mesh.indices[3 * size_t(triangle)];
  TangentFrame f;
  f.n = glm::dvec3(0.0);
  f.t = glm::dvec3(0.0);
  double w = 0;
  for (int c = 0; c < 3; ++c) {
    const Vertex& v = mesh.vertices[idx[c]];
    f.n += bary[c] * glm::dvec3(v.normal);
    f.t += bary[c] * glm::dvec3(v.tangent);
    w += bary[c] * double(v.tangent.w);
  }
  f.b = (w < 0.0 ? -1.0 : 1.0) * glm::cross(f.n, f.t);
  return f;
}

glm::dvec3 toTangent(const TangentFrame& f, glm::dvec3 n) {
  const glm::dmat3 m(f.t, f.b, f.n);
  const double det = glm::determinant(m);
  if (!(std::abs(det) > 1e-300)) return glm::dvec3(0.0, 0.0, 1.0); // no frame: nothing to invert
  return glm::normalize(glm::inverse(m) * n);
}

glm::dvec3 toObject(const TangentFrame& f, glm::dvec3 s) { return glm::normalize(glm::dmat3(f.t, f.b, f.n) * s); }

UvCoverage rasterizeUv(const Mesh& mesh, int width, int height, double ox, double oy) {
  UvCoverage out;
  const size_t texels = size_t(width) * height;
  out.triangle.assign(texels, kNone);
  out.barycentric.resize(texels);
  std::vector<uint8_t> claimed(texels, 0);
  std::atomic<size_t> overlapping{0};
  forEachSample(mesh, width, height, ox, oy, claimed, overlapping, [&](uint32_t t, const Sample* run, int count) {
    for (int n = 0; n < count; ++n) {
      out.triangle[run[n].texel] = t;
      out.barycentric[run[n].texel] = run[n].barycentric;
    }
  });
  out.overlapping = overlapping.load();
  return out;
}

BakeResult bakeMaps(const Mesh& low, const Mesh& high, const BakeSettings& s, const BakeProgress& progress) {
  if (s.width < 1 || s.height < 1) throw std::invalid_argument("the bake needs at least one texel");
  const int grid = int(std::lround(std::sqrt(double(s.samples))));
  if (s.samples < 1 || s.samples > 255 || grid * grid != s.samples)
    throw std::invalid_argument("--samples must be a perfect square (1, 4, 9, 16 ...)");
  if (s.maxDistance && !(*s.maxDistance > 0)) throw std::invalid_argument("--max-distance must be greater than 0");
  const size_t triangles = low.indices.size() / 3;
  if (triangles == 0) throw std::invalid_argument("the low-poly mesh has no triangles");
  if (high.indices.size() / 3 == 0) throw std::invalid_argument("the detailed mesh has no triangles");
  if (s.cage && s.cage->indices.size() / 3 != triangles)
    throw std::invalid_argument("the cage has " + std::to_string(s.cage->indices.size() / 3) + " triangles and the low-poly " +
                                std::to_string(triangles) + ": a cage must have the low-poly's topology");

  // Per low-poly vertex, where the cage is relative to it. An explicit cage is given per corner,
  // so a low-poly vertex shared by corners must find one cage point at all of them.
  std::vector<glm::vec3> cageOffsets(low.vertices.size(), glm::vec3(0.0f));
  if (s.cage) {
    std::vector<uint8_t> seen(low.vertices.size(), 0);
    for (size_t c = 0; c < 3 * triangles; ++c) {
      const uint32_t lv = low.indices[c], cv = s.cage->indices[c];
      const glm::vec3 offset = s.cage->vertices[cv].position - low.vertices[lv].position;
      if (seen[lv] && glm::length(offset - cageOffsets[lv]) > 1e-5f * (1.0f + glm::length(offset)))
        throw std::invalid_argument("the cage's corners do not match the low-poly's vertices (triangle " + std::to_string(c / 3) +
                                    "): a cage must have the low-poly's topology");
      cageOffsets[lv] = offset;
      seen[lv] = 1;
    }
  } else {
    const std::vector<glm::vec3> smooth = smoothedNormals(low);
    for (size_t i = 0; i < smooth.size(); ++i) cageOffsets[i] = s.cageOffset * smooth[i];
  }
  glm::vec3 lo(HUGE_VALF), hi(-HUGE_VALF);
  float reach = 0.0f;
  for (size_t i = 0; i < low.vertices.size(); ++i) {
    lo = glm::min(lo, low.vertices[i].position);
    hi = glm::max(hi, low.vertices[i].position);
    reach = std::max(reach, glm::length(cageOffsets[i]));
  }
  const float radius = 0.5f * glm::length(hi - lo);
  if (!(reach <= kMaxCageReach * radius)) {
    char why[200];
    std::snprintf(why, sizeof why, "the cage lies up to %g from the low-poly, more than %g times its bounding radius (%g): "
                  "rays cast from so far lose a float's precision", double(reach), double(kMaxCageReach), double(radius));
    throw std::invalid_argument(why);
  }

  BakeResult r;
  r.width = s.width;
  r.height = s.height;
  const size_t texels = size_t(s.width) * s.height;

  auto t0 = Clock::now();
  EmbreeScene embree;
  buildEmbreeScene(embree, high);
  r.buildMs = msSince(t0);

  // Per texel: the sum of its samples' normals (in the output space) and of its hits' heights,
  // and their counts.
  r.normals.assign(texels, glm::vec3(0.0f));
  r.heights.assign(texels, 0.0f);
  std::vector<uint8_t> samples(texels, 0), hits(texels, 0), claimed(texels);
  std::atomic<size_t> rays{0}, misses{0}, overlapping{0};
  std::mutex progressMutex;
  const double totalRays = double(s.samples) * double(texels);

  auto trace = [&](uint32_t tri, const Sample* run, int count) {
    const uint32_t* idx = &low.indices[3 * size_t(tri)];
    RTCRayHit rayHits[kRun];
    TangentFrame frames[kRun];
    double cageDistances[kRun];
    for (int n = 0; n < count; ++n) {
      const glm::dvec3 bary = run[n].barycentric;
      const glm::dvec3 p = position(low, tri, bary);
      const glm::dvec3 c = p + interpolate(cageOffsets, idx, bary);
      frames[n] = interpolatedFrame(low, tri, bary);
      glm::dvec3 dir = p - c;
      const double cageDistance = glm::length(dir);
      cageDistances[n] = cageDistance;
      dir = cageDistance > 0 ? dir / cageDistance : -glm::normalize(frames[n].n);
      RTCRayHit& rh = rayHits[n];
      rh.ray.org_x = float(c.x), rh.ray.org_y = float(c.y), rh.ray.org_z = float(c.z);
      rh.ray.dir_x = float(dir.x), rh.ray.dir_y = float(dir.y), rh.ray.dir_z = float(dir.z);
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = float(s.maxDistance ? double(*s.maxDistance) : 2.0 * cageDistance);
      rh.ray.mask = ~0u;
      rh.ray.flags = 0;
      rh.ray.time = 0.0f;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    }
    // Neighbouring texels of one triangle: nearly parallel rays from nearby points, which
    // Embree's coherent stream traces as packets.
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect1M(embree.scene, &context, rayHits, unsigned(count), sizeof(RTCRayHit));

    size_t missed = 0;
    for (int n = 0; n < count; ++n) {
      const RTCRayHit& rh = rayHits[n];
      const size_t k = run[n].texel;
      glm::dvec3 normal; // object space
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        const uint32_t* h = &high.indices[3 * size_t(rh.hit.primID)];
        const double u = rh.hit.u, v = rh.hit.v;
        normal = (1.0 - u - v) * glm::dvec3(high.vertices[h[0]].normal) + u * glm::dvec3(high.vertices[h[1]].normal) +
                 v * glm::dvec3(high.vertices[h[2]].normal);
        const double len = glm::length(normal);
        // A hit whose normals cancel has no direction: the geometric normal stands in.
        normal = len > 0 ? normal / len : glm::normalize(glm::dvec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
        r.heights[k] += float(cageDistances[n] - double(rh.ray.tfar));
        hits[k]++;
      } else {
        normal = glm::normalize(frames[n].n); // a miss: the flat normal
        ++missed;
      }
      glm::dvec3 out = s.space == BakeSpace::Tangent ? toTangent(frames[n], normal) : normal;
      if (s.convention == Convention::DirectX && s.space == BakeSpace::Tangent) out.y = -out.y;
      r.normals[k] += glm::vec3(out);
      samples[k]++;
    }
    if (missed) misses.fetch_add(missed, std::memory_order_relaxed);
    const size_t before = rays.fetch_add(size_t(count), std::memory_order_relaxed);
    if (progress && (before + count) / 65536 != before / 65536) {
      std::unique_lock lock(progressMutex, std::try_to_lock);
      if (lock) progress(double(before + count) / totalRays);
    }
  };
  // One pass per sub-sample position: within a pass each texel belongs to one triangle, so its
  // sums are written by one thread at a time.
  for (int sy = 0; sy < grid; ++sy)
    for (int sx = 0; sx < grid; ++sx) {
      auto ta = Clock::now();
      std::fill(claimed.begin(), claimed.end(), uint8_t(0));
      forEachSample(low, s.width, s.height, (sx + 0.5) / grid, (sy + 0.5) / grid, claimed, overlapping, trace);
      r.traceMs += msSince(ta);
    }
  if (progress) progress(1.0);
  r.rays = rays;
  r.misses = misses;
  r.overlappingSamples = overlapping;

  const glm::vec3 background = s.space == BakeSpace::Tangent ? glm::vec3(0, 0, 1) : glm::vec3(0.0f);
  r.covered.assign(texels, 0);
  r.missed.assign(texels, 0);
  bool anyHeight = false;
  for (size_t k = 0; k < texels; ++k) {
    if (!samples[k]) {
      r.normals[k] = background;
      continue;
    }
    r.covered[k] = 1;
    r.texelsCovered++;
    const float len = glm::length(r.normals[k]);
    r.normals[k] = len > 0 ? r.normals[k] / len : background;
    if (hits[k]) {
      r.heights[k] /= float(hits[k]);
    } else {
      r.missed[k] = 1;
      r.missedTexels++;
    }
    r.heightMin = anyHeight ? std::min(r.heightMin, r.heights[k]) : r.heights[k];
    r.heightMax = anyHeight ? std::max(r.heightMax, r.heights[k]) : r.heights[k];
    anyHeight = true;
  }
  auto tp = Clock::now();
  r.written = r.covered;
  for (int round = 0; round < s.padding; ++round) dilate(r);
  r.padMs = msSince(tp);
  return r;
}

} // namespace vkdemo
