#include "gpu/render/scene_setup.h"

#include "core/io/scope_exit.h"
#include "core/maps/height_image.h"
#include "core/maps/normalmap_io.h"
#include "core/scene/builtin_scene.h"
#include "gpu/passes/heights_pass.h"

#include <algorithm>
#include <chrono>
#include <map>

namespace vkdemo {

EnvironmentImage environmentImage(const std::string& file) {
  return file.empty() ? makeSkyEnvironment() : readEnvironment(file);
}

PreparedScene prepareScene(const SceneRequest& r) {
  PreparedScene p;
  p.model = r.model;
  p.view = r.view;
  p.reliefDepth = r.reliefDepth;
  auto t0 = std::chrono::steady_clock::now();
  if (r.withEnvironment) p.environment = environmentImage(r.environment);
  if (r.model.empty()) {
    p.scene = makeBuiltinScene(r.textureSize);
    return p;
  }
  GltfLoadReport report;
  // libpng and tinygltf print to stderr on broken images: their words join the one-line error.
  p.scene = foldingLibraryStderr([&] { return loadGltf(r.model, &report, r.tangents, r.maxBytes); });
  const Bounds bounds = sceneBounds(p.scene);
  if (!r.heightFile.empty() && r.heightFile != kAutoHeights) {
    HeightField field = readHeightFieldOneLine(r.heightFile);
    SceneImage heights;
    heights.name = r.heightFile;
    heights.width = field.width;
    heights.height = field.height;
    heights.grey = std::move(field.h);
    p.scene.images.push_back(std::move(heights));
    // The heights live in the normal texture's uv space; a material without a normal texture
    // gets its normal map from them, as the built-in scene does.
    for (SceneMaterial& m : p.scene.materials) {
      m.height.image = int(p.scene.images.size() - 1);
      m.height.texCoord = m.normal.present() ? m.normal.texCoord : 0;
      m.height.sampler = m.normal.present() ? m.normal.sampler : -1;
      if (!m.normal.present()) m.normalFromHeight = true;
    }
  }
  if (!r.reliefDepthGiven && r.heightFile != kAutoHeights) {
    p.reliefDepth = 0.02f * bounds.radius();
    // A file that carries its heights (`vkdemo bake --gltf`) also says how deep they are.
    if (r.heightFile.empty())
      for (const SceneMaterial& m : p.scene.materials)
        if (m.height.present() && m.heightScale > 0.0f) p.reliefDepth = m.heightScale;
  }
  // Models: front view (glTF's +Z) and their own light unless asked otherwise, framed to their bounds.
  if (!r.cameraAnglesGiven) p.view.camera = {0.0f, 0.0f, 0.0f};
  if (!r.lightGiven) p.view.light = kModelLight;
  frameBounds(p.view, bounds.center(), bounds.radius(), r.cameraDistanceGiven ? r.view.camera.z : 0.0f);
  p.loadMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  p.load = std::move(report);
  return p;
}

bool sceneHasRelief(const Scene& scene, bool autoHeights) {
  bool relief = true;
  for (const SceneObject& obj : scene.objects) {
    const SceneMaterial& m = scene.materials[size_t(obj.material)];
    relief = relief && (m.height.present() || (autoHeights && m.normal.present()));
  }
  return relief;
}

// At strength 1, so the heights come out in texels; the relief depth they imply is their range ×
// the world size of a texel.
double heightsFromNormalMaps(const Context& ctx, PreparedScene& prepared, bool keepDepth) {
  Scene& scene = prepared.scene;
  HeightsPass pass;
  ScopeExit releasePass([&] { destroyHeightsPass(ctx, pass); });
  createHeightsPass(ctx, pass);
  double ms = 0.0, depth = 0.0;
  std::map<int, int> made; // normal image → height image
  {
    for (size_t mi = 0; mi < scene.materials.size(); ++mi) {
      SceneMaterial& m = scene.materials[mi];
      if (!m.normal.present()) continue;
      auto it = made.find(m.normal.image);
      if (it == made.end()) {
        // A copy of what is needed: pushing the heights below may move scene.images.
        const SceneImage& normal = scene.images[size_t(m.normal.image)];
        const int width = normal.width;
        const size_t texels = size_t(normal.width) * size_t(normal.height);
        const float scale = normal.bits == 16 ? 65535.0f : 255.0f;
        // glTF's normal textures are OpenGL's convention (SPEC.md §1).
        const GradientField g = decodeNormalMap(
            prepared.model + ": " + normal.name, normal.width, normal.height,
            [&](int y, float* rgb) {
              const uint16_t* c = normal.rgba.data() + size_t(y) * size_t(width) * 4;
              for (int x = 0; x < width; ++x)
                for (int k = 0; k < 3; ++k) rgb[3 * x + k] = float(c[4 * x + k]) / scale;
            },
            1.0f, Convention::OpenGL);
        HeightsStats stats;
        std::vector<float> u = integrateHeightsGpu(ctx, pass, g, Wrap::Repeat, &stats);
        ms += stats.solveMs;
        const auto [lo, hi] = std::minmax_element(u.begin(), u.end());
        const float range = *hi - *lo;
        SceneImage heights;
        heights.name = normal.name + " (heights integrated)";
        heights.width = normal.width;
        heights.height = normal.height;
        heights.grey.resize(texels);
        for (size_t i = 0; i < texels; ++i) heights.grey[i] = range > 0.0f ? (u[i] - *lo) / range : 1.0f;
        scene.images.push_back(std::move(heights));
        it = made.emplace(m.normal.image, int(scene.images.size() - 1)).first;
        // Depth in world units: `range` texels of height, a texel being worldPerUv / width wide.
        for (const SceneObject& obj : scene.objects)
          if (obj.material == int(mi)) depth = std::max(depth, double(range) * worldPerUv(obj, m.normal.texCoord) / width);
      }
      m.height = m.normal;
      m.height.image = it->second;
    }
  }
  if (!keepDepth && depth > 0.0) prepared.reliefDepth = float(depth);
  return ms;
}

} // namespace vkdemo
