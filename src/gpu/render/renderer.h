// The graphics pipelines of every mode (SPEC.md §5) over a scene on the GPU (scene_gpu.h), and
// the recording of views with them (record.cpp). The renderer records into colour/depth
// attachments it is given: an offscreen image (offscreen.h) or a swapchain image (the window).
#pragma once
#include "core/scene/render_mode.h"
#include "core/scene/view.h"
#include "gpu/render/scene_gpu.h"

#include <array>
#include <map>
#include <string>
#include <vector>

namespace vkdemo {

// Frames the CPU may record while the GPU still draws earlier ones (the window's two; the
// offscreen path waits for each and uses slot 0). Each has its own uniform block.
constexpr uint32_t kFramesInFlight = 2;

// Modes that read heights (the others need only what glTF gives).
bool needsHeights(RenderMode mode);

// --debug channels, in the order of DEBUG_* in shared.h.
enum class DebugChannel { None, Normal, GeometryNormal, Tangent, Bitangent, Uv, NormalTexture, Height, Handedness };
constexpr int kDebugChannelCount = 9;
const char* toString(DebugChannel channel);

// How a frame is drawn. The relief depth is the scene's (SceneGpu::reliefDepth): the normal maps
// made from heights depend on it.
struct RenderSettings {
  glm::vec2 layers{8.0f, 48.0f};    // steep / pom: min, max layers (by view angle)
  bool shadows = false;             // pom self-shadowing
  float tessLevel = 0.0f;           // displacement: fixed level, 0 = adaptive
  // Displacement, adaptive: target edge length in pixels. 3: the least at which adaptive
  // displacement is closer to level 64 than POM at the default view (docs/techniques.md).
  float edgePx = 3.0f;
  ViewSettings view;
  DebugChannel debug = DebugChannel::None;
  float lightIntensity = 3.0f;       // illuminance of the directional light (linear units)
  float environmentIntensity = 1.0f; // scales the image-based light
  // The seed's per-fragment frame (renormalised, re-orthogonalised: for `average` tangents)
  // rather than the interpolated one MikkTSpace's bakers invert (file and MikkTSpace tangents).
  bool seedFrame = false;
  bool wireframe = false; // polygon edges only, on a renderer made with wireframe pipelines
  // Roughness widened by the spread of the normals a minified normal map averages (Toksvig).
  bool specularAntiAliasing = true;
};

struct Renderer {
  DescriptorSetLayout frameLayout;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  // Per frame in flight: recording frame k writes slot k's uniforms while the GPU may still
  // read the other slot's.
  std::array<VkDescriptorSet, kFramesInFlight> frameSets{};
  std::array<Buffer, kFramesInFlight> uniforms{};
  // Pipelines per mode × cull mode × front face × blending, for the combinations the scene
  // uses. Static state rather than dynamic: lavapipe compiles a draw-time variant of a pipeline
  // whose cull mode or front face is dynamic, a long stall at the first draw of each
  // (docs/techniques.md, "Renderer choices measured on lavapipe").
  struct PipelineKey {
    RenderMode mode;
    bool doubleSided; // cull none, else back faces
    bool mirrored;    // clockwise front faces: a transform with negative determinant
    bool blended;     // alpha blending, no depth writes (on targets that can blend)
    bool wireframe;   // polygon mode line (renderers made with `wireframe`)
    auto operator<=>(const PipelineKey&) const = default;
  };
  std::map<PipelineKey, VkPipeline> pipelines;
  VkFormat colorFormat = VK_FORMAT_UNDEFINED, depthFormat = VK_FORMAT_UNDEFINED;
};

// `wireframe`: also the line pipelines RenderSettings::wireframe draws with (needs ctx.fillModeNonSolid).
void createRenderer(const Context& ctx, Renderer& renderer, const SceneGpu& scene, VkFormat colorFormat,
                    VkFormat depthFormat, bool wireframe = false);
void destroyRenderer(const Context& ctx, Renderer& renderer);

// One view: a mode drawn into a rectangle of the target.
struct View {
  RenderMode mode;
  VkRect2D rect;
};

// Throws with a clear message when a view asks for something the device or the scene lacks.
void checkModeSupported(const Context& ctx, const SceneGpu& scene, RenderMode mode);

// Records the views into colour/depth (both already in attachment layouts), one timed pass each,
// with the uniforms of frame slot `slot` (< kFramesInFlight; its previous frame must have completed).
void recordViews(VkCommandBuffer cmd, const Context& ctx, Renderer& renderer, const SceneGpu& scene,
                 const std::vector<View>& views, const RenderSettings& settings, VkImage colorImage,
                 VkImageView color, VkImage depthImage, VkImageView depth, GpuTimer& timer, uint32_t slot = 0);

// Patches per draw call for displacement at `maxLevel`: lavapipe silently drops output when one
// draw generates more than 2^16 tessellated vertices, so (patches)·(level + 1)² stays below it.
uint32_t patchesPerDraw(float maxLevel);

} // namespace vkdemo
