#include "gpu/window/swapchain.h"

#include <algorithm>
#include <stdexcept>

namespace vkdemo {

VkPresentModeKHR choosePresentMode(const std::vector<VkPresentModeKHR>& offered, bool vsync) {
  if (vsync) return VK_PRESENT_MODE_FIFO_KHR;
  for (VkPresentModeKHR wanted : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
    if (std::find(offered.begin(), offered.end(), wanted) != offered.end()) return wanted;
  return VK_PRESENT_MODE_FIFO_KHR;
}

VkSurfaceFormatKHR chooseSurfaceFormat(const std::vector<VkSurfaceFormatKHR>& offered) {
  for (VkFormat wanted : {VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB})
    for (const VkSurfaceFormatKHR& f : offered)
      if (f.format == wanted && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return f;
  throw std::runtime_error("the display offers no 8-bit sRGB swapchain format");
}

namespace {

void destroyImagesOf(const Context& ctx, Swapchain& s) {
  for (VkImageView v : s.views) vkDestroyImageView(ctx.device, v, nullptr);
  for (VkSemaphore sem : s.rendered) vkDestroySemaphore(ctx.device, sem, nullptr);
  s.views.clear();
  s.rendered.clear();
  s.images.clear();
}

} // namespace

void createSwapchain(const Context& ctx, Swapchain& s, VkSurfaceKHR surface, VkExtent2D size, bool vsync) {
  if (size.width == 0 || size.height == 0) throw std::logic_error("createSwapchain: a zero-sized framebuffer");
  VkSurfaceCapabilitiesKHR caps;
  VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx.physicalDevice, surface, &caps));
  uint32_t count = 0;
  VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice, surface, &count, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(count);
  VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice, surface, &count, formats.data()));
  VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physicalDevice, surface, &count, nullptr));
  std::vector<VkPresentModeKHR> modes(count);
  VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physicalDevice, surface, &count, modes.data()));
  const VkSurfaceFormatKHR format = chooseSurfaceFormat(formats);

  // The surface's own size where it has one; else the framebuffer's, within its limits.
  VkExtent2D extent = caps.currentExtent;
  if (extent.width == UINT32_MAX) {
    extent.width = std::clamp(size.width, caps.minImageExtent.width, caps.maxImageExtent.width);
    extent.height = std::clamp(size.height, caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  if (extent.width == 0 || extent.height == 0) throw std::logic_error("createSwapchain: the surface has no area");
  // One image more than the minimum: the CPU need not wait for the presentation engine to
  // release one while two frames are in flight.
  uint32_t images = caps.minImageCount + 1;
  if (caps.maxImageCount > 0) images = std::min(images, caps.maxImageCount);

  VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  info.surface = surface;
  info.minImageCount = images;
  info.imageFormat = format.format;
  info.imageColorSpace = format.colorSpace;
  info.imageExtent = extent;
  info.imageArrayLayers = 1;
  const bool copyable = caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  info.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (copyable ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
  info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.preTransform = caps.currentTransform;
  info.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                            ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                            : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
  info.presentMode = choosePresentMode(modes, vsync);
  info.clipped = VK_TRUE;
  info.oldSwapchain = s.swapchain;
  VkSwapchainKHR created;
  VK_CHECK(vkCreateSwapchainKHR(ctx.device, &info, nullptr, &created));
  destroySwapchain(ctx, s);
  s.swapchain = created;
  s.format = format.format;
  s.extent = extent;
  s.presentMode = info.presentMode;
  s.copyable = copyable;

  VK_CHECK(vkGetSwapchainImagesKHR(ctx.device, s.swapchain, &count, nullptr));
  s.images.resize(count);
  VK_CHECK(vkGetSwapchainImagesKHR(ctx.device, s.swapchain, &count, s.images.data()));
  for (VkImage image : s.images) {
    VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = s.format;
    view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    s.views.emplace_back();
    VK_CHECK(vkCreateImageView(ctx.device, &view, nullptr, &s.views.back()));
    VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    s.rendered.emplace_back();
    VK_CHECK(vkCreateSemaphore(ctx.device, &semaphore, nullptr, &s.rendered.back()));
  }
}

void destroySwapchain(const Context& ctx, Swapchain& s) {
  destroyImagesOf(ctx, s);
  if (s.swapchain) vkDestroySwapchainKHR(ctx.device, s.swapchain, nullptr);
  s.swapchain = VK_NULL_HANDLE;
}

} // namespace vkdemo
