// The window's swapchain: created for a surface and a framebuffer size, recreated when the
// size changes or presentation reports it out of date.
#pragma once
#include "gpu/context.h"

#include <vector>

namespace vkdemo {

struct Swapchain {
  VkSwapchainKHR swapchain = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkExtent2D extent{};
  VkPresentModeKHR presentMode = VK_PRESENT_MODE_FIFO_KHR;
  std::vector<VkImage> images;
  std::vector<VkImageView> views;
  // One per image, signalled by the frame that drew it and waited for by its present: a
  // semaphore per frame in flight could be signalled again while a present still waits on it.
  std::vector<VkSemaphore> rendered;
  bool copyable = false; // TRANSFER_SRC usage: screenshots read the presented image
};

// FIFO (the only mode Vulkan guarantees, tear-free) with vsync; without: MAILBOX, then
// IMMEDIATE, where offered, else FIFO.
VkPresentModeKHR choosePresentMode(const std::vector<VkPresentModeKHR>& offered, bool vsync);

// An sRGB format (the shaders write linear light, as into the offscreen target); throws when
// the surface offers none.
VkSurfaceFormatKHR chooseSurfaceFormat(const std::vector<VkSurfaceFormatKHR>& offered);

// Creates `swapchain` for a framebuffer of `size`, or recreates it (the old one is retired and
// destroyed). The caller has waited for the device to be idle. Throws on a zero size: a
// minimised window has no swapchain until it is restored.
void createSwapchain(const Context& ctx, Swapchain& swapchain, VkSurfaceKHR surface, VkExtent2D size, bool vsync);
void destroySwapchain(const Context& ctx, Swapchain& swapchain);

} // namespace vkdemo
