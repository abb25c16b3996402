// Shared by C++ and GLSL: bindings, workgroup sizes, mode numbers and parameter blocks.
// GLSL sees it with VKDEMO_GLSL defined (cmake/Shaders.cmake passes -DVKDEMO_GLSL=1).
#ifndef VKDEMO_SHARED_H
#define VKDEMO_SHARED_H

#ifndef VKDEMO_GLSL
#include <cstdint>
#include <glm/glm.hpp>
namespace vkdemo::shader {
using uint = std::uint32_t;
using glm::vec2;
using glm::vec3;
using glm::vec4;
using glm::mat4;
#endif

// ---- normal map from a height field (normalmap.comp.glsl) ----------------------------
// One invocation walks a column of NORMALMAP_ROWS texels, keeping the rows it has read in
// registers: each new row costs one load per tap instead of one per tap per texel.
#define NORMALMAP_GROUP_X 64
#define NORMALMAP_ROWS 16

#define FILTER_CENTRAL 0
#define FILTER_CENTRAL4 1
#define FILTER_SOBEL 2
#define FILTER_SCHARR 3

#define WRAP_REPEAT 0
#define WRAP_CLAMP 1
#define WRAP_MIRROR 2

#define OUTPUT_RGBA8 0   // one uint per texel, RGBA8 packed
#define OUTPUT_RGBA16 1  // two uints per texel, RGBA16 packed
#define OUTPUT_RGBA32F 2 // four floats per texel

#define NORMALMAP_BINDING_HEIGHTS 0
#define NORMALMAP_BINDING_NORMALS 1

// Push constants. The band's height buffer holds `rows + 2*NORMALMAP_HALO` rows of `width`
// floats: the host resolves vertical edge addressing when it fills the halo rows.
#define NORMALMAP_HALO 2
struct NormalMapParams {
  uint width;
  uint rows;          // rows of output in this band
  float strength;     // S, texels per unit of height (SPEC.md §1)
  float greenSign;    // +1 OpenGL, -1 DirectX
};

#ifndef VKDEMO_GLSL
} // namespace vkdemo::shader
#endif
#endif
