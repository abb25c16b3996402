// The built-in scene: a procedural cobblestone relief on a slab seen at a slant and on a
// cylinder standing on it, whose silhouette shows what parallax cannot do and displacement can.
#pragma once
#include "core/material.h"
#include "core/mesh.h"

#include <glm/glm.hpp>

#include <vector>

namespace vkdemo {

struct SceneObject {
  Mesh mesh;
  glm::mat4 model{1.0f};
};

struct BuiltinScene {
  Material material;
  std::vector<SceneObject> objects;
  float tileWorldSize = 1.0f; // world size of one texture repeat, the same on every object
};

// `textureSize`: texels per side of the material (1024 by default: detail a 1080p view resolves).
BuiltinScene makeBuiltinScene(int textureSize = 1024);

// Relief depth in world units ↔ normal-map strength in texels per unit of height (SPEC.md §1).
inline float strengthFromDepth(float depth, int textureSize, float tileWorldSize) {
  return depth * float(textureSize) / tileWorldSize;
}

} // namespace vkdemo
