#include "gpu/render/renderer.h"

#include "core/io/scope_exit.h"
#include "shared.h"

#include <cstddef>
#include <set>
#include <tuple>
#include <stdexcept>

namespace vkdemo {

static_assert(int(RenderMode::Diffuse) == MODE_DIFFUSE && int(RenderMode::Normal) == MODE_NORMAL &&
                  int(RenderMode::Bump) == MODE_BUMP && int(RenderMode::Parallax) == MODE_PARALLAX &&
                  int(RenderMode::Steep) == MODE_STEEP && int(RenderMode::Pom) == MODE_POM &&
                  int(RenderMode::Displacement) == MODE_DISPLACEMENT,
              "RenderMode's order is the shaders' MODE_*");
static_assert(int(DebugChannel::None) == DEBUG_NONE && int(DebugChannel::Normal) == DEBUG_NORMAL &&
                  int(DebugChannel::GeometryNormal) == DEBUG_GEOMETRY_NORMAL && int(DebugChannel::Tangent) == DEBUG_TANGENT &&
                  int(DebugChannel::Bitangent) == DEBUG_BITANGENT && int(DebugChannel::Uv) == DEBUG_UV &&
                  int(DebugChannel::NormalTexture) == DEBUG_NORMAL_TEXTURE && int(DebugChannel::Height) == DEBUG_HEIGHT &&
                  int(DebugChannel::Handedness) == DEBUG_HANDEDNESS,
              "DebugChannel's order is the shaders' DEBUG_*");

bool needsHeights(RenderMode mode) { return mode != RenderMode::Diffuse && mode != RenderMode::Normal; }

const char* toString(DebugChannel channel) {
  switch (channel) {
  case DebugChannel::None: return "none";
  case DebugChannel::Normal: return "normal";
  case DebugChannel::GeometryNormal: return "geometry-normal";
  case DebugChannel::Tangent: return "tangent";
  case DebugChannel::Bitangent: return "bitangent";
  case DebugChannel::Uv: return "uv";
  case DebugChannel::NormalTexture: return "normal-texture";
  case DebugChannel::Height: return "height";
  case DebugChannel::Handedness: return "handedness";
  }
  return "?";
}

namespace {

struct SceneShaders {
  VkShaderModule vert = VK_NULL_HANDLE, frag = VK_NULL_HANDLE, tesc = VK_NULL_HANDLE, tese = VK_NULL_HANDLE;
};

VkPipeline createScenePipeline(const Context& ctx, const Renderer& r, const SceneShaders& shaders,
                               const Renderer::PipelineKey& key) {
  const RenderMode mode = key.mode;
  const bool blended = key.blended;
  const bool tess = mode == RenderMode::Displacement;
  int32_t modeId = int32_t(mode);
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
  addStage(VK_SHADER_STAGE_VERTEX_BIT, shaders.vert, nullptr);
  if (tess) {
    addStage(VK_SHADER_STAGE_TESSELLATION_CONTROL_BIT, shaders.tesc, nullptr);
    addStage(VK_SHADER_STAGE_TESSELLATION_EVALUATION_BIT, shaders.tese, nullptr);
  }
  addStage(VK_SHADER_STAGE_FRAGMENT_BIT, shaders.frag, &spec);

  VkVertexInputBindingDescription binding{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
  VkVertexInputAttributeDescription attributes[5] = {
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
      {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
      {2, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv)},
      {3, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, tangent)},
      {4, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv1)},
  };
  VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vertexInput.vertexBindingDescriptionCount = 1;
  vertexInput.pVertexBindingDescriptions = &binding;
  vertexInput.vertexAttributeDescriptionCount = 5;
  vertexInput.pVertexAttributeDescriptions = attributes;
  VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  assembly.topology = tess ? VK_PRIMITIVE_TOPOLOGY_PATCH_LIST : VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineTessellationStateCreateInfo tessState{VK_STRUCTURE_TYPE_PIPELINE_TESSELLATION_STATE_CREATE_INFO};
  tessState.patchControlPoints = 3;
  VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  viewport.viewportCount = 1;
  viewport.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  raster.polygonMode = key.wireframe ? VK_POLYGON_MODE_LINE : VK_POLYGON_MODE_FILL;
  raster.lineWidth = 1.0f;
  raster.cullMode = key.doubleSided ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT;
  // Meshes are counter-clockwise seen from outside (glTF). The projection's y flip and Vulkan's
  // y-down framebuffer cancel, so counter-clockwise stays front-facing, unless the transform
  // mirrors (negative determinant), which reverses every winding.
  raster.frontFace = key.mirrored ? VK_FRONT_FACE_CLOCKWISE : VK_FRONT_FACE_COUNTER_CLOCKWISE;
  VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  depth.depthTestEnable = VK_TRUE;
  depth.depthWriteEnable = blended ? VK_FALSE : VK_TRUE; // blended surfaces must not hide what is behind them
  depth.depthCompareOp = VK_COMPARE_OP_LESS;
  VkPipelineColorBlendAttachmentState blendAttachment{};
  blendAttachment.colorWriteMask = 0xF;
  if (blended) {
    blendAttachment.blendEnable = VK_TRUE;
    blendAttachment.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    blendAttachment.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blendAttachment.colorBlendOp = VK_BLEND_OP_ADD;
    blendAttachment.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    blendAttachment.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blendAttachment.alphaBlendOp = VK_BLEND_OP_ADD;
  }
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
  VK_CHECK(vkCreateGraphicsPipelines(ctx.device, ctx.pipelineCache.handle, 1, &info, nullptr, &pipeline));
  return pipeline;
}

} // namespace

void createRenderer(const Context& ctx, Renderer& r, const SceneGpu& scene, VkFormat colorFormat, VkFormat depthFormat,
                    bool wireframe) {
  if (wireframe && !ctx.fillModeNonSolid) throw std::logic_error("createRenderer: wireframe needs fillModeNonSolid");
  r.colorFormat = colorFormat;
  r.depthFormat = depthFormat;
  const VkShaderStageFlags stages = sceneStages(ctx);
  const VkShaderStageFlags fragment = VK_SHADER_STAGE_FRAGMENT_BIT;
  createDescriptorSetLayout(ctx, r.frameLayout,
                            {{SCENE_BINDING_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, stages, nullptr},
                             {SCENE_BINDING_ENV_SPECULAR, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, fragment, nullptr},
                             {SCENE_BINDING_ENV_IRRADIANCE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, fragment, nullptr},
                             {SCENE_BINDING_BRDF_LUT, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, fragment, nullptr}});
  VkDescriptorSetLayout sets[2] = {r.frameLayout.layout, scene.materialLayout.layout};
  r.layout = createPipelineLayout(ctx, sets, 2, {stages, 0, sizeof(shader::DrawConstants)});
  r.pool = createDescriptorPool(ctx, r.frameLayout, kFramesInFlight);
  const EnvironmentGpu& env = scene.environment;
  for (uint32_t slot = 0; slot < kFramesInFlight; ++slot) {
    createBuffer(ctx, r.uniforms[slot], sizeof(shader::FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryUse::Upload);
    r.frameSets[slot] = allocateDescriptorSet(ctx, r.pool, r.frameLayout,
                                              {{r.uniforms[slot].buffer, 0, VK_WHOLE_SIZE},
                                               {env.equirect, env.specular.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
                                               {env.equirect, env.irradiance.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
                                               {env.lut, env.brdfLut.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}});
  }

  // Every pipeline once per run, up front: never while recording a frame. Blended pipelines only
  // where the target format can blend (debug targets draw blended materials opaque).
  const bool canBlend = formatSupports(ctx, colorFormat, VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT);
  std::set<std::tuple<bool, bool, bool>> states;
  for (const GpuMesh& mesh : scene.meshes) {
    const GpuMaterial& m = scene.materials[size_t(mesh.material)];
    states.insert({m.doubleSided, glm::determinant(glm::mat3(mesh.model)) < 0.0f, canBlend && m.alphaMode == AlphaMode::Blend});
  }
  SceneShaders shaders;
  ScopeExit release([&] {
    for (VkShaderModule m : {shaders.vert, shaders.frag, shaders.tesc, shaders.tese}) vkDestroyShaderModule(ctx.device, m, nullptr);
  });
  shaders.vert = loadShader(ctx, "scene.vert");
  shaders.frag = loadShader(ctx, "scene.frag");
  if (ctx.tessellation) {
    shaders.tesc = loadShader(ctx, "displace.tesc");
    shaders.tese = loadShader(ctx, "displace.tese");
  }
  for (int m = 0; m < kRenderModeCount; ++m) {
    if (RenderMode(m) == RenderMode::Displacement && !ctx.tessellation) continue;
    for (auto [doubleSided, mirrored, blended] : states)
      for (bool lines : {false, true}) {
        if (lines && !wireframe) continue;
        Renderer::PipelineKey key{RenderMode(m), doubleSided, mirrored, blended, lines};
        r.pipelines[key] = createScenePipeline(ctx, r, shaders, key);
      }
  }
}

void destroyRenderer(const Context& ctx, Renderer& r) {
  for (auto& [key, p] : r.pipelines) vkDestroyPipeline(ctx.device, p, nullptr);
  for (Buffer& b : r.uniforms) destroyBuffer(ctx, b);
  vkDestroyDescriptorPool(ctx.device, r.pool, nullptr);
  vkDestroyPipelineLayout(ctx.device, r.layout, nullptr);
  destroyDescriptorSetLayout(ctx, r.frameLayout);
  r = {};
}

void checkModeSupported(const Context& ctx, const SceneGpu& scene, RenderMode mode) {
  if (mode == RenderMode::Displacement && !ctx.tessellation)
    throw std::runtime_error("displacement needs tessellation shaders, which this run does not have (device '" +
                             ctx.deviceName + "' lacks the tessellationShader feature, or they were turned off); "
                             "every other mode works without them");
  if (needsHeights(mode) && !scene.hasRelief)
    throw std::runtime_error(std::string(toString(mode)) + " needs heights, and the scene has none");
}

} // namespace vkdemo
