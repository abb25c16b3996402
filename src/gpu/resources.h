// Buffers and images as plain structs with matching create/destroy functions.
#pragma once
#include "gpu/context.h"

namespace vkdemo {

enum class MemoryUse {
  DeviceOnly, // device-local; filled by transfers
  Upload,     // host-visible, written by the CPU (device-local too where the device has such memory)
  Readback,   // host-visible and cached, read by the CPU
};

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr; // persistently mapped for Upload / Readback
  VkMemoryPropertyFlags memoryFlags = 0; // of the memory type it got: tells whether flush/invalidate are needed
};

void createBuffer(const Context& ctx, Buffer& buffer, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use);
void destroyBuffer(const Context& ctx, Buffer& buffer);
// Host writes to / reads from mapped memory: needed on non-coherent memory, harmless on coherent.
void flushBuffer(const Context& ctx, const Buffer& buffer);
void invalidateBuffer(const Context& ctx, const Buffer& buffer);

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0, height = 0, mipLevels = 1;
  VkImageUsageFlags usage = 0;
};

void createImage(const Context& ctx, Image& image, uint32_t width, uint32_t height, VkFormat format,
                 VkImageUsageFlags usage, uint32_t mipLevels = 1, VkImageCreateFlags flags = 0);
void destroyImage(const Context& ctx, Image& image);

uint32_t mipLevelsFor(uint32_t width, uint32_t height);

// Whether optimal-tiling images of `format` have all of `features` on this device.
bool formatSupports(const Context& ctx, VkFormat format, VkFormatFeatureFlags features);

// Records an image layout transition with synchronization2 stage/access masks.
void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage,
                  VkAccessFlags2 dstAccess, uint32_t baseMip = 0, uint32_t mipCount = VK_REMAINING_MIP_LEVELS);

// The buffers' barrier, as imageBarrier is the images': makes writes of `srcStage` / `srcAccess`
// available and visible to `dstStage` / `dstAccess` (VK_PIPELINE_STAGE_2_HOST_BIT and
// VK_ACCESS_2_HOST_READ_BIT: the host's reads of mapped memory). A global memory barrier: buffers
// have no layouts, and every use here orders all the buffers a pass touched.
void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess);

// A command buffer recorded and submitted once, then waited for.
VkCommandBuffer beginOneShot(const Context& ctx);
void submitAndWait(const Context& ctx, VkCommandBuffer cmd);

// Timestamp queries around named passes; times read back in milliseconds.
struct GpuTimer {
  VkQueryPool pool = VK_NULL_HANDLE;
  uint32_t capacity = 0;
  uint32_t used = 0;
  double periodNs = 1.0;
  bool enabled = false;
};
void createGpuTimer(const Context& ctx, GpuTimer& timer, uint32_t maxPasses);
void destroyGpuTimer(const Context& ctx, GpuTimer& timer);
void resetGpuTimer(VkCommandBuffer cmd, GpuTimer& timer);
// Returns the pass index; call timePassEnd with it after the pass's commands.
uint32_t timePassBegin(VkCommandBuffer cmd, GpuTimer& timer);
void timePassEnd(VkCommandBuffer cmd, GpuTimer& timer, uint32_t pass);
// Milliseconds of each pass begun since the last reset (after the submission completed).
std::vector<double> readGpuTimes(const Context& ctx, const GpuTimer& timer);

VkShaderModule loadShader(const Context& ctx, const char* name); // name: "normalmap.comp"

// A pipeline layout of `sets` (set 0, 1, ...) plus one push-constant range (none if its size is 0).
VkPipelineLayout createPipelineLayout(const Context& ctx, const VkDescriptorSetLayout* sets, uint32_t setCount,
                                      VkPushConstantRange push = {});
VkPipeline createComputePipeline(const Context& ctx, VkShaderModule module, VkPipelineLayout layout,
                                 const VkSpecializationInfo* spec = nullptr);
// A view of mip levels [baseMip, baseMip + count) of `image` (e.g. one level as a storage image),
// in the image's format or another compatible one (VK_FORMAT_UNDEFINED: the image's).
VkImageView createImageView(const Context& ctx, const Image& image, uint32_t baseMip, uint32_t count,
                            VkFormat format = VK_FORMAT_UNDEFINED);

// Level 0 of `dst` from `src` (the image goes UNDEFINED → TRANSFER_DST_OPTIMAL).
void copyBufferToLevel0(VkCommandBuffer cmd, const Buffer& src, const Image& dst);
// Level 0 of `image` is in TRANSFER_DST_OPTIMAL; blits each level from the one above and leaves
// every level SHADER_READ_ONLY_OPTIMAL for `readers`.
void generateMips(VkCommandBuffer cmd, const Image& image, VkPipelineStageFlags2 readers);

} // namespace vkdemo
