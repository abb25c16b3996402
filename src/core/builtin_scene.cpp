#include "core/builtin_scene.h"

#include "core/shapes.h"

#include <glm/gtc/matrix_transform.hpp>

namespace vkdemo {

BuiltinScene makeBuiltinScene(int textureSize) {
  BuiltinScene scene;
  scene.tileWorldSize = 1.0f;
  scene.material = makeCobbles(textureSize);
  // 4×4 world units, 4 repeats of the texture each way; 24×24 cells give displacement patches
  // that tessellate well below the device's level limit at 1080p.
  scene.objects.push_back({makeSlab(4.0f, 4.0f, 24, 24, scene.tileWorldSize), glm::mat4(1.0f)});
  // Radius n·tile/2π with n = 3 repeats around: the side's texel footprint is exactly the slab's.
  const float radius = 3.0f * scene.tileWorldSize / 6.2831853f;
  scene.objects.push_back({makeCylinder(radius, 1.0f, 48, 8, scene.tileWorldSize),
                           glm::translate(glm::mat4(1.0f), glm::vec3(0.55f, 0.0f, -0.45f))});
  return scene;
}

} // namespace vkdemo
