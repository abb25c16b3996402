#include "cli/render_command.h"

#include "cli/option_checks.h"
#include "core/image_io.h"
#include "gpu/frame.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>

namespace vkdemo {

void addRenderOptions(CLI::App& app, RenderOptions& o) {
  app.add_option("--mode", o.mode,
                 "diffuse | normal | bump | parallax | steep | pom | displacement | compare (the README explains each)")
      ->capture_default_str();
  app.add_option("-o,--output", o.output, "Image to write (PNG, or any format OpenImageIO writes). Default: vkdemo-MODE.png");
  app.add_option("--size", o.size, "Image size WxH")->capture_default_str();
  app.add_option("--height-scale", o.settings.heightScale,
                 "Relief depth D in world units, shared by every mode (the slab is 4 units wide; one texture repeat "
                 "covers 1 unit)")
      ->capture_default_str()
      ->check(numberIn({0, 1}));
  app.add_option("--light", o.light, "Light direction AZ,EL in degrees (default -40,35)")
      ->delimiter(',')
      ->expected(2)
      ->check(numberIn({.what = "azimuth"}, 0))
      ->check(numberIn({.lo = -90, .hi = 90, .what = "elevation"}, 1));
  app.add_option("--camera", o.camera, "Camera AZ,EL,DIST: degrees around and above the scene, distance in world units "
                                       "(default 25,28,4.6)")
      ->delimiter(',')
      ->expected(3)
      ->check(numberIn({.what = "azimuth"}, 0))
      ->check(numberIn({.lo = -90, .hi = 90, .loOpen = true, .hiOpen = true, .what = "elevation"}, 1))
      ->check(numberIn({.lo = 0.1, .hi = 100, .loOpen = true, .hiOpen = true, .what = "distance"}, 2));
  app.add_option("--layers", o.layers, "steep/pom: MIN,MAX layers, chosen by view angle (default 8,48)")
      ->delimiter(',')
      ->expected(2)
      ->check(numberIn({.lo = 1, .hi = 256, .integer = true}));
  app.add_flag("--shadows", o.settings.shadows, "pom: self-shadowing by marching the relief toward the light");
  app.add_option("--tess-level", o.settings.tessLevel, "displacement: fixed tessellation level (default: adaptive)")
      ->check(numberIn({1, 64}));
  app.add_option("--edge-px", o.settings.edgePx, "displacement, adaptive: target edge length in pixels")
      ->capture_default_str()
      ->check(numberIn({0.5, 1000}));
  app.add_option("--texture-size", o.textureSize, "Texels per side of the procedural material")
      ->capture_default_str()
      ->check(numberIn({16, 8192, false, false, true}));
  app.add_flag("--no-tessellation", o.noTessellation,
               "Behave as on a device without tessellation shaders (displacement then reports it)");
  addDeviceOptions(app, o.device);
}

void resolveRenderOptions(RenderOptions& o, uint32_t& width, uint32_t& height) {
  viewsForMode(o.mode, {1, 1}); // throws on an unknown mode
  std::smatch m;
  static const std::regex sizeRe(R"(^\s*(\d{1,6})\s*[xX]\s*(\d{1,6})\s*$)");
  if (!std::regex_match(o.size, m, sizeRe)) throw std::runtime_error("--size " + o.size + ": expected WxH, e.g. 1280x720");
  width = uint32_t(std::stoul(m[1]));
  height = uint32_t(std::stoul(m[2]));
  if (width == 0 || height == 0) throw std::runtime_error("--size " + o.size + ": width and height must be at least 1");
  if (o.mode == "compare" && (width < 2 || height < 2))
    throw std::runtime_error("--size " + o.size + ": compare needs at least 2x2");
  // Each number was range-checked as it was parsed (addRenderOptions).
  if (!o.light.empty()) o.settings.view.light = {o.light[0], o.light[1]};
  if (!o.camera.empty()) o.settings.view.camera = {o.camera[0], o.camera[1], o.camera[2]};
  if (!o.layers.empty()) {
    if (o.layers[1] < o.layers[0]) throw std::runtime_error("--layers: need MIN <= MAX");
    o.settings.layers = {o.layers[0], o.layers[1]};
  }
  if (o.output.empty()) o.output = "vkdemo-" + o.mode + ".png";
}

namespace {

// Labels each view of `compare` in its top-left corner, in white on a dark band.
void drawLabels(std::vector<uint8_t>& rgba, int width, int height, const std::vector<View>& views) {
  OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::UINT8);
  OIIO::ImageBuf buf(spec, rgba.data());
  auto labels = viewLabels(views);
  for (size_t i = 0; i < views.size(); ++i) {
    const VkRect2D& r = views[i].rect;
    int fontSize = std::max(10, int(r.extent.height / 18));
    OIIO::ROI band(r.offset.x, r.offset.x + int(r.extent.width), r.offset.y,
                   r.offset.y + std::min(int(r.extent.height), fontSize * 3 / 2), 0, 1, 0, 4);
    float dark[4] = {0.0f, 0.0f, 0.0f, 0.55f};
    OIIO::ImageBuf shade(OIIO::ImageSpec(band.width(), band.height(), 4, OIIO::TypeDesc::UINT8));
    OIIO::ImageBufAlgo::fill(shade, dark);
    OIIO::ImageBuf over = OIIO::ImageBufAlgo::over(shade, OIIO::ImageBufAlgo::cut(buf, band));
    OIIO::ImageBufAlgo::paste(buf, band.xbegin, band.ybegin, 0, 0, over);
    float white[4] = {1.0f, 1.0f, 1.0f, 1.0f};
    if (!OIIO::ImageBufAlgo::render_text(buf, r.offset.x + fontSize / 2, r.offset.y + fontSize * 6 / 5, labels[i],
                                         fontSize, "DejaVuSans", white))
      throw std::runtime_error("compare: cannot draw labels (" + buf.geterror() +
                               "); the DejaVu font is needed: apt-get install fonts-dejavu-core");
  }
  // Opaque again: the written image has no alpha.
  for (size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;
}

} // namespace

void runRender(RenderOptions o) {
  uint32_t width = 0, height = 0;
  resolveRenderOptions(o, width, height);
  checkOutputPath(o.output);
  auto start = std::chrono::steady_clock::now();
  BuiltinScene scene = makeBuiltinScene(o.textureSize);
  GpuSession session(o.device, !o.noTessellation);
  Context& ctx = session.ctx();
  auto views = viewsForMode(o.mode, {width, height});
  for (const View& v : views) checkModeSupported(ctx, v.mode);

  FrameSetup setup;
  Frame frame;
  try {
    createFrameSetup(ctx, setup, scene, o.settings.heightScale, width, height);
    frame = renderFrame(ctx, setup, views, o.settings);
  } catch (...) {
    destroyFrameSetup(ctx, setup);
    throw;
  }
  double normalMs = setup.scene.normalMapMs, uploadMs = setup.scene.uploadMs;
  float strength = setup.scene.normalStrength;
  destroyFrameSetup(ctx, setup);
  session.finish();

  if (o.mode == "compare") drawLabels(frame.rgba, int(width), int(height), views);
  writeRgba8(o.output, int(width), int(height), frame.rgba.data());
  double wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  std::printf("wrote %s (%ux%u, mode %s, relief depth %g, normal map strength %.1f texels/unit, on %s)\n",
              std::filesystem::absolute(o.output).string().c_str(), width, height, o.mode.c_str(),
              o.settings.heightScale, strength, ctx.deviceName.c_str());
  std::printf("GPU time per pass: normal map (compute) %.2f ms, texture upload + mips %.2f ms", normalMs, uploadMs);
  for (auto& [name, ms] : frame.passMs) std::printf(", %s %.2f ms", name.c_str(), ms);
  std::printf("; wall %.0f ms\n", wallMs);
}

} // namespace vkdemo
