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
// One invocation walks NORMALMAP_COLUMNS adjacent columns down NORMALMAP_ROWS rows, keeping
// the rows it has read in registers: each new row costs one vec4 fetch and one or two side
// taps for four texels. 8 rows × 4 columns an invocation, 128-wide groups: the fastest shape
// measured on lavapipe (docs/normal-maps.md, "The kernel's shape").
#define NORMALMAP_GROUP_X 128
#define NORMALMAP_COLUMNS 4
#define NORMALMAP_ROWS 8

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

// Texel buffers over the band's two buffers: heights as RGBA32F (four columns an element) and
// R32F; normals as RGBA32UI (four packed words an element) and R32UI.
#define NORMALMAP_BINDING_HEIGHTS4 0
#define NORMALMAP_BINDING_HEIGHTS 1
#define NORMALMAP_BINDING_NORMALS4 2
#define NORMALMAP_BINDING_NORMALS 3

// Push constants. The band's height buffer holds `rows + 2*NORMALMAP_HALO` rows of `width`
// floats: the host resolves vertical edge addressing when it fills the halo rows.
#define NORMALMAP_HALO 2
struct NormalMapParams {
  uint width;
  uint rows;          // rows of output in this band
  float strength;     // S, texels per unit of height (SPEC.md §1)
  float greenSign;    // +1 OpenGL, -1 DirectX
};

// ---- rendering (scene.*.glsl, displace.*.glsl) ------------------------------------------
// Render modes, also the MODE specialisation constant of the scene pipelines.
#define MODE_DIFFUSE 0
#define MODE_NORMAL 1
#define MODE_BUMP 2
#define MODE_PARALLAX 3
#define MODE_STEEP 4
#define MODE_POM 5
#define MODE_DISPLACEMENT 6

// Set 0: per frame. Set 1: per material.
#define SCENE_BINDING_FRAME 0
#define SCENE_BINDING_ENV_SPECULAR 1   // equirectangular radiance, mip level = roughness · (levels − 1)
#define SCENE_BINDING_ENV_IRRADIANCE 2 // equirectangular (1/π)∫L cos: Lambert's outgoing radiance per unit albedo
#define SCENE_BINDING_BRDF_LUT 3       // split-sum scale and bias by (N·V, roughness)

#define MATERIAL_BINDING_UNIFORMS 0
#define MATERIAL_BINDING_BASE_COLOR 1
#define MATERIAL_BINDING_METALLIC_ROUGHNESS 2
#define MATERIAL_BINDING_NORMAL 3
#define MATERIAL_BINDING_OCCLUSION 4
#define MATERIAL_BINDING_EMISSIVE 5
#define MATERIAL_BINDING_HEIGHT 6
#define MATERIAL_BINDING_COUNT 7

// --debug channels (FrameUniforms.debugChannel): vectors written as 0.5·v + 0.5, unlit.
#define DEBUG_NONE 0
#define DEBUG_NORMAL 1          // world-space shading normal after the normal map
#define DEBUG_GEOMETRY_NORMAL 2 // interpolated vertex normal (flipped on back faces of double-sided materials)
#define DEBUG_TANGENT 3
#define DEBUG_BITANGENT 4       // B' = w·N×T' as the shader builds it
#define DEBUG_UV 5              // texture coordinates of the normal texture's set, (s, t, 0)
#define DEBUG_NORMAL_TEXTURE 6  // the normal texel as read (after any parallax shift)
#define DEBUG_HEIGHT 7          // the height as read (after any parallax shift)
#define DEBUG_HANDEDNESS 8      // 0.5·w + 0.5: 1 for w = +1, 0 for w = −1

#define ALPHA_OPAQUE 0
#define ALPHA_MASK 1
#define ALPHA_BLEND 2

// Environment prefiltering (env_*.comp.glsl, brdf_lut.comp.glsl).
#define ENV_GROUP 8
#define ENV_SPECULAR_WIDTH 512 // level 0; each level halves
#define ENV_SPECULAR_LEVELS 6
#define ENV_IRRADIANCE_WIDTH 64
#define BRDF_LUT_SIZE 64
#define ENV_BINDING_SOURCE 0
#define ENV_BINDING_TARGET 1

struct EnvParams {
  vec4 params; // x: roughness of the level written, y: source level-0 width, z: samples, w: target width
};

// Mip generation (mips.comp.glsl).
#define MIPS_GROUP 8
#define MIPS_BINDING_SOURCE 0
#define MIPS_BINDING_TARGET 1

// Uniform blocks (std140) and push constants (std430), laid out so that C++ and GLSL agree
// without padding: each vec3 is followed by a scalar that fills its fourth slot, a vec2 starts on
// 8 bytes, flags are uints (0 or 1). gpu/render/renderer.cpp checks the offsets.
struct FrameUniforms {
  mat4 viewProj;
  vec3 cameraPos;             // world position of the eye
  float reliefDepth;          // D in world units: the surface is the mesh moved by D·(h − 1) along N
  vec3 lightDir;              // unit vector toward the light (world)
  float minViewCosine;        // the smallest view/light cosine steep, pom and shadows divide by
  vec3 lightIlluminance;      // the directional light's radiance × solid angle
  float environmentIntensity; // scales the image-based light
  float minLayers, maxLayers; // steep, pom: layers at normal and at grazing view
  uint shadows;               // pom self-shadowing
  uint specularAntiAliasing;  // roughness widened by the normal map's mean length (Toksvig)
  float tessLevel;            // displacement: fixed level, 0 = adaptive
  float edgePx;               // adaptive: target edge length in pixels
  float maxTessLevel;
  float pixelSize;            // world size of a pixel at unit distance: 2 tan(fovY/2) / view height
  vec2 viewport;              // size of the view in pixels
  uint debugChannel;          // DEBUG_*
  uint seedFrame;             // the seed's frame (renormalise, re-orthogonalise), not the interpolated one
};

struct MaterialUniforms {
  vec4 baseColorFactor;
  vec3 emissiveFactor;
  float metallicFactor;
  float roughnessFactor;
  float normalScale;
  float occlusionStrength;
  float alphaCutoff;
  uint alphaMode;   // ALPHA_*
  uint doubleSided;
  // Texture coordinate set (0 or 1) each texture reads; the height map reads the normal texture's.
  uint baseColorTexCoord, metallicRoughnessTexCoord, normalTexCoord, occlusionTexCoord;
  uint emissiveTexCoord, heightTexCoord;
};

struct DrawConstants {
  mat4 model;
  vec4 normalMatrix[3]; // columns of the inverse transpose of model's upper 3×3 (w unused)
  float worldPerUv;     // world units per unit of texture coordinate (tangent-space offsets ↔ uv offsets)
  float bitangentSign;  // sign of det(model): a mirroring transform flips the bitangent
};

#ifndef VKDEMO_GLSL
} // namespace vkdemo::shader
#endif
#endif
