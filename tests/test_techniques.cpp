// What each technique gets right (docs/techniques.md, "What each technique fixes"): the per-technique
// table's ordering where the theory says it must hold, and the shading frame against a CPU
// reference on a plain and on a mirrored (w = −1) surface.
#include "core/scene/builtin_scene.h"
#include "core/scene/environment.h"
#include "core/mesh/tangents.h"
#include "gpu/render/technique_report.h"
#include "test_util.h"

#include <map>

namespace vkdemo::test {
namespace {

constexpr uint32_t kWidth = 320, kHeight = 180;

// The built-in slab alone, its texture mirrored in s when `mirrored`: MikkTSpace then gives every
// vertex w = −1, which nothing in the built-in scene has (B′ = w·N×T′ must use w).
Scene slabScene(int textureSize, bool mirrored) {
  Scene scene = makeBuiltinScene(textureSize);
  scene.objects.resize(1);
  if (mirrored) {
    Mesh& mesh = scene.objects[0].mesh;
    for (Vertex& v : mesh.vertices) v.uv.x = -v.uv.x;
    computeTangents(mesh);
  }
  return scene;
}

EnvironmentImage& sky() {
  static EnvironmentImage e = makeSkyEnvironment();
  return e;
}

class TechniqueTest : public GpuTest {
protected:
  // Each mode of `modes` against displacement at level 64, the scene set up at `depth`.
  // Displacement at level 32 is the reference here: its vertices are still several to a pixel at
  // 320×180 (docs/techniques.md's table uses 64 at 640×360), for a quarter of the cost.
  std::map<RenderMode, TechniqueErrors> measure(const Scene& scene, int texels, float depth, glm::vec3 camera,
                                                const std::vector<RenderMode>& modes, bool seedFrame = false) {
    FrameSetup debugSetup, colourSetup;
    createFrameSetup(ctx, debugSetup, scene, sky(), depth, kWidth, kHeight, true);
    createFrameSetup(ctx, colourSetup, scene, sky(), depth, kWidth, kHeight);
    RenderSettings s;
      s.view.camera = camera;
    s.seedFrame = seedFrame;
    auto rows = measureTechniques(ctx, debugSetup, colourSetup, s, modes, float(texels), 32.0f);
    destroyFrameSetup(ctx, colourSetup);
    destroyFrameSetup(ctx, debugSetup);
    std::map<RenderMode, TechniqueErrors> out;
    std::printf("depth %.3f, camera %g,%g,%g%s\n", depth, camera.x, camera.y, camera.z, seedFrame ? ", seed frame" : "");
    for (const TechniqueRow& r : rows) {
      out[r.mode] = r.errors;
      std::printf("  %-13s normal %6.2f deg (same texel %6.2f, %5.1f%% matched), position p50 %7.2f p90 %7.2f texels, silhouette %5.2f%%, colour %5.2f\n",
                  toString(r.mode), r.errors.shadingDeg, r.errors.texelShadingDeg, r.errors.texelMatchedPct, r.errors.positionMedian, r.errors.positionP90,
                  r.errors.silhouettePct, r.errors.colourMad);
    }
    return out;
  }
};

const glm::vec3 kFarCamera{25.0f, 28.0f, 4.6f}, kCloseCamera{25.0f, 30.0f, 1.5f};

} // namespace

// The theory: normal mapping fixes the shading normal but not where the texture lies; parallax
// and POM move the texture to where the true surface shows it (POM better at depth, and better
// than steep parallax thanks to its final linear refinement); only displacement moves the silhouette.
TEST_F(TechniqueTest, EachTechniqueFixesWhatItClaims) {
  static Scene scene = makeBuiltinScene();
  const std::vector<RenderMode> modes = {RenderMode::Diffuse, RenderMode::Normal,   RenderMode::Parallax,
                                         RenderMode::Steep,   RenderMode::Pom,      RenderMode::Displacement};
  // Shallow relief from afar (the old default view), and deep relief close up (docs/techniques.md has all four).
  for (auto [depth, camera] : {std::pair{0.025f, kFarCamera}, std::pair{0.05f, kCloseCamera}}) {
      SCOPED_TRACE("depth " + std::to_string(depth) + ", camera distance " + std::to_string(camera.z));
      auto e = measure(scene, 1024, depth, camera, modes);
      using M = RenderMode;
      // Shading: the normal map gives each texel its normal, wherever the texel is shown. At the
      // pixel it can be worse than none (the right normal of the wrong texel, at depth).
      EXPECT_LT(e[M::Normal].texelShadingDeg, 0.7 * e[M::Diffuse].texelShadingDeg);
      // Position: normal mapping reads the texture where diffuse does, the relief modes move it.
      EXPECT_DOUBLE_EQ(e[M::Normal].positionMedian, e[M::Diffuse].positionMedian);
      EXPECT_LT(e[M::Parallax].positionMedian, 0.4 * e[M::Normal].positionMedian); // 0.23 and 0.29
      EXPECT_LT(e[M::Pom].positionMedian, 0.5 * e[M::Normal].positionMedian);
      EXPECT_LT(e[M::Pom].positionMedian, 0.8 * e[M::Steep].positionMedian);
      if (depth > 0.03f) {
        EXPECT_LT(e[M::Pom].positionP90, e[M::Parallax].positionP90);
      }
      // Silhouette: every mode but displacement draws the base mesh.
      EXPECT_DOUBLE_EQ(e[M::Pom].silhouettePct, e[M::Diffuse].silhouettePct);
      EXPECT_LT(e[M::Displacement].silhouettePct, 0.6 * e[M::Pom].silhouettePct);
    }
}

// On a mirrored surface (w = −1) the relief still moves the right way: the tangent-space view
// vector is built with B′ = w·N×T′ in both frames, so POM lands close to the displaced surface,
// far closer than no shift at all (normal mapping), as on the plain slab.
TEST_F(TechniqueTest, ReliefOnAMirroredSurfaceMovesTheRightWay) {
  const Scene mirrored = slabScene(256, true);
  for (bool seedFrame : {false, true}) {
    auto e = measure(mirrored, 256, 0.05f, kCloseCamera, {RenderMode::Normal, RenderMode::Pom}, seedFrame);
    EXPECT_LT(e[RenderMode::Pom].positionMedian, 0.3 * e[RenderMode::Normal].positionMedian) << seedFrame;
  }
}

// The shading normal, pixel by pixel, against a CPU reference: the map made by the C++
// reference of the compute pass, sampled bilinearly at the uv the pixel shows (--debug uv) and
// taken to world space by the frame the slab's geometry implies: T = ±X (s grows along +X, or
// −X when mirrored), B = −Z (t grows along +Z, "up the image" is −Z), N = +Y. On a flat slab the
// frame is the same everywhere, so this holds in every mode that reads the normal map, wherever
// it moved the texture to. Close up, so the map is magnified (mip level 0). Both frames
// (interpolated, seed), plain and mirrored.
TEST_F(TechniqueTest, ShadingNormalMatchesCpuFrameOnPlainAndMirroredSlab) {
  const int texels = 128;
  const float depth = 0.025f;
  RenderSettings s;
  s.tessLevel = 16.0f;
  s.view.camera = {25.0f, 60.0f, 1.0f};
  const VkRect2D all{{0, 0}, {kWidth, kHeight}};
  for (bool mirrored : {false, true}) {
    Scene scene = slabScene(texels, mirrored);
    const SceneImage& heights = scene.images[size_t(scene.materials[0].height.image)];
    FrameSetup setup;
    createFrameSetup(ctx, setup, scene, sky(), depth, kWidth, kHeight, true);
    NormalMapSettings ns;
    ns.strength = setup.scene.normalStrength;
    std::vector<uint8_t> map(size_t(texels) * texels * 4);
    normalMapCpu(HeightField{heights.width, heights.height, 16, heights.grey}, ns, Encoding::Unorm8, map.data());
    const auto texel = [&](int i, int j) {
      i = ((i % texels) + texels) % texels;
      j = ((j % texels) + texels) % texels;
      const uint8_t* p = &map[(size_t(j) * texels + size_t(i)) * 4];
      return glm::dvec3(p[0], p[1], p[2]) / 255.0;
    };
    const double tx = mirrored ? -1.0 : 1.0;
    for (RenderMode mode : {RenderMode::Normal, RenderMode::Parallax, RenderMode::Pom, RenderMode::Displacement}) {
      RenderSettings uvSettings = s;
      uvSettings.debug = DebugChannel::Uv;
      const std::vector<float> uv = renderFrame(ctx, setup, {View{mode, all}}, uvSettings).values;
      for (bool seedFrame : {false, true}) {
        RenderSettings n = s;
        n.debug = DebugChannel::Normal;
        n.seedFrame = seedFrame;
        const std::vector<float> normal = renderFrame(ctx, setup, {View{mode, all}}, n).values;
        std::vector<double> errors;
        for (size_t p = 0; p < size_t(kWidth) * kHeight; ++p) {
          if (uv[4 * p + 3] < 0.5f) continue;
          const double x = uv[4 * p] * texels - 0.5, y = uv[4 * p + 1] * texels - 0.5;
          const int i = int(std::floor(x)), j = int(std::floor(y));
          const double a = x - i, b = y - j;
          const glm::dvec3 c = glm::mix(glm::mix(texel(i, j), texel(i + 1, j), a),
                                        glm::mix(texel(i, j + 1), texel(i + 1, j + 1), a), b);
          const glm::dvec3 t = glm::normalize(2.0 * c - 1.0);
          const glm::dvec3 expected = t.x * glm::dvec3(tx, 0, 0) + t.y * glm::dvec3(0, 0, -1) + t.z * glm::dvec3(0, 1, 0);
          const float* g = &normal[4 * p];
          errors.push_back(angleDeg(glm::dvec3(g[0], g[1], g[2]) * 2.0 - 1.0, expected));
        }
        AngleStats st = angleStats(errors);
        std::printf("%-12s %s slab, %s frame: %zu pixels, angle to the CPU frame mean %.3f, p99 %.3f, max %.3f deg\n",
                    toString(mode), mirrored ? "mirrored" : "plain", seedFrame ? "seed" : "interpolated", errors.size(),
                    st.mean, st.p99, st.max);
        // Correct: mean 0.34°, p99 2.9° (the far rows are minified to mip level 1); displacement
        // mean 0.72°, p99 12.6°: its steep triangles read the map at coarser levels. A bitangent
        // of the wrong sign, a swapped axis or a missing decode costs several degrees on average.
        const bool moved = mode == RenderMode::Displacement;
        const std::string what = std::string(toString(mode)) + (mirrored ? " mirrored" : " plain") + (seedFrame ? " seed" : "");
        EXPECT_GT(errors.size(), size_t(kWidth) * kHeight / 2) << what;
        EXPECT_LT(st.mean, moved ? 1.0 : 0.5) << what;
        EXPECT_LT(st.p99, moved ? 15.0 : 4.0) << what;
      }
    }
    destroyFrameSetup(ctx, setup);
  }
}

} // namespace vkdemo::test
