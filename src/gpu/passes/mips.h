// Mip chains made by a compute shader (mips.comp): each level the 2×2 mean of the level above,
// sRGB textures averaged in linear light. On lavapipe this is faster than a chain of
// vkCmdBlitImage (docs/techniques.md, "Rendering: `vkdemo --mode M`"); where a format cannot be a
// storage image, the blits remain (generateMips).
// Normal maps get a chain of their own: unit directions, and in alpha the length of the mean
// normal over each texel's footprint, for specular anti-aliasing (mips.comp explains).
#pragma once
#include "gpu/descriptors.h"
#include "gpu/resources.h"

#include <vector>

namespace vkdemo {

struct MipGenerator {
  VkShaderModule module = VK_NULL_HANDLE;
  DescriptorSetLayout setLayout;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline linear = VK_NULL_HANDLE, srgb = VK_NULL_HANDLE, normal = VK_NULL_HANDLE;
  VkSampler sampler = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  std::vector<VkImageView> views; // the per-level views recorded so far
  uint32_t setsLeft = 0;
};

// The format a storage view of `format` takes (sRGB → UNORM), or UNDEFINED when this device
// cannot write it from mips.comp: then the image needs no storage usage and gets blits.
VkFormat mipStorageFormat(const Context& ctx, VkFormat format);
// Image creation flags and extra usage an image made with compute mips needs.
VkImageCreateFlags mipImageFlags(const Context& ctx, VkFormat format);
VkImageUsageFlags mipImageUsage(const Context& ctx, VkFormat format);

// `levels`: how many levels all the images recorded with this generator will make together.
void createMipGenerator(const Context& ctx, MipGenerator& gen, uint32_t levels);
void destroyMipGenerator(const Context& ctx, MipGenerator& gen);

// What a texture's texels are: colours (or any values) are averaged; a tangent-space normal map
// (c = 0.5n + 0.5, alpha 1 at level 0) gets renormalised directions and its mean length in alpha.
enum class MipContent { Values, NormalMap };

// Level 0 of `image` is in TRANSFER_DST_OPTIMAL; fills every other level and leaves them all
// SHADER_READ_ONLY_OPTIMAL for `readers`. Keep `gen` alive until the commands completed. Where
// blits stand in (no storage format), a normal map's levels hold the plain mean: directions the
// shader renormalises, and alpha 1, so shading works and specular anti-aliasing does nothing.
void recordMips(VkCommandBuffer cmd, const Context& ctx, MipGenerator& gen, const Image& image,
                VkPipelineStageFlags2 readers, MipContent content = MipContent::Values);

} // namespace vkdemo
