#include "gpu/vk_check.h"

#include <vulkan/vulkan.hpp>
#include <vulkan/vulkan_to_string.hpp>

#include <filesystem>

namespace vkdemo {

const char* vkResultName(VkResult result) {
  // vulkan_to_string.hpp names results without the VK_ prefix ("ErrorOutOfHostMemory"); keep
  // one string per value alive so callers get a stable pointer.
  static thread_local std::string name;
  name = vk::to_string(static_cast<vk::Result>(result));
  return name.c_str();
}

void throwVulkanError(VkResult result, const char* call, const char* file, int line) {
  std::string where = std::filesystem::path(file).filename().string() + ":" + std::to_string(line);
  throw VulkanError(result, std::string("Vulkan call failed: ") + call + " returned " + vkResultName(result) +
                                " (" + std::to_string(static_cast<int>(result)) + ") at " + where);
}

} // namespace vkdemo
