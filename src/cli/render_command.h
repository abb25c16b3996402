// The default command: `vkdemo [--mode M] [--model FILE] ...` renders the built-in scene or a
// glTF model offscreen to an image.
#pragma once
#include "cli/session.h"
#include "gpu/render/renderer.h"
#include "gpu/render/scene_setup.h"

#include <CLI/CLI.hpp>

#include <string>

namespace vkdemo {

struct RenderOptions {
  std::string mode = "parallax";
  std::string output; // default: vkdemo-MODE.png in the current folder
  std::string size = "1280x720";
  std::string model;       // glTF file; empty: the built-in scene
  std::string heightFile;  // height image for the relief modes on a model
  std::string environment; // equirectangular EXR/HDR; empty: the built-in sky
  std::string debug = "none";
  std::string tangents = "mikktspace"; // for models without TANGENT
  std::string specularAa = "on";
  std::string preset;                  // a ViewPreset's name; empty: the defaults
  RenderSettings settings;
  float reliefDepth = kBuiltinReliefDepth; // --height-scale (the built-in scene's; a model's where given)
  bool heightScaleGiven = false;
  bool modeGiven = false; // a model without heights defaults to `normal`, not `parallax`
  std::vector<float> light, camera, layers;
  int textureSize = 1024;
  uint64_t maxBytes = 0; // what a model may make the loader allocate (--max-memory); 0: half of memory
  bool noTessellation = false;
  DeviceOptions device;
};

// Registers the render options on `app` (they apply when no subcommand is given).
void addRenderOptions(CLI::App& app, RenderOptions& options);
// Checks and converts the textual options into settings; throws with a one-line message.
void resolveRenderOptions(RenderOptions& options, uint32_t& width, uint32_t& height);

// The scene the (resolved) options ask for, with the environment image (--environment FILE, or
// the built-in sky) unless `withEnvironment` is false; prints the loader's warnings and what
// loading took.
PreparedScene loadScene(const RenderOptions& options, bool withEnvironment = true);
// Whether every drawn material has heights (given, or to come from --height auto).
bool sceneHasRelief(const Scene& scene, const RenderOptions& options);
// Throws the command line's message when a view of the mode needs heights the scene lacks.
void checkReliefAvailable(const std::vector<View>& views, bool relief, const RenderOptions& options);
// --height auto: heights from the normal maps (heightsFromNormalMaps), a depth of their own
// unless --height-scale was given. Returns the GPU time of the solves.
double autoHeights(const Context& ctx, PreparedScene& prepared, const RenderOptions& options);
// The options' settings with the view the scene was prepared with (its relief depth: prepared.reliefDepth).
RenderSettings renderSettings(const RenderOptions& options, const PreparedScene& prepared);

void runRender(RenderOptions options);

} // namespace vkdemo
