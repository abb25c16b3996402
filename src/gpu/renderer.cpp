#include "gpu/renderer.h"

#include "shared.h"

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace vkdemo {
namespace {

void uploadMesh(const Context& ctx, GpuMesh& gpu, const Mesh& mesh) {
  size_t vbytes = mesh.vertices.size() * sizeof(Vertex), ibytes = mesh.indices.size() * sizeof(uint32_t);
  createBuffer(ctx, gpu.vertices, vbytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryUse::Upload);
  createBuffer(ctx, gpu.indices, ibytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, MemoryUse::Upload);
  std::memcpy(gpu.vertices.mapped, mesh.vertices.data(), vbytes);
  std::memcpy(gpu.indices.mapped, mesh.indices.data(), ibytes);
  flushBuffer(ctx, gpu.vertices);
  flushBuffer(ctx, gpu.indices);
  gpu.indexCount = static_cast<uint32_t>(mesh.indices.size());
}

// Level 0 of `image` is in TRANSFER_DST_OPTIMAL; blits each level from the one above and leaves
// every level SHADER_READ_ONLY_OPTIMAL for the fragment and tessellation stages.
void generateMips(VkCommandBuffer cmd, const Context& ctx, const Image& image) {
  const VkPipelineStageFlags2 readers =
      VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT |
      (ctx.tessellation ? VK_PIPELINE_STAGE_2_TESSELLATION_EVALUATION_SHADER_BIT : VK_PIPELINE_STAGE_2_NONE);
  int32_t w = int32_t(image.width), h = int32_t(image.height);
  for (uint32_t level = 1; level < image.mipLevels; ++level) {
    imageBarrier(cmd, image.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                 VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT, level - 1, 1);
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level - 1, 0, 1};
    blit.srcOffsets[1] = {w, h, 1};
    w = std::max(1, w / 2);
    h = std::max(1, h / 2);
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level, 0, 1};
    blit.dstOffsets[1] = {w, h, 1};
    vkCmdBlitImage(cmd, image.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, image.image,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
    imageBarrier(cmd, image.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                 VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                 readers, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, level - 1, 1);
  }
  imageBarrier(cmd, image.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
               VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
               readers, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, image.mipLevels - 1, 1);
}

void copyBufferToLevel0(VkCommandBuffer cmd, const Buffer& src, const Image& dst) {
  imageBarrier(cmd, dst.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
               VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
               VK_ACCESS_2_TRANSFER_WRITE_BIT);
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {dst.width, dst.height, 1};
  vkCmdCopyBufferToImage(cmd, src.buffer, dst.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
}

// Every stage of the scene pipelines: the tessellation stages exist only where the device has them.
VkShaderStageFlags sceneStages(const Context& ctx) {
  return VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT |
         (ctx.tessellation ? VK_SHADER_STAGE_TESSELLATION_CONTROL_BIT | VK_SHADER_STAGE_TESSELLATION_EVALUATION_BIT : 0);
}

// Steep, POM and their shadows divide by the view (or light) direction's cosine to the normal;
// clamping it caps a ray's texture shift at D / 0.12 (about 8 D) at grazing angles.
constexpr float kMinViewCosine = 0.12f;

shader::FrameUniforms frameUniforms(const RenderSettings& s, const SceneGpu& scene, VkExtent2D viewSize,
                                    float maxLevel) {
  shader::FrameUniforms u{};
  u.viewProj = viewProjection(s.view, float(viewSize.width) / float(viewSize.height));
  u.cameraPos = glm::vec4(cameraPosition(s.view), 1.0f);
  u.lightDir = glm::vec4(directionFromAngles(s.view.light.x, s.view.light.y), 0.0f);
  u.relief = glm::vec4(s.heightScale, scene.tileWorldSize, float(scene.textureSize), kMinViewCosine);
  u.layers = glm::vec4(s.layers.x, s.layers.y, s.shadows ? 1.0f : 0.0f, 0.0f);
  u.tess = glm::vec4(s.tessLevel, s.edgePx, maxLevel,
                     2.0f * std::tan(glm::radians(s.view.fovYDeg) * 0.5f) / float(viewSize.height));
  u.viewport = glm::vec4(float(viewSize.width), float(viewSize.height), 0.0f, 0.0f);
  return u;
}

} // namespace

const char* toString(RenderMode mode) {
  switch (mode) {
  case RenderMode::Diffuse: return "diffuse";
  case RenderMode::Normal: return "normal";
  case RenderMode::Bump: return "bump";
  case RenderMode::Parallax: return "parallax";
  case RenderMode::Steep: return "steep";
  case RenderMode::Pom: return "pom";
  case RenderMode::Displacement: return "displacement";
  }
  return "?";
}

uint32_t patchesPerDraw(float maxLevel) {
  uint32_t level = uint32_t(std::ceil(std::max(maxLevel, 1.0f)));
  return std::max<uint32_t>(1, 65535u / ((level + 1) * (level + 1)));
}

namespace {

// What createSceneGpu needs only while it uploads; released on every path, errors included.
struct SceneStaging {
  const Context& ctx;
  NormalMapPass& normalPass;
  Buffer albedo, height, computeIn, computeOut;
  VkDescriptorSet set = VK_NULL_HANDLE;
  GpuTimer timer;
  ~SceneStaging() {
    destroyGpuTimer(ctx, timer);
    if (set) freeNormalMapSet(ctx, normalPass, set);
    for (Buffer* b : {&albedo, &height, &computeIn, &computeOut}) destroyBuffer(ctx, *b);
  }
};

// R16_UNORM keeps the heights' 16 bits, but linear filtering and blits of it are optional in
// Vulkan; R16_SFLOAT has both everywhere (and 11 bits of mantissa, enough for a fallback).
VkFormat heightTextureFormat(const Context& ctx) {
  const VkFormatFeatureFlags needed = VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT | VK_FORMAT_FEATURE_BLIT_SRC_BIT |
                                      VK_FORMAT_FEATURE_BLIT_DST_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
  return formatSupports(ctx, VK_FORMAT_R16_UNORM, needed) ? VK_FORMAT_R16_UNORM : VK_FORMAT_R16_SFLOAT;
}

void fillScene(const Context& ctx, SceneGpu& gpu, const BuiltinScene& scene, float heightScale, NormalMapPass& normalPass);

} // namespace

void createSceneGpu(const Context& ctx, SceneGpu& gpu, const BuiltinScene& scene, float heightScale,
                    NormalMapPass& normalPass) {
  try {
    fillScene(ctx, gpu, scene, heightScale, normalPass);
  } catch (...) {
    destroySceneGpu(ctx, gpu); // every destroy below accepts what was never created
    throw;
  }
}

namespace {

void fillScene(const Context& ctx, SceneGpu& gpu, const BuiltinScene& scene, float heightScale, NormalMapPass& normalPass) {
  const Material& mat = scene.material;
  const uint32_t size = uint32_t(mat.size);
  gpu.textureSize = mat.size;
  gpu.tileWorldSize = scene.tileWorldSize;
  gpu.normalStrength = strengthFromDepth(heightScale, mat.size, scene.tileWorldSize);
  for (const auto& object : scene.objects) {
    GpuMesh m;
    uploadMesh(ctx, m, object.mesh);
    m.model = object.model;
    gpu.meshes.push_back(m);
  }

  const uint32_t mips = mipLevelsFor(size, size);
  const VkImageUsageFlags usage =
      VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  createImage(ctx, gpu.albedo, size, size, VK_FORMAT_R8G8B8A8_SRGB, usage, mips);
  const VkFormat heightFormat = heightTextureFormat(ctx);
  createImage(ctx, gpu.height, size, size, heightFormat, usage, mips);
  createImage(ctx, gpu.normal, size, size, VK_FORMAT_R8G8B8A8_UNORM, usage, mips);

  // Staging: albedo bytes, 16-bit heights for sampling, float heights (with halo) for the compute pass.
  const size_t texels = size_t(size) * size;
  SceneStaging stage{ctx, normalPass};
  createBuffer(ctx, stage.albedo, texels * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Upload);
  createBuffer(ctx, stage.height, texels * 2, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Upload);
  createBuffer(ctx, stage.computeIn, size_t(size) * (size + 2 * NORMALMAP_HALO) * 4, kNormalMapHeightsUsage,
               MemoryUse::Upload);
  createBuffer(ctx, stage.computeOut, texels * 4, kNormalMapNormalsUsage | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
               MemoryUse::DeviceOnly);
  std::memcpy(stage.albedo.mapped, mat.albedo.data(), texels * 4);
  auto* h16 = static_cast<uint16_t*>(stage.height.mapped);
  for (size_t i = 0; i < texels; ++i) {
    float h = std::clamp(mat.height[i], 0.0f, 1.0f);
    h16[i] = heightFormat == VK_FORMAT_R16_UNORM ? uint16_t(h * 65535.0f + 0.5f) : uint16_t(glm::packHalf1x16(h));
  }
  HeightField field{mat.size, mat.size, 32, mat.height};
  fillHeightBand(field, 0, mat.size, Wrap::Repeat, static_cast<float*>(stage.computeIn.mapped));
  for (Buffer* b : {&stage.albedo, &stage.height, &stage.computeIn}) flushBuffer(ctx, *b);

  NormalMapSettings settings;
  settings.strength = gpu.normalStrength;
  settings.filter = GradientFilter::Central4; // float heights: the most accurate kernel
  settings.wrap = Wrap::Repeat;               // the material tiles
  stage.set = allocateNormalMapSet(ctx, normalPass, stage.computeIn, stage.computeOut);

  GpuTimer& timer = stage.timer;
  createGpuTimer(ctx, timer, 2);
  VkCommandBuffer cmd = beginOneShot(ctx);
  resetGpuTimer(cmd, timer);
  uint32_t computePass = timePassBegin(cmd, timer);
  recordNormalMap(cmd, ctx, normalPass, stage.set, size, size, settings, Encoding::Unorm8);
  timePassEnd(cmd, timer, computePass);
  // The compute shader's writes must land before the copy into the texture reads them.
  VkBufferMemoryBarrier2 toCopy{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
  toCopy.srcStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
  toCopy.srcAccessMask = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
  toCopy.dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
  toCopy.dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
  toCopy.srcQueueFamilyIndex = toCopy.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  toCopy.buffer = stage.computeOut.buffer;
  toCopy.size = VK_WHOLE_SIZE;
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.bufferMemoryBarrierCount = 1;
  dep.pBufferMemoryBarriers = &toCopy;
  vkCmdPipelineBarrier2(cmd, &dep);

  uint32_t uploadPass = timePassBegin(cmd, timer);
  copyBufferToLevel0(cmd, stage.albedo, gpu.albedo);
  copyBufferToLevel0(cmd, stage.height, gpu.height);
  copyBufferToLevel0(cmd, stage.computeOut, gpu.normal);
  for (Image* image : {&gpu.albedo, &gpu.height, &gpu.normal}) generateMips(cmd, ctx, *image);
  timePassEnd(cmd, timer, uploadPass);
  submitAndWait(ctx, cmd);
  auto times = readGpuTimes(ctx, timer);
  gpu.normalMapMs = times[0];
  gpu.uploadMs = times[1];

  VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sampler.magFilter = sampler.minFilter = VK_FILTER_LINEAR;
  sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  sampler.maxLod = VK_LOD_CLAMP_NONE;
  // No anisotropic filtering: on lavapipe it made POM 8x slower and left speckles of wrong
  // texels on steep relief; trilinear keeps every device's images alike for the golden tests.
  VK_CHECK(vkCreateSampler(ctx.device, &sampler, nullptr, &gpu.sampler));
}

} // namespace

void destroySceneGpu(const Context& ctx, SceneGpu& gpu) {
  for (auto& m : gpu.meshes) {
    destroyBuffer(ctx, m.vertices);
    destroyBuffer(ctx, m.indices);
  }
  destroyImage(ctx, gpu.albedo);
  destroyImage(ctx, gpu.height);
  destroyImage(ctx, gpu.normal);
  vkDestroySampler(ctx.device, gpu.sampler, nullptr);
  gpu = {};
}

namespace {

struct SceneShaders {
  VkShaderModule vert = VK_NULL_HANDLE, frag = VK_NULL_HANDLE, tesc = VK_NULL_HANDLE, tese = VK_NULL_HANDLE;
};

VkPipeline createScenePipeline(const Context& ctx, const Renderer& r, const SceneShaders& shaders, RenderMode mode) {
  const bool tess = mode == RenderMode::Displacement;
  const VkShaderModule vert = shaders.vert, frag = shaders.frag, tesc = shaders.tesc, tese = shaders.tese;

  int32_t modeId = int32_t(mode); // RenderMode's order is MODE_* (shared.h)
  VkSpecializationMapEntry entry{0, 0, sizeof(int32_t)};
  VkSpecializationInfo spec{1, &entry, sizeof(modeId), &modeId};
  std::vector<VkPipelineShaderStageCreateInfo> stages;
  auto addStage = [&](VkShaderStageFlagBits stage, VkShaderModule module, const VkSpecializationInfo* s) {
    VkPipelineShaderStageCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    info.stage = stage;
    info.module = module;
    info.pName = "main";
    info.pSpecializationInfo = s;
    stages.push_back(info);
  };
  addStage(VK_SHADER_STAGE_VERTEX_BIT, vert, nullptr);
  if (tess) {
    addStage(VK_SHADER_STAGE_TESSELLATION_CONTROL_BIT, tesc, nullptr);
    addStage(VK_SHADER_STAGE_TESSELLATION_EVALUATION_BIT, tese, nullptr);
  }
  addStage(VK_SHADER_STAGE_FRAGMENT_BIT, frag, &spec);

  VkVertexInputBindingDescription binding{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
  VkVertexInputAttributeDescription attributes[4] = {
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
      {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
      {2, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv)},
      {3, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, tangent)},
  };
  VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vertexInput.vertexBindingDescriptionCount = 1;
  vertexInput.pVertexBindingDescriptions = &binding;
  vertexInput.vertexAttributeDescriptionCount = 4;
  vertexInput.pVertexAttributeDescriptions = attributes;
  VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  assembly.topology = tess ? VK_PRIMITIVE_TOPOLOGY_PATCH_LIST : VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineTessellationStateCreateInfo tessState{VK_STRUCTURE_TYPE_PIPELINE_TESSELLATION_STATE_CREATE_INFO};
  tessState.patchControlPoints = 3;
  VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  viewport.viewportCount = 1;
  viewport.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  raster.polygonMode = VK_POLYGON_MODE_FILL;
  // Meshes are counter-clockwise seen from outside (glTF). The projection's y flip and Vulkan's
  // y-down framebuffer cancel, so counter-clockwise stays front-facing.
  raster.cullMode = VK_CULL_MODE_BACK_BIT;
  raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  raster.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  depth.depthTestEnable = VK_TRUE;
  depth.depthWriteEnable = VK_TRUE;
  depth.depthCompareOp = VK_COMPARE_OP_LESS;
  VkPipelineColorBlendAttachmentState blendAttachment{};
  blendAttachment.colorWriteMask = 0xF;
  VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  blend.attachmentCount = 1;
  blend.pAttachments = &blendAttachment;
  VkDynamicState dynamics[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dynamic.dynamicStateCount = 2;
  dynamic.pDynamicStates = dynamics;
  VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
  rendering.colorAttachmentCount = 1;
  rendering.pColorAttachmentFormats = &r.colorFormat;
  rendering.depthAttachmentFormat = r.depthFormat;

  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rendering};
  info.stageCount = uint32_t(stages.size());
  info.pStages = stages.data();
  info.pVertexInputState = &vertexInput;
  info.pInputAssemblyState = &assembly;
  info.pTessellationState = tess ? &tessState : nullptr;
  info.pViewportState = &viewport;
  info.pRasterizationState = &raster;
  info.pMultisampleState = &multisample;
  info.pDepthStencilState = &depth;
  info.pColorBlendState = &blend;
  info.pDynamicState = &dynamic;
  info.layout = r.layout;
  VkPipeline pipeline;
  VK_CHECK(vkCreateGraphicsPipelines(ctx.device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline));
  return pipeline;
}

} // namespace

void createRenderer(const Context& ctx, Renderer& r, const SceneGpu& scene, VkFormat colorFormat, VkFormat depthFormat) {
  r.colorFormat = colorFormat;
  r.depthFormat = depthFormat;
  const VkShaderStageFlags stages = sceneStages(ctx);
  VkDescriptorSetLayoutBinding bindings[4] = {
      {SCENE_BINDING_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, stages, nullptr},
      {SCENE_BINDING_ALBEDO, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stages, nullptr},
      {SCENE_BINDING_NORMALS, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stages, nullptr},
      {SCENE_BINDING_HEIGHTS, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stages, nullptr},
  };
  createPipelineLayout(ctx, bindings, 4, {stages, 0, sizeof(shader::DrawConstants)}, r.setLayout, r.layout);

  VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1}, {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 3}};
  VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  poolInfo.maxSets = 1;
  poolInfo.poolSizeCount = 2;
  poolInfo.pPoolSizes = sizes;
  VK_CHECK(vkCreateDescriptorPool(ctx.device, &poolInfo, nullptr, &r.pool));
  VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  alloc.descriptorPool = r.pool;
  alloc.descriptorSetCount = 1;
  alloc.pSetLayouts = &r.setLayout;
  VK_CHECK(vkAllocateDescriptorSets(ctx.device, &alloc, &r.set));

  createBuffer(ctx, r.uniforms, sizeof(shader::FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryUse::Upload);
  VkDescriptorBufferInfo ubo{r.uniforms.buffer, 0, VK_WHOLE_SIZE};
  VkDescriptorImageInfo images[3] = {
      {scene.sampler, scene.albedo.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
      {scene.sampler, scene.normal.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
      {scene.sampler, scene.height.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
  };
  VkWriteDescriptorSet writes[4]{};
  for (int i = 0; i < 4; ++i) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = r.set;
    writes[i].dstBinding = bindings[i].binding;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = bindings[i].descriptorType;
    if (i == 0) writes[i].pBufferInfo = &ubo;
    else writes[i].pImageInfo = &images[i - 1];
  }
  vkUpdateDescriptorSets(ctx.device, 4, writes, 0, nullptr);

  // Every pipeline once per run, up front: never while recording a frame.
  SceneShaders shaders;
  try {
    shaders.vert = loadShader(ctx, "scene.vert");
    shaders.frag = loadShader(ctx, "scene.frag");
    if (ctx.tessellation) {
      shaders.tesc = loadShader(ctx, "displace.tesc");
      shaders.tese = loadShader(ctx, "displace.tese");
    }
    for (int m = 0; m < kRenderModeCount; ++m) {
      if (RenderMode(m) == RenderMode::Displacement && !ctx.tessellation) continue;
      r.pipelines[m] = createScenePipeline(ctx, r, shaders, RenderMode(m));
    }
  } catch (...) {
    for (VkShaderModule m : {shaders.vert, shaders.frag, shaders.tesc, shaders.tese}) vkDestroyShaderModule(ctx.device, m, nullptr);
    throw;
  }
  for (VkShaderModule m : {shaders.vert, shaders.frag, shaders.tesc, shaders.tese}) vkDestroyShaderModule(ctx.device, m, nullptr);
}

void destroyRenderer(const Context& ctx, Renderer& r) {
  for (VkPipeline p : r.pipelines)
    if (p) vkDestroyPipeline(ctx.device, p, nullptr);
  destroyBuffer(ctx, r.uniforms);
  vkDestroyDescriptorPool(ctx.device, r.pool, nullptr);
  vkDestroyPipelineLayout(ctx.device, r.layout, nullptr);
  vkDestroyDescriptorSetLayout(ctx.device, r.setLayout, nullptr);
  r = {};
}

void checkModeSupported(const Context& ctx, RenderMode mode) {
  if (mode == RenderMode::Displacement && !ctx.tessellation)
    throw std::runtime_error("--mode displacement needs tessellation shaders, which this run does not have (device '" +
                             ctx.deviceName + "' lacks the tessellationShader feature, or --no-tessellation was given); "
                             "every other mode works without them");
}

void recordViews(VkCommandBuffer cmd, const Context& ctx, Renderer& r, const SceneGpu& scene,
                 const std::vector<View>& views, const RenderSettings& settings, VkImage colorImage, VkImageView color,
                 VkImage depthImage, VkImageView depth, GpuTimer& timer) {
  if (views.empty()) return;
  // One uniform block serves every view: they share the camera, and their sizes differ by at
  // most a pixel (compare's odd-sized halves).
  const float maxLevel = settings.tessLevel > 0.0f
                             ? std::min(settings.tessLevel, float(ctx.properties.limits.maxTessellationGenerationLevel))
                             : float(ctx.properties.limits.maxTessellationGenerationLevel);
  RenderSettings clamped = settings;
  if (clamped.tessLevel > 0.0f) clamped.tessLevel = maxLevel;
  auto uniforms = frameUniforms(clamped, scene, views[0].rect.extent, maxLevel);
  std::memcpy(r.uniforms.mapped, &uniforms, sizeof(uniforms));
  flushBuffer(ctx, r.uniforms);

  const VkShaderStageFlags pushStages = sceneStages(ctx);
  for (size_t i = 0; i < views.size(); ++i) {
    const View& view = views[i];
    if (i > 0) {
      // The views share the attachments: order this view's writes after the previous view's.
      imageBarrier(cmd, colorImage, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                   VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                   VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                   VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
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
    colorAttachment.clearValue.color = {{0.02f, 0.025f, 0.03f, 1.0f}};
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
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.layout, 0, 1, &r.set, 0, nullptr);
    VkViewport vp{float(view.rect.offset.x), float(view.rect.offset.y), float(view.rect.extent.width),
                  float(view.rect.extent.height), 0.0f, 1.0f};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &view.rect);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.pipelines[int(view.mode)]);
    const bool tess = view.mode == RenderMode::Displacement;
    const uint32_t batch = tess ? 3 * patchesPerDraw(maxLevel) : UINT32_MAX;
    for (const GpuMesh& mesh : scene.meshes) {
      shader::DrawConstants constants{mesh.model};
      vkCmdPushConstants(cmd, r.layout, pushStages, 0, sizeof(constants), &constants);
      VkDeviceSize offset = 0;
      vkCmdBindVertexBuffers(cmd, 0, 1, &mesh.vertices.buffer, &offset);
      vkCmdBindIndexBuffer(cmd, mesh.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
      for (uint32_t first = 0; first < mesh.indexCount; first += batch)
        vkCmdDrawIndexed(cmd, std::min(batch, mesh.indexCount - first), 1, first, 0, 0);
    }
    vkCmdEndRendering(cmd);
    timePassEnd(cmd, timer, pass);
  }
}

} // namespace vkdemo
