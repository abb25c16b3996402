// VK_CHECK: every Vulkan call that returns VkResult goes through it. It never compiles out:
// a failed call throws with the call's text, the VkResult's name and where it happened.
#pragma once
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace vkdemo {

// "VK_ERROR_OUT_OF_DEVICE_MEMORY" for VK_ERROR_OUT_OF_DEVICE_MEMORY.
std::string vkResultName(VkResult result);

struct VulkanError : std::runtime_error {
  VkResult result;
  VulkanError(VkResult r, const std::string& what) : std::runtime_error(what), result(r) {}
};

[[noreturn]] void throwVulkanError(VkResult result, const char* call, const char* file, int line);

} // namespace vkdemo

#define VK_CHECK(call)                                                     \
  do {                                                                     \
    VkResult vk_check_result_ = (call);                                    \
    if (vk_check_result_ < 0)                                              \
      ::vkdemo::throwVulkanError(vk_check_result_, #call, __FILE__, __LINE__); \
  } while (0)
