#include "gpu/render/frame.h"

#include "core/io/scope_exit.h"

#include <cstring>
#include <optional>
#include <stdexcept>

namespace vkdemo {

void createFrameSetup(const Context& ctx, FrameSetup& s, const Scene& scene, const EnvironmentImage& environment,
                      float reliefDepth, uint32_t width, uint32_t height, bool debug) {
  EnvironmentGpu env;
  createEnvironmentGpu(ctx, env, environment);
  createFrameSetup(ctx, s, scene, std::move(env), reliefDepth, width, height, debug);
}

void createFrameSetup(const Context& ctx, FrameSetup& s, const Scene& scene, EnvironmentGpu&& environment,
                      float reliefDepth, uint32_t width, uint32_t height, bool debug) {
  EnvironmentGpu env = std::exchange(environment, EnvironmentGpu{});
  const VkFormat colorFormat = debug ? kOffscreenDebugFormat : kOffscreenColorFormat;
  {
    ScopeExit onFailure([&] { destroyEnvironmentGpu(ctx, env); });
    createOffscreenTarget(ctx, s.target, width, height, colorFormat); // first: it validates the size
    createNormalMapPass(ctx, s.normalPass);
    onFailure.dismiss();
  }
  createSceneGpu(ctx, s.scene, scene, std::move(env), reliefDepth, s.normalPass);
  createRenderer(ctx, s.renderer, s.scene, colorFormat, s.target.depth.format);
  createGpuTimer(ctx, s.timer, 8);
}

void destroyFrameSetup(const Context& ctx, FrameSetup& s) {
  vkDeviceWaitIdle(ctx.device);
  // Each destroy accepts parts never created, so a setup that failed half-way cleans up too.
  destroyGpuTimer(ctx, s.timer);
  destroyRenderer(ctx, s.renderer);
  destroySceneGpu(ctx, s.scene);
  destroyNormalMapPass(ctx, s.normalPass);
  destroyOffscreenTarget(ctx, s.target);
}

std::vector<View> viewsForMode(const std::string& mode, VkExtent2D extent, bool withRelief) {
  if (mode == "compare") {
    // The right column and bottom row take any odd pixel, so the views cover the whole image.
    uint32_t w = extent.width / 2, h = extent.height / 2, w2 = extent.width - w, h2 = extent.height - h;
    if (!withRelief)
      return {View{RenderMode::Diffuse, {{0, 0}, {w, extent.height}}},
              View{RenderMode::Normal, {{int32_t(w), 0}, {w2, extent.height}}}};
    return {View{RenderMode::Diffuse, {{0, 0}, {w, h}}}, View{RenderMode::Normal, {{int32_t(w), 0}, {w2, h}}},
            View{RenderMode::Pom, {{0, int32_t(h)}, {w, h2}}},
            View{RenderMode::Displacement, {{int32_t(w), int32_t(h)}, {w2, h2}}}};
  }
  const std::optional<RenderMode> one = renderModeNamed(mode);
  if (!one) throw std::invalid_argument("no render mode is named '" + mode + "'");
  return {View{*one, {{0, 0}, extent}}};
}

std::vector<std::string> viewLabels(const std::vector<View>& views) {
  std::vector<std::string> labels;
  for (const View& v : views) {
    switch (v.mode) {
    case RenderMode::Diffuse: labels.push_back("diffuse: vertex normals"); break;
    case RenderMode::Normal: labels.push_back("normal mapping"); break;
    case RenderMode::Pom: labels.push_back("parallax occlusion mapping"); break;
    case RenderMode::Displacement: labels.push_back("displacement (tessellation)"); break;
    default: labels.push_back(toString(v.mode)); break;
    }
  }
  return labels;
}

Frame renderFrame(const Context& ctx, FrameSetup& s, const std::vector<View>& views, const RenderSettings& settings) {
  for (const View& v : views) checkModeSupported(ctx, s.scene, v.mode);
  if ((settings.debug != DebugChannel::None) != (s.target.color.format == kOffscreenDebugFormat))
    throw std::logic_error("renderFrame: debug channels need a debug target, colour needs a colour target");
  VkCommandBuffer cmd = beginOneShot(ctx);
  resetGpuTimer(cmd, s.timer);
  recordBeginOffscreen(cmd, s.target);
  recordViews(cmd, ctx, s.renderer, s.scene, views, settings, s.target.color.image, s.target.color.view,
              s.target.depth.image, s.target.depth.view, s.timer);
  uint32_t readbackPass = timePassBegin(cmd, s.timer);
  recordReadback(cmd, s.target);
  timePassEnd(cmd, s.timer, readbackPass);
  submitAndWait(ctx, cmd);
  auto ms = readGpuTimes(ctx, s.timer);
  Frame frame;
  std::vector<uint8_t> bytes = readPixels(ctx, s.target);
  if (s.target.color.format == kOffscreenDebugFormat) {
    frame.values.resize(bytes.size() / sizeof(float));
    std::memcpy(frame.values.data(), bytes.data(), bytes.size());
  } else {
    frame.rgba = std::move(bytes);
  }
  for (size_t i = 0; i < views.size(); ++i) frame.passMs.push_back({toString(views[i].mode), ms[i]});
  frame.passMs.push_back({"readback", ms[views.size()]});
  return frame;
}

} // namespace vkdemo
