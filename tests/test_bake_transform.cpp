// A baker's map is seam-free only under the transform it inverted. Blender 3.4 baked a smooth
// sphere's normals onto a coarse 8 × 4 low-poly sphere (tests/make_bake_fixture.py), in the
// tangent frames it exported with the low-poly. Rendered in `--debug normal` with the file's
// tangents, the documented MikkTSpace transform (N, T as interpolated, B = w·N×T) must come
// closer to the sphere's own normals than the seed's re-orthogonalised frame.
//
// The reference for a pixel is what the baker stored there: `--debug uv` gives the low-poly
// point (the triangle holding that uv), and the bake's ray from it along the interpolated
// normal meets the unit sphere at the point whose normal the map holds.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <optional>

#include "core/gltf/gltf_loader.h"
#include "test_util.h"

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

struct FloatImage {
  int width = 0, height = 0;
  std::vector<float> rgba;
  glm::dvec3 rgb(int x, int y) const {
    const float* p = &rgba[4 * (size_t(y) * size_t(width) + size_t(x))];
    return glm::dvec3(p[0], p[1], p[2]);
  }
};

FloatImage readFloatImage(const std::string& path) {
  FloatImage img;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    ADD_FAILURE() << "cannot open " << path;
    return img;
  }
  img.width = in->spec().width;
  img.height = in->spec().height;
  img.rgba.assign(size_t(img.width) * size_t(img.height) * 4, 1.0f);
  in->read_image(0, 0, 0, std::min(4, in->spec().nchannels), OIIO::TypeDesc::FLOAT, img.rgba.data(), 4 * sizeof(float));
  return img;
}

// The low-poly point at texture coordinate `uv`: position and interpolated normal (object space).
struct SurfacePoint {
  glm::dvec3 position, normal;
};

std::optional<SurfacePoint> pointAtUv(const Mesh& m, glm::dvec2 uv) {
  for (size_t f = 0; f + 2 < m.indices.size(); f += 3) {
    const Vertex &a = m.vertices[m.indices[f]], &b = m.vertices[m.indices[f + 1]], &c = m.vertices[m.indices[f + 2]];
    const glm::dvec2 e1 = glm::dvec2(b.uv) - glm::dvec2(a.uv), e2 = glm::dvec2(c.uv) - glm::dvec2(a.uv), d = uv - glm::dvec2(a.uv);
    const double det = e1.x * e2.y - e1.y * e2.x;
    if (std::abs(det) < 1e-12) continue;
    const double s = (d.x * e2.y - d.y * e2.x) / det, t = (e1.x * d.y - e1.y * d.x) / det;
    if (s < -1e-6 || t < -1e-6 || s + t > 1 + 1e-6) continue;
    const double r = 1 - s - t;
    SurfacePoint p;
    p.position = r * glm::dvec3(a.position) + s * glm::dvec3(b.position) + t * glm::dvec3(c.position);
    p.normal = glm::normalize(r * glm::dvec3(a.normal) + s * glm::dvec3(b.normal) + t * glm::dvec3(c.normal));
    return p;
  }
  return std::nullopt;
}

// Where the ray p + s·n (s ≥ 0) leaves the unit sphere: the normal the baker found there.
glm::dvec3 bakedNormal(const SurfacePoint& p) {
  const double pn = glm::dot(p.position, p.normal), c = glm::dot(p.position, p.position) - 1.0;
  const double s = -pn + std::sqrt(std::max(0.0, pn * pn - c));
  return glm::normalize(p.position + s * p.normal);
}

glm::dvec3 decode(glm::dvec3 c) { return 2.0 * c - 1.0; }

} // namespace

TEST(BakeTransform, DocumentedTransformBeatsTheSeedsOnABlenderBake) {
  TempDir dir;
  const std::string model = std::string(VKDEMO_TEST_DATA) + "/bake/sphere_low.glb";
  const std::string size = "512x512";
  struct Render {
    const char* name;
    std::vector<std::string> args;
  };
  const std::vector<Render> renders = {
      {"uv", {"--debug", "uv"}},
      {"documented", {"--debug", "normal"}},
      {"seed", {"--debug", "normal", "--tangents", "average"}}, // the file's tangents, the seed's transform
      {"no map", {"--debug", "geometry-normal"}},
  };
  std::vector<FloatImage> images;
  for (const Render& r : renders) {
    std::vector<std::string> args = {"--model", model, "--size", size, "-o", dir.path(std::string(r.name) + ".exr")};
    args.insert(args.end(), r.args.begin(), r.args.end());
    RunResult run = runVkdemo(args);
    ASSERT_EQ(run.exitCode, 0) << run.err;
    images.push_back(readFloatImage(dir.path(std::string(r.name) + ".exr")));
    ASSERT_EQ(images.back().width, 512);
  }
  GltfLoadReport report;
  const Scene scene = loadGltf(model, &report);
  ASSERT_EQ(scene.objects.size(), 1u);
  ASSERT_TRUE(report.fileAttributes[0].tangents) << "the low-poly must carry Blender's tangents";
  const Mesh& mesh = scene.objects[0].mesh;
  const glm::dmat3 toWorld = glm::transpose(glm::inverse(glm::dmat3(scene.objects[0].model)));

  const FloatImage& uv = images[0];
  auto covered = [&](int x, int y) { return std::abs(glm::length(decode(images[1].rgb(x, y))) - 1.0) < 0.01; };
  std::vector<double> errors[3];
  for (int y = 1; y + 1 < uv.height; ++y)
    for (int x = 1; x + 1 < uv.width; ++x) {
      // Away from the silhouette and the uv seam, where a pixel's uv is not one surface point.
      bool inside = true;
      for (auto [dx, dy] : {std::pair{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        inside = inside && covered(x + dx, y + dy) &&
                 glm::length(glm::dvec2(uv.rgb(x + dx, y + dy)) - glm::dvec2(uv.rgb(x, y))) < 0.02;
      }
      if (!inside) continue;
      const std::optional<SurfacePoint> p = pointAtUv(mesh, glm::dvec2(uv.rgb(x, y)));
      if (!p) continue;
      const glm::dvec3 want = glm::normalize(toWorld * bakedNormal(*p));
      for (int k = 0; k < 3; ++k) errors[k].push_back(angleDeg(want, glm::normalize(decode(images[size_t(k) + 1].rgb(x, y)))));
    }
  ASSERT_GT(errors[0].size(), 30000u) << "the sphere must fill much of the image";
  AngleStats s[3];
  for (int k = 0; k < 3; ++k) {
    s[k] = angleStats(errors[k]);
    std::printf("[ info ] Blender bake on an 8x4 sphere, %-10s: %zu pixels, mean %.4f deg, p99 %.4f deg, max %.3f deg\n",
                renders[size_t(k) + 1].name, errors[k].size(), s[k].mean, s[k].p99, s[k].max);
    ::testing::Test::RecordProperty(std::string(renders[size_t(k) + 1].name) + "_mean_deg", std::to_string(s[k].mean));
  }
  EXPECT_LT(s[0].mean, s[1].mean) << "MikkTSpace's documented transform must reproduce the bake better than the seed's";
  EXPECT_LT(s[0].p99, s[1].p99);
  // What the documented transform measured here: 0.0174°. Subtler departures from it stay below
  // the seed's figure but not below this: renormalising T alone gives 0.0216°.
  EXPECT_LE(s[0].mean, 0.019) << "the bake is reproduced less well than the documented transform does";
  EXPECT_LT(s[1].mean, s[2].mean) << "either way the map must do better than no map";
}
