// The built-in scene: a procedural cobblestone relief on a slab seen at a slant and on a
// cylinder standing on it, whose silhouette shows what parallax cannot do and displacement can.
// It is a Scene like any loaded model: one material whose normal map the compute pass makes
// from its heights.
#pragma once
#include "core/scene/scene.h"

namespace vkdemo {

// World size of one texture repeat on every built-in object.
constexpr float kBuiltinTileWorldSize = 1.0f;

// `textureSize`: texels per side of the material (1024 by default: detail a 1080p view resolves).
Scene makeBuiltinScene(int textureSize = 1024);

} // namespace vkdemo
