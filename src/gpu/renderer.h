// The scene on the GPU and the graphics pipelines of every mode (SPEC.md §5). The renderer
// records into colour/depth attachments it is given, so the same code draws into an offscreen
// image (offscreen.h) or, later, a swapchain image.
#pragma once
#include "core/builtin_scene.h"
#include "core/view.h"
#include "gpu/normalmap_pass.h"
#include "gpu/resources.h"

#include <array>
#include <string>
#include <vector>

namespace vkdemo {

enum class RenderMode { Diffuse, Normal, Bump, Parallax, Steep, Pom, Displacement };
constexpr int kRenderModeCount = 7;
const char* toString(RenderMode mode);

struct RenderSettings {
  // Relief depth D in world units, shared by every mode: a fifth of a cobble's width (0.125).
  float heightScale = 0.025f;
  glm::vec2 layers{8.0f, 48.0f};    // steep / pom: min, max layers (by view angle)
  bool shadows = false;             // pom self-shadowing
  float tessLevel = 0.0f;           // displacement: fixed level, 0 = adaptive
  float edgePx = 8.0f;              // displacement, adaptive: target edge length in pixels
  ViewSettings view;
};

struct GpuMesh {
  Buffer vertices, indices;
  uint32_t indexCount = 0;
  glm::mat4 model{1.0f};
};

struct SceneGpu {
  std::vector<GpuMesh> meshes;
  Image albedo, height, normal;
  VkSampler sampler = VK_NULL_HANDLE;
  int textureSize = 0;
  float tileWorldSize = 1.0f;
  float normalStrength = 0.0f; // S the normal map was made with, from the relief depth
  double normalMapMs = 0.0;    // GPU time of the compute pass that made the normal map
  double uploadMs = 0.0;       // GPU time of texture uploads and mip generation
};

// Uploads meshes and textures; the normal map is computed from the height field by the compute
// shader (strength from the relief depth), then copied into a mip-mapped texture.
void createSceneGpu(const Context& ctx, SceneGpu& gpu, const BuiltinScene& scene, float heightScale,
                    NormalMapPass& normalPass);
void destroySceneGpu(const Context& ctx, SceneGpu& gpu);

struct Renderer {
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
  Buffer uniforms;
  std::array<VkPipeline, kRenderModeCount> pipelines{}; // displacement stays null without tessellation
  VkFormat colorFormat = VK_FORMAT_UNDEFINED, depthFormat = VK_FORMAT_UNDEFINED;
};

void createRenderer(const Context& ctx, Renderer& renderer, const SceneGpu& scene, VkFormat colorFormat,
                    VkFormat depthFormat);
void destroyRenderer(const Context& ctx, Renderer& renderer);

// One view: a mode drawn into a rectangle of the target.
struct View {
  RenderMode mode;
  VkRect2D rect;
};

// Throws with a clear message when a view asks for something the device lacks.
void checkModeSupported(const Context& ctx, RenderMode mode);

// Records the views into colour/depth (both already in attachment layouts), one timed pass each.
void recordViews(VkCommandBuffer cmd, const Context& ctx, Renderer& renderer, const SceneGpu& scene,
                 const std::vector<View>& views, const RenderSettings& settings, VkImage colorImage,
                 VkImageView color, VkImage depthImage, VkImageView depth, GpuTimer& timer);

// Patches per draw call for displacement at `maxLevel`: lavapipe silently drops output when one
// draw generates more than 2^16 tessellated vertices, so (patches)·(level + 1)² stays below it.
uint32_t patchesPerDraw(float maxLevel);

} // namespace vkdemo
