#include "gpu/vk_check.h"

#include <vulkan/vulkan.hpp>
#include <vulkan/vulkan_to_string.hpp>

#include <cctype>
#include <filesystem>

namespace vkdemo {

std::string vkResultName(VkResult result) {
  // vulkan_to_string.hpp spells results in C++ style ("ErrorOutOfHostMemory", "SuboptimalKHR");
  // turn that back into the C enumerant people search for: VK_ERROR_OUT_OF_HOST_MEMORY.
  std::string cpp = vk::to_string(static_cast<vk::Result>(result));
  if (cpp.rfind("invalid", 0) == 0) return "unknown VkResult";
  std::string name = "VK_";
  for (size_t i = 0; i < cpp.size(); ++i) {
    char c = cpp[i];
    bool boundary = i > 0 && std::isupper(static_cast<unsigned char>(c)) &&
                    (std::islower(static_cast<unsigned char>(cpp[i - 1])) || std::isdigit(static_cast<unsigned char>(cpp[i - 1])));
    if (boundary) name += '_';
    name += char(std::toupper(static_cast<unsigned char>(c)));
  }
  return name;
}

void throwVulkanError(VkResult result, const char* call, const char* file, int line) {
  std::string where = std::filesystem::path(file).filename().string() + ":" + std::to_string(line);
  throw VulkanError(result, std::string("Vulkan call failed: ") + call + " returned " + vkResultName(result) +
                                " (" + std::to_string(static_cast<int>(result)) + ") at " + where);
}

} // namespace vkdemo
