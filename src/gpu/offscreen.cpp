#include "gpu/offscreen.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace vkdemo {

VkFormat chooseDepthFormat(const Context& ctx) {
  return formatSupports(ctx, VK_FORMAT_D32_SFLOAT, VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT)
             ? VK_FORMAT_D32_SFLOAT
             : VK_FORMAT_X8_D24_UNORM_PACK32;
}

namespace {
size_t bytesPerPixel(VkFormat format) { return format == kOffscreenDebugFormat ? 16 : 4; }
} // namespace

VkExtent2D maxOffscreenExtent(const Context& ctx) {
  const auto& limits = ctx.properties.limits;
  return {std::min(limits.maxFramebufferWidth, limits.maxImageDimension2D),
          std::min(limits.maxFramebufferHeight, limits.maxImageDimension2D)};
}

void createOffscreenTarget(const Context& ctx, OffscreenTarget& t, uint32_t width, uint32_t height, VkFormat colorFormat) {
  const VkExtent2D most = maxOffscreenExtent(ctx);
  if (width == 0 || height == 0 || width > most.width || height > most.height)
    throw std::invalid_argument("offscreen target of " + std::to_string(width) + "x" + std::to_string(height) +
                                " pixels: it must be at least 1x1 and at most the device's " +
                                std::to_string(most.width) + "x" + std::to_string(most.height));
  createImage(ctx, t.color, width, height, colorFormat,
              VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  createImage(ctx, t.depth, width, height, chooseDepthFormat(ctx), VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);
  createBuffer(ctx, t.readback, size_t(width) * height * bytesPerPixel(colorFormat), VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Readback);
  t.extent = {width, height};
}

void destroyOffscreenTarget(const Context& ctx, OffscreenTarget& t) {
  destroyImage(ctx, t.color);
  destroyImage(ctx, t.depth);
  destroyBuffer(ctx, t.readback);
  t = {};
}

void recordBeginOffscreen(VkCommandBuffer cmd, const OffscreenTarget& t) {
  // From whatever the previous frame left (its read-back copy) to a fresh attachment.
  imageBarrier(cmd, t.color.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
               VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
               VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
  imageBarrier(cmd, t.depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
               VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
               VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
               VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
               VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
               VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
}

void recordReadback(VkCommandBuffer cmd, const OffscreenTarget& t) {
  imageBarrier(cmd, t.color.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
               VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
               VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {t.extent.width, t.extent.height, 1};
  vkCmdCopyImageToBuffer(cmd, t.color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t.readback.buffer, 1, &region);
  memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

std::vector<uint8_t> readPixels(const Context& ctx, const OffscreenTarget& t) {
  invalidateBuffer(ctx, t.readback);
  std::vector<uint8_t> pixels(size_t(t.extent.width) * t.extent.height * bytesPerPixel(t.color.format));
  std::memcpy(pixels.data(), t.readback.mapped, pixels.size());
  return pixels;
}

} // namespace vkdemo
