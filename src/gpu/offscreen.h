// An offscreen colour + depth target and its read-back: where images for files and tests come from.
#pragma once
#include "gpu/resources.h"

#include <vector>

namespace vkdemo {

struct OffscreenTarget {
  Image color, depth;
  Buffer readback;
  VkExtent2D extent{};
};

constexpr VkFormat kOffscreenColorFormat = VK_FORMAT_R8G8B8A8_SRGB; // shaders write linear light
// --debug images are measurements: 32-bit floats, written as they come from the shader.
constexpr VkFormat kOffscreenDebugFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
// D32_SFLOAT, or X8_D24 where it is not a depth attachment format (Vulkan requires one of the two).
VkFormat chooseDepthFormat(const Context& ctx);

// The largest target the device can render into and make an image of.
VkExtent2D maxOffscreenExtent(const Context& ctx);
// std::invalid_argument when the size is zero or beyond maxOffscreenExtent (callers check their
// users' sizes first, in their own terms).
void createOffscreenTarget(const Context& ctx, OffscreenTarget& target, uint32_t width, uint32_t height,
                           VkFormat colorFormat = kOffscreenColorFormat);
void destroyOffscreenTarget(const Context& ctx, OffscreenTarget& target);

// Transitions both attachments for rendering (contents discarded).
void recordBeginOffscreen(VkCommandBuffer cmd, const OffscreenTarget& target);
// Copies the colour image into the read-back buffer and makes it visible to the host.
void recordReadback(VkCommandBuffer cmd, const OffscreenTarget& target);
// The colour image's bytes (RGBA8 sRGB-encoded, or RGBA32F), row 0 at the top. Call after the
// submission completed.
std::vector<uint8_t> readPixels(const Context& ctx, const OffscreenTarget& target);

} // namespace vkdemo
