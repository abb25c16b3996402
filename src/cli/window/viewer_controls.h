// What the window's mouse, keys and overlay panel change: the camera and the render settings.
// The window (window_command.cpp) only forwards events here and draws what the settings say.
#pragma once
#include "gpu/render/renderer.h"

#include <string>
#include <utility>
#include <vector>

namespace vkdemo {

// Mouse: left drag orbits the target, right (or middle) drag pans, the wheel zooms.
// Degrees of azimuth/elevation per pixel dragged.
constexpr float kOrbitDegPerPixel = 0.3f;
void orbitCamera(ViewSettings& view, float dxPixels, float dyPixels);
// Moves the target with the cursor: a point at the target's depth stays under the cursor.
void panCamera(ViewSettings& view, float dxPixels, float dyPixels, float viewportHeightPixels);
// Each wheel step brings the camera 10% closer (negative steps: farther).
void zoomCamera(ViewSettings& view, float steps);
// Near and far planes around the scene's bounding sphere seen from where the camera now is
// (as frameBounds sets them for the first view of a model).
void fitDepthRange(ViewSettings& view, const Bounds& bounds);

struct ViewerState {
  std::string mode;           // a mode's name, or "compare"
  RenderSettings settings;
  std::string tangents;       // models: mikktspace | average
  bool showPanel = true;
  bool screenshot = false;    // save the next frame
  bool remakeNormals = false; // a new relief depth: the compute pass makes the normal maps again
  bool reload = false;        // new tangents: the model is loaded again
  std::string status;         // the last thing that did not work, shown in the panel
  float reliefDepth = 0.0f;   // the scene's, world units
  float depth = 0.0f;         // the relief depth slider's value while it is dragged
  bool editingDepth = false;
};

// What the panel shows besides the settings.
struct PanelInfo {
  std::string device;
  std::string presentMode;
  VkExtent2D extent{};
  double frameMs = 0.0;                                // CPU time between frames
  std::vector<std::pair<std::string, double>> passMs;  // GPU time of each pass of a finished frame
  bool wireframe = false;      // the renderer has line pipelines
  bool model = false;          // a glTF model (tangent methods apply)
  bool relief = false;         // the scene has heights (relief modes)
  bool depthRemakesNormals = false; // the normal maps are made from heights with the relief depth
  bool tessellation = false;
  float depthRange[2] = {1e-4f, 0.25f}; // of the relief depth slider, world units
};

// Keys 1–7: the modes in RenderMode's order; C: compare.
const char* modeForKey(int digit); // digit 1..7; nullptr otherwise
// The next --debug channel after `current` (none, normal, ..., handedness, none).
DebugChannel nextDebugChannel(DebugChannel current);

// The overlay's panel (Dear ImGui, between beginOverlayFrame and ImGui::Render).
void drawPanel(ViewerState& state, const PanelInfo& info);
// Labels of compare's views, drawn over them.
void drawViewLabels(const std::vector<View>& views);

} // namespace vkdemo
