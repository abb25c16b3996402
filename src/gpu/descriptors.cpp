#include "gpu/descriptors.h"

#include <map>
#include <stdexcept>

namespace vkdemo {

void createDescriptorSetLayout(const Context& ctx, DescriptorSetLayout& set,
                               const std::vector<VkDescriptorSetLayoutBinding>& bindings) {
  set.bindings = bindings;
  for (const VkDescriptorSetLayoutBinding& b : set.bindings)
    if (b.descriptorCount != 1) throw std::logic_error("createDescriptorSetLayout: one descriptor a binding");
  VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  info.bindingCount = uint32_t(set.bindings.size());
  info.pBindings = set.bindings.data();
  VK_CHECK(vkCreateDescriptorSetLayout(ctx.device, &info, nullptr, &set.layout));

  std::vector<VkDescriptorUpdateTemplateEntry> entries;
  for (size_t i = 0; i < set.bindings.size(); ++i)
    entries.push_back({set.bindings[i].binding, 0, 1, set.bindings[i].descriptorType, i * sizeof(DescriptorInfo),
                       sizeof(DescriptorInfo)});
  VkDescriptorUpdateTemplateCreateInfo templateInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_UPDATE_TEMPLATE_CREATE_INFO};
  templateInfo.descriptorUpdateEntryCount = uint32_t(entries.size());
  templateInfo.pDescriptorUpdateEntries = entries.data();
  templateInfo.templateType = VK_DESCRIPTOR_UPDATE_TEMPLATE_TYPE_DESCRIPTOR_SET;
  templateInfo.descriptorSetLayout = set.layout;
  VK_CHECK(vkCreateDescriptorUpdateTemplate(ctx.device, &templateInfo, nullptr, &set.update));
}

void destroyDescriptorSetLayout(const Context& ctx, DescriptorSetLayout& set) {
  vkDestroyDescriptorUpdateTemplate(ctx.device, set.update, nullptr);
  vkDestroyDescriptorSetLayout(ctx.device, set.layout, nullptr);
  set = {};
}

VkDescriptorPool createDescriptorPool(const Context& ctx, const DescriptorSetLayout& layout, uint32_t sets, bool freeable) {
  std::map<VkDescriptorType, uint32_t> counts;
  for (const VkDescriptorSetLayoutBinding& b : layout.bindings) counts[b.descriptorType] += sets;
  std::vector<VkDescriptorPoolSize> sizes;
  for (const auto& [type, count] : counts) sizes.push_back({type, count});
  VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  info.flags = freeable ? VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT : 0;
  info.maxSets = sets;
  info.poolSizeCount = uint32_t(sizes.size());
  info.pPoolSizes = sizes.data();
  VkDescriptorPool pool;
  VK_CHECK(vkCreateDescriptorPool(ctx.device, &info, nullptr, &pool));
  return pool;
}

void writeDescriptorSet(const Context& ctx, const DescriptorSetLayout& layout, VkDescriptorSet set,
                        const std::vector<DescriptorInfo>& infos) {
  if (infos.size() != layout.bindings.size())
    throw std::logic_error("writeDescriptorSet: " + std::to_string(infos.size()) + " descriptors for " +
                           std::to_string(layout.bindings.size()) + " bindings");
  vkUpdateDescriptorSetWithTemplate(ctx.device, set, layout.update, infos.data());
}

VkDescriptorSet allocateDescriptorSet(const Context& ctx, VkDescriptorPool pool, const DescriptorSetLayout& layout) {
  VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  alloc.descriptorPool = pool;
  alloc.descriptorSetCount = 1;
  alloc.pSetLayouts = &layout.layout;
  VkDescriptorSet set;
  VK_CHECK(vkAllocateDescriptorSets(ctx.device, &alloc, &set));
  return set;
}

VkDescriptorSet allocateDescriptorSet(const Context& ctx, VkDescriptorPool pool, const DescriptorSetLayout& layout,
                                      const std::vector<DescriptorInfo>& infos) {
  VkDescriptorSet set = allocateDescriptorSet(ctx, pool, layout);
  writeDescriptorSet(ctx, layout, set, infos);
  return set;
}

} // namespace vkdemo
