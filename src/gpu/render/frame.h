// Everything needed to render a scene offscreen, set up once and reused per frame: the
// benchmark renders many frames, the command one, the tests many modes, with one setup.
#pragma once
#include "gpu/offscreen.h"
#include "gpu/render/renderer.h"

#include <string>
#include <utility>
#include <vector>

namespace vkdemo {

struct FrameSetup {
  NormalMapPass normalPass;
  SceneGpu scene;
  Renderer renderer;
  OffscreenTarget target;
  GpuTimer timer;
};

// `debug`: the target holds 32-bit float measurements (--debug) instead of sRGB colour.
void createFrameSetup(const Context& ctx, FrameSetup& setup, const Scene& scene, const EnvironmentImage& environment,
                      float reliefDepth, uint32_t width, uint32_t height, bool debug = false);
// With the environment already prefiltered on the GPU (made while the scene loaded): `setup`
// takes it over, and destroys it on failure too.
void createFrameSetup(const Context& ctx, FrameSetup& setup, const Scene& scene, EnvironmentGpu&& environment,
                      float reliefDepth, uint32_t width, uint32_t height, bool debug = false);
void destroyFrameSetup(const Context& ctx, FrameSetup& setup);

// The views of a mode (kRenderModes' names): the whole target, or for `compare` the seed's figure
// in a 2×2 grid (diffuse, normal, pom, displacement); `compare` without heights shows diffuse and
// normal. std::invalid_argument for any other name (the command line checks --mode first).
std::vector<View> viewsForMode(const std::string& mode, VkExtent2D extent, bool withRelief = true);
// Labels of the views of `compare`, in viewsForMode's order.
std::vector<std::string> viewLabels(const std::vector<View>& views);

struct Frame {
  std::vector<uint8_t> rgba;                           // sRGB, row 0 at the top (colour targets)
  std::vector<float> values;                           // RGBA floats, row 0 at the top (debug targets)
  std::vector<std::pair<std::string, double>> passMs;  // GPU time per pass
};

Frame renderFrame(const Context& ctx, FrameSetup& setup, const std::vector<View>& views, const RenderSettings& settings);

} // namespace vkdemo
