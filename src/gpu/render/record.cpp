#include "gpu/render/renderer.h"

#include "shared.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace vkdemo {

namespace {

// Steep, POM and their shadows divide by the view (or light) direction's cosine to the normal;
// clamping it caps a ray's texture shift at D / 0.12 (about 8 D) at grazing angles.
constexpr float kMinViewCosine = 0.12f;

// shared.h's blocks as GLSL lays them out (std140 uniforms, std430 push constants).
static_assert(offsetof(shader::FrameUniforms, reliefDepth) == 76 && offsetof(shader::FrameUniforms, minViewCosine) == 92 &&
              offsetof(shader::FrameUniforms, environmentIntensity) == 108 &&
              offsetof(shader::FrameUniforms, viewport) == 144 && sizeof(shader::FrameUniforms) == 160);
static_assert(offsetof(shader::MaterialUniforms, metallicFactor) == 28 &&
              offsetof(shader::MaterialUniforms, heightTexCoord) == 76 && sizeof(shader::MaterialUniforms) == 80);
static_assert(offsetof(shader::DrawConstants, worldPerUv) == 112 && sizeof(shader::DrawConstants) == 120);

shader::FrameUniforms frameUniforms(const RenderSettings& s, float reliefDepth, VkExtent2D viewSize, float maxLevel) {
  shader::FrameUniforms u{};
  u.viewProj = viewProjection(s.view, float(viewSize.width) / float(viewSize.height));
  u.cameraPos = cameraPosition(s.view);
  u.reliefDepth = reliefDepth;
  u.lightDir = directionFromAngles(s.view.light.x, s.view.light.y);
  u.minViewCosine = kMinViewCosine;
  u.lightIlluminance = glm::vec3(s.lightIntensity);
  u.environmentIntensity = s.environmentIntensity;
  u.minLayers = s.layers.x;
  u.maxLayers = s.layers.y;
  u.shadows = s.shadows;
  u.specularAntiAliasing = s.specularAntiAliasing;
  u.tessLevel = s.tessLevel;
  u.edgePx = s.edgePx;
  u.maxTessLevel = maxLevel;
  u.pixelSize = 2.0f * std::tan(glm::radians(s.view.fovYDeg) * 0.5f) / float(viewSize.height);
  u.viewport = glm::vec2(float(viewSize.width), float(viewSize.height));
  u.debugChannel = uint32_t(s.debug);
  u.seedFrame = s.seedFrame;
  return u;
}

} // namespace

uint32_t patchesPerDraw(float maxLevel) {
  uint32_t level = uint32_t(std::ceil(std::max(maxLevel, 1.0f)));
  return std::max<uint32_t>(1, 65535u / ((level + 1) * (level + 1)));
}

void recordViews(VkCommandBuffer cmd, const Context& ctx, Renderer& r, const SceneGpu& scene,
                 const std::vector<View>& views, const RenderSettings& settings, VkImage colorImage, VkImageView color,
                 VkImage depthImage, VkImageView depth, GpuTimer& timer, uint32_t slot) {
  if (views.empty()) return;
  if (slot >= kFramesInFlight) throw std::logic_error("recordViews: no such frame slot");
  // One uniform block serves every view: they share the camera, and their sizes differ by at
  // most a pixel (compare's odd-sized halves).
  const float maxLevel = settings.tessLevel > 0.0f
                             ? std::min(settings.tessLevel, float(ctx.properties.limits.maxTessellationGenerationLevel))
                             : float(ctx.properties.limits.maxTessellationGenerationLevel);
  RenderSettings clamped = settings;
  if (clamped.tessLevel > 0.0f) clamped.tessLevel = maxLevel;
  auto uniforms = frameUniforms(clamped, scene.reliefDepth, views[0].rect.extent, maxLevel);
  std::memcpy(r.uniforms[slot].mapped, &uniforms, sizeof(uniforms));
  flushBuffer(ctx, r.uniforms[slot]);

  // Draw order: opaque and alpha-tested meshes, then blended ones back to front by their centres.
  std::vector<size_t> opaque, blended;
  for (size_t i = 0; i < scene.meshes.size(); ++i)
    (scene.materials[size_t(scene.meshes[i].material)].alphaMode == AlphaMode::Blend ? blended : opaque).push_back(i);
  const glm::vec3 eye = cameraPosition(settings.view);
  std::stable_sort(blended.begin(), blended.end(), [&](size_t a, size_t b) {
    return glm::distance(scene.meshes[a].center, eye) > glm::distance(scene.meshes[b].center, eye);
  });

  const VkShaderStageFlags pushStages = sceneStages(ctx);
  for (size_t i = 0; i < views.size(); ++i) {
    const View& view = views[i];
    if (i > 0) {
      // The views share the attachments: order this view's writes after the previous view's.
      imageBarrier(cmd, colorImage, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                   VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                   VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                   VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT);
      const VkPipelineStageFlags2 depthStages =
          VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
      imageBarrier(cmd, depthImage, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                   VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, depthStages, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                   depthStages,
                   VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
    }
    // Each view is its own rendering instance, cleared over its own rectangle, so its timestamps
    // enclose its work: lavapipe rasterises a rendering instance's draws when the instance ends.
    uint32_t pass = timePassBegin(cmd, timer);
    VkRenderingAttachmentInfo colorAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    colorAttachment.imageView = color;
    colorAttachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    colorAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    colorAttachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    // Debug images are measurements: the background is zero, never a vector.
    if (settings.debug == DebugChannel::None) colorAttachment.clearValue.color = {{0.02f, 0.025f, 0.03f, 1.0f}};
    else colorAttachment.clearValue.color = {{0.0f, 0.0f, 0.0f, 0.0f}};
    VkRenderingAttachmentInfo depthAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depthAttachment.imageView = depth;
    depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depthAttachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    depthAttachment.clearValue.depthStencil = {1.0f, 0};
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = view.rect;
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachments = &colorAttachment;
    rendering.pDepthAttachment = &depthAttachment;
    vkCmdBeginRendering(cmd, &rendering);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.layout, 0, 1, &r.frameSets[slot], 0, nullptr);
    VkViewport vp{float(view.rect.offset.x), float(view.rect.offset.y), float(view.rect.extent.width),
                  float(view.rect.extent.height), 0.0f, 1.0f};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &view.rect);
    const bool tess = view.mode == RenderMode::Displacement;
    const uint32_t batch = tess ? 3 * patchesPerDraw(maxLevel) : UINT32_MAX;
    for (const auto* list : {&opaque, &blended}) {
      VkPipeline bound = VK_NULL_HANDLE;
      int boundMaterial = -1;
      for (size_t index : *list) {
        const GpuMesh& mesh = scene.meshes[index];
        const GpuMaterial& material = scene.materials[size_t(mesh.material)];
        const glm::mat3 m3(mesh.model);
        const float det = glm::determinant(m3);
        Renderer::PipelineKey key{view.mode, material.doubleSided, det < 0.0f, list == &blended, settings.wireframe};
        auto it = r.pipelines.find(key);
        if (it == r.pipelines.end()) {
          key.blended = false; // a target that cannot blend draws blended materials opaque
          it = r.pipelines.find(key);
        }
        if (it == r.pipelines.end()) throw std::logic_error("renderer: no pipeline for a mode the scene needs");
        if (it->second != bound) {
          vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, it->second);
          bound = it->second;
        }
        if (mesh.material != boundMaterial) {
          vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.layout, 1, 1, &material.set, 0, nullptr);
          boundMaterial = mesh.material;
        }
        shader::DrawConstants constants{};
        constants.model = mesh.model;
        const glm::mat3 normalMatrix = glm::transpose(glm::inverse(m3));
        for (int c = 0; c < 3; ++c) constants.normalMatrix[c] = glm::vec4(normalMatrix[c], 0.0f);
        constants.worldPerUv = mesh.worldPerUv;
        constants.bitangentSign = det < 0.0f ? -1.0f : 1.0f;
        vkCmdPushConstants(cmd, r.layout, pushStages, 0, sizeof(constants), &constants);
        VkDeviceSize offset = 0;
        vkCmdBindVertexBuffers(cmd, 0, 1, &mesh.vertices.buffer, &offset);
        vkCmdBindIndexBuffer(cmd, mesh.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
        for (uint32_t first = 0; first < mesh.indexCount; first += batch)
          vkCmdDrawIndexed(cmd, std::min(batch, mesh.indexCount - first), 1, first, 0, 0);
      }
    }
    vkCmdEndRendering(cmd);
    timePassEnd(cmd, timer, pass);
  }
}

} // namespace vkdemo
