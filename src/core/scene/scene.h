// A scene is meshes with transforms and materials, whatever made it: the built-in cobble scene
// and every glTF model become this, and the renderer draws only this.
#pragma once
#include "core/mesh/mesh.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace vkdemo {

// Decoded pixels, row 0 at the top. Exactly one of the two pixel vectors is filled.
struct SceneImage {
  std::string name;          // for messages: file name or "image 3"
  int width = 0, height = 0;
  int bits = 8;              // 8 or 16 for `rgba`
  std::vector<uint16_t> rgba; // width*height*4 values of `bits` bits (8-bit values stored as 0..255)
  std::vector<float> grey;    // width*height floats (heights), when the image is a height field
};

enum class Wrap3D { Repeat, ClampToEdge, MirroredRepeat };
enum class TexFilter { Nearest, Linear };

// glTF sampler; the defaults are glTF's (repeat, linear, trilinear mip-mapping).
struct SceneSampler {
  Wrap3D wrapS = Wrap3D::Repeat, wrapT = Wrap3D::Repeat;
  TexFilter mag = TexFilter::Linear, min = TexFilter::Linear;
  TexFilter mipmap = TexFilter::Linear;
  bool useMipmaps = true;
  bool operator==(const SceneSampler&) const = default;
};

struct TextureRef {
  int image = -1;   // index into Scene::images, -1: none
  int sampler = -1; // index into Scene::samplers, -1: the default sampler
  int texCoord = 0; // 0 or 1
  bool present() const { return image >= 0; }
};

enum class AlphaMode { Opaque, Mask, Blend };

// glTF 2.0 metallic-roughness material, plus vkdemo's relief: a height image in the normal
// texture's uv space (SPEC.md §1 heights), `reliefDepth` world units deep.
struct SceneMaterial {
  std::string name;
  glm::vec4 baseColorFactor{1.0f};
  TextureRef baseColor;         // sRGB
  float metallicFactor = 1.0f, roughnessFactor = 1.0f;
  TextureRef metallicRoughness; // B = metalness, G = roughness (linear)
  TextureRef normal;            // linear, SPEC.md §1 encoding
  float normalScale = 1.0f;
  TextureRef occlusion;         // R
  float occlusionStrength = 1.0f;
  glm::vec3 emissiveFactor{0.0f};
  TextureRef emissive;          // sRGB
  AlphaMode alphaMode = AlphaMode::Opaque;
  float alphaCutoff = 0.5f;
  bool doubleSided = false;
  TextureRef height;            // `grey` image; -1: no relief (relief modes refuse to run)
  float heightScale = 0.0f;     // the heights' depth in model units as the file gives it; 0: not given
  // The normal map is computed from `height` by the compute pass (the built-in scene): the
  // relief depth then sets its strength, so the two never disagree.
  bool normalFromHeight = false;
};

struct SceneObject {
  Mesh mesh;
  glm::mat4 model{1.0f};
  int material = 0;
  std::string name; // "mesh 'Name' primitive 0", for messages
};

struct Bounds {
  glm::vec3 min{0.0f}, max{0.0f};
  glm::vec3 center() const { return 0.5f * (min + max); }
  float radius() const { return 0.5f * glm::length(max - min); }
};

struct Scene {
  std::vector<SceneImage> images;
  std::vector<SceneSampler> samplers;
  std::vector<SceneMaterial> materials; // never empty once built
  std::vector<SceneObject> objects;
  bool builtin = false;
};

// World-space bounds of every object's vertices.
Bounds sceneBounds(const Scene& scene);

// World units per unit of texture coordinate on `object` (√(world area / uv area) over its
// triangles, in texture coordinate set `texCoord`): turns tangent-space world offsets into uv
// offsets for parallax, and relief depth into normal-map strength. 0 when the uv area is zero.
float worldPerUv(const SceneObject& object, int texCoord);

// Relief depth in world units ↔ normal-map strength in texels per unit of height (SPEC.md §1).
inline float strengthFromDepth(float depth, int textureSize, float worldUnitsPerUv) {
  return depth * float(textureSize) / worldUnitsPerUv;
}

} // namespace vkdemo
