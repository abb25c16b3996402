#include "core/view.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

namespace vkdemo {

glm::vec3 directionFromAngles(float azimuthDeg, float elevationDeg) {
  float az = glm::radians(azimuthDeg), el = glm::radians(elevationDeg);
  return glm::vec3(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
}

glm::vec3 cameraPosition(const ViewSettings& view) {
  return view.target + view.camera.z * directionFromAngles(view.camera.x, view.camera.y);
}

glm::mat4 viewProjection(const ViewSettings& view, float aspect) {
  glm::mat4 proj = glm::perspective(glm::radians(view.fovYDeg), aspect, 0.05f, 100.0f);
  proj[1][1] *= -1.0f; // GLM's clip space has y up; Vulkan's framebuffer has y down
  return proj * glm::lookAt(cameraPosition(view), view.target, glm::vec3(0, 1, 0));
}

} // namespace vkdemo
