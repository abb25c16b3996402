// Baking (SPEC.md §3) against analytic surfaces made here: a displaced grid over a flat
// two-triangle low-poly, and a smooth sphere over a faceted one. In process for the numbers, then
// through the binary: files, the renderer showing the bake, and bad input.
#include "bake_fixture.h"
#include "core/bake/bake.h"
#include "core/gltf/gltf_loader.h"
#include "process_util.h"
#include "test_util.h"

#include <OpenImageIO/imagebuf.h>

#include <cmath>
#include <regex>

namespace vkdemo::test {
namespace {

// SPEC.md §1: texel (i, j) has its centre at x = (i + 0.5)/W, y = 1 − (j + 0.5)/H on the flat low-poly.
glm::dvec2 texelCentre(int i, int j, int w, int h) { return {(i + 0.5) / w, 1.0 - (j + 0.5) / h}; }

// A unit normal through 16-bit encoding and back (what a 16-bit PNG keeps).
glm::dvec3 quantised16(glm::vec3 n) {
  glm::dvec3 c;
  for (int k = 0; k < 3; ++k) c[k] = std::floor((0.5 * n[k] + 0.5) * 65535.0 + 0.5) / 65535.0;
  return glm::normalize(2.0 * c - 1.0);
}

BakeSettings flatSettings(int size) {
  BakeSettings s;
  s.width = s.height = size;
  s.cageOffset = 0.05f;
  return s;
}

// Loads what the binary would: tangents computed by MikkTSpace as the renderer does.
Mesh loaded(const std::string& path) { return worldMesh(loadGltf(path)); }

struct FlatFiles {
  TempDir dir;
  std::string low = dir.path("low.glb"), high = dir.path("high.glb");
  explicit FlatFiles(bool mirrored = false) {
    writeMeshGlb(low, flatLowPoly(mirrored));
    writeMeshGlb(high, displacedGrid(256), false);
  }
};

// ---- rasterisation ---------------------------------------------------------------------------

// An 8 × 8 grid of quads over the whole image whose edges pass exactly through sample points
// (diagonals through texel centres; with the sample at the texel corner, every edge): each
// sample must belong to exactly one triangle, whichever way the triangles wind.
TEST(BakeRaster, SharedEdgesCoveredExactlyOnce) {
  for (bool reversed : {false, true})
    for (double offset : {0.5, 0.0}) {
      Mesh m;
      const int n = 8;
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          Vertex v{};
          v.uv = glm::vec2(float(i) / n, float(j) / n);
          m.vertices.push_back(v);
        }
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + n + 1, d = c + 1;
          if (reversed) m.indices.insert(m.indices.end(), {a, d, b, a, c, d});
          else m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
        }
      const UvCoverage cov = rasterizeUv(m, 64, 64, offset, offset);
      EXPECT_EQ(cov.overlapping, 0u) << "reversed " << reversed << " offset " << offset;
      size_t holes = 0;
      for (uint32_t t : cov.triangle) holes += t == ~0u;
      EXPECT_EQ(holes, 0u) << "reversed " << reversed << " offset " << offset;
      // Barycentrics reproduce the sample point.
      for (int k : {0, 777, 4095}) {
        const uint32_t* idx = &m.indices[3 * cov.triangle[k]];
        const glm::dvec3 b = cov.barycentric[k];
        const glm::dvec2 uv = b.x * glm::dvec2(m.vertices[idx[0]].uv) + b.y * glm::dvec2(m.vertices[idx[1]].uv) +
                              b.z * glm::dvec2(m.vertices[idx[2]].uv);
        EXPECT_NEAR(uv.x * 64, (k % 64) + offset, 1e-6);
        EXPECT_NEAR(uv.y * 64, (k / 64) + offset, 1e-6);
      }
    }
}

// A triangle smaller than a texel covers the one centre inside it or none; a huge one is clipped.
TEST(BakeRaster, TrianglesOfAnySize) {
  Mesh m;
  for (glm::vec2 uv : {glm::vec2(0.51f, 0.51f) / 8.0f, glm::vec2(0.6f, 0.51f) / 8.0f, glm::vec2(0.51f, 0.6f) / 8.0f,
                       glm::vec2(-10.0f, -10.0f), glm::vec2(30.0f, -10.0f), glm::vec2(-10.0f, 30.0f)}) {
    Vertex v{};
    v.uv = uv;
    m.vertices.push_back(v);
  }
  m.indices = {0, 1, 2};
  UvCoverage tiny = rasterizeUv(m, 8, 8);
  size_t covered = 0;
  for (uint32_t t : tiny.triangle) covered += t != ~0u;
  EXPECT_EQ(covered, 0u); // (0.5, 0.5) lies just outside it
  m.indices = {0, 2, 1};  // the other winding covers the same nothing; moved over the centre:
  for (int c = 0; c < 3; ++c) m.vertices[c].uv -= glm::vec2(0.02f / 8.0f);
  tiny = rasterizeUv(m, 8, 8);
  EXPECT_EQ(tiny.triangle[0], 0u);
  m.indices = {3, 4, 5};
  const UvCoverage huge = rasterizeUv(m, 8, 8);
  for (uint32_t t : huge.triangle) EXPECT_EQ(t, 0u);
}

// ---- the tangent frame ----------------------------------------------------------------------------

// The renderer shades a texel s as normalize((T B N)·s) with N, T as interpolated (neither unit
// nor orthogonal in general) and B = sign(w)·N×T (shaders/scene.frag.glsl). The bake's s must
// give back the detailed normal exactly through that transform, for any such frame.
TEST(BakeFrame, TangentSpaceIsTheExactInverseOfTheRenderersTransform) {
  Mesh m;
  for (auto [n, t] : {std::pair{glm::vec3(0.1f, 0.05f, 0.8f), glm::vec4(0.9f, 0.1f, 0.3f, -1.0f)},
                      std::pair{glm::vec3(-0.2f, 0.1f, 1.0f), glm::vec4(1.0f, -0.3f, 0.1f, -1.0f)},
                      std::pair{glm::vec3(0.3f, -0.1f, 0.7f), glm::vec4(0.6f, 0.2f, -0.2f, 1.0f)}}) {
    Vertex v{};
    v.normal = n;
    v.tangent = t;
    m.vertices.push_back(v);
  }
  m.indices = {0, 1, 2};
  const glm::dvec3 bary(0.5, 0.3, 0.2);
  const TangentFrame f = interpolatedFrame(m, 0, bary);
  const glm::dvec3 n = 0.5 * glm::dvec3(m.vertices[0].normal) + 0.3 * glm::dvec3(m.vertices[1].normal) + 0.2 * glm::dvec3(m.vertices[2].normal);
  const glm::dvec3 t = 0.5 * glm::dvec3(m.vertices[0].tangent) + 0.3 * glm::dvec3(m.vertices[1].tangent) + 0.2 * glm::dvec3(m.vertices[2].tangent);
  EXPECT_LT(glm::length(f.n - n), 1e-12);
  EXPECT_LT(glm::length(f.t - t), 1e-12);
  EXPECT_LT(glm::length(f.b + glm::cross(n, t)), 1e-12); // interpolated w = −0.6: B = −N×T
  for (glm::dvec3 detailed : {glm::dvec3(0.3, 0.2, 0.9), glm::dvec3(-0.5, 0.4, 0.6), glm::dvec3(0.0, -0.7, 0.7)}) {
    detailed = glm::normalize(detailed);
    const glm::dvec3 s = toTangent(f, detailed);
    const glm::dvec3 shaded = glm::normalize(glm::dmat3(f.t, f.b, f.n) * s);
    EXPECT_LT(angleDeg(shaded, detailed), 1e-9);
  }
}

// ---- the flat case -----------------------------------------------------------------------------

// The thresholds, 16-bit: mean ≤ 0.05°, p99 ≤ 0.15° away from the outer border; the
// heights against the analytic ones.
TEST(BakeFlat, TangentSpaceMatchesAnalyticNormals) {
  FlatFiles f;
  const Mesh low = loaded(f.low), high = loaded(f.high);
  for (int samples : {1, 4}) {
    BakeSettings s = flatSettings(256);
    s.samples = samples;
    const BakeResult r = bakeMaps(low, high, s);
    EXPECT_EQ(r.texelsCovered, 256u * 256u);
    EXPECT_EQ(r.misses, 0u);
    EXPECT_EQ(r.overlappingSamples, 0u);
    std::vector<double> errors;
    double worstHeight = 0;
    for (int j = 2; j < 254; ++j)
      for (int i = 2; i < 254; ++i) {
        const size_t k = size_t(j) * 256 + i;
        const glm::dvec2 p = texelCentre(i, j, 256, 256);
        errors.push_back(angleDeg(quantised16(r.normals[k]), flatCaseNormal(p.x, p.y)));
        worstHeight = std::max(worstHeight, std::abs(r.heights[k] - flatCaseHeight(p.x, p.y)));
      }
    const AngleStats e = angleStats(errors);
    std::printf("flat bake, %d sample(s): mean %.4f°, p99 %.4f°, max %.4f°; heights max error %.2e\n", samples, e.mean, e.p99,
                e.max, worstHeight);
    EXPECT_LE(e.mean, 0.05);
    EXPECT_LE(e.p99, 0.15);
    EXPECT_LE(worstHeight, 2e-5); // of an amplitude of 0.02
    EXPECT_NEAR(r.heightMax, 0.02, 1e-4);
    EXPECT_NEAR(r.heightMin, -0.02, 1e-4);
  }
}

TEST(BakeFlat, DirectXFlipsGreenAndMissesAreFlat) {
  FlatFiles f;
  const Mesh low = loaded(f.low), high = loaded(f.high);
  BakeSettings s = flatSettings(64);
  const BakeResult gl = bakeMaps(low, high, s);
  s.convention = Convention::DirectX;
  const BakeResult dx = bakeMaps(low, high, s);
  for (size_t k = 0; k < gl.normals.size(); k += 97) {
    EXPECT_FLOAT_EQ(dx.normals[k].y, -gl.normals[k].y);
    EXPECT_FLOAT_EQ(dx.normals[k].x, gl.normals[k].x);
  }
  // Rays too short to reach the relief: every one misses, every texel is flat and counted.
  s.convention = Convention::OpenGL;
  s.cageOffset = 0.5f;
  s.maxDistance = 0.1f;
  const BakeResult miss = bakeMaps(low, high, s);
  EXPECT_EQ(miss.misses, miss.rays);
  EXPECT_EQ(miss.missedTexels, 64u * 64u);
  for (const glm::vec3& n : miss.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
}

// Padding: at mip levels 0–3 (box-filtered), no texel that bilinear filtering reads for a point
// inside an island may contain a texel the bake did not write. The island is a triangle with
// slanted borders in the middle of the image; 4 texels of padding are not enough for level 3.
TEST(BakePadding, NoMissColourUnderBilinearAtMips0To3) {
  TempDir dir;
  Mesh low;
  for (glm::dvec2 uv : {glm::dvec2(0.21, 0.23), glm::dvec2(0.77, 0.31), glm::dvec2(0.4, 0.74)}) {
    Vertex v{};
    v.position = glm::vec3(float(uv.x), float(1 - uv.y), 0.0f);
    v.normal = glm::vec3(0, 0, 1);
    v.uv = glm::vec2(uv);
    low.vertices.push_back(v);
  }
  low.indices = {0, 1, 2};
  writeMeshGlb(dir.path("low.glb"), low);
  writeMeshGlb(dir.path("high.glb"), displacedGrid(64), false);
  const Mesh lowLoaded = loaded(dir.path("low.glb")), high = loaded(dir.path("high.glb"));
  auto unreadable = [&](int padding) {
    BakeSettings s = flatSettings(128);
    s.padding = padding;
    const BakeResult r = bakeMaps(lowLoaded, high, s);
    size_t bad = 0;
    for (int level = 0; level <= 3; ++level) {
      const int size = 128 >> level, block = 1 << level;
      std::vector<uint8_t> clean(size_t(size) * size, 1);
      for (int j = 0; j < 128; ++j)
        for (int i = 0; i < 128; ++i)
          if (!r.written[size_t(j) * 128 + i]) clean[size_t(j / block) * size + i / block] = 0;
      for (int j = 0; j < 128; ++j)
        for (int i = 0; i < 128; ++i) {
          if (!r.covered[size_t(j) * 128 + i]) continue;
          // Bilinear at this level reads the 2 × 2 texels around the point (i + 0.5, j + 0.5) / block.
          const double x = (i + 0.5) / block - 0.5, y = (j + 0.5) / block - 0.5;
          const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
          for (int dy = 0; dy <= 1; ++dy)
            for (int dx = 0; dx <= 1; ++dx) {
              const int xi = std::clamp(x0 + dx, 0, size - 1), yi = std::clamp(y0 + dy, 0, size - 1);
              bad += !clean[size_t(yi) * size + xi];
            }
        }
    }
    return bad;
  };
  EXPECT_EQ(unreadable(16), 0u);
  EXPECT_GT(unreadable(4), 0u); // the test can tell
}

// ---- the curved case -----------------------------------------------------------------------------

struct SphereFiles {
  TempDir dir;
  std::string low = dir.path("low.glb"), high = dir.path("high.glb"), cage = dir.path("cage.glb");
  SphereFiles() {
    const Mesh faceted = facetedSphere(16, 8);
    writeMeshGlb(low, faceted);
    writeMeshGlb(cage, scaled(faceted, 1.1f));
    writeMeshGlb(high, smoothSphere(256, 128), false);
  }
};

// The cage is the low-poly scaled from the centre, so each ray runs along the radius through its
// surface point q, and the smooth sphere's normal there is q/|q|.
TEST(BakeCurved, ObjectAndTangentSpaceMatchTheSphere) {
  SphereFiles f;
  const Mesh low = loaded(f.low), high = loaded(f.high), cage = loaded(f.cage);
  BakeSettings s;
  s.width = s.height = 128;
  s.cage = &cage;
  s.space = BakeSpace::Object;
  const BakeResult object = bakeMaps(low, high, s);
  s.space = BakeSpace::Tangent;
  const BakeResult tangent = bakeMaps(low, high, s);
  EXPECT_EQ(object.misses, 0u);
  const UvCoverage cov = rasterizeUv(low, 128, 128);
  std::vector<double> analytic, agree;
  for (size_t k = 0; k < cov.triangle.size(); ++k) {
    if (cov.triangle[k] == ~0u) continue;
    const uint32_t* idx = &low.indices[3 * cov.triangle[k]];
    const glm::dvec3 b = cov.barycentric[k];
    const glm::dvec3 q = b.x * glm::dvec3(low.vertices[idx[0]].position) + b.y * glm::dvec3(low.vertices[idx[1]].position) +
                         b.z * glm::dvec3(low.vertices[idx[2]].position);
    analytic.push_back(angleDeg(glm::dvec3(object.normals[k]), glm::normalize(q)));
    // Tangent space taken back to object space by the renderer's transform.
    const TangentFrame frame = interpolatedFrame(low, cov.triangle[k], b);
    agree.push_back(angleDeg(toObject(frame, glm::dvec3(tangent.normals[k])), glm::dvec3(object.normals[k])));
  }
  const AngleStats a = angleStats(analytic), g = angleStats(agree);
  std::printf("sphere bake: object space vs analytic mean %.4f°, max %.4f°; tangent→object vs object max %.5f°\n", a.mean,
              a.max, g.max);
  EXPECT_LE(a.mean, 0.01);
  EXPECT_LE(g.max, 0.001);
  // The faceted surface's own normals are far from the sphere's: the map carries the curvature.
  double flat = 0;
  for (const glm::vec3& n : tangent.normals) flat = std::max(flat, angleDeg(glm::dvec3(n), glm::dvec3(0, 0, 1)));
  EXPECT_GT(flat, 5.0);
}


// ---- through the binary ----------------------------------------------------------------------

std::vector<std::string> bakeArgs(const std::string& high, const std::string& low, const std::string& out,
                                  std::vector<std::string> extra) {
  std::vector<std::string> args = {"bake", "--high", high, "--low", low, "-o", out};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// Pixels of an image as floats (`channels` of each), row 0 at the top.
std::vector<float> readPixels(const std::string& path, int& width, int& height, int channels = 3) {
  OIIO::ImageBuf image(path);
  EXPECT_TRUE(image.read(0, 0, true, OIIO::TypeDesc::FLOAT)) << path;
  width = image.spec().width;
  height = image.spec().height;
  std::vector<float> px(size_t(width) * height * channels);
  image.get_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, channels), OIIO::TypeDesc::FLOAT, px.data());
  return px;
}

// Renders `model` in `--debug normal` and `--debug uv` (float EXR), and hands each pixel that
// shows it to `visit(normal, uv)`.
template <class Visit> void renderDebug(const TempDir& dir, const std::string& model, Visit visit) {
  for (const char* channel : {"normal", "uv"}) {
    RunResult r = runVkdemo({"--model", model, "--debug", channel, "--size", "256x256", "-o", dir.path(std::string(channel) + ".exr")});
    ASSERT_EQ(r.exitCode, 0) << r.err;
  }
  int w, h;
  const std::vector<float> n = readPixels(dir.path("normal.exr"), w, h), uv = readPixels(dir.path("uv.exr"), w, h);
  for (size_t k = 0; k < size_t(w) * h; ++k) {
    const glm::dvec3 v = 2.0 * glm::dvec3(n[3 * k], n[3 * k + 1], n[3 * k + 2]) - 1.0;
    if (std::abs(glm::length(v) - 1.0) > 0.1) continue; // background: cleared to 0, (−1, −1, −1) decoded
    visit(glm::normalize(v), glm::dvec2(uv[3 * k], uv[3 * k + 1]));
  }
}

// The bake's --gltf output rendered by vkdemo in --debug normal against the sphere's analytic
// normals: the proof that bake and renderer share one tangent space.
TEST(BakeCli, CurvedBakeRendersTheSphere) {
  SphereFiles f;
  const std::string glb = f.dir.path("baked.glb");
  RunResult r = runVkdemo(bakeArgs(f.high, f.low, f.dir.path("n.png"), {"--cage", f.cage, "--size", "256", "--gltf", glb}));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Mesh low = facetedSphere(16, 8);
  std::vector<double> errors;
  renderDebug(f.dir, glb, [&](glm::dvec3 n, glm::dvec2 uv) {
    // Where the pixel lies on the faceted surface, from its uv: the triangle whose uv holds it.
    for (size_t t = 0; t < low.indices.size(); t += 3) {
      const glm::dvec2 a = low.vertices[low.indices[t]].uv, b = low.vertices[low.indices[t + 1]].uv,
                       c = low.vertices[low.indices[t + 2]].uv;
      const double det = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
      const double l1 = ((uv.x - a.x) * (c.y - a.y) - (uv.y - a.y) * (c.x - a.x)) / det;
      const double l2 = ((b.x - a.x) * (uv.y - a.y) - (b.y - a.y) * (uv.x - a.x)) / det;
      if (l1 < -1e-4 || l2 < -1e-4 || l1 + l2 > 1 + 1e-4) continue;
      const glm::dvec3 q = (1 - l1 - l2) * glm::dvec3(low.vertices[low.indices[t]].position) +
                           l1 * glm::dvec3(low.vertices[low.indices[t + 1]].position) +
                           l2 * glm::dvec3(low.vertices[low.indices[t + 2]].position);
      if (glm::normalize(q).z < 0.5) return; // grazing: mip blur, not the bake
      errors.push_back(angleDeg(n, glm::normalize(q)));
      return;
    }
  });
  ASSERT_GT(errors.size(), 10000u);
  const AngleStats e = angleStats(errors);
  std::printf("sphere bake rendered (--debug normal): mean %.3f°, p99 %.3f° over %zu pixels\n", e.mean, e.p99, errors.size());
  EXPECT_LE(e.mean, 0.5);
}

// Mirrored uvs (the right half's island runs the other way, tangent w = −1): the rendered normals
// match the analytic ones on both sides of the mirror line, so there is no seam.
TEST(BakeCli, MirroredUvsRenderWithoutASeam) {
  FlatFiles f(true);
  const std::string glb = f.dir.path("baked.glb");
  RunResult r = runVkdemo(bakeArgs(f.high, f.low, f.dir.path("n.png"), {"--size", "256", "--cage-offset", "0.05", "--gltf", glb}));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::vector<double> left, right, all;
  renderDebug(f.dir, glb, [&](glm::dvec3 n, glm::dvec2 uv) {
    const double x = uv.x <= 0.5 ? uv.x / 0.9 : 0.5 + (1.0 - uv.x) / 0.9, y = 1.0 - uv.y;
    const double e = angleDeg(n, flatCaseNormal(x, y));
    all.push_back(e);
    if (std::abs(x - 0.5) < 0.02) (uv.x <= 0.5 ? left : right).push_back(e);
  });
  ASSERT_GT(left.size(), 100u);
  ASSERT_GT(right.size(), 100u);
  const AngleStats l = angleStats(left), rt = angleStats(right), a = angleStats(all);
  std::printf("mirrored bake rendered: left of the mirror line mean %.3f°, right %.3f°, whole plane %.3f°\n", l.mean, rt.mean, a.mean);
  EXPECT_LE(l.mean, 0.1);
  EXPECT_LE(rt.mean, 0.1);
  EXPECT_LE(a.mean, 0.1);
}

// Files: the 16-bit normal map, the height map with its printed scale, the mask, the summary.
TEST(BakeCli, WritesMapsHeightsMaskAndSummary) {
  FlatFiles f;
  RunResult r = runVkdemo(bakeArgs(f.high, f.low, f.dir.path("n.png"),
                                   {"--size", "128", "--cage-offset", "0.05", "--height", f.dir.path("h.png"), "--mask",
                                    f.dir.path("m.png")}));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("heights: (\\S+) to (\\S+) .*height scale (\\S+)"))) << r.out;
  const double lo = std::stod(m[1]), scale = std::stod(m[3]);
  EXPECT_NEAR(scale, 0.04, 2e-4);
  EXPECT_TRUE(std::regex_search(r.out, std::regex("texels covered 16384 of 16384, rays 16384, misses 0 .*Mrays/s"))) << r.out;
  int w, h;
  const std::vector<float> n = readPixels(f.dir.path("n.png"), w, h), hm = readPixels(f.dir.path("h.png"), w, h, 1),
                           mask = readPixels(f.dir.path("m.png"), w, h, 1);
  OIIO::ImageBuf spec(f.dir.path("n.png"));
  spec.init_spec(f.dir.path("n.png"), 0, 0);
  EXPECT_EQ(spec.spec().format, OIIO::TypeDesc::UINT16);
  std::vector<double> errors;
  double worstHeight = 0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const size_t k = size_t(j) * w + i;
      const glm::dvec2 p = texelCentre(i, j, w, h);
      errors.push_back(angleDeg(glm::normalize(2.0 * glm::dvec3(n[3 * k], n[3 * k + 1], n[3 * k + 2]) - 1.0),
                                flatCaseNormal(p.x, p.y)));
      worstHeight = std::max(worstHeight, std::abs(lo + hm[k] * scale - flatCaseHeight(p.x, p.y)));
      EXPECT_EQ(mask[k], 1.0f);
    }
  EXPECT_LE(angleStats(errors).mean, 0.05);
  EXPECT_LE(worstHeight, 1e-4);
}

TEST(BakeCli, BadInput) {
  FlatFiles f;
  const std::string out = f.dir.path("out.png");
  auto expectError = [&](const std::vector<std::string>& args, const std::string& words) {
    RunResult r = runVkdemo(args);
    EXPECT_NE(r.exitCode, 0) << words;
    ASSERT_EQ(r.errLines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find(words), std::string::npos) << r.err;
    for (const std::string& name : f.dir.entries())
      EXPECT_EQ(std::filesystem::path(name).extension(), ".glb") << words << ": " << name << " was written";
  };
  writeMeshGlb(f.dir.path("nouv.glb"), flatLowPoly(), false);
  expectError(bakeArgs(f.high, f.dir.path("nouv.glb"), out, {}), "nouv.glb: has no texture coordinates");
  std::filesystem::remove(f.dir.path("nouv.glb"));
  writeMeshGlb(f.dir.path("cage.glb"), displacedGrid(2));
  expectError(bakeArgs(f.high, f.low, out, {"--cage", f.dir.path("cage.glb")}), "cage.glb: the cage has 8 triangles and the low-poly 2");
  std::filesystem::remove(f.dir.path("cage.glb"));
  expectError(bakeArgs(f.high, f.low, out, {"--max-distance", "0"}), "--max-distance");
  expectError(bakeArgs(f.high, f.low, out, {"--size", "8192", "--max-memory", "1"}), "--size 8192: a bake of 8192x8192 texels needs");
  expectError(bakeArgs(f.high, f.low, out, {"--samples", "3"}), "--samples");
  expectError(bakeArgs(f.high, f.dir.path("missing.glb"), out, {}), "missing.glb");
  expectError(bakeArgs(f.high, f.low, out, {"--gltf", f.dir.path("x.gltf")}), "name it .glb");

  // Overlapping islands (a second plane beside the first, on the same uvs): a warning, and the bake runs.
  Mesh twice = flatLowPoly();
  for (Vertex v : flatLowPoly().vertices) {
    v.position.x += 2.0f;
    twice.vertices.push_back(v);
    twice.indices.push_back(uint32_t(twice.vertices.size() - 1));
  }
  writeMeshGlb(f.dir.path("twice.glb"), twice);
  RunResult r = runVkdemo(bakeArgs(f.high, f.dir.path("twice.glb"), out, {"--size", "64", "--cage-offset", "0.05"}));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  const std::string warning = f.dir.path("twice.glb") + ": 4096 samples lie under more than one triangle";
  EXPECT_NE(r.err.find("warning: " + warning), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out));
}

// A cage more than kMaxCageReach (100) bounding radii away is refused before the rays: as an
// option (exit status 2, the option named) or as a cage file (the file named). `--cage-offset
// 1e19` used to abort inside Embree (its rays cannot start beyond ±1.8e18). Up to the limit, and
// --max-distance over its whole range, the bake runs.
TEST(BakeCli, CageReachIsLimitedAndTheRestOfTheRangeWorks) {
  FlatFiles f; // the low-poly is [0,1]² at z = 0: bounding radius 0.7071
  const std::string out = f.dir.path("out.png");
  for (const char* offset : {"1e19", "71"}) {
    RunResult r = runVkdemo(bakeArgs(f.high, f.low, out, {"--size", "16", "--cage-offset", offset}));
    EXPECT_EQ(r.exitCode, 2) << r.err;
    ASSERT_EQ(r.errLines().size(), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("vkdemo: --cage-offset " + std::string(offset == std::string("71") ? "71" : "1e+19") +
                              ": at most 70.7107 here, 100 times the low-poly's bounding radius",
                          0),
              0u)
        << r.err;
  }
  Mesh far = flatLowPoly();
  for (Vertex& v : far.vertices) v.position.z += 1000.0f;
  writeMeshGlb(f.dir.path("far.glb"), far);
  RunResult cage = runVkdemo(bakeArgs(f.high, f.low, out, {"--size", "16", "--cage", f.dir.path("far.glb")}));
  EXPECT_EQ(cage.exitCode, 1) << cage.err;
  EXPECT_EQ(cage.err, "vkdemo: " + f.dir.path("far.glb") + ": the cage lies up to 1000 from the low-poly, more than 100 "
                      "times its bounding radius (0.707107): rays cast from so far lose a float's precision\n");
  EXPECT_FALSE(std::filesystem::exists(out));
  for (const std::vector<std::string>& ok : {std::vector<std::string>{"--cage-offset", "70"},
                                             std::vector<std::string>{"--cage-offset", "0.05", "--max-distance", "1e30"}}) {
    std::vector<std::string> extra = {"--size", "16"};
    extra.insert(extra.end(), ok.begin(), ok.end());
    RunResult r = runVkdemo(bakeArgs(f.high, f.low, out, extra));
    EXPECT_EQ(r.exitCode, 0) << ok[1] << ": " << r.err;
    EXPECT_NE(r.out.find("misses 0 "), std::string::npos) << r.out;
  }
}

// The --gltf output carries the heights and their depth where the loader finds them, so the
// relief modes render it with nothing else given.
TEST(BakeCli, GltfCarriesHeightsForTheRenderer) {
  FlatFiles f;
  const std::string glb = f.dir.path("baked.glb");
  RunResult r = runVkdemo(bakeArgs(f.high, f.low, f.dir.path("n.png"), {"--size", "64", "--cage-offset", "0.05", "--gltf", glb}));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Scene scene = loadGltf(glb);
  ASSERT_EQ(scene.objects.size(), 1u);
  const SceneMaterial& m = scene.materials[size_t(scene.objects[0].material)];
  ASSERT_TRUE(m.normal.present());
  ASSERT_TRUE(m.height.present());
  EXPECT_NEAR(m.heightScale, 0.04, 1e-3);
  const SceneImage& heights = scene.images[size_t(m.height.image)];
  EXPECT_EQ(heights.grey.size(), 64u * 64u);
  EXPECT_TRUE(heights.rgba.empty());
  // Texel (16, 48): x = 0.2578, y = 0.2422, near the relief's top (h = 1 there is 0.02 up).
  EXPECT_NEAR(heights.grey[48 * 64 + 16] * m.heightScale - 0.02, flatCaseHeight(16.5 / 64, 1 - 48.5 / 64), 2e-4);
  r = runVkdemo({"--model", glb, "--mode", "pom", "--size", "64x64", "-o", f.dir.path("pom.png")});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  std::smatch depth;
  ASSERT_TRUE(std::regex_search(r.out, depth, std::regex("relief depth ([0-9.]+)"))) << r.out;
  EXPECT_NEAR(std::stod(depth[1]), m.heightScale, 1e-5); // the file's, not the 2%-of-radius default
}

// The --gltf output passes the Khronos glTF-Validator (tools/validate-gltf.js, where installed).
TEST(BakeCli, GltfPassesTheValidator) {
  const std::string validator = std::string(VKDEMO_SOURCE_DIR) + "/tools/validate-gltf.js";
  if (!std::filesystem::exists(std::string(VKDEMO_SOURCE_DIR) + "/tools/node_modules/gltf-validator"))
    GTEST_SKIP() << "the glTF-Validator is not installed in tools/";
  FlatFiles f;
  const std::string glb = f.dir.path("baked.glb");
  RunResult r = runVkdemo(bakeArgs(f.high, f.low, f.dir.path("n.png"),
                                   {"--size", "64", "--cage-offset", "0.05", "--height", f.dir.path("h.png"), "--gltf", glb}));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const int status = std::system(("node " + shellQuote(validator) + " " + shellQuote(glb) + " >/dev/null").c_str());
  EXPECT_EQ(status, 0);
}

// ---- bench bake's Blender --------------------------------------------------------------------

// A stand-in `blender` first on the PATH: a script that writes its arguments, one a line, to
// `args` beside `bin/`, then runs `body` ($8 is the EXR it is asked to write, $EXR a flat one).
struct FakeBlender {
  TempDir dir;
  std::string args = dir.path("args"), exr = dir.path("blender.exr");
  explicit FakeBlender(const std::string& body) {
    std::filesystem::create_directories(dir.path("bin"));
    const std::string script = dir.path("bin/blender");
    std::ofstream(script) << "#!/bin/sh\nEXR=" << shellQuote(exr) << "\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done > "
                          << shellQuote(args) << "\n" << body << "\n";
    std::filesystem::permissions(script, std::filesystem::perms::owner_all);
    // A flat normal map for the stand-in to hand back.
    std::vector<float> flat(16 * 16 * 3);
    for (size_t k = 0; k < flat.size(); ++k) flat[k] = k % 3 == 2 ? 1.0f : 0.5f;
    auto out = OIIO::ImageOutput::create(exr);
    EXPECT_TRUE(out && out->open(exr, OIIO::ImageSpec(16, 16, 3, OIIO::TypeDesc::FLOAT)));
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, flat.data()));
    out->close();
  }
  // `vkdemo bench bake` at its smallest, with this Blender and its folder as TMPDIR.
  FaultRun run(const std::string& blenderScript) const {
    return runVkdemoWith({"bench", "bake", "--size", "16", "--grid", "2", "--blender-script", blenderScript},
                         {.env = {"PATH=" + dir.path("bin") + ":" + std::getenv("PATH"), "TMPDIR=" + dir.dir().string()}});
  }
};

// The script's name, quotes and semicolons and all, reaches Blender as one argument, and runs
// nothing: bench bake used to build a shell command of it (`'...'; touch pwned; '...'` ran).
TEST(BakeBench, BlenderGetsItsArgumentsWithoutAShell) {
  FakeBlender blender("cp \"$EXR\" \"$8\"");
  const std::string pwned = blender.dir.path("pwned");
  const std::string script = blender.dir.path("x'; touch " + pwned + "; echo '.py");
  const FaultRun r = blender.run(script);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(pwned)) << "the script's name ran as a command";
  std::vector<std::string> argv;
  std::istringstream lines(readWhole(blender.args));
  for (std::string line; std::getline(lines, line);) argv.push_back(line);
  ASSERT_EQ(argv.size(), 11u) << readWhole(blender.args);
  EXPECT_EQ(std::vector<std::string>(argv.begin(), argv.begin() + 5),
            (std::vector<std::string>{"-b", "--factory-startup", "--python", script, "--"}));
  EXPECT_EQ(std::filesystem::path(argv[7]).filename(), "blender.exr");
  EXPECT_EQ(argv[8], "16");
  EXPECT_NE(r.out.find("Blender 3.4 Cycles bake"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("vkdemo / Blender: "), std::string::npos) << r.out;
  // The bench's folder under TMPDIR is gone.
  EXPECT_EQ(blender.dir.entries(), (std::vector<std::string>{"args", "bin", "blender.exr"}));
}

// A Blender that fails (an exit status, a signal, no output file) fails the bench with one line
// and no speed ratio; it used to be reported as "skipped", or timed all the same.
TEST(BakeBench, AFailingBlenderFailsTheBench) {
  const struct {
    std::string body, says;
  } cases[] = {
      {"exit 3", "vkdemo: bench bake: Blender failed (exit status 3) running "},
      {"kill -9 $$", "vkdemo: bench bake: Blender failed (killed by signal 9 (Killed)) running "},
      {"exit 0", "vkdemo: bench bake: Blender exited 0 but wrote no readable "},
  };
  for (const auto& c : cases) {
    FakeBlender blender(c.body);
    const FaultRun r = blender.run(blender.dir.path("script.py"));
    EXPECT_EQ(r.exitCode, 1) << c.body << ": " << r.err;
    // (Before it, `vkdemo bake` in a pipe prints its progress.)
    std::vector<std::string> messages;
    for (const std::string& line : r.errLines())
      if (line.rfind("vkdemo: ", 0) == 0) messages.push_back(line);
    ASSERT_EQ(messages.size(), 1u) << r.err;
    EXPECT_EQ(messages[0].rfind(c.says, 0), 0u) << r.err;
    EXPECT_EQ(r.out.find("vkdemo / Blender"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("vkdemo bake (whole command"), std::string::npos) << r.out;
  }
}

} // namespace
} // namespace vkdemo::test
