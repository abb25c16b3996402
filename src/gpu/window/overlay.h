// The window's overlay: Dear ImGui (its GLFW and Vulkan back ends, Debian's libimgui-dev),
// drawn over the scene in a render pass of its own, since the back end of ImGui 1.86 knows
// render passes only (the renderer draws with dynamic rendering).
#pragma once
#include "gpu/window/swapchain.h"

#include <vector>

struct GLFWwindow;
struct ImDrawData;

namespace vkdemo {

struct Overlay {
  VkRenderPass renderPass = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  std::vector<VkFramebuffer> framebuffers; // one per swapchain image
  VkFormat format = VK_FORMAT_UNDEFINED;
  bool imguiContext = false, glfwBackend = false, vulkanBackend = false; // what destroyOverlay undoes
};

// Sets up ImGui for `window` and uploads its font. Install the window's own input callbacks
// first: ImGui's replace them and call them on. `framesInFlight`: how many frames the window
// records before it waits for the oldest.
void createOverlay(const Context& ctx, Overlay& overlay, GLFWwindow* window, const Swapchain& swapchain,
                   uint32_t framesInFlight);
// After the swapchain was recreated: framebuffers for its new images.
void resizeOverlay(const Context& ctx, Overlay& overlay, const Swapchain& swapchain);
void destroyOverlay(const Context& ctx, Overlay& overlay);

// Starts an ImGui frame; the caller then builds its windows and calls ImGui::Render().
void beginOverlayFrame();
// Draws ImGui's draw data over swapchain image `image` (in COLOR_ATTACHMENT_OPTIMAL, left so).
void recordOverlay(VkCommandBuffer cmd, const Overlay& overlay, const Swapchain& swapchain, uint32_t image);

} // namespace vkdemo
