#include "gpu/passes/environment.h"

#include "core/io/scope_exit.h"
#include "gpu/descriptors.h"
#include "shared.h"

#include <glm/gtc/packing.hpp>

#include <cstring>
#include <vector>

namespace vkdemo {
namespace {

constexpr uint32_t kPrefilterSamples = 96;
constexpr uint32_t kLutSamples = 256;
constexpr uint32_t kIrradianceSourceWidth = 64; // the source level the irradiance integrates over

// What the prefilter passes need only while they run.
struct PrefilterScratch {
  Buffer staging;
  DescriptorSetLayout setLayout;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline prefilter = VK_NULL_HANDLE, irradiance = VK_NULL_HANDLE, lut = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  std::vector<VkImageView> views;
  GpuTimer timer;
};

void destroyPrefilterScratch(const Context& ctx, PrefilterScratch& s) {
  destroyGpuTimer(ctx, s.timer);
  for (VkImageView v : s.views) vkDestroyImageView(ctx.device, v, nullptr);
  vkDestroyDescriptorPool(ctx.device, s.pool, nullptr);
  for (VkPipeline p : {s.prefilter, s.irradiance, s.lut}) vkDestroyPipeline(ctx.device, p, nullptr);
  vkDestroyPipelineLayout(ctx.device, s.layout, nullptr);
  destroyDescriptorSetLayout(ctx, s.setLayout);
  destroyBuffer(ctx, s.staging);
  s = {};
}

VkPipeline pipelineFor(const Context& ctx, const char* shader, VkPipelineLayout layout) {
  VkShaderModule module = loadShader(ctx, shader);
  ScopeExit release([&] { vkDestroyShaderModule(ctx.device, module, nullptr); });
  return createComputePipeline(ctx, module, layout);
}

void fill(const Context& ctx, EnvironmentGpu& env, const EnvironmentImage& image) {
  const VkImageUsageFlags sampledUsage =
      VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  const VkImageUsageFlags storageUsage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT;
  // Half floats: linear filtering, blits and storage of R16G16B16A16_SFLOAT are required of every device.
  const VkFormat format = VK_FORMAT_R16G16B16A16_SFLOAT;
  const uint32_t w = uint32_t(image.width), h = uint32_t(image.height);
  createImage(ctx, env.source, w, h, format, sampledUsage, mipLevelsFor(w, h));
  createImage(ctx, env.specular, ENV_SPECULAR_WIDTH, ENV_SPECULAR_WIDTH / 2, format, storageUsage, ENV_SPECULAR_LEVELS);
  createImage(ctx, env.irradiance, ENV_IRRADIANCE_WIDTH, ENV_IRRADIANCE_WIDTH / 2, format, storageUsage);
  createImage(ctx, env.brdfLut, BRDF_LUT_SIZE, BRDF_LUT_SIZE, format, storageUsage);

  VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sampler.magFilter = sampler.minFilter = VK_FILTER_LINEAR;
  sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  sampler.addressModeU = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sampler.maxLod = VK_LOD_CLAMP_NONE;
  VK_CHECK(vkCreateSampler(ctx.device, &sampler, nullptr, &env.equirect));
  sampler.addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sampler.maxLod = 0.0f;
  VK_CHECK(vkCreateSampler(ctx.device, &sampler, nullptr, &env.lut));

  PrefilterScratch s;
  ScopeExit releaseScratch([&] { destroyPrefilterScratch(ctx, s); });
  createBuffer(ctx, s.staging, size_t(w) * h * 8, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Upload);
  auto* half = static_cast<uint16_t*>(s.staging.mapped);
  for (size_t i = 0; i < image.rgba.size(); ++i) half[i] = uint16_t(glm::packHalf1x16(image.rgba[i]));
  flushBuffer(ctx, s.staging);

  createDescriptorSetLayout(
      ctx, s.setLayout,
      {{ENV_BINDING_SOURCE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
       {ENV_BINDING_TARGET, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr}});
  s.layout = createPipelineLayout(ctx, &s.setLayout.layout, 1, {VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(shader::EnvParams)});
  s.prefilter = pipelineFor(ctx, "env_prefilter.comp", s.layout);
  s.irradiance = pipelineFor(ctx, "env_irradiance.comp", s.layout);
  s.lut = pipelineFor(ctx, "brdf_lut.comp", s.layout);

  // One set per dispatch: each specular level, the irradiance, the table.
  s.pool = createDescriptorPool(ctx, s.setLayout, ENV_SPECULAR_LEVELS + 2);
  auto makeSet = [&](VkImageView target) {
    return allocateDescriptorSet(ctx, s.pool, s.setLayout,
                                 {{env.equirect, env.source.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
                                  {target, VK_IMAGE_LAYOUT_GENERAL}});
  };

  createGpuTimer(ctx, s.timer, 2);
  VkCommandBuffer cmd = beginOneShot(ctx);
  resetGpuTimer(cmd, s.timer);
  uint32_t upload = timePassBegin(cmd, s.timer);
  copyBufferToLevel0(cmd, s.staging, env.source);
  generateMips(cmd, env.source, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT);
  timePassEnd(cmd, s.timer, upload);

  uint32_t prefilter = timePassBegin(cmd, s.timer);
  for (Image* target : {&env.specular, &env.irradiance, &env.brdfLut})
    imageBarrier(cmd, target->image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL,
                 VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                 VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
  auto dispatch = [&](VkPipeline pipeline, VkImageView target, uint32_t tw, uint32_t th, glm::vec4 params) {
    VkDescriptorSet set = makeSet(target);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s.layout, 0, 1, &set, 0, nullptr);
    shader::EnvParams p{params};
    vkCmdPushConstants(cmd, s.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(p), &p);
    vkCmdDispatch(cmd, (tw + ENV_GROUP - 1) / ENV_GROUP, (th + ENV_GROUP - 1) / ENV_GROUP, 1);
  };
  for (uint32_t level = 0; level < ENV_SPECULAR_LEVELS; ++level) {
    s.views.push_back(createImageView(ctx, env.specular, level, 1));
    const uint32_t lw = std::max(1u, uint32_t(ENV_SPECULAR_WIDTH) >> level);
    dispatch(s.prefilter, s.views.back(), lw, std::max(1u, lw / 2),
             {float(level) / float(ENV_SPECULAR_LEVELS - 1), float(w), float(kPrefilterSamples), float(lw)});
  }
  // The irradiance integrates over the source level closest to 64 texels wide.
  uint32_t irradianceLevel = 0;
  while ((w >> irradianceLevel) > kIrradianceSourceWidth && irradianceLevel + 1 < env.source.mipLevels) ++irradianceLevel;
  dispatch(s.irradiance, env.irradiance.view, ENV_IRRADIANCE_WIDTH, ENV_IRRADIANCE_WIDTH / 2,
           {float(irradianceLevel), 0.0f, 0.0f, 0.0f});
  dispatch(s.lut, env.brdfLut.view, BRDF_LUT_SIZE, BRDF_LUT_SIZE, {0.0f, 0.0f, float(kLutSamples), 0.0f});
  const VkPipelineStageFlags2 readers =
      VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
  for (Image* target : {&env.specular, &env.irradiance, &env.brdfLut})
    imageBarrier(cmd, target->image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL,
                 VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                 VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, readers, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  timePassEnd(cmd, s.timer, prefilter);
  submitAndWait(ctx, cmd);
  auto times = readGpuTimes(ctx, s.timer);
  env.uploadMs = times[0];
  env.prefilterMs = times[1];
}

} // namespace

void createEnvironmentGpu(const Context& ctx, EnvironmentGpu& env, const EnvironmentImage& image) {
  ScopeExit onFailure([&] { destroyEnvironmentGpu(ctx, env); });
  fill(ctx, env, image);
  onFailure.dismiss();
}

void destroyEnvironmentGpu(const Context& ctx, EnvironmentGpu& env) {
  for (Image* i : {&env.source, &env.specular, &env.irradiance, &env.brdfLut}) destroyImage(ctx, *i);
  vkDestroySampler(ctx.device, env.equirect, nullptr);
  vkDestroySampler(ctx.device, env.lut, nullptr);
  env = {};
}

} // namespace vkdemo
