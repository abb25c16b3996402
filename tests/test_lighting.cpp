// Direct light against the glTF 2.0 BRDF (Appendix B) written out again here, per pixel, on
// the flat slab: what the shader adds or takes away from the BRDF shows.
#include "core/scene/builtin_scene.h"
#include "core/scene/environment.h"
#include "core/scene/view.h"
#include "gpu/render/frame.h"
#include "test_util.h"

#include <glm/gtc/constants.hpp>

namespace vkdemo::test {
namespace {

constexpr uint32_t kWidth = 320, kHeight = 180;

double srgbEncode(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}

// glTF 2.0 Appendix B for a dielectric: Lambert + GGX, Smith height-correlated, Schlick Fresnel;
// radiance toward v from a directional light of illuminance e.
double gltfDirect(glm::dvec3 n, glm::dvec3 v, glm::dvec3 l, double baseColor, double roughness, double e) {
  const double nl = glm::dot(n, l), nv = glm::dot(n, v);
  if (nl <= 0.0) return 0.0;
  const glm::dvec3 h = glm::normalize(l + v);
  const double nh = glm::dot(n, h), vh = glm::dot(v, h);
  const double a = roughness * roughness, a2 = a * a;
  const double f = 0.04 + 0.96 * std::pow(1.0 - vh, 5.0);
  const double d = a2 / (glm::pi<double>() * std::pow(nh * nh * (a2 - 1.0) + 1.0, 2.0));
  const double vis = 0.5 / (nl * std::sqrt(nv * nv * (1.0 - a2) + a2) + nv * std::sqrt(nl * nl * (1.0 - a2) + a2));
  return ((1.0 - f) * baseColor / glm::pi<double>() + f * d * vis) * e * nl;
}

} // namespace

// The slab in `diffuse` mode (shading normal = the vertex normal, +Y) in a uniform grey
// material, lit only by the sun (environment off), at elevations down to 5°: every pixel is
// the BRDF's radiance at the point of the slab it shows. A grazing light is not dimmed by
// anything the BRDF does not say (the old ad-hoc `facing` fade gave ×0.77 at 5°).
class LightingTest : public GpuTest {};

TEST_F(LightingTest, GrazingLightLightsTheSlabAsTheBrdfSays) {
  Scene scene = makeBuiltinScene(64);
  scene.objects.resize(1);
  SceneMaterial& m = scene.materials[0];
  m.baseColor = TextureRef{};
  m.baseColorFactor = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f);
  const double base = 0.5, roughness = m.roughnessFactor;
  static EnvironmentImage sky = makeSkyEnvironment();
  FrameSetup setup;
  createFrameSetup(ctx, setup, scene, sky, 0.025f, kWidth, kHeight);
  for (float elevation : {5.0f, 20.0f, 45.0f}) {
    RenderSettings s;
    s.environmentIntensity = 0.0f;
    s.view.light = {-40.0f, elevation};
    auto rgba = renderFrame(ctx, setup, {View{RenderMode::Diffuse, {{0, 0}, {kWidth, kHeight}}}}, s).rgba;
    const glm::dmat4 inv = glm::inverse(glm::dmat4(viewProjection(s.view, float(kWidth) / float(kHeight))));
    const glm::dvec3 eye = cameraPosition(s.view), l = directionFromAngles(-40.0f, elevation);
    double sum = 0, worst = 0, litSum = 0;
    size_t n = 0;
    for (uint32_t y = 0; y < kHeight; ++y)
      for (uint32_t x = 0; x < kWidth; ++x) {
        const glm::dvec2 ndc((x + 0.5) / kWidth * 2.0 - 1.0, (y + 0.5) / kHeight * 2.0 - 1.0);
        glm::dvec4 far = inv * glm::dvec4(ndc, 1.0, 1.0);
        const glm::dvec3 dir = glm::normalize(glm::dvec3(far) / far.w - eye);
        if (dir.y >= 0.0) continue;
        const glm::dvec3 p = eye + dir * (-eye.y / dir.y); // the slab's top, y = 0
        if (std::abs(p.x) > 1.95 || std::abs(p.z) > 1.95) continue; // away from its edges
        const double expected = 255.0 * srgbEncode(gltfDirect({0, 1, 0}, -dir, l, base, roughness, s.lightIntensity));
        const double got = rgba[(size_t(y) * kWidth + x) * 4 + 1];
        sum += std::abs(got - expected);
        worst = std::max(worst, std::abs(got - expected));
        litSum += expected;
        ++n;
      }
    std::printf("light %g° above the slab: %zu pixels, mean %.1f /255, |rendered − BRDF| mean %.3f, max %.2f\n",
                elevation, n, litSum / double(n), sum / double(n), worst);
    EXPECT_GT(n, size_t(kWidth) * kHeight / 3);
    EXPECT_LT(sum / double(n), 0.6) << elevation;
    EXPECT_LT(worst, 2.5) << elevation;
  }
  // A light 5° below the slab: the mapped normals of stones leaning toward it face it, but the
  // opaque slab is in the way. Only the sun lights this frame, so it must be black.
  RenderSettings below;
  below.environmentIntensity = 0.0f;
  below.view.light = {-40.0f, -5.0f};
  auto dark = renderFrame(ctx, setup, {View{RenderMode::Normal, {{0, 0}, {kWidth, kHeight}}}}, below).rgba;
  size_t lit = 0; // pixels neither black nor the background (the corner pixel)
  for (size_t i = 0; i < dark.size(); i += 4)
    lit += std::max({dark[i], dark[i + 1], dark[i + 2]}) > 1 &&
           (dark[i] != dark[0] || dark[i + 1] != dark[1] || dark[i + 2] != dark[2]);
  std::printf("light 5° below the slab, normal mapping: %zu pixels lit\n", lit);
  EXPECT_EQ(lit, 0u);
  destroyFrameSetup(ctx, setup);
}

} // namespace vkdemo::test
