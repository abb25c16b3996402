// Normal maps under minification: the normal-map mip chain (renormalised directions, the mean
// normal's length in alpha; mips.comp) and the specular anti-aliasing that reads it (Toksvig,
// pbr.glsl), against a supersampled reference of a far view.
#include "core/scene/builtin_scene.h"
#include "core/scene/environment.h"
#include "gpu/render/frame.h"
#include "gpu/passes/mips.h"
#include "test_util.h"

#include <array>
#include <cmath>
#include <cstring>

namespace vkdemo::test {
namespace {

// The unit normal an RGBA8 texel encodes (SPEC.md §1), as the shaders decode it.
glm::dvec3 decode(const uint8_t* c) {
  return glm::normalize(glm::dvec3(c[0], c[1], c[2]) / 255.0 * 2.0 - 1.0);
}

// Every level of a W×H RGBA8 normal map after recordMips(NormalMap), level by level.
std::vector<std::vector<uint8_t>> normalMips(const Context& ctx, uint32_t w, uint32_t h, const std::vector<uint8_t>& level0) {
  Image image;
  const VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  createImage(ctx, image, w, h, format,
              VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                  mipImageUsage(ctx, format),
              mipLevelsFor(w, h), mipImageFlags(ctx, format));
  Buffer upload, readback;
  createBuffer(ctx, upload, level0.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Upload);
  std::memcpy(upload.mapped, level0.data(), level0.size());
  flushBuffer(ctx, upload);
  createBuffer(ctx, readback, level0.size() * 2, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Readback);
  MipGenerator gen;
  createMipGenerator(ctx, gen, image.mipLevels - 1);
  VkCommandBuffer cmd = beginOneShot(ctx);
  copyBufferToLevel0(cmd, upload, image);
  recordMips(cmd, ctx, gen, image, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, MipContent::NormalMap);
  imageBarrier(cmd, image.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
               VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_NONE,
               VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
  std::vector<VkBufferImageCopy> regions;
  VkDeviceSize offset = 0;
  for (uint32_t level = 0; level < image.mipLevels; ++level) {
    VkBufferImageCopy r{};
    r.bufferOffset = offset;
    r.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level, 0, 1};
    r.imageExtent = {std::max(1u, w >> level), std::max(1u, h >> level), 1};
    offset += VkDeviceSize(r.imageExtent.width) * r.imageExtent.height * 4;
    regions.push_back(r);
  }
  vkCmdCopyImageToBuffer(cmd, image.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer, uint32_t(regions.size()),
                         regions.data());
  memoryBarrier(cmd, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                VK_ACCESS_2_HOST_READ_BIT);
  submitAndWait(ctx, cmd);
  invalidateBuffer(ctx, readback);
  std::vector<std::vector<uint8_t>> levels;
  for (const VkBufferImageCopy& r : regions) {
    const auto* p = static_cast<const uint8_t*>(readback.mapped) + r.bufferOffset;
    levels.emplace_back(p, p + size_t(r.imageExtent.width) * r.imageExtent.height * 4);
  }
  destroyMipGenerator(ctx, gen);
  destroyBuffer(ctx, upload);
  destroyBuffer(ctx, readback);
  destroyImage(ctx, image);
  return levels;
}

double srgbToLinear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double linearToSrgb(double l) { return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055; }

// A scale × scale box of `rgba` (row length `stride` pixels) averaged in linear light, as a
// camera's pixel integrates radiance, then encoded back to sRGB (0..255).
std::array<double, 3> boxMean(const std::vector<uint8_t>& rgba, uint32_t stride, uint32_t x, uint32_t y, uint32_t scale) {
  std::array<double, 3> sum{};
  for (uint32_t j = 0; j < scale; ++j)
    for (uint32_t i = 0; i < scale; ++i)
      for (int c = 0; c < 3; ++c) sum[c] += srgbToLinear(rgba[(size_t(y * scale + j) * stride + x * scale + i) * 4 + c] / 255.0);
  for (double& s : sum) s = 255.0 * linearToSrgb(s / double(scale * scale));
  return sum;
}

class SpecularAaTest : public GpuTest {};

} // namespace

// A 4×4 map of known normals: each level must be the mean of the level-0 unit normals under it,
// its direction renormalised in RGB and its length in alpha. The blocks: a pair tilted ±53° in x
// (mean straight up, length 0.6), one normal repeated (length 1), a pair tilted ±37° in y
// (length 0.8), and four normals 90° apart around a 45° cone (length cos 45°). Level 2 is the
// mean of all 16, which is not the mean of level 1's renormalised directions.
TEST_F(SpecularAaTest, NormalMipsKeepTheMeanNormalsLengthAndARenormalisedDirection) {
  auto encode = [](glm::dvec3 n) {
    n = glm::normalize(n);
    return std::array<uint8_t, 4>{uint8_t(std::lround(127.5 * n.x + 127.5)), uint8_t(std::lround(127.5 * n.y + 127.5)),
                                  uint8_t(std::lround(127.5 * n.z + 127.5)), 255};
  };
  const double s = std::sqrt(0.5);
  // Level-0 normals of each 2×2 block (top-left, top-right, bottom-left, bottom-right).
  const std::array<std::array<glm::dvec3, 4>, 4> blocks = {{
      {{{0.8, 0, 0.6}, {-0.8, 0, 0.6}, {-0.8, 0, 0.6}, {0.8, 0, 0.6}}},
      {{{0.3, 0.2, 0.9}, {0.3, 0.2, 0.9}, {0.3, 0.2, 0.9}, {0.3, 0.2, 0.9}}},
      {{{0, 0.6, 0.8}, {0, 0.6, 0.8}, {0, -0.6, 0.8}, {0, -0.6, 0.8}}},
      {{{s * s, s * s, s}, {-s * s, s * s, s}, {s * s, -s * s, s}, {-s * s, -s * s, s}}},
  }};
  std::vector<uint8_t> level0(4 * 4 * 4);
  for (int b = 0; b < 4; ++b)
    for (int k = 0; k < 4; ++k) {
      const int x = (b % 2) * 2 + k % 2, y = (b / 2) * 2 + k / 2;
      auto c = encode(blocks[size_t(b)][size_t(k)]);
      std::memcpy(&level0[size_t(y * 4 + x) * 4], c.data(), 4);
    }
  auto levels = normalMips(ctx, 4, 4, level0);
  ASSERT_EQ(levels.size(), 3u);
  EXPECT_EQ(levels[0], level0); // level 0 as uploaded

  // The CPU reference: the mean of the decoded level-0 unit normals of each footprint.
  // Level 1 is one rounding from exact inputs; level 2 also carries level 1's roundings.
  auto expectTexel = [&](const uint8_t* got, glm::dvec3 mean, const char* what, double lsb) {
    const double len = glm::length(mean);
    const glm::dvec3 dir = mean / len;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], 127.5 * dir[c] + 127.5, lsb) << what << " channel " << c;
    EXPECT_NEAR(got[3], 255.0 * len, lsb) << what << " length";
    std::printf("%s: |mean| %.4f, alpha %d (%.4f)\n", what, len, got[3], got[3] / 255.0);
  };
  glm::dvec3 all(0.0);
  const char* names[4] = {"level 1 (0,0)", "level 1 (1,0)", "level 1 (0,1)", "level 1 (1,1)"};
  for (int b = 0; b < 4; ++b) {
    glm::dvec3 mean(0.0);
    for (int k = 0; k < 4; ++k) {
      const int x = (b % 2) * 2 + k % 2, y = (b / 2) * 2 + k / 2;
      mean += decode(&level0[size_t(y * 4 + x) * 4]) / 4.0;
    }
    all += mean / 4.0;
    expectTexel(&levels[1][size_t(b) * 4], mean, names[b], 0.51);
  }
  expectTexel(levels[2].data(), all, "level 2", 1.0);
  // The lengths the design asks for, independently of the reference's arithmetic.
  EXPECT_NEAR(levels[1][3] / 255.0, 0.6, 0.01);
  EXPECT_EQ(levels[1][7], 255);
  EXPECT_NEAR(levels[1][11] / 255.0, 0.8, 0.01);
  EXPECT_NEAR(levels[1][15] / 255.0, s, 0.01);
}

// Where no level above 0 is read (every pixel magnified), specular anti-aliasing changes
// nothing: level 0's mean length is exactly 1, and Toksvig's widening with it is zero.
TEST_F(SpecularAaTest, ChangesNothingWhereTheNormalMapIsNotMinified) {
  // 64 texels per unit seen from 1.2 units straight down: about 0.3 texels a pixel.
  Scene scene = makeBuiltinScene(64);
  static EnvironmentImage sky = makeSkyEnvironment();
  constexpr uint32_t kSize = 128;
  // Shallow relief: at the default depth displacement's stone walls stand steep enough to be
  // seen at a slant, and there the footprint rightly reaches level 1.
  constexpr float kDepth = 0.025f;
  FrameSetup setup;
  createFrameSetup(ctx, setup, scene, sky, kDepth, kSize, kSize);
  RenderSettings on;
  on.view.camera = {0.0f, 80.0f, 1.2f};
  on.view.target = {-1.0f, 0.0f, 1.0f}; // away from the cylinder
  on.view.light = {180.0f, 60.0f};      // the highlight in view
  RenderSettings off = on;
  off.specularAntiAliasing = false;
  for (RenderMode mode : {RenderMode::Normal, RenderMode::Bump, RenderMode::Pom, RenderMode::Displacement}) {
    const std::vector<View> views{View{mode, {{0, 0}, {kSize, kSize}}}};
    auto a = renderFrame(ctx, setup, views, on).rgba, b = renderFrame(ctx, setup, views, off).rgba;
    size_t differ = 0;
    for (size_t i = 0; i < a.size(); ++i) differ += a[i] != b[i];
    EXPECT_EQ(differ, 0u) << toString(mode);
  }
  destroyFrameSetup(ctx, setup);
}

// A far view of the built-in slab with the sun's highlight on it, at N×N, against the same view
// at 8N×8N box-filtered to N×N in linear light (64 samples a pixel). The material has 64 texels
// a tile so that the reference reads the normal map near level 0 (about 3 levels finer than the
// N×N view, which reads levels 3 to 5): with a 4× reference at 1024 texels, the reference itself
// read level 2–3 and still sparkled. Without specular anti-aliasing the mips' averaged normals
// make the distant relief a smooth mirror: its highlight too bright (mean linear green 0.65
// against the reference's 0.43 at 20°). The reference is rendered without the feature, so it
// cannot favour it; the error against one rendered with it is printed too.
TEST_F(SpecularAaTest, FarViewIsCloserToTheSupersampledReference) {
  Scene scene = makeBuiltinScene(64);
  static EnvironmentImage sky = makeSkyEnvironment();
  constexpr uint32_t kN = 64, kScale = 8, kBig = kN * kScale;
  FrameSetup setup;
  createFrameSetup(ctx, setup, scene, sky, kBuiltinReliefDepth, kBig, kBig);
  // Two views, each with the sun where its mirror reflection falls on the slab's centre.
  for (float elevation : {20.0f, 35.0f}) {
  RenderSettings on;
  on.view.camera = {25.0f + 2.0f * (elevation - 20.0f), elevation, 12.0f};
  on.view.fovYDeg = 19.0f;
  on.view.target = {0.0f, 0.0f, 0.0f};
  on.view.light = {on.view.camera.x + 180.0f, elevation};
  RenderSettings off = on;
  off.specularAntiAliasing = false;
  for (RenderMode mode : {RenderMode::Normal, RenderMode::Bump, RenderMode::Parallax, RenderMode::Pom}) {
    auto small = [&](const RenderSettings& s) {
      return renderFrame(ctx, setup, {View{mode, {{0, 0}, {kN, kN}}}}, s).rgba; // the top-left N×N of the target
    };
    const auto reference = renderFrame(ctx, setup, {View{mode, {{0, 0}, {kBig, kBig}}}}, off).rgba;
    const auto referenceOn = renderFrame(ctx, setup, {View{mode, {{0, 0}, {kBig, kBig}}}}, on).rgba;
    const auto withAa = small(on), withoutAa = small(off);
    // Pixels whose 64 reference samples all show the scene: no silhouette, where coverage differs.
    const uint8_t* bg = &reference[0];
    double errOn = 0, errOff = 0, errOnToOn = 0, errOffToOn = 0;
    size_t n = 0;
    for (uint32_t y = 0; y < kN; ++y)
      for (uint32_t x = 0; x < kN; ++x) {
        bool covered = true;
        for (uint32_t j = 0; j < kScale && covered; ++j)
          for (uint32_t i = 0; i < kScale && covered; ++i) {
            const uint8_t* p = &reference[(size_t(y * kScale + j) * kBig + x * kScale + i) * 4];
            covered = std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) > 3;
          }
        if (!covered) continue;
        const auto ref = boxMean(reference, kBig, x, y, kScale), refOn = boxMean(referenceOn, kBig, x, y, kScale);
        const size_t at = (size_t(y) * kBig + x) * 4;
        for (int c = 0; c < 3; ++c) {
          errOn += std::abs(withAa[at + c] - ref[c]);
          errOff += std::abs(withoutAa[at + c] - ref[c]);
          errOnToOn += std::abs(withAa[at + c] - refOn[c]);
          errOffToOn += std::abs(withoutAa[at + c] - refOn[c]);
        }
        n += 3;
      }
    ASSERT_GT(n, size_t(kN) * kN / 2) << toString(mode);
    errOn /= double(n);
    errOff /= double(n);
    errOnToOn /= double(n);
    errOffToOn /= double(n);
    std::printf("elevation %g, %-9s far view %ux%u against 8x8 supersampled (reference without | with specular AA): "
                "with specular AA %.3f | %.3f /255, without %.3f | %.3f /255, ratio %.2f\n",
                elevation, toString(mode), kN, kN, errOn, errOnToOn, errOff, errOffToOn, errOn / errOff);
    EXPECT_LT(errOn, 0.8 * errOff) << toString(mode);
  }
  }
  destroyFrameSetup(ctx, setup);
}

} // namespace vkdemo::test
