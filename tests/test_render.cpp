// The renderer on lavapipe: goldens per mode, the approximation ladder against displacement,
// coverage (no missing pixels, no cracks), validation, and the command line's errors.
#include "bake_fixture.h"
#include "core/scene/builtin_scene.h"
#include "core/scene/environment.h"
#include "core/io/image_io.h"
#include "core/io/output_file.h"
#include "gpu/render/frame.h"
#include "test_util.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cstdlib>

namespace vkdemo::test {
namespace {

constexpr uint32_t kWidth = 320, kHeight = 180; // small: CI renders every mode several times

// One scene and one setup for every test of the suite; each test still gets its own validated context.
class RenderTest : public GpuTest {
protected:
  static Scene& scene() {
    static Scene s = makeBuiltinScene();
    return s;
  }
  static EnvironmentImage& sky() {
    static EnvironmentImage e = makeSkyEnvironment();
    return e;
  }
  FrameSetup setup;
  void SetUp() override {
    GpuTest::SetUp();
    createFrameSetup(ctx, setup, scene(), sky(), kBuiltinReliefDepth, kWidth, kHeight);
  }
  void TearDown() override {
    destroyFrameSetup(ctx, setup);
    GpuTest::TearDown();
  }
  std::vector<uint8_t> render(const std::string& mode, const RenderSettings& settings = {}) {
    return renderFrame(ctx, setup, viewsForMode(mode, {kWidth, kHeight}), settings).rgba;
  }
};

bool isBackground(const uint8_t* p, const uint8_t* bg) {
  return std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) <= 3;
}

// Mean absolute difference of RGB (0..255) over the pixels where `mask` is set.
double meanAbsDiff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, const std::vector<bool>& mask) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    for (int c = 0; c < 3; ++c) sum += std::abs(int(a[4 * i + c]) - int(b[4 * i + c]));
    n += 3;
  }
  return n ? sum / double(n) : 0.0;
}

// Pixels covered by the scene in `image` (the corner pixel is background at the default camera).
std::vector<bool> coverage(const std::vector<uint8_t>& image) {
  std::vector<bool> mask(image.size() / 4);
  for (size_t i = 0; i < mask.size(); ++i) mask[i] = !isBackground(&image[4 * i], &image[0]);
  return mask;
}

// Shrinks a mask by `r` pixels, so that silhouettes (which displacement legitimately moves) drop out.
std::vector<bool> erode(const std::vector<bool>& mask, int r) {
  std::vector<bool> out(mask.size(), false);
  for (int y = r; y < int(kHeight) - r; ++y)
    for (int x = r; x < int(kWidth) - r; ++x) {
      bool all = true;
      for (int dy = -r; dy <= r && all; ++dy)
        for (int dx = -r; dx <= r && all; ++dx) all = mask[size_t(y + dy) * kWidth + x + dx];
      out[size_t(y) * kWidth + x] = all;
    }
  return out;
}

size_t count(const std::vector<bool>& mask) { return size_t(std::count(mask.begin(), mask.end(), true)); }

OIIO::ImageBuf toImageBuf(const std::vector<uint8_t>& rgba) {
  OIIO::ImageBuf buf(OIIO::ImageSpec(kWidth, kHeight, 4, OIIO::TypeDesc::UINT8));
  buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT8, rgba.data());
  return buf;
}

const char* kModes[] = {"diffuse", "normal", "bump", "parallax", "steep", "pom", "displacement", "compare"};

} // namespace

// Goldens rendered by this program on lavapipe; VKDEMO_UPDATE_GOLDENS=1 rewrites them. The
// tolerance absorbs rasterisation and filtering differences of a driver update, not a changed technique.
TEST_F(RenderTest, EveryModeMatchesItsGolden) {
  const bool update = updateGoldens();
  for (const char* mode : kModes) {
    auto image = render(mode);
    std::string golden = std::string(VKDEMO_SOURCE_DIR) + "/tests/golden/" + mode + ".png";
    if (update) {
      encodeRgba8(golden, kWidth, kHeight, image.data())->commit();
      continue;
    }
    OIIO::ImageBuf expected(golden);
    ASSERT_TRUE(expected.read(0, 0, 0, 3, true, OIIO::TypeDesc::UINT8)) << golden << ": " << expected.geterror();
    OIIO::ImageBuf actual = OIIO::ImageBufAlgo::channels(toImageBuf(image), 3, {0, 1, 2});
    // A pixel fails beyond 0.1 (26/255); at most 0.5% may fail, and the mean must stay tiny.
    auto cmp = OIIO::ImageBufAlgo::compare(actual, expected, 0.1f, 0.02f);
    std::printf("%-13s mean error %.5f, max %.3f, %zu pixels over 0.1\n", mode, cmp.meanerror, cmp.maxerror, cmp.nfail);
    EXPECT_LT(cmp.meanerror, 0.004) << mode;
    EXPECT_LT(double(cmp.nfail), 0.005 * kWidth * kHeight) << mode;
  }
}

TEST(RenderGoldens, RewrittenOnlyWhenAskedWithOne) {
  const char* saved = std::getenv("VKDEMO_UPDATE_GOLDENS");
  const std::string before = saved ? saved : "";
  for (const char* value : {"0", "", "yes", "1"}) {
    setenv("VKDEMO_UPDATE_GOLDENS", value, 1);
    EXPECT_EQ(updateGoldens(), std::string(value) == "1") << "VKDEMO_UPDATE_GOLDENS=" << value;
  }
  unsetenv("VKDEMO_UPDATE_GOLDENS");
  EXPECT_FALSE(updateGoldens());
  if (saved) setenv("VKDEMO_UPDATE_GOLDENS", before.c_str(), 1);
}

// Each technique changes the picture where the relief is; none is a silent copy of diffuse.
TEST_F(RenderTest, EveryModeDiffersFromDiffuseOnTheRelief) {
  auto diffuse = render("diffuse");
  auto mask = erode(coverage(diffuse), 2);
  ASSERT_GT(count(mask), kWidth * kHeight / 4);
  for (const char* mode : {"normal", "bump", "parallax", "steep", "pom", "displacement"}) {
    double d = meanAbsDiff(render(mode), diffuse, mask);
    std::printf("%-13s differs from diffuse by %.2f / 255 on average\n", mode, d);
    EXPECT_GT(d, 4.0) << mode;
  }
}

// Bump mapping takes the height texture's gradient in the fragment shader; the normal map is the
// compute shader's gradient of the same heights. Same relief, so nearly the same picture where
// texels are resolved (close up: under minification the two filter differently, by design).
TEST_F(RenderTest, BumpMatchesNormalMapping) {
  RenderSettings close;
  close.view.camera = {10.0f, 35.0f, 1.5f};
  auto normal = render("normal", close), bump = render("bump", close), diffuse = render("diffuse", close);
  auto mask = erode(coverage(diffuse), 2);
  double bumpToNormal = meanAbsDiff(bump, normal, mask), diffuseToNormal = meanAbsDiff(diffuse, normal, mask);
  std::printf("bump vs normal %.2f, diffuse vs normal %.2f (per channel, /255)\n", bumpToNormal, diffuseToNormal);
  EXPECT_LT(bumpToNormal, 0.25 * diffuseToNormal);
}

// SPEC.md §1: every mode approximates the displaced surface. With displacement at a high fixed
// level as the reference, each cheaper technique is further from it: pom < parallax < normal < diffuse.
// One pixel metric ranks so only for shallow relief seen from afar (at depth 0.05 the right normal
// in the wrong place costs more than none: docs/techniques.md), so this pins
// the view that was the default when the ladder was measured.
TEST_F(RenderTest, ApproximationLadderAgainstDisplacement) {
  constexpr float kShallow = 0.025f;
  RenderSettings shallow;
  shallow.view.camera = {25.0f, 28.0f, 4.6f};
  shallow.view.light = {-40.0f, 35.0f};
  destroyFrameSetup(ctx, setup);
  createFrameSetup(ctx, setup, scene(), sky(), kShallow, kWidth, kHeight);
  RenderSettings reference = shallow;
  reference.tessLevel = 64.0f;
  auto truth = render("displacement", reference);
  auto mask = erode(coverage(render("diffuse", shallow)), 2);
  std::map<std::string, double> error;
  for (const char* mode : {"diffuse", "normal", "parallax", "pom"}) {
    error[mode] = meanAbsDiff(render(mode, shallow), truth, mask);
    std::printf("error against displacement (level 64): %-9s %.2f / 255\n", mode, error[mode]);
  }
  EXPECT_LT(error["pom"], error["parallax"]);
  EXPECT_LT(error["parallax"], error["normal"]);
  EXPECT_LT(error["normal"], error["diffuse"]);
}

// POM self-shadowing only ever darkens, and with a low light it darkens the relief. The cobbles'
// shadows fall into narrow mortar lines, so at this size the mean effect is small (~0.4/255).
TEST_F(RenderTest, PomShadowsOnlyDarken) {
  RenderSettings lit;
  lit.view.light = {-40.0f, 15.0f};
  RenderSettings shadowed = lit;
  shadowed.shadows = true;
  auto a = render("pom", lit), b = render("pom", shadowed);
  auto mask = erode(coverage(a), 2);
  double darker = 0;
  int brighter = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    for (int c = 0; c < 3; ++c) {
      int d = int(a[4 * i + c]) - int(b[4 * i + c]);
      darker += d;
      brighter += d < -1;
    }
  }
  darker /= 3.0 * double(count(mask));
  std::printf("shadows darken the relief by %.2f / 255 on average; %d channels brighter\n", darker, brighter);
  EXPECT_GT(darker, 0.2);
  EXPECT_EQ(brighter, 0);
}

// lavapipe drops tessellated output silently when one draw makes too many vertices, and cracks
// would show the background through the surface: inside the scene's silhouette, displacement
// must cover every pixel that normal mapping covers, at the adaptive default and the maximum level.
// Close up, most patches are off screen and culled in the control shader: culling must never
// drop a patch that is visible.
TEST_F(RenderTest, DisplacementCoversTheSurfaceWithoutHolesOrCracks) {
  RenderSettings close;
  close.view.camera = {0.0f, 40.0f, 1.4f};
  for (const RenderSettings& view : {RenderSettings{}, close}) {
    auto inside = erode(coverage(render("normal", view)), 3);
    for (float level : {0.0f, 64.0f}) {
      RenderSettings s = view;
      s.tessLevel = level;
      auto covered = coverage(render("displacement", s));
      size_t holes = 0;
      for (size_t i = 0; i < inside.size(); ++i) holes += inside[i] && !covered[i];
      std::printf("displacement, camera distance %.1f, level %s: %zu of %zu interior pixels not drawn\n",
                  view.view.camera.z, level > 0 ? "64" : "adaptive", holes, count(inside));
      EXPECT_GT(count(inside), kWidth * kHeight / 5);
      // A correct build draws every one (0 of 34367 and 0 of 54120 on lavapipe); giving each
      // edge the patch's largest level instead opens cracks between patches.
      EXPECT_EQ(holes, 0u) << "level " << level;
    }
  }
}

TEST(RenderDraws, PatchBatchesStayUnderLavapipesVertexLimit) {
  for (float level : {1.0f, 7.5f, 16.0f, 64.0f}) {
    uint32_t n = patchesPerDraw(level);
    uint32_t l = uint32_t(std::ceil(level));
    EXPECT_GE(n, 1u);
    EXPECT_LT(n * (l + 1) * (l + 1), 65536u) << level;
  }
}

// The first command people type: no arguments but the mode, in an empty folder.
TEST(RenderCli, ParallaxWithNoOtherArgumentWritesTheImage) {
  TempDir dir;
  auto r = runVkdemo({"--mode", "parallax", "--validate"}, dir.dir().string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.path("vkdemo-parallax.png")));
  EXPECT_NE(r.out.find("vkdemo-parallax.png"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("parallax"), std::string::npos);
  OIIO::ImageBuf img(dir.path("vkdemo-parallax.png"));
  ASSERT_TRUE(img.read());
  EXPECT_EQ(img.spec().width, 1280);
  EXPECT_EQ(img.spec().height, 720);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"vkdemo-parallax.png"});
}

TEST(RenderCli, CompareWritesLabelledImage) {
  TempDir dir;
  auto r = runVkdemo({"--mode", "compare", "--size", "480x270", "-o", dir.path("c.png"), "--validate"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  OIIO::ImageBuf img(dir.path("c.png"));
  ASSERT_TRUE(img.read(0, 0, true, OIIO::TypeDesc::UINT8));
  // The label text is white: the top-left label band holds near-white pixels, which the scene never has there.
  int white = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 200; ++x) {
      float p[3];
      img.getpixel(x, y, p, 3);
      white += p[0] > 0.9f && p[1] > 0.9f && p[2] > 0.9f;
    }
  EXPECT_GT(white, 20);
}

// A float output holds linear light: re-encoded to sRGB it is the PNG of the same frame.
TEST(RenderCli, ExrOutputIsLinear) {
  TempDir dir;
  for (const char* name : {"f.png", "f.exr"})
    ASSERT_EQ(runVkdemo({"--mode", "normal", "--size", "64x36", "-o", dir.path(name)}).exitCode, 0) << name;
  OIIO::ImageBuf png(dir.path("f.png")), exr(dir.path("f.exr"));
  ASSERT_TRUE(png.read(0, 0, true, OIIO::TypeDesc::FLOAT));
  ASSERT_TRUE(exr.read(0, 0, true, OIIO::TypeDesc::FLOAT));
  EXPECT_EQ(exr.spec().format, OIIO::TypeDesc::FLOAT);
  double worst = 0;
  for (int y = 0; y < 36; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) {
        float l = exr.getchannel(x, y, 0, c);
        float srgb = l <= 0.0031308f ? 12.92f * l : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
        worst = std::max(worst, double(std::abs(srgb - png.getchannel(x, y, 0, c))));
      }
  EXPECT_LT(worst, 0.6 / 255.0);
}

TEST(RenderCli, BadInputGivesOneLineAndFails) {
  TempDir dir, models;
  // No normal texture: --height auto has nothing to integrate, and says so.
  const std::string plain = models.path("plain.glb");
  writeMeshGlb(plain, flatLowPoly());
  struct Case {
    std::vector<std::string> args;
    std::string mentions; // what the line must say: the option, as the user wrote it
  };
  const std::vector<Case> cases = {
      {{"--mode", "shiny"}, "--mode shiny: unknown mode (diffuse, normal, bump, parallax, steep, pom, displacement, compare)"},
      {{"--size", "0x0"}, "--size 0x0"},
      // Checked against the device by the command line: the renderer's own error names no option.
      {{"--size", "20000x20000"}, "--size 20000x20000: beyond the device's limit of"},
      {{"--size", "big"}, "--size big"},
      {{"--camera", "1"}, "--camera"},
      {{"--camera", "1,2,3,4"}, "--camera"},
      {{"--camera", "a,b,c"}, "--camera"},
      {{"--camera", "0,95,3"}, "--camera"},
      {{"--camera", "0,30,-1"}, "--camera"},
      {{"--layers", "32,8"}, "--layers"},
      {{"--light", "0"}, "--light"},
      {{"--preset", "sideways"}, "--preset"},
      {{"--preset", "grazing", "--model", std::string(VKDEMO_SOURCE_DIR) + "/assets/gltf/Avocado/Avocado.gltf"}, "--preset"},
      {{"--no-tessellation", "--mode", "displacement"}, "displacement needs tessellation shaders"},
      {{"--no-tessellation", "--mode", "compare"}, "displacement needs tessellation shaders"},
      {{"--mode", "pom", "-o", dir.path("missing/x.png")}, "missing/x.png"},
      {{"--model", plain, "--height", "auto", "--mode", "pom"},
       "--height auto: " + plain + " has a material without a normal texture, so there are no heights to integrate for "
       "--mode pom: pass --height FILE"},
  };
  for (Case c : cases) {
    std::vector<std::string>& args = c.args;
    std::string joined;
    for (auto& a : args) joined += a + " ";
    if (args[0] != "--size") args.insert(args.end(), {"--size", "64x36"}); // keep the valid cases fast
    auto r = runVkdemo(args, dir.dir().string());
    EXPECT_NE(r.exitCode, 0) << joined;
    EXPECT_EQ(r.errLines().size(), 1u) << joined << "\n" << r.err;
    EXPECT_NE(r.err.find(c.mentions), std::string::npos) << joined << ": should say " << c.mentions << "\n" << r.err;
    std::printf("%-40s -> %s", joined.c_str(), r.err.c_str());
  }
  EXPECT_TRUE(dir.entries().empty());
}

// Without tessellation only displacement is refused; the other modes still render.
TEST(RenderCli, WithoutTessellationOtherModesStillWork) {
  TempDir dir;
  auto r = runVkdemo({"--no-tessellation", "--mode", "pom", "--size", "64x36", "-o", dir.path("p.png"), "--validate"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.path("p.png")));
}

} // namespace vkdemo::test
