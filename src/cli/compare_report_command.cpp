// `vkdemo compare-report`: the per-technique table of docs/techniques.md. Each mode is measured on what
// it claims (shading normal, texture position, silhouette) against displacement at level 64,
// at two relief depths and two views (gpu/render/technique_report.h).
#include "cli/commands.h"
#include "cli/option_checks.h"
#include "cli/render_command.h"
#include "core/io/scope_exit.h"
#include "gpu/render/technique_report.h"

#include <cstdio>
#include <cstdlib>
#include <memory>

namespace vkdemo {
namespace {

struct CompareReportOptions {
  RenderOptions render;
  std::vector<float> depths{0.025f, kBuiltinReliefDepth};
  bool depthsGiven = false; // without --depths, a --preset is measured at its own depth
  std::vector<std::string> modes; // empty: every mode
};

// Popping: pixels of adaptive displacement that change by more than 20/255 in some channel when
// --edge-px grows by 2.5% (8 → 8.2), nothing else changing, at a low view of the slab.
size_t poppingPixels(const Context& ctx, FrameSetup& colourSetup, RenderSettings s) {
  s.view.camera = {25.0f, 14.0f, 2.0f};
  const std::vector<View> views = {View{RenderMode::Displacement, {{0, 0}, colourSetup.target.extent}}};
  const std::vector<uint8_t> a = renderFrame(ctx, colourSetup, views, s).rgba;
  s.edgePx *= 1.025f;
  const std::vector<uint8_t> b = renderFrame(ctx, colourSetup, views, s).rgba;
  size_t changed = 0;
  for (size_t i = 0; i + 3 < a.size(); i += 4)
    changed += std::abs(a[i] - b[i]) > 20 || std::abs(a[i + 1] - b[i + 1]) > 20 || std::abs(a[i + 2] - b[i + 2]) > 20;
  return changed;
}

// The default view, and close up where texels are resolved and the relief is several pixels deep.
const glm::vec3 kReportCameras[] = {ViewSettings{}.camera, {25.0f, 30.0f, 1.5f}};

void compareReport(CompareReportOptions o) {
  uint32_t width = 0, height = 0;
  resolveRenderOptions(o.render, width, height);
  std::vector<RenderMode> modes;
  for (const std::string& name : o.modes) {
    if (name == "compare") throw UsageError("--modes compare: not a mode of its own (it shows four of them)");
    try {
      modes.push_back(parseRenderMode(name));
    } catch (const UsageError&) {
      throw UsageError("--modes " + name + ": unknown mode (diffuse, normal, bump, parallax, steep, pom, displacement)");
    }
  }
  if (modes.empty())
    for (int m = 0; m < kRenderModeCount; ++m) modes.push_back(RenderMode(m));
  PreparedScene prepared = loadScene(o.render);
  const RenderSettings base = renderSettings(o.render, prepared);
  GpuSession session(o.render.device, true);
  Context& ctx = session.ctx();
  checkSizeOnDevice(ctx, width, height);
  std::vector<glm::vec3> cameras(std::begin(kReportCameras), std::end(kReportCameras));
  if (!o.render.camera.empty() || !o.render.preset.empty()) cameras = {base.view.camera};
  if (!o.render.preset.empty() && !o.depthsGiven) o.depths = {prepared.reliefDepth};
  std::printf("against displacement at level 64, %ux%u, on %s; position in texels of the %d² height map; "
              "displacement adaptive at --edge-px %g\n",
              width, height, ctx.deviceName.c_str(), o.render.textureSize, base.edgePx);
  for (float depth : o.depths) {
    FrameSetup debugSetup, colourSetup;
    ScopeExit release([&] {
      destroyFrameSetup(ctx, debugSetup);
      destroyFrameSetup(ctx, colourSetup);
    });
    createFrameSetup(ctx, debugSetup, prepared.scene, prepared.environment, depth, width, height, true);
    createFrameSetup(ctx, colourSetup, prepared.scene, prepared.environment, depth, width, height);
    for (glm::vec3 camera : cameras) {
      RenderSettings s = base;
      s.view.camera = camera;
      auto rows = measureTechniques(ctx, debugSetup, colourSetup, s, modes, float(o.render.textureSize));
      std::printf("\ndepth %g, camera %g,%g,%g\n", depth, camera.x, camera.y, camera.z);
      std::printf("%-13s %12s %12s %13s %10s %12s %12s\n", "mode", "normal@texel", "normal@pixel", "position p50",
                  "p90", "silhouette %", "colour /255");
      for (const TechniqueRow& r : rows)
        std::printf("%-13s %12.2f %12.2f %13.2f %10.2f %12.2f %12.2f\n", toString(r.mode), r.errors.texelShadingDeg,
                    r.errors.shadingDeg, r.errors.positionMedian, r.errors.positionP90, r.errors.silhouettePct,
                    r.errors.colourMad);
    }
    if (depth == o.depths.front()) {
      RenderSettings s = base;
      std::printf("\npopping: --edge-px %g -> %g at camera 25,14,2 changes %zu pixels by more than 20/255\n",
                  s.edgePx, s.edgePx * 1.025f, poppingPixels(ctx, colourSetup, s));
    }
  }
  session.finish();
}

} // namespace

Runner addCompareReportCommand(CLI::App& app) {
  auto o = std::make_shared<CompareReportOptions>();
  o->render.size = "640x360";
  CLI::App* cmd = app.add_subcommand(
      "compare-report", "Each mode measured on what it claims (shading normal, texture position, silhouette) against "
                        "displacement at level 64, at two relief depths and two views");
  addRenderOptions(*cmd, o->render);
  for (const char* unused : {"--mode", "--output", "--debug", "--height-scale", "--tess-level"})
    cmd->remove_option(cmd->get_option(unused));
  cmd->add_option("--depths", o->depths, "Relief depths to measure at")
      ->delimiter(',')
      ->capture_default_str()
      ->check(numberIn({.lo = 0, .hi = 1e6, .loOpen = true}))
      ->each([o](const std::string&) { o->depthsGiven = true; });
  cmd->add_option("--modes", o->modes, "Modes to measure (default: every mode)")->delimiter(',');
  return [o, cmd] {
    if (cmd->parsed()) compareReport(*o);
  };
}

} // namespace vkdemo
