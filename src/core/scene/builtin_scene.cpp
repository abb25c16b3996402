#include "core/scene/builtin_scene.h"

#include "core/maps/material.h"
#include "core/mesh/shapes.h"

#include <glm/gtc/matrix_transform.hpp>

namespace vkdemo {

Scene makeBuiltinScene(int textureSize) {
  Scene scene;
  scene.builtin = true;
  Material cobbles = makeCobbles(textureSize);
  SceneImage albedo;
  albedo.name = "built-in cobble albedo";
  albedo.width = albedo.height = cobbles.size;
  albedo.rgba.assign(cobbles.albedo.begin(), cobbles.albedo.end());
  SceneImage height;
  height.name = "built-in cobble heights";
  height.width = height.height = cobbles.size;
  height.grey = std::move(cobbles.height);
  scene.images = {std::move(albedo), std::move(height)};

  SceneMaterial stone;
  stone.name = "cobbles";
  stone.baseColor.image = 0;
  stone.height.image = 1;
  stone.normalFromHeight = true;
  // Dry stone: a dielectric with a broad highlight.
  stone.metallicFactor = 0.0f;
  stone.roughnessFactor = 0.55f;
  scene.materials.push_back(stone);

  // 4×4 world units, 4 repeats of the texture each way; 24×24 cells give displacement patches
  // that tessellate well below the device's level limit at 1080p.
  scene.objects.push_back({makeSlab(4.0f, 4.0f, 24, 24, kBuiltinTileWorldSize), glm::mat4(1.0f), 0, "slab"});
  // Radius n·tile/2π with n = 3 repeats around: the side's texel footprint is exactly the slab's.
  const float radius = 3.0f * kBuiltinTileWorldSize / 6.2831853f;
  scene.objects.push_back({makeCylinder(radius, 1.0f, 48, 8, kBuiltinTileWorldSize),
                           glm::translate(glm::mat4(1.0f), glm::vec3(0.55f, 0.0f, -0.45f)), 0, "cylinder"});
  return scene;
}

} // namespace vkdemo
