#include "cli/window/viewer_controls.h"

#include "gpu/render/frame.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>

namespace vkdemo {

void orbitCamera(ViewSettings& view, float dx, float dy) {
  // Dragging right turns the scene right: the camera goes the other way round.
  view.camera.x = std::remainder(view.camera.x - dx * kOrbitDegPerPixel, 360.0f);
  // Short of the poles, where lookAt's up vector would be parallel to the view.
  view.camera.y = std::clamp(view.camera.y + dy * kOrbitDegPerPixel, -89.0f, 89.0f);
}

void panCamera(ViewSettings& view, float dx, float dy, float viewportHeight) {
  const glm::vec3 eye = cameraPosition(view);
  const glm::vec3 forward = glm::normalize(view.target - eye);
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0, 1, 0)));
  const glm::vec3 up = glm::cross(right, forward);
  // World units per pixel at the target's depth.
  const float perPixel = 2.0f * view.camera.z * std::tan(glm::radians(view.fovYDeg) * 0.5f) / viewportHeight;
  view.target += (-dx * right + dy * up) * perPixel;
}

void zoomCamera(ViewSettings& view, float steps) { view.camera.z *= std::pow(0.9f, steps); }

void fitDepthRange(ViewSettings& view, const Bounds& bounds) {
  const float r = std::max(bounds.radius(), 1e-6f);
  const float d = glm::distance(cameraPosition(view), bounds.center());
  view.nearPlane = std::max(d - r * 1.5f, std::max(d, r) * 1e-3f);
  view.farPlane = d + r * 1.5f;
}

const char* modeForKey(int digit) {
  if (digit < 1 || digit > kRenderModeCount) return nullptr;
  return toString(RenderMode(digit - 1));
}

DebugChannel nextDebugChannel(DebugChannel current) { return DebugChannel((int(current) + 1) % kDebugChannelCount); }

namespace {

// A combo box over names; true when the choice changed.
bool chooseName(const char* label, std::string& value, const std::vector<std::string>& names) {
  bool changed = false;
  if (ImGui::BeginCombo(label, value.c_str())) {
    for (const std::string& name : names) {
      if (ImGui::Selectable(name.c_str(), name == value) && name != value) {
        value = name;
        changed = true;
      }
    }
    ImGui::EndCombo();
  }
  return changed;
}

} // namespace

void drawPanel(ViewerState& s, const PanelInfo& info) {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(0.8f);
  ImGui::Begin("vkdemo", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::Text("%s, %ux%u, %s", info.device.c_str(), info.extent.width, info.extent.height, info.presentMode.c_str());
  ImGui::Text("frame %.1f ms", info.frameMs);

  std::vector<std::string> modes;
  for (int m = 0; m < kRenderModeCount; ++m) modes.push_back(toString(RenderMode(m)));
  modes.push_back("compare");
  chooseName("mode (1-7, C)", s.mode, modes);

  RenderSettings& r = s.settings;
  // Relief depth is one value: where the normal maps are made from heights, a new depth makes
  // them again (the compute pass), so it applies when the slider is let go, to both at once.
  if (!s.editingDepth) s.depth = s.reliefDepth;
  const bool moved = ImGui::SliderFloat("relief depth", &s.depth, info.depthRange[0], info.depthRange[1], "%.4f",
                                        ImGuiSliderFlags_Logarithmic);
  s.editingDepth = ImGui::IsItemActive();
  if (info.depthRemakesNormals ? ImGui::IsItemDeactivatedAfterEdit() : moved) {
    s.remakeNormals = s.remakeNormals || (info.depthRemakesNormals && s.depth != s.reliefDepth);
    s.reliefDepth = s.depth;
  }
  int layers[2] = {int(r.layers.x), int(r.layers.y)};
  if (ImGui::SliderInt2("layers (steep, pom)", layers, 1, 256)) {
    layers[1] = std::max(layers[0], layers[1]);
    r.layers = {float(layers[0]), float(layers[1])};
  }
  ImGui::Checkbox("pom self-shadowing", &r.shadows);
  if (info.tessellation) {
    ImGui::SliderFloat("tess level (0: adaptive)", &r.tessLevel, 0.0f, 64.0f, "%.0f");
    r.tessLevel = std::round(r.tessLevel);
    ImGui::SliderFloat("edge px (adaptive)", &r.edgePx, 0.5f, 64.0f, "%.1f", ImGuiSliderFlags_Logarithmic);
  }
  ImGui::SliderFloat("light azimuth", &r.view.light.x, -180.0f, 180.0f, "%.0f");
  ImGui::SliderFloat("light elevation", &r.view.light.y, -89.0f, 89.0f, "%.0f");
  ImGui::SliderFloat("light intensity", &r.lightIntensity, 0.0f, 10.0f, "%.2f");
  ImGui::SliderFloat("environment", &r.environmentIntensity, 0.0f, 4.0f, "%.2f");
  std::vector<std::string> channels;
  for (int c = 0; c < kDebugChannelCount; ++c) channels.push_back(toString(DebugChannel(c)));
  std::string channel = toString(r.debug);
  if (chooseName("debug (D)", channel, channels))
    for (int c = 0; c < kDebugChannelCount; ++c)
      if (channel == channels[size_t(c)]) r.debug = DebugChannel(c);
  if (info.wireframe) ImGui::Checkbox("wireframe (W)", &r.wireframe);
  if (info.model && chooseName("tangents", s.tangents, {"mikktspace", "average"})) s.reload = true;
  ImGui::Text("camera: azimuth %.0f, elevation %.0f, distance %.3g", r.view.camera.x, r.view.camera.y, r.view.camera.z);

  ImGui::Separator();
  ImGui::Text("GPU time per pass");
  for (const auto& [name, ms] : info.passMs) ImGui::Text("  %-14s %7.2f ms", name.c_str(), ms);
  if (!s.status.empty()) {
    ImGui::Separator();
    ImGui::TextWrapped("%s", s.status.c_str());
  }
  ImGui::TextDisabled("drag: orbit, right drag: pan, wheel: zoom, P: screenshot, H: panel, Esc: quit");
  ImGui::End();
}

void drawViewLabels(const std::vector<View>& views) {
  if (views.size() < 2) return;
  ImDrawList* draw = ImGui::GetBackgroundDrawList(); // under the panel, over the scene
  const auto labels = viewLabels(views);
  for (size_t i = 0; i < views.size(); ++i) {
    const VkRect2D& r = views[i].rect;
    const ImVec2 at(float(r.offset.x) + 6.0f, float(r.offset.y + int32_t(r.extent.height)) - 22.0f);
    const ImVec2 size = ImGui::CalcTextSize(labels[i].c_str());
    draw->AddRectFilled(ImVec2(at.x - 3, at.y - 2), ImVec2(at.x + size.x + 3, at.y + size.y + 2), IM_COL32(0, 0, 0, 140));
    draw->AddText(at, IM_COL32(255, 255, 255, 255), labels[i].c_str());
  }
}

} // namespace vkdemo
