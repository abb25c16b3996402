#include "gpu/resources.h"

#include "core/io/huge_pages.h"
#include "gpu/embedded_shaders.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace vkdemo {
namespace {

uint32_t findMemoryType(const Context& ctx, uint32_t typeBits, VkMemoryPropertyFlags required,
                        VkMemoryPropertyFlags preferred) {
  const auto& mp = ctx.memoryProperties;
  for (VkMemoryPropertyFlags want : {required | preferred, required}) {
    for (uint32_t i = 0; i < mp.memoryTypeCount; ++i)
      if ((typeBits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want) return i;
  }
  throw std::runtime_error("no Vulkan memory type with the needed properties");
}

VkDeviceMemory allocate(const Context& ctx, VkMemoryRequirements req, VkMemoryPropertyFlags required,
                        VkMemoryPropertyFlags preferred, VkMemoryPropertyFlags* flags = nullptr) {
  VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  info.allocationSize = req.size;
  info.memoryTypeIndex = findMemoryType(ctx, req.memoryTypeBits, required, preferred);
  if (flags) *flags = ctx.memoryProperties.memoryTypes[info.memoryTypeIndex].propertyFlags;
  VkDeviceMemory memory;
  VK_CHECK(vkAllocateMemory(ctx.device, &info, nullptr, &memory));
  return memory;
}

} // namespace

void createBuffer(const Context& ctx, Buffer& buffer, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use) {
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = size;
  info.usage = usage;
  VK_CHECK(vkCreateBuffer(ctx.device, &info, nullptr, &buffer.buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(ctx.device, buffer.buffer, &req);
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (use) {
  case MemoryUse::DeviceOnly: preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT; break;
  case MemoryUse::Upload:
    required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
    preferred = VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
    break;
  case MemoryUse::Readback:
    required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
    preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    break;
  }
  buffer.memory = allocate(ctx, req, required, preferred, &buffer.memoryFlags);
  buffer.size = size;
  VK_CHECK(vkBindBufferMemory(ctx.device, buffer.buffer, buffer.memory, 0));
  if (use != MemoryUse::DeviceOnly) {
    VK_CHECK(vkMapMemory(ctx.device, buffer.memory, 0, VK_WHOLE_SIZE, 0, &buffer.mapped));
    // Where the mapping is ordinary host memory (lavapipe, integrated GPUs) nothing has touched
    // it yet; on a device's own memory the hint is refused.
    adviseHugePages(buffer.mapped, size_t(size));
  } else if ((buffer.memoryFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) && size >= (VkDeviceSize(4) << 20)) {
    // Device memory the host could map is host memory (lavapipe, unified memory): advised the
    // same way through a mapping made only for that.
    void* p = nullptr;
    VK_CHECK(vkMapMemory(ctx.device, buffer.memory, 0, VK_WHOLE_SIZE, 0, &p));
    adviseHugePages(p, size_t(size));
    vkUnmapMemory(ctx.device, buffer.memory);
  }
}

void destroyBuffer(const Context& ctx, Buffer& buffer) {
  if (buffer.mapped) vkUnmapMemory(ctx.device, buffer.memory);
  vkDestroyBuffer(ctx.device, buffer.buffer, nullptr);
  vkFreeMemory(ctx.device, buffer.memory, nullptr);
  buffer = {};
}

void flushBuffer(const Context& ctx, const Buffer& buffer) {
  VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  range.memory = buffer.memory;
  range.size = VK_WHOLE_SIZE;
  VK_CHECK(vkFlushMappedMemoryRanges(ctx.device, 1, &range));
}

void invalidateBuffer(const Context& ctx, const Buffer& buffer) {
  VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  range.memory = buffer.memory;
  range.size = VK_WHOLE_SIZE;
  VK_CHECK(vkInvalidateMappedMemoryRanges(ctx.device, 1, &range));
}

bool formatSupports(const Context& ctx, VkFormat format, VkFormatFeatureFlags features) {
  VkFormatProperties props;
  vkGetPhysicalDeviceFormatProperties(ctx.physicalDevice, format, &props);
  return (props.optimalTilingFeatures & features) == features;
}

uint32_t mipLevelsFor(uint32_t width, uint32_t height) {
  uint32_t levels = 1;
  for (uint32_t s = width > height ? width : height; s > 1; s >>= 1) ++levels;
  return levels;
}

void createImage(const Context& ctx, Image& image, uint32_t width, uint32_t height, VkFormat format,
                 VkImageUsageFlags usage, uint32_t mipLevels, VkImageCreateFlags flags) {
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.flags = flags;
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = format;
  info.extent = {width, height, 1};
  info.mipLevels = mipLevels;
  info.arrayLayers = 1;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VK_CHECK(vkCreateImage(ctx.device, &info, nullptr, &image.image));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(ctx.device, image.image, &req);
  image.memory = allocate(ctx, req, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  VK_CHECK(vkBindImageMemory(ctx.device, image.image, image.memory, 0));
  bool depth = format == VK_FORMAT_D32_SFLOAT || format == VK_FORMAT_X8_D24_UNORM_PACK32;
  VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  view.image = image.image;
  view.viewType = VK_IMAGE_VIEW_TYPE_2D;
  view.format = format;
  view.subresourceRange = {static_cast<VkImageAspectFlags>(depth ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT),
                           0, mipLevels, 0, 1};
  // A mutable sRGB image written through UNORM storage views: its own views only sample.
  VkImageViewUsageCreateInfo viewUsage{VK_STRUCTURE_TYPE_IMAGE_VIEW_USAGE_CREATE_INFO};
  viewUsage.usage = usage & ~VkImageUsageFlags(VK_IMAGE_USAGE_STORAGE_BIT);
  if ((usage & VK_IMAGE_USAGE_STORAGE_BIT) && !formatSupports(ctx, format, VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT))
    view.pNext = &viewUsage;
  VK_CHECK(vkCreateImageView(ctx.device, &view, nullptr, &image.view));
  image.usage = usage;
  image.format = format;
  image.width = width;
  image.height = height;
  image.mipLevels = mipLevels;
}

void destroyImage(const Context& ctx, Image& image) {
  vkDestroyImageView(ctx.device, image.view, nullptr);
  vkDestroyImage(ctx.device, image.image, nullptr);
  vkFreeMemory(ctx.device, image.memory, nullptr);
  image = {};
}

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage,
                  VkAccessFlags2 dstAccess, uint32_t baseMip, uint32_t mipCount) {
  VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  b.srcStageMask = srcStage;
  b.srcAccessMask = srcAccess;
  b.dstStageMask = dstStage;
  b.dstAccessMask = dstAccess;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {aspect, baseMip, mipCount, 0, 1};
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.imageMemoryBarrierCount = 1;
  dep.pImageMemoryBarriers = &b;
  vkCmdPipelineBarrier2(cmd, &dep);
}

void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
  VkMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
  barrier.srcStageMask = srcStage;
  barrier.srcAccessMask = srcAccess;
  barrier.dstStageMask = dstStage;
  barrier.dstAccessMask = dstAccess;
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.memoryBarrierCount = 1;
  dep.pMemoryBarriers = &barrier;
  vkCmdPipelineBarrier2(cmd, &dep);
}

VkCommandBuffer beginOneShot(const Context& ctx) {
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = ctx.commandPool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cmd;
  VK_CHECK(vkAllocateCommandBuffers(ctx.device, &alloc, &cmd));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(cmd, &begin));
  return cmd;
}

void submitAndWait(const Context& ctx, VkCommandBuffer cmd) {
  VK_CHECK(vkEndCommandBuffer(cmd));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  VkResult r = vkResetFences(ctx.device, 1, &ctx.oneShotFence);
  if (r >= 0) r = vkQueueSubmit(ctx.queue, 1, &submit, ctx.oneShotFence);
  if (r >= 0) r = vkWaitForFences(ctx.device, 1, &ctx.oneShotFence, VK_TRUE, UINT64_MAX);
  vkFreeCommandBuffers(ctx.device, ctx.commandPool, 1, &cmd);
  VK_CHECK(r);
}

void createGpuTimer(const Context& ctx, GpuTimer& timer, uint32_t maxPasses) {
  timer.enabled = ctx.timestamps;
  timer.capacity = maxPasses;
  timer.periodNs = ctx.properties.limits.timestampPeriod;
  if (!timer.enabled) return;
  VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  info.queryType = VK_QUERY_TYPE_TIMESTAMP;
  info.queryCount = 2 * maxPasses;
  VK_CHECK(vkCreateQueryPool(ctx.device, &info, nullptr, &timer.pool));
}

void destroyGpuTimer(const Context& ctx, GpuTimer& timer) {
  if (timer.pool) vkDestroyQueryPool(ctx.device, timer.pool, nullptr);
  timer = {};
}

void resetGpuTimer(VkCommandBuffer cmd, GpuTimer& timer) {
  timer.used = 0;
  if (timer.enabled) vkCmdResetQueryPool(cmd, timer.pool, 0, 2 * timer.capacity);
}

uint32_t timePassBegin(VkCommandBuffer cmd, GpuTimer& timer) {
  if (timer.used >= timer.capacity) throw std::logic_error("GpuTimer: more passes than its capacity");
  uint32_t pass = timer.used++;
  if (timer.enabled) vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_NONE, timer.pool, 2 * pass);
  return pass;
}

void timePassEnd(VkCommandBuffer cmd, GpuTimer& timer, uint32_t pass) {
  if (timer.enabled) vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, timer.pool, 2 * pass + 1);
}

std::vector<double> readGpuTimes(const Context& ctx, const GpuTimer& timer) {
  std::vector<double> ms(timer.used, 0.0);
  if (!timer.enabled || timer.used == 0) return ms;
  std::vector<uint64_t> ticks(2 * timer.used);
  // No WAIT_BIT: the caller has waited for the submission, so the results are there; a read that
  // would block (a frame still in flight) is a bug, not a stall to hide.
  const VkResult r = vkGetQueryPoolResults(ctx.device, timer.pool, 0, 2 * timer.used, ticks.size() * sizeof(uint64_t),
                                           ticks.data(), sizeof(uint64_t), VK_QUERY_RESULT_64_BIT);
  VK_CHECK(r);
  if (r == VK_NOT_READY) throw std::logic_error("readGpuTimes: read before the submission that wrote them completed");
  for (uint32_t i = 0; i < timer.used; ++i)
    ms[i] = double(ticks[2 * i + 1] - ticks[2 * i]) * timer.periodNs * 1e-6;
  return ms;
}

VkPipelineLayout createPipelineLayout(const Context& ctx, const VkDescriptorSetLayout* sets, uint32_t setCount,
                                      VkPushConstantRange push) {
  VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layoutInfo.setLayoutCount = setCount;
  layoutInfo.pSetLayouts = sets;
  layoutInfo.pushConstantRangeCount = push.size > 0 ? 1 : 0;
  layoutInfo.pPushConstantRanges = &push;
  VkPipelineLayout layout;
  VK_CHECK(vkCreatePipelineLayout(ctx.device, &layoutInfo, nullptr, &layout));
  return layout;
}

VkPipeline createComputePipeline(const Context& ctx, VkShaderModule module, VkPipelineLayout layout,
                                 const VkSpecializationInfo* spec) {
  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = spec;
  info.layout = layout;
  VkPipeline pipeline;
  VK_CHECK(vkCreateComputePipelines(ctx.device, ctx.pipelineCache.handle, 1, &info, nullptr, &pipeline));
  return pipeline;
}

VkImageView createImageView(const Context& ctx, const Image& image, uint32_t baseMip, uint32_t count, VkFormat format) {
  VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  view.image = image.image;
  view.viewType = VK_IMAGE_VIEW_TYPE_2D;
  view.format = format == VK_FORMAT_UNDEFINED ? image.format : format;
  view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, baseMip, count, 0, 1};
  VkImageViewUsageCreateInfo viewUsage{VK_STRUCTURE_TYPE_IMAGE_VIEW_USAGE_CREATE_INFO};
  viewUsage.usage = image.usage & ~VkImageUsageFlags(VK_IMAGE_USAGE_STORAGE_BIT);
  if ((image.usage & VK_IMAGE_USAGE_STORAGE_BIT) && !formatSupports(ctx, view.format, VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT))
    view.pNext = &viewUsage;
  VkImageView result;
  VK_CHECK(vkCreateImageView(ctx.device, &view, nullptr, &result));
  return result;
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

void generateMips(VkCommandBuffer cmd, const Image& image, VkPipelineStageFlags2 readers) {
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

VkShaderModule loadShader(const Context& ctx, const char* name) {
  for (const auto& s : embeddedShaders()) {
    if (std::strcmp(s.name, name) == 0) {
      VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
      info.codeSize = s.wordCount * sizeof(uint32_t);
      info.pCode = s.words;
      VkShaderModule module;
      VK_CHECK(vkCreateShaderModule(ctx.device, &info, nullptr, &module));
      return module;
    }
  }
  throw std::logic_error(std::string("shader not embedded: ") + name);
}

} // namespace vkdemo
