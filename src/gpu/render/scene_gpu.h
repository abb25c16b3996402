// Any Scene on the GPU: meshes, textures (normal maps made from heights by the compute pass),
// samplers, materials' descriptor sets and the environment.
#pragma once
#include "core/scene/scene.h"
#include "gpu/passes/environment.h"
#include "gpu/descriptors.h"
#include "gpu/passes/normalmap_pass.h"
#include "gpu/resources.h"

#include <vector>

namespace vkdemo {

// Every stage of the scene pipelines: the tessellation stages exist only where the device has them.
VkShaderStageFlags sceneStages(const Context& ctx);

struct GpuMesh {
  Buffer vertices, indices;
  uint32_t indexCount = 0;
  glm::mat4 model{1.0f};
  int material = 0;
  float worldPerUv = 1.0f;    // in the normal texture's texture coordinates
  glm::vec3 center{0.0f};     // world-space centre of its bounds: blended meshes are sorted by it
};

struct GpuMaterial {
  VkDescriptorSet set = VK_NULL_HANDLE;
  AlphaMode alphaMode = AlphaMode::Opaque;
  bool doubleSided = false;
  bool hasHeight = false;
};

struct SceneGpu {
  std::vector<GpuMesh> meshes;
  std::vector<Image> textures;      // the scene's textures and the 1×1 defaults
  std::vector<VkSampler> samplers;  // [0]: glTF's default sampler, then the scene's
  std::vector<GpuMaterial> materials;
  Buffer materialUniforms;
  DescriptorSetLayout materialLayout;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  EnvironmentGpu environment;
  Bounds bounds;
  bool hasRelief = false;       // every drawn material has heights
  float reliefDepth = 0.0f;     // D in world units, shared by every mode (createSceneGpu, setReliefDepth)
  float normalStrength = 0.0f;  // S of normal maps made from heights (SPEC.md §1), 0 if none was made
  double normalMapMs = 0.0;     // GPU time of the compute pass that made them
  // The normal maps made from heights: which texture, from which height image, at what world
  // size per uv (setReliefDepth makes them again for a new relief depth).
  struct HeightNormals {
    int texture, image;
    float worldPerUv;
  };
  std::vector<HeightNormals> heightNormals;
  double uploadMs = 0.0;        // GPU time of texture uploads and mip generation
};

// Uploads meshes and textures, and takes over the environment (prefiltered on the GPU already,
// possibly while the scene loaded): `gpu` destroys it with the rest, on failure too. Normal maps
// of materials with `normalFromHeight` are computed from their heights by the compute shader,
// with the strength that the relief depth `reliefDepth` implies (S = D · texels / worldPerUv).
void createSceneGpu(const Context& ctx, SceneGpu& gpu, const Scene& scene, EnvironmentGpu&& environment,
                    float reliefDepth, NormalMapPass& normalPass);
void destroySceneGpu(const Context& ctx, SceneGpu& gpu);
// A new relief depth, drawn from the next frame on. Normal maps made from heights are made again
// by the compute pass with the strength it implies, into the same textures (mips included), so
// depth and strength agree: where there are any, call with no frame in flight that samples them.
void setReliefDepth(const Context& ctx, SceneGpu& gpu, const Scene& scene, float reliefDepth, NormalMapPass& normalPass);

} // namespace vkdemo
