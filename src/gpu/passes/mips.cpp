#include "gpu/passes/mips.h"

#include "shared.h"

#include <algorithm>
#include <array>
#include <utility>

namespace vkdemo {
namespace {

bool isSrgb(VkFormat f) { return f == VK_FORMAT_R8G8B8A8_SRGB; }

} // namespace

VkFormat mipStorageFormat(const Context& ctx, VkFormat format) {
  if (!ctx.storageWriteWithoutFormat) return VK_FORMAT_UNDEFINED;
  const VkFormat storage = isSrgb(format) ? VK_FORMAT_R8G8B8A8_UNORM : format;
  return formatSupports(ctx, storage, VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT) ? storage : VK_FORMAT_UNDEFINED;
}

VkImageCreateFlags mipImageFlags(const Context& ctx, VkFormat format) {
  // An sRGB image written through a UNORM view: its own format need not support storage.
  if (isSrgb(format) && mipStorageFormat(ctx, format) != VK_FORMAT_UNDEFINED)
    return VK_IMAGE_CREATE_MUTABLE_FORMAT_BIT | VK_IMAGE_CREATE_EXTENDED_USAGE_BIT;
  return 0;
}

VkImageUsageFlags mipImageUsage(const Context& ctx, VkFormat format) {
  return mipStorageFormat(ctx, format) != VK_FORMAT_UNDEFINED ? VK_IMAGE_USAGE_STORAGE_BIT : 0;
}

void createMipGenerator(const Context& ctx, MipGenerator& gen, uint32_t levels) {
  createDescriptorSetLayout(ctx, gen.setLayout,
                            {{MIPS_BINDING_SOURCE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
                             {MIPS_BINDING_TARGET, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr}});
  gen.layout = createPipelineLayout(ctx, &gen.setLayout.layout, 1);
  gen.module = loadShader(ctx, "mips.comp");
  // Specialisation (ENCODE_SRGB, NORMAL_MAP) per pipeline.
  const std::pair<VkPipeline*, std::array<int32_t, 2>> variants[3] = {
      {&gen.linear, {0, 0}}, {&gen.srgb, {1, 0}}, {&gen.normal, {0, 1}}};
  for (const auto& [pipeline, values] : variants) {
    VkSpecializationMapEntry entries[2] = {{0, 0, sizeof(int32_t)}, {1, sizeof(int32_t), sizeof(int32_t)}};
    VkSpecializationInfo spec{2, entries, sizeof(values), values.data()};
    *pipeline = createComputePipeline(ctx, gen.module, gen.layout, &spec);
  }
  VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sampler.maxLod = VK_LOD_CLAMP_NONE;
  VK_CHECK(vkCreateSampler(ctx.device, &sampler, nullptr, &gen.sampler));
  const uint32_t sets = std::max(levels, 1u);
  gen.views.reserve(size_t(sets) * 2);
  gen.pool = createDescriptorPool(ctx, gen.setLayout, sets);
  gen.setsLeft = sets;
}

void destroyMipGenerator(const Context& ctx, MipGenerator& gen) {
  for (VkImageView v : gen.views) vkDestroyImageView(ctx.device, v, nullptr);
  vkDestroyDescriptorPool(ctx.device, gen.pool, nullptr);
  vkDestroySampler(ctx.device, gen.sampler, nullptr);
  vkDestroyPipeline(ctx.device, gen.linear, nullptr);
  vkDestroyPipeline(ctx.device, gen.srgb, nullptr);
  vkDestroyPipeline(ctx.device, gen.normal, nullptr);
  vkDestroyShaderModule(ctx.device, gen.module, nullptr);
  vkDestroyPipelineLayout(ctx.device, gen.layout, nullptr);
  destroyDescriptorSetLayout(ctx, gen.setLayout);
  gen = {};
}

void recordMips(VkCommandBuffer cmd, const Context& ctx, MipGenerator& gen, const Image& image, VkPipelineStageFlags2 readers,
                MipContent content) {
  const VkFormat storage = mipStorageFormat(ctx, image.format);
  if (storage == VK_FORMAT_UNDEFINED || image.mipLevels - 1 > gen.setsLeft) {
    generateMips(cmd, image, readers);
    return;
  }
  // Every level GENERAL while the chain is made: level k − 1 is read while level k is written.
  imageBarrier(cmd, image.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL,
               VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
               VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, 0, 1);
  if (image.mipLevels > 1)
    imageBarrier(cmd, image.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL,
                 VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                 VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, 1, image.mipLevels - 1);
  const VkPipeline pipeline = content == MipContent::NormalMap ? gen.normal : storage != image.format ? gen.srgb : gen.linear;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
  uint32_t w = image.width, h = image.height;
  for (uint32_t level = 1; level < image.mipLevels; ++level) {
    w = std::max(1u, w / 2);
    h = std::max(1u, h / 2);
    gen.views.push_back(createImageView(ctx, image, level - 1, 1));
    const VkImageView above = gen.views.back();
    gen.views.push_back(createImageView(ctx, image, level, 1, storage));
    VkDescriptorSet set = allocateDescriptorSet(
        ctx, gen.pool, gen.setLayout,
        {{gen.sampler, above, VK_IMAGE_LAYOUT_GENERAL}, {gen.views.back(), VK_IMAGE_LAYOUT_GENERAL}});
    --gen.setsLeft;
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, gen.layout, 0, 1, &set, 0, nullptr);
    vkCmdDispatch(cmd, (w + MIPS_GROUP - 1) / MIPS_GROUP, (h + MIPS_GROUP - 1) / MIPS_GROUP, 1);
    // This level's writes land before the next level reads it.
    imageBarrier(cmd, image.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL,
                 VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                 VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, level, 1);
  }
  imageBarrier(cmd, image.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
               VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, readers, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
}

} // namespace vkdemo
