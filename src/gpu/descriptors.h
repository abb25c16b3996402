// Descriptor sets, one way everywhere: a set layout made with the update template that writes all
// of its bindings at once from DescriptorInfo values in binding order, pools sized from the
// layout for a number of sets, and sets allocated and written in one call.
#pragma once
#include "gpu/context.h"

#include <vector>

namespace vkdemo {

// What one binding of a set refers to: an image (with its sampler for combined image samplers),
// a buffer range, or a texel buffer view.
struct DescriptorInfo {
  union {
    VkDescriptorImageInfo image;
    VkDescriptorBufferInfo buffer;
    VkBufferView texelBuffer;
  };
  DescriptorInfo(VkSampler sampler, VkImageView view, VkImageLayout layout) : image{sampler, view, layout} {}
  DescriptorInfo(VkImageView view, VkImageLayout layout) : image{VK_NULL_HANDLE, view, layout} {}
  DescriptorInfo(VkBuffer b, VkDeviceSize offset, VkDeviceSize range) : buffer{b, offset, range} {}
  explicit DescriptorInfo(VkBufferView view) : texelBuffer(view) {}
};

struct DescriptorSetLayout {
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  VkDescriptorUpdateTemplate update = VK_NULL_HANDLE;
  std::vector<VkDescriptorSetLayoutBinding> bindings; // one descriptor each
};

void createDescriptorSetLayout(const Context& ctx, DescriptorSetLayout& set,
                               const std::vector<VkDescriptorSetLayoutBinding>& bindings);
void destroyDescriptorSetLayout(const Context& ctx, DescriptorSetLayout& set);

// Room for `sets` sets of `layout`; `freeable`: sets may be freed one by one (vkFreeDescriptorSets).
VkDescriptorPool createDescriptorPool(const Context& ctx, const DescriptorSetLayout& layout, uint32_t sets,
                                      bool freeable = false);

// A set of `layout` from `pool`, with `infos[i]` written to the layout's i-th binding.
VkDescriptorSet allocateDescriptorSet(const Context& ctx, VkDescriptorPool pool, const DescriptorSetLayout& layout,
                                      const std::vector<DescriptorInfo>& infos);
// The same, unwritten: for sets whose resources are made once the set exists.
VkDescriptorSet allocateDescriptorSet(const Context& ctx, VkDescriptorPool pool, const DescriptorSetLayout& layout);
// Writes `infos[i]` to the layout's i-th binding of `set`.
void writeDescriptorSet(const Context& ctx, const DescriptorSetLayout& layout, VkDescriptorSet set,
                        const std::vector<DescriptorInfo>& infos);

} // namespace vkdemo
