// Camera and light from the command line's angles.
#pragma once

#include <glm/glm.hpp>

#include <string>
#include <vector>

namespace vkdemo {

// The built-in scene's defaults, chosen by measurement (docs/techniques.md, "The default view and
// --preset grazing"): close enough and deep enough that each step of the compare figure shows
// (normal mapping against POM 22.7/255, twice the old default's 10.9), with the whole cylinder in view.
struct ViewSettings {
  glm::vec2 light{-60.0f, 25.0f};          // azimuth, elevation in degrees
  glm::vec3 camera{25.0f, 22.0f, 3.2f};    // azimuth, elevation in degrees, distance in world units
  glm::vec3 target{0.0f, 0.25f, 0.0f};
  float fovYDeg = 40.0f;
  float nearPlane = 0.05f, farPlane = 100.0f; // world units
};

// A model's light unless --light is given (its camera is framed: frameBounds): from the upper
// left, in front, where the built-in scene's is low and from the side for the relief.
inline const glm::vec2 kModelLight{-40.0f, 35.0f};

// Relief depth of the built-in scene in world units: two fifths of a cobble's width (0.125).
constexpr float kBuiltinReliefDepth = 0.05f;

// A named view of the built-in scene (`--preset`): camera, light and relief depth together;
// explicit options override each part.
struct ViewPreset {
  std::string name;
  glm::vec3 camera;
  glm::vec2 light;
  float reliefDepth;
};
// "default": the defaults above. "grazing": a low view and light where each technique's failure
// shows (docs/techniques.md, the same section).
const std::vector<ViewPreset>& viewPresets();
// Throws with the list of names when `name` is not a preset.
const ViewPreset& viewPreset(const std::string& name);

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
