// Camera and light from the command line's angles.
#pragma once

#include <glm/glm.hpp>

namespace vkdemo {

struct ViewSettings {
  glm::vec2 light{-40.0f, 35.0f};          // azimuth, elevation in degrees
  glm::vec3 camera{25.0f, 28.0f, 4.6f};    // azimuth, elevation in degrees, distance in world units
  glm::vec3 target{0.0f, 0.25f, 0.0f};
  float fovYDeg = 40.0f;
  float nearPlane = 0.05f, farPlane = 100.0f; // world units
};

// The view of a model: aimed at the centre of its bounding sphere of `radius`, from `distance`
// (≤ 0: far enough to frame the whole sphere), with near and far planes that hug the sphere
// so that a model in millimetres and one in kilometres get the same depth precision.
void frameBounds(ViewSettings& view, const glm::vec3& center, float radius, float distance);

// Unit direction for azimuth (from +Z toward +X) and elevation (above the XZ plane).
glm::vec3 directionFromAngles(float azimuthDeg, float elevationDeg);

// View-projection for Vulkan (depth 0..1, y down in the framebuffer).
glm::mat4 viewProjection(const ViewSettings& view, float aspect);
glm::vec3 cameraPosition(const ViewSettings& view);

} // namespace vkdemo
