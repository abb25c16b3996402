#include "cli/render_command.h"

#include "cli/option_checks.h"
#include "core/io/output_file.h"
#include "core/io/scope_exit.h"
#include "gpu/render/frame.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <future>
#include <map>
#include <regex>

namespace vkdemo {

namespace {

std::vector<std::string> debugChannelNames() {
  std::vector<std::string> names;
  for (int c = 0; c < kDebugChannelCount; ++c) names.push_back(toString(DebugChannel(c)));
  return names;
}

// "a,b[,c]" as the command line takes it: the help text states the defaults the code has.
std::string angles(std::initializer_list<float> values) {
  std::string out;
  char buf[32];
  for (float v : values) {
    std::snprintf(buf, sizeof buf, "%g", double(v));
    out += (out.empty() ? "" : ",") + std::string(buf);
  }
  return out;
}

std::string presetNames() {
  std::string names;
  for (const ViewPreset& p : viewPresets()) names += (names.empty() ? "" : " | ") + p.name;
  return names;
}

} // namespace

void addRenderOptions(CLI::App& app, RenderOptions& o) {
  app.add_option("--mode", o.mode,
                 "diffuse | normal | bump | parallax | steep | pom | displacement | compare (the README explains each); "
                 "a --model without --height defaults to normal")
      ->capture_default_str()
      ->each([&o](const std::string&) { o.modeGiven = true; });
  app.add_option("-o,--output", o.output, "Image to write (PNG, or any format OpenImageIO writes). Default: vkdemo-MODE.png");
  app.add_option("--size", o.size, "Image size WxH")->capture_default_str();
  app.add_option("--model", o.model, "glTF 2.0 model (.gltf or .glb) to render instead of the built-in scene");
  addMaxMemoryOption(app, o.maxBytes, "a model whose loading", ": its buffers, images and what its counts declare");
  app.add_option("--height", o.heightFile,
                 "With --model: height image (SPEC.md heights, 1 = highest) in the uv space of the model's normal "
                 "texture, for bump, parallax, steep, pom and displacement; or 'auto': heights integrated from the "
                 "model's own normal map at start-up (the compute pass of `vkdemo heights`), with the relief depth "
                 "the map implies unless --height-scale is given");
  app.add_option("--environment", o.environment,
                 "Equirectangular (2:1) EXR or HDR image lighting the scene (default: a built-in sky with a sharp horizon)");
  app.add_option("--debug", o.debug,
                 "Write a measurement instead of a picture: " +
                     [] {
                       std::string all;
                       for (auto& n : debugChannelNames()) all += (all.empty() ? "" : ", ") + n;
                       return all;
                     }() +
                     ". Vectors as 0.5v+0.5, unlit, linear; 16-bit PNG or float EXR keep the precision")
      ->check(CLI::IsMember(debugChannelNames()));
  app.add_option("--tangents", o.tangents,
                 "With --model: how tangents are made where the file has none: mikktspace (what glTF asks for; "
                 "shaded with MikkTSpace's transform: the frame as interpolated) or average (the lecture notes' "
                 "method; shaded with their per-fragment Gram-Schmidt)")
      ->capture_default_str()
      ->check(CLI::IsMember({"mikktspace", "average"}));
  const ViewSettings view;
  app.add_option("--height-scale", o.reliefDepth,
                 "Relief depth D in world units, shared by every mode (built-in scene: the slab is 4 units wide and one "
                 "texture repeat covers 1 unit; default " + angles({kBuiltinReliefDepth}) +
                     ". Models: default 2% of the model's radius)")
      ->check(numberIn({0, 1e6}))
      ->each([&o](const std::string&) { o.heightScaleGiven = true; });
  app.add_option("--light", o.light,
                 "Light direction AZ,EL in degrees (default " + angles({view.light.x, view.light.y}) +
                     " on the built-in scene, " + angles({kModelLight.x, kModelLight.y}) + " with --model)")
      ->delimiter(',')
      ->expected(2)
      ->check(numberIn({.what = "azimuth"}, 0))
      ->check(numberIn({.lo = -90, .hi = 90, .what = "elevation"}, 1));
  app.add_option("--camera", o.camera,
                 "Camera AZ,EL[,DIST]: degrees around and above the target, distance in world units. Azimuth 0, "
                 "elevation 0 looks from +Z toward -Z (glTF's front view). Default " +
                     angles({view.camera.x, view.camera.y, view.camera.z}) +
                     " on the built-in scene; 0,0 framing the whole model with --model")
      ->delimiter(',')
      ->expected(2, 3)
      ->check(numberIn({.what = "azimuth"}, 0))
      ->check(numberIn({.lo = -90, .hi = 90, .loOpen = true, .hiOpen = true, .what = "elevation"}, 1))
      ->check(numberIn({.lo = 0, .hi = 1e7, .loOpen = true, .hiOpen = true, .what = "distance"}, 2));
  app.add_option("--preset", o.preset,
                 "Built-in scene: camera, light and relief depth together: " + presetNames() +
                     " (grazing: where each technique fails, README). --camera, --light and --height-scale "
                     "given with it override its parts")
      ->check(CLI::IsMember([] {
        std::vector<std::string> names;
        for (const ViewPreset& p : viewPresets()) names.push_back(p.name);
        return names;
      }()));
  app.add_option("--layers", o.layers, "steep/pom: MIN,MAX layers, chosen by view angle (default 8,48)")
      ->delimiter(',')
      ->expected(2)
      ->check(numberIn({.lo = 1, .hi = 256, .integer = true}));
  app.add_flag("--shadows", o.settings.shadows, "pom: self-shadowing by marching the relief toward the light");
  app.add_option("--specular-aa", o.specularAa,
                 "on | off: widen the highlight where the normal map is minified, by the spread of the normals each "
                 "mip level averages (Toksvig), so distant relief does not sparkle")
      ->capture_default_str()
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--tess-level", o.settings.tessLevel, "displacement: fixed tessellation level (default: adaptive)")
      ->check(numberIn({1, 64}));
  app.add_option("--edge-px", o.settings.edgePx, "displacement, adaptive: target edge length in pixels")
      ->capture_default_str()
      ->check(numberIn({0.5, 1000}));
  app.add_option("--texture-size", o.textureSize, "Texels per side of the built-in scene's procedural material")
      ->capture_default_str()
      ->check(numberIn({16, 8192, false, false, true}));
  app.add_flag("--no-tessellation", o.noTessellation,
               "Behave as on a device without tessellation shaders (displacement then reports it)");
  addDeviceOptions(app, o.device);
}

void resolveRenderOptions(RenderOptions& o, uint32_t& width, uint32_t& height) {
  if (o.mode != "compare") parseRenderMode(o.mode); // throws on an unknown mode
  std::smatch m;
  static const std::regex sizeRe(R"(^\s*(\d{1,6})\s*[xX]\s*(\d{1,6})\s*$)");
  if (!std::regex_match(o.size, m, sizeRe)) throw UsageError("--size " + o.size + ": expected WxH, e.g. 1280x720");
  width = uint32_t(std::stoul(m[1]));
  height = uint32_t(std::stoul(m[2]));
  if (width == 0 || height == 0) throw UsageError("--size " + o.size + ": width and height must be at least 1");
  if (o.mode == "compare" && (width < 2 || height < 2))
    throw UsageError("--size " + o.size + ": compare needs at least 2x2");
  if (!o.preset.empty()) {
    if (!o.model.empty())
      throw UsageError("--preset " + o.preset + ": only for the built-in scene (a model is framed by its bounds)");
    // The preset first, so that the options given with it override its parts.
    const ViewPreset& p = viewPreset(o.preset);
    o.settings.view.camera = p.camera;
    o.settings.view.light = p.light;
    if (!o.heightScaleGiven) o.reliefDepth = p.reliefDepth;
  }
  // Each number was range-checked as it was parsed (addRenderOptions).
  if (!o.light.empty()) o.settings.view.light = {o.light[0], o.light[1]};
  if (!o.camera.empty()) {
    if (o.camera.size() < 2) throw UsageError("--camera: expected AZ,EL or AZ,EL,DIST");
    // The built-in scene is a few units across: its distance stays within (0.1, 100).
    if (o.camera.size() == 3 && o.model.empty() && !(o.camera[2] > 0.1f && o.camera[2] < 100.0f))
      throw UsageError("--camera: distance must be within (0.1, 100) world units on the built-in scene, not " +
                       std::to_string(o.camera[2]));
    o.settings.view.camera.x = o.camera[0];
    o.settings.view.camera.y = o.camera[1];
    if (o.camera.size() == 3) o.settings.view.camera.z = o.camera[2];
  }
  if (!o.layers.empty()) {
    if (o.layers[1] < o.layers[0]) throw UsageError("--layers: need MIN <= MAX");
    o.settings.layers = {o.layers[0], o.layers[1]};
  }
  for (int c = 0; c < kDebugChannelCount; ++c)
    if (o.debug == toString(DebugChannel(c))) o.settings.debug = DebugChannel(c);
  // A normal map is right only under the transform that made it: MikkTSpace's bakers invert the
  // interpolated frame; the seed's method is shaded with its own re-orthogonalised one.
  o.settings.seedFrame = o.tangents == "average";
  o.settings.specularAntiAliasing = o.specularAa == "on";
  if (!o.heightFile.empty() && o.model.empty())
    throw UsageError("--height " + o.heightFile + ": only with --model (the built-in scene has its own heights)");
  if (!o.model.empty() && o.heightFile.empty() && !o.modeGiven) o.mode = "normal";
  if (o.output.empty()) o.output = "vkdemo-" + o.mode + ".png";
}

PreparedScene loadScene(const RenderOptions& o, bool withEnvironment) {
  SceneRequest r;
  r.model = o.model;
  r.heightFile = o.heightFile;
  r.environment = o.environment;
  r.withEnvironment = withEnvironment;
  r.tangents = o.tangents == "average" ? TangentMethod::Average : TangentMethod::MikkTSpace;
  r.textureSize = o.textureSize;
  r.maxBytes = o.maxBytes;
  r.view = o.settings.view;
  r.cameraAnglesGiven = !o.camera.empty();
  r.cameraDistanceGiven = o.camera.size() == 3;
  r.lightGiven = !o.light.empty();
  r.reliefDepth = o.reliefDepth;
  r.reliefDepthGiven = o.heightScaleGiven;
  PreparedScene p = prepareScene(r);
  if (const std::optional<GltfLoadReport>& report = p.load) {
    for (const std::string& w : report->warnings) std::fprintf(stderr, "vkdemo: warning: %s\n", w.c_str());
    std::printf("loaded %s: %zu triangles in %zu primitives, %zu materials; tangents from the file for %zu, computed (%s) "
                "for %zu, %zu vertices split; %.0f ms (parse %.0f, images %.0f, meshes %.0f, tangents %.0f)\n",
                o.model.c_str(), report->triangles, p.scene.objects.size(), p.scene.materials.size() - 1,
                report->primitivesWithTangents, o.tangents.c_str(), report->primitivesTangentsComputed,
                report->verticesSplitForTangents, p.loadMs, report->parseMs, report->imagesMs, report->meshesMs,
                report->tangentsMs);
  }
  return p;
}

bool sceneHasRelief(const Scene& scene, const RenderOptions& o) { return sceneHasRelief(scene, o.heightFile == kAutoHeights); }

double autoHeights(const Context& ctx, PreparedScene& prepared, const RenderOptions& o) {
  return o.heightFile == kAutoHeights ? heightsFromNormalMaps(ctx, prepared, o.heightScaleGiven) : 0.0;
}

RenderSettings renderSettings(const RenderOptions& o, const PreparedScene& prepared) {
  RenderSettings s = o.settings;
  s.view = prepared.view;
  return s;
}

void checkReliefAvailable(const std::vector<View>& views, bool relief, const RenderOptions& o) {
  for (const View& v : views)
    if (needsHeights(v.mode) && !relief) {
      // --height auto integrates a normal texture: a material without one gives it nothing to work on.
      if (o.heightFile == kAutoHeights)
        throw std::runtime_error("--height auto: " + o.model + " has a material without a normal texture, so there are no "
                                 "heights to integrate for --mode " + o.mode + ": pass --height FILE (a height image in "
                                 "its uv space; the normals are then made from it), or use --mode diffuse");
      throw std::runtime_error("--mode " + o.mode + " needs heights, and " + o.model +
                               " has none: pass --height FILE (a height image in the uv space of its normal texture), "
                               "or use --mode normal or diffuse");
    }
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

// A debug image keeps what the shader wrote: floats in EXR/HDR, 16 bits in PNG/TIFF, else 8.
void writeMeasurement(const std::string& path, int width, int height, const std::vector<float>& rgba) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (isFloatImageFormat(path)) {
    ImageFileWriter writer(path, width, height, 3, OIIO::TypeDesc::FLOAT);
    writer.writeRows(0, height, rgba.data(), 4 * sizeof(float));
    writer.commit();
    return;
  }
  const bool deep = ext == ".png" || ext == ".tif" || ext == ".tiff";
  const float scale = deep ? 65535.0f : 255.0f;
  std::vector<uint16_t> q(rgba.size());
  for (size_t i = 0; i < rgba.size(); ++i) {
    const float v = std::isfinite(rgba[i]) ? std::clamp(rgba[i], 0.0f, 1.0f) : 0.0f;
    q[i] = uint16_t(v * scale + 0.5f);
  }
  if (deep) {
    ImageFileWriter writer(path, width, height, 3, OIIO::TypeDesc::UINT16);
    writer.writeRows(0, height, q.data(), 4 * sizeof(uint16_t));
    writer.commit();
  } else {
    std::vector<uint8_t> b(q.begin(), q.end());
    ImageFileWriter writer(path, width, height, 3, OIIO::TypeDesc::UINT8);
    writer.writeRows(0, height, b.data(), 4);
    writer.commit();
  }
}

} // namespace

// The device and the prefiltered environment, made on a second thread while the model loads.
struct GpuStart {
  GpuStart(const DeviceOptions& device, bool tessellation) : session(device, tessellation) {}
  GpuSession session;
  EnvironmentGpu environment; // until createFrameSetup takes it over
};

void runRender(RenderOptions o) {
  uint32_t width = 0, height = 0;
  resolveRenderOptions(o, width, height);
  checkOutputPath(o.output);
  auto start = std::chrono::steady_clock::now();
  // The device and the prefiltered environment do not depend on the model: they are made on a
  // second thread while the model loads (docs/benchmarks.md, "Loading a model: `vkdemo bench load`").
  std::future<std::unique_ptr<GpuStart>> gpuStart = std::async(
      std::launch::async, [device = o.device, tessellation = !o.noTessellation, file = o.environment] {
        auto ready = std::make_unique<GpuStart>(device, tessellation);
        createEnvironmentGpu(ready->session.ctx(), ready->environment, environmentImage(file));
        return ready;
      });
  std::unique_ptr<GpuStart> gpu;
  // The environment on every path where createFrameSetup did not take it over, also when the
  // model fails while the device is being made: before the session ends, so nothing outlives it.
  ScopeExit releaseEnvironment([&] {
    if (!gpu && gpuStart.valid()) {
      try {
        gpu = gpuStart.get();
      } catch (...) {
        return; // the device failed too: nothing was made
      }
    }
    if (gpu && gpu->environment.source.image != VK_NULL_HANDLE) destroyEnvironmentGpu(gpu->session.ctx(), gpu->environment);
  });
  PreparedScene prepared = loadScene(o, false);
  const bool relief = sceneHasRelief(prepared.scene, o);
  auto views = viewsForMode(o.mode, {width, height}, relief);
  checkReliefAvailable(views, relief, o);
  gpu = gpuStart.get();
  GpuSession& session = gpu->session;
  Context& ctx = session.ctx();
  checkSizeOnDevice(ctx, width, height);
  const double heightsMs = autoHeights(ctx, prepared, o);
  const RenderSettings settings = renderSettings(o, prepared);

  const bool debug = settings.debug != DebugChannel::None;
  Frame frame;
  double normalMs = 0.0, uploadMs = 0.0, envMs = 0.0;
  float strength = 0.0f;
  {
    FrameSetup setup;
    ScopeExit releaseSetup([&] { destroyFrameSetup(ctx, setup); });
    createFrameSetup(ctx, setup, prepared.scene, std::move(gpu->environment), prepared.reliefDepth, width, height, debug);
    frame = renderFrame(ctx, setup, views, settings);
    const SceneGpu& sg = setup.scene;
    normalMs = sg.normalMapMs;
    uploadMs = sg.uploadMs;
    envMs = sg.environment.uploadMs + sg.environment.prefilterMs;
    strength = sg.normalStrength;
  }
  session.finish();

  if (debug) {
    writeMeasurement(o.output, int(width), int(height), frame.values);
  } else {
    if (o.mode == "compare") drawLabels(frame.rgba, int(width), int(height), views);
    encodeRgba8(o.output, int(width), int(height), frame.rgba.data())->commit();
  }
  double wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  std::printf("wrote %s (%ux%u, mode %s%s%s, relief depth %g", std::filesystem::absolute(o.output).string().c_str(), width,
              height, o.mode.c_str(), debug ? ", debug " : "", debug ? o.debug.c_str() : "", prepared.reliefDepth);
  if (strength > 0.0f) std::printf(", normal map strength %.1f texels/unit", strength);
  std::printf(", on %s)\n", ctx.deviceName.c_str());
  std::printf("GPU time per pass: environment (upload + prefilter) %.2f ms", envMs);
  if (heightsMs > 0.0) std::printf(", heights from the normal map (compute) %.2f ms", heightsMs);
  if (normalMs > 0.0) std::printf(", normal map (compute) %.2f ms", normalMs);
  std::printf(", texture upload + mips %.2f ms", uploadMs);
  for (auto& [name, ms] : frame.passMs) std::printf(", %s %.2f ms", name.c_str(), ms);
  std::printf("; wall %.0f ms\n", wallMs);
}

} // namespace vkdemo
