#include "core/scene/view.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vkdemo {

glm::vec3 directionFromAngles(float azimuthDeg, float elevationDeg) {
  float az = glm::radians(azimuthDeg), el = glm::radians(elevationDeg);
  return glm::vec3(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
}

glm::vec3 cameraPosition(const ViewSettings& view) {
  return view.target + view.camera.z * directionFromAngles(view.camera.x, view.camera.y);
}

glm::mat4 viewProjection(const ViewSettings& view, float aspect) {
  glm::mat4 proj = glm::perspective(glm::radians(view.fovYDeg), aspect, view.nearPlane, view.farPlane);
  proj[1][1] *= -1.0f; // GLM's clip space has y up; Vulkan's framebuffer has y down
  return proj * glm::lookAt(cameraPosition(view), view.target, glm::vec3(0, 1, 0));
}

const std::vector<ViewPreset>& viewPresets() {
  static const std::vector<ViewPreset> presets = {
      {"default", ViewSettings{}.camera, ViewSettings{}.light, kBuiltinReliefDepth},
      // A lower camera, a light 10° up and deeper relief: the far slab is seen at grazing angles
      // (parallax smears, steep's layers show as steps), the cylinder's straight outline is POM's,
      // and the cap is seen from just above its rim, where displacement's split vertices part.
      {"grazing", {30.0f, 18.0f, 2.8f}, {-60.0f, 10.0f}, 0.08f},
  };
  return presets;
}

const ViewPreset& viewPreset(const std::string& name) {
  std::string names;
  for (const ViewPreset& p : viewPresets()) {
    if (p.name == name) return p;
    names += (names.empty() ? "" : ", ") + p.name;
  }
  throw std::runtime_error("--preset " + name + ": unknown preset (" + names + ")");
}

void frameBounds(ViewSettings& view, const glm::vec3& center, float radius, float distance) {
  const float r = radius > 0.0f ? radius : 1.0f;
  // The sphere fits the vertical field of view with a 10% margin.
  const float fit = r / std::sin(glm::radians(view.fovYDeg) * 0.5f) * 1.1f;
  const float d = distance > 0.0f ? distance : fit;
  view.target = center;
  view.camera.z = d;
  view.nearPlane = std::max(d - r * 1.5f, d * 1e-3f);
  view.farPlane = d + r * 1.5f;
}

} // namespace vkdemo
