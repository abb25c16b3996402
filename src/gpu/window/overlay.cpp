#include "gpu/window/overlay.h"

#include "gpu/resources.h"


#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include <stdexcept>

namespace vkdemo {
namespace {

// ImGui's back end reports Vulkan results through a plain function pointer: VK_CHECK's rule.
void checkImGuiResult(VkResult r) { VK_CHECK(r); }

VkRenderPass createOverlayPass(const Context& ctx, VkFormat format) {
  // Loads what the scene drew and keeps the image an attachment: the frame's own barrier takes
  // it on to presentation or to the screenshot copy.
  VkAttachmentDescription colour{};
  colour.format = format;
  colour.samples = VK_SAMPLE_COUNT_1_BIT;
  colour.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
  colour.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  colour.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  colour.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  colour.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  colour.finalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &ref;
  // After the scene's colour writes (the load reads them); before whatever follows in the frame.
  VkSubpassDependency deps[2]{};
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[0].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].dstAccessMask = 0;
  VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  info.attachmentCount = 1;
  info.pAttachments = &colour;
  info.subpassCount = 1;
  info.pSubpasses = &subpass;
  info.dependencyCount = 2;
  info.pDependencies = deps;
  VkRenderPass pass;
  VK_CHECK(vkCreateRenderPass(ctx.device, &info, nullptr, &pass));
  return pass;
}

void destroyFramebuffers(const Context& ctx, Overlay& o) {
  for (VkFramebuffer f : o.framebuffers) vkDestroyFramebuffer(ctx.device, f, nullptr);
  o.framebuffers.clear();
}

} // namespace

void createOverlay(const Context& ctx, Overlay& o, GLFWwindow* window, const Swapchain& swapchain,
                   uint32_t framesInFlight) {
  o.format = swapchain.format;
  o.renderPass = createOverlayPass(ctx, swapchain.format);
  // The font texture's one descriptor set (ImGui 1.86 allocates nothing else).
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
  VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  poolInfo.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  poolInfo.maxSets = 1;
  poolInfo.poolSizeCount = 1;
  poolInfo.pPoolSizes = &size;
  VK_CHECK(vkCreateDescriptorPool(ctx.device, &poolInfo, nullptr, &o.pool));

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  o.imguiContext = true;
  ImGui::GetIO().IniFilename = nullptr; // no imgui.ini written into the user's folder
  ImGui::StyleColorsDark();
  if (!ImGui_ImplGlfw_InitForVulkan(window, true)) throw std::runtime_error("ImGui's GLFW back end failed");
  o.glfwBackend = true;
  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = ctx.instance;
  info.PhysicalDevice = ctx.physicalDevice;
  info.Device = ctx.device;
  info.QueueFamily = ctx.queueFamily;
  info.Queue = ctx.queue;
  info.PipelineCache = ctx.pipelineCache.handle;
  info.DescriptorPool = o.pool;
  info.Subpass = 0;
  // The back end keeps a vertex buffer per image it is told of and cycles through them, one per
  // draw: with two frames in flight, the buffer it refills belongs to a frame already waited for.
  info.MinImageCount = framesInFlight;
  info.ImageCount = framesInFlight;
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = checkImGuiResult;
  if (!ImGui_ImplVulkan_Init(&info, o.renderPass)) throw std::runtime_error("ImGui's Vulkan back end failed");
  o.vulkanBackend = true;
  VkCommandBuffer cmd = beginOneShot(ctx);
  ImGui_ImplVulkan_CreateFontsTexture(cmd);
  submitAndWait(ctx, cmd);
  ImGui_ImplVulkan_DestroyFontUploadObjects();
  resizeOverlay(ctx, o, swapchain);
}

void resizeOverlay(const Context& ctx, Overlay& o, const Swapchain& swapchain) {
  if (swapchain.format != o.format) throw std::runtime_error("the overlay's swapchain changed its format");
  destroyFramebuffers(ctx, o);
  for (VkImageView view : swapchain.views) {
    VkFramebufferCreateInfo info{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    info.renderPass = o.renderPass;
    info.attachmentCount = 1;
    info.pAttachments = &view;
    info.width = swapchain.extent.width;
    info.height = swapchain.extent.height;
    info.layers = 1;
    o.framebuffers.emplace_back();
    VK_CHECK(vkCreateFramebuffer(ctx.device, &info, nullptr, &o.framebuffers.back()));
  }
}

void destroyOverlay(const Context& ctx, Overlay& o) {
  if (o.vulkanBackend) ImGui_ImplVulkan_Shutdown();
  if (o.glfwBackend) ImGui_ImplGlfw_Shutdown();
  if (o.imguiContext) ImGui::DestroyContext();
  destroyFramebuffers(ctx, o);
  if (o.renderPass) vkDestroyRenderPass(ctx.device, o.renderPass, nullptr);
  if (o.pool) vkDestroyDescriptorPool(ctx.device, o.pool, nullptr);
  o = {};
}

void beginOverlayFrame() {
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void recordOverlay(VkCommandBuffer cmd, const Overlay& o, const Swapchain& swapchain, uint32_t image) {
  VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  begin.renderPass = o.renderPass;
  begin.framebuffer = o.framebuffers.at(image);
  begin.renderArea = {{0, 0}, swapchain.extent};
  vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
  ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
  vkCmdEndRenderPass(cmd);
}

} // namespace vkdemo
