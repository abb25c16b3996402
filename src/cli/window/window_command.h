// `vkdemo --window`: the offscreen command's scene, modes and options in a window (GLFW), with
// input and an overlay (Dear ImGui), drawn by the same renderer; scripted runs for the tests.
#pragma once
#include "cli/render_command.h"

#include <CLI/CLI.hpp>

#include <string>

namespace vkdemo {

struct WindowOptions {
  bool enabled = false;    // --window
  int frames = 0;          // --frames N: close after N frames (0: when the user closes it)
  std::string screenshot;  // --screenshot FILE: the last frame of a scripted run, as the window showed it
  std::vector<std::string> resizeAt; // --resize-at K WxH: resize the window before frame K
  bool noUi = false;       // --no-ui: no overlay (a screenshot then shows the scene alone)
  bool noVsync = false;    // --no-vsync: MAILBOX or IMMEDIATE presentation where offered
};

void addWindowOptions(CLI::App& app, WindowOptions& options);
// Throws with a one-line message for window options without --window.
void checkWindowOptionsUnused(const WindowOptions& options);

void runWindow(RenderOptions render, const WindowOptions& options);

} // namespace vkdemo
