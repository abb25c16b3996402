// The default command: `vkdemo [--mode M] ...` renders the built-in scene offscreen to an image.
#pragma once
#include "cli/session.h"
#include "gpu/renderer.h"

#include <CLI/CLI.hpp>

#include <string>

namespace vkdemo {

struct RenderOptions {
  std::string mode = "parallax";
  std::string output; // default: vkdemo-MODE.png in the current folder
  std::string size = "1280x720";
  RenderSettings settings;
  std::vector<float> light, camera, layers;
  int textureSize = 1024;
  bool noTessellation = false;
  DeviceOptions device;
};

// Registers the render options on `app` (they apply when no subcommand is given).
void addRenderOptions(CLI::App& app, RenderOptions& options);
// Checks and converts the textual options into settings; throws with a one-line message.
void resolveRenderOptions(RenderOptions& options, uint32_t& width, uint32_t& height);
void runRender(RenderOptions options);

} // namespace vkdemo
