// Vulkan instance, physical device choice, logical device and queue.
#pragma once
#include "gpu/pipeline_cache.h"
#include "gpu/vk_check.h"

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vkdemo {

struct ContextOptions {
  bool validate = false;       // VK_LAYER_KHRONOS_validation (+ synchronisation validation)
  int deviceIndex = -1;        // -1: prefer a discrete GPU, then integrated, then CPU
  bool wantTessellation = true;
  std::vector<const char*> instanceExtensions; // e.g. the window system's surface extensions
  std::vector<const char*> deviceExtensions;   // e.g. VK_KHR_swapchain; a device without them is refused
  // Set by a window: the queue family must be able to present to it, and a device with no such
  // family is passed over (or refused when --device names it).
  std::function<bool(VkInstance, VkPhysicalDevice, uint32_t family)> canPresent;
};

// Errors a caller may answer in its own terms (the command line names its option), thrown instead
// of a plain std::runtime_error where that is so.
struct NoSuchDeviceError : std::runtime_error {
  int index, count;
  NoSuchDeviceError(int index, int count)
      : std::runtime_error("device " + std::to_string(index) + " was asked for, and there are only " +
                           std::to_string(count) + " Vulkan devices"),
        index(index), count(count) {}
};
// What was asked is beyond a limit of this device (another way may be offered: the CPU's).
struct DeviceLimitError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct DeviceInfo {
  int index;
  std::string name;
  std::string type;       // "discrete GPU", "CPU", ...
  std::string driverName; // from VkPhysicalDeviceDriverProperties
  std::string driverInfo;
  std::string apiVersion;
  bool vulkan13;
};

struct Context {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  VkCommandPool commandPool = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties{};
  VkPhysicalDeviceMemoryProperties memoryProperties{};
  bool tessellation = false;        // tessellationShader feature enabled
  bool timestamps = false;          // queue family supports timestamps
  bool storageWriteWithoutFormat = false; // shaderStorageImageWriteWithoutFormat enabled
  bool fillModeNonSolid = false;    // enabled: wireframe pipelines can be made
  // Reused by every submitAndWait (reset before each): creating one per submission cost a
  // driver object per upload, pass and frame.
  VkFence oneShotFence = VK_NULL_HANDLE;
  // Every pipeline is made through it; kept on disk between runs (gpu/pipeline_cache.h).
  PipelineCache pipelineCache;
  std::string deviceName;
  // Counted by the debug messenger; a run with validation that saw errors fails.
  std::atomic<int> validationErrors{0};
  std::atomic<int> validationWarnings{0};
};

// Throws std::runtime_error with a message that says what to do (no device, bad --device ...).
void createContext(Context& ctx, const ContextOptions& options);
void destroyContext(Context& ctx);

std::vector<DeviceInfo> listDevices();

// Validation is on when asked for, or when VKDEMO_VALIDATE=1 is in the environment (tests set it).
bool validationRequestedByEnvironment();

} // namespace vkdemo
