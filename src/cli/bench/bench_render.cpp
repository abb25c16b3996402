// `vkdemo bench render`: every mode at 1920x1080 for N frames, median GPU time per pass.
#include "cli/bench/bench_util.h"
#include "cli/bench/bench_commands.h"
#include "cli/option_checks.h"
#include "cli/render_command.h"
#include "core/io/scope_exit.h"
#include "gpu/render/frame.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>

namespace vkdemo {
namespace {

struct BenchRenderOptions {
  RenderOptions render;
  int frames = 9;
};

void benchRender(BenchRenderOptions o) {
  uint32_t width = 0, height = 0;
  resolveRenderOptions(o.render, width, height);
  auto prepareStart = std::chrono::steady_clock::now();
  PreparedScene prepared = loadScene(o.render); // the built-in scene: its procedural material is made here
  const RenderSettings settings = renderSettings(o.render, prepared);
  double prepareMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - prepareStart).count();
  GpuSession session(o.render.device, !o.render.noTessellation);
  Context& ctx = session.ctx();
  checkSizeOnDevice(ctx, width, height);
  FrameSetup setup;
  ScopeExit release([&] { destroyFrameSetup(ctx, setup); }); // before the session's end, on every path
  auto t0 = std::chrono::steady_clock::now();
  createFrameSetup(ctx, setup, prepared.scene, prepared.environment, prepared.reliefDepth, width, height);
  double setupMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("device: %s\n%ux%u, %d frames per mode (median), texture %d², relief depth %g\n", ctx.deviceName.c_str(),
              width, height, o.frames, o.render.textureSize, prepared.reliefDepth);
  std::printf("once per run: scene prepared in %.0f ms wall (materials, meshes); setup %.0f ms wall (pipelines, textures, "
              "environment); normal map compute %.2f ms GPU, uploads + mips %.2f ms GPU, environment upload %.2f + "
              "prefilter %.2f ms GPU\n\n",
              prepareMs, setupMs, setup.scene.normalMapMs, setup.scene.uploadMs, setup.scene.environment.uploadMs,
              setup.scene.environment.prefilterMs);
  std::printf("%-13s %12s %12s %12s %10s\n", "mode", "scene ms", "readback ms", "frame ms", "x normal");
  std::map<RenderMode, double> scenePass;
  std::vector<std::pair<RenderMode, std::pair<double, double>>> rows;
  for (int m = 0; m < kRenderModeCount; ++m) {
    RenderMode mode = RenderMode(m);
    if (mode == RenderMode::Displacement && !ctx.tessellation) continue;
    if (needsHeights(mode) && !setup.scene.hasRelief) continue;
    std::vector<View> views = {View{mode, {{0, 0}, {width, height}}}};
    std::vector<double> sceneMs, readbackMs;
    renderFrame(ctx, setup, views, settings); // warm-up: first-touch of the attachments
    for (int f = 0; f < o.frames; ++f) {
      Frame frame = renderFrame(ctx, setup, views, settings);
      sceneMs.push_back(frame.passMs[0].second);
      readbackMs.push_back(frame.passMs[1].second);
    }
    scenePass[mode] = median(sceneMs);
    rows.push_back({mode, {median(sceneMs), median(readbackMs)}});
  }
  release.dismiss(); // released here on the normal path: the device goes with session.finish() below
  destroyFrameSetup(ctx, setup);
  for (auto& [mode, t] : rows)
    std::printf("%-13s %12.2f %12.2f %12.2f %10.2f\n", toString(mode), t.first, t.second, t.first + t.second,
                t.first / scenePass[RenderMode::Normal]);
  std::printf("\ngoals: normal <= 1.5x diffuse (%.2fx), pom <= 4x normal (%.2fx)", 
              scenePass[RenderMode::Normal] / scenePass[RenderMode::Diffuse],
              scenePass[RenderMode::Pom] / scenePass[RenderMode::Normal]);
  if (scenePass.count(RenderMode::Displacement))
    std::printf(", displacement <= 8x normal (%.2fx)", scenePass[RenderMode::Displacement] / scenePass[RenderMode::Normal]);
  std::printf("\n");
  session.finish();
}

} // namespace

Runner addBenchRenderCommand(CLI::App& bench) {
  auto o = std::make_shared<BenchRenderOptions>();
  o->render.size = "1920x1080";
  CLI::App* cmd = bench.add_subcommand("render", "Every mode on the built-in scene (or --model): median GPU time per pass");
  addRenderOptions(*cmd, o->render);
  cmd->remove_option(cmd->get_option("--mode"));
  cmd->remove_option(cmd->get_option("--output"));
  cmd->add_option("--frames", o->frames, "Frames per mode (median reported)")->capture_default_str()->check(numberIn({1, 1000, false, false, true}));
  return [o, cmd] {
    if (cmd->parsed()) benchRender(*o);
  };
}

} // namespace vkdemo
