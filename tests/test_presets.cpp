// The built-in scene's defaults teach and `--preset grazing` shows each technique's failure
// (docs/techniques.md, "The default view" and "Where each technique fails"), measured on the renders
// themselves; explicit options override a preset's parts.
#include "core/scene/builtin_scene.h"
#include "core/scene/environment.h"
#include "gpu/render/technique_report.h"
#include "test_util.h"

#include <OpenImageIO/imagebuf.h>

#include <map>

namespace vkdemo::test {
namespace {

constexpr uint32_t kWidth = 320, kHeight = 180; // small: CI budget, where the measure allows

const Scene& builtin() {
  static Scene s = makeBuiltinScene();
  return s;
}

EnvironmentImage& sky() {
  static EnvironmentImage e = makeSkyEnvironment();
  return e;
}

// Mean absolute RGB difference (/255) over the pixels both images cover (the corner is background).
double panelDifference(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  auto covered = [](const std::vector<uint8_t>& im, size_t i) {
    return std::abs(im[i] - im[0]) + std::abs(im[i + 1] - im[1]) + std::abs(im[i + 2] - im[2]) > 3;
  };
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i + 3 < a.size(); i += 4) {
    if (!covered(a, i) || !covered(b, i)) continue;
    for (int c = 0; c < 3; ++c) sum += std::abs(int(a[i + c]) - int(b[i + c]));
    n += 3;
  }
  return n ? sum / double(n) : 0.0;
}

// RenderSettings for a preset, as `--preset NAME` sets them (its relief depth goes to the setup).
RenderSettings presetSettings(const std::string& name) {
  const ViewPreset& p = viewPreset(name);
  RenderSettings s;
  s.view.camera = p.camera;
  s.view.light = p.light;
  return s;
}

class PresetTest : public GpuTest {
protected:
  FrameSetup debugSetup, colourSetup;
  void setUpAt(float depth, uint32_t width = kWidth, uint32_t height = kHeight) {
    createFrameSetup(ctx, debugSetup, builtin(), sky(), depth, width, height, true);
    createFrameSetup(ctx, colourSetup, builtin(), sky(), depth, width, height);
  }
  void TearDown() override {
    destroyFrameSetup(ctx, colourSetup);
    destroyFrameSetup(ctx, debugSetup);
    GpuTest::TearDown();
  }
  std::vector<uint8_t> render(RenderMode mode, const RenderSettings& s) {
    return renderFrame(ctx, colourSetup, {View{mode, {{0, 0}, colourSetup.target.extent}}}, s).rgba;
  }
  // Against displacement at `referenceLevel` (32: its vertices still several to a pixel at 320×180).
  std::map<RenderMode, TechniqueErrors> measure(const RenderSettings& s, const std::vector<RenderMode>& modes,
                                                float referenceLevel = 32.0f) {
    std::map<RenderMode, TechniqueErrors> out;
    for (const TechniqueRow& r : measureTechniques(ctx, debugSetup, colourSetup, s, modes, 1024.0f, referenceLevel)) {
      out[r.mode] = r.errors;
      std::printf("  %-13s normal %6.2f deg, position p50 %6.2f p90 %6.2f texels, silhouette %5.2f%%, colour %5.2f\n",
                  toString(r.mode), r.errors.shadingDeg, r.errors.positionMedian, r.errors.positionP90,
                  r.errors.silhouettePct, r.errors.colourMad);
    }
    return out;
  }
};

} // namespace

// At the default view each panel of `--mode compare` differs visibly from the one before (the
// old default, depth 0.025 from 4.6 units, gave 3–6.5/255 on the measure), and
// displacement, the panel presented as the true geometry, is the closest to the reference.
// At the size of the figure's panels (640×360) and docs/techniques.md's table's reference (level 64):
// at 320×180 adaptive displacement's vertices are twice as sparse on the relief, and its lead
// over POM (7.50 against 7.55) is too thin to test.
TEST_F(PresetTest, DefaultViewShowsEachStep) {
  const RenderSettings s;
  setUpAt(kBuiltinReliefDepth, 640, 360);
  const auto diffuse = render(RenderMode::Diffuse, s), normal = render(RenderMode::Normal, s),
             pom = render(RenderMode::Pom, s);
  const double normalToDiffuse = panelDifference(normal, diffuse), normalToPom = panelDifference(normal, pom);
  std::printf("default view: normal vs diffuse %.2f, normal vs pom %.2f (/255)\n", normalToDiffuse, normalToPom);
  EXPECT_GT(normalToDiffuse, 12.0);  // 15.5 measured; 8.7 at the old default
  EXPECT_GT(normalToPom, 18.6);      // 22.7; the scale to beat (10.9 at the old default)
  auto e = measure(s, {RenderMode::Pom, RenderMode::Displacement}, 64.0f);
  EXPECT_LT(e[RenderMode::Displacement].colourMad, e[RenderMode::Pom].colourMad);
  EXPECT_LT(e[RenderMode::Displacement].shadingDeg, e[RenderMode::Pom].shadingDeg);
  EXPECT_LT(e[RenderMode::Displacement].silhouettePct, 0.5 * e[RenderMode::Pom].silhouettePct);
}

// `--preset grazing` shows where each technique fails: parallax smears (the texel it shows far
// from the true one: its median position error several times POM's), steep parallax steps (a picture visibly apart from POM's),
// POM keeps the base mesh's outline (silhouette error far beyond displacement's), and
// displacement's split vertices part at the cylinder's rim: the side wall shows where the cap was.
TEST_F(PresetTest, GrazingPresetShowsEachFailure) {
  const RenderSettings s = presetSettings("grazing");
  setUpAt(viewPreset("grazing").reliefDepth);
  auto e = measure(s, {RenderMode::Parallax, RenderMode::Steep, RenderMode::Pom, RenderMode::Displacement});
  EXPECT_GT(e[RenderMode::Parallax].positionMedian, 3.0 * e[RenderMode::Pom].positionMedian); // 19.5 and 3.9
  EXPECT_GT(e[RenderMode::Pom].silhouettePct, 2.0 * e[RenderMode::Displacement].silhouettePct); // 4.8% and 1.5%
  const double steepToPom = panelDifference(render(RenderMode::Steep, s), render(RenderMode::Pom, s));
  std::printf("grazing: steep vs pom %.2f /255\n", steepToPom);
  EXPECT_GT(steepToPom, 3.0); // 4.95

  // The rim: pixels whose vertex normal is the cap's (up) in normal mapping and the side's
  // (horizontal) in displacement. The slab's normal is the cap's too, but displacement only
  // ever moves the side inward, so it never covers the slab: only the rim can count.
  const DebugImages flat = captureDebugImages(ctx, debugSetup, colourSetup, RenderMode::Normal, s);
  const DebugImages displaced = captureDebugImages(ctx, debugSetup, colourSetup, RenderMode::Displacement, s);
  size_t rim = 0;
  for (size_t i = 0; i < size_t(kWidth) * kHeight; ++i) {
    const float flatUp = 2.0f * flat.geometryNormal[4 * i + 1] - 1.0f;
    const float displacedUp = 2.0f * displaced.geometryNormal[4 * i + 1] - 1.0f;
    rim += flat.geometryNormal[4 * i + 3] > 0.0f && displaced.geometryNormal[4 * i + 3] > 0.0f && flatUp > 0.9f &&
           std::abs(displacedUp) < 0.3f;
  }
  std::printf("grazing: %zu pixels of the side wall where the cap was\n", rim);
  EXPECT_GT(rim, 15u); // 33
}

namespace {

std::vector<float> readPixels(const std::string& path) {
  OIIO::ImageBuf img(path);
  EXPECT_TRUE(img.read(0, 0, true, OIIO::TypeDesc::FLOAT)) << path;
  std::vector<float> px(size_t(img.spec().width) * img.spec().height * img.spec().nchannels);
  img.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, px.data());
  return px;
}

} // namespace

// A preset sets camera, light and depth: the same pixels as its values given by hand. What is
// given with it wins, part by part (two camera numbers keep the preset's distance).
TEST(PresetCli, ExplicitOptionsOverrideThePreset) {
  const ViewPreset& grazing = viewPreset("grazing");
  auto pair = [](float a, float b) { return std::to_string(a) + "," + std::to_string(b); };
  TempDir dir;
  auto run = [&](const std::string& name, std::vector<std::string> args) {
    args.insert(args.end(), {"--mode", "normal", "--size", "96x54", "-o", dir.path(name)});
    auto r = runVkdemo(args);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return r;
  };
  run("grazing.png", {"--preset", "grazing"});
  run("by-hand.png", {"--camera", pair(grazing.camera.x, grazing.camera.y) + "," + std::to_string(grazing.camera.z),
                      "--light", pair(grazing.light.x, grazing.light.y), "--height-scale",
                      std::to_string(grazing.reliefDepth)});
  EXPECT_EQ(readPixels(dir.path("grazing.png")), readPixels(dir.path("by-hand.png")));
  run("preset.png", {"--preset", "grazing", "--camera", "10,30", "--light", "-40,35"});
  run("explicit.png", {"--camera", "10,30," + std::to_string(grazing.camera.z), "--height-scale",
                       std::to_string(grazing.reliefDepth), "--light", "-40,35"});
  EXPECT_EQ(readPixels(dir.path("preset.png")), readPixels(dir.path("explicit.png")));
  EXPECT_NE(readPixels(dir.path("preset.png")), readPixels(dir.path("grazing.png")));
  auto r = run("depth.png", {"--preset", "grazing", "--height-scale", "0.03"});
  EXPECT_NE(r.out.find("relief depth 0.03,"), std::string::npos) << r.out;
}

} // namespace vkdemo::test
