#include "gpu/context.h"


#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace vkdemo {
namespace {

const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                             VkDebugUtilsMessageTypeFlagsEXT,
                                             const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* ctx = static_cast<Context*>(user);
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
    // Print the first few; the count at the end of the run says how many there were.
    if (ctx->validationErrors++ < 5) std::fprintf(stderr, "validation error: %s\n", data->pMessage);
  } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    if (ctx->validationWarnings++ < 5) std::fprintf(stderr, "validation warning: %s\n", data->pMessage);
  }
  return VK_FALSE;
}

bool hasLayer(const char* name) {
  uint32_t count = 0;
  VK_CHECK(vkEnumerateInstanceLayerProperties(&count, nullptr));
  std::vector<VkLayerProperties> layers(count);
  VK_CHECK(vkEnumerateInstanceLayerProperties(&count, layers.data()));
  for (auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

const char* typeName(VkPhysicalDeviceType t) {
  switch (t) {
  case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
  case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
  case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
  case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
  default: return "other";
  }
}

int typeRank(VkPhysicalDeviceType t) {
  switch (t) {
  case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
  case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
  case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
  case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
  default: return 4;
  }
}

VkDebugUtilsMessengerCreateInfoEXT messengerInfo(Context* ctx) {
  VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = debugCallback;
  info.pUserData = ctx;
  return info;
}

// `ctx` receives the messages of instance creation and destruction too (null: no validation).
VkInstance createInstance(Context* ctx, const std::vector<const char*>& wanted = {}) {
  const bool validate = ctx != nullptr;
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "vkdemo";
  app.apiVersion = VK_API_VERSION_1_3;
  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  std::vector<const char*> extensions = wanted;
  std::vector<const char*> layers;
  // Synchronisation validation catches missing barriers between the compute pass and the
  // graphics passes, which core validation does not.
  VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;
  VkDebugUtilsMessengerCreateInfoEXT instanceMessenger{};
  if (validate) {
    instanceMessenger = messengerInfo(ctx);
    features.pNext = &instanceMessenger;
  }
  if (validate) {
    if (!hasLayer(kValidationLayer))
      throw std::runtime_error("validation was asked for, and VK_LAYER_KHRONOS_validation is not installed "
                               "(Debian: apt-get install vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    info.pNext = &features;
  }
  info.enabledLayerCount = static_cast<uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = vkCreateInstance(&info, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
    throw std::runtime_error("no Vulkan 1.3 driver found (on a machine without a GPU: "
                             "apt-get install mesa-vulkan-drivers for lavapipe)");
  if (r == VK_ERROR_EXTENSION_NOT_PRESENT) {
    std::string names;
    for (const char* e : wanted) names += std::string(names.empty() ? "" : ", ") + e;
    throw std::runtime_error("the Vulkan loader lacks an instance extension the window needs (" + names + ")");
  }
  VK_CHECK(r);
  return instance;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
  uint32_t count = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
  return devices;
}

bool hasDeviceExtension(VkPhysicalDevice device, const char* name) {
  uint32_t count = 0;
  VK_CHECK(vkEnumerateDeviceExtensionProperties(device, nullptr, &count, nullptr));
  std::vector<VkExtensionProperties> extensions(count);
  VK_CHECK(vkEnumerateDeviceExtensionProperties(device, nullptr, &count, extensions.data()));
  for (auto& e : extensions)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

// The first family with graphics and compute (and presentation, when asked); -1 if none.
int chooseQueueFamily(VkInstance instance, VkPhysicalDevice device, const ContextOptions& options) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, families.data());
  const VkQueueFlags needed = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
  for (uint32_t i = 0; i < count; ++i) {
    if ((families[i].queueFlags & needed) != needed) continue;
    if (options.canPresent && !options.canPresent(instance, device, i)) continue;
    return int(i);
  }
  return -1;
}

// Whether the device can run the window's part: its extensions and a presenting queue.
bool servesWindow(VkInstance instance, VkPhysicalDevice device, const ContextOptions& options) {
  for (const char* e : options.deviceExtensions)
    if (!hasDeviceExtension(device, e)) return false;
  return chooseQueueFamily(instance, device, options) >= 0;
}

std::string versionString(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

} // namespace

bool validationRequestedByEnvironment() {
  const char* v = std::getenv("VKDEMO_VALIDATE");
  return v && std::strcmp(v, "0") != 0 && *v;
}

std::vector<DeviceInfo> listDevices() {
  VkInstance instance = createInstance(nullptr);
  std::vector<DeviceInfo> out;
  auto devices = physicalDevices(instance);
  for (size_t i = 0; i < devices.size(); ++i) {
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
    vkGetPhysicalDeviceProperties2(devices[i], &props);
    out.push_back({static_cast<int>(i), props.properties.deviceName, typeName(props.properties.deviceType),
                   driver.driverName, driver.driverInfo, versionString(props.properties.apiVersion),
                   props.properties.apiVersion >= VK_API_VERSION_1_3});
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

void createContext(Context& ctx, const ContextOptions& options) {
  bool validate = options.validate || validationRequestedByEnvironment();
  ctx.instance = createInstance(validate ? &ctx : nullptr, options.instanceExtensions);
  if (validate) {
    VkDebugUtilsMessengerCreateInfoEXT info = messengerInfo(&ctx);
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(ctx.instance, "vkCreateDebugUtilsMessengerEXT"));
    VK_CHECK(create(ctx.instance, &info, nullptr, &ctx.messenger));
  }

  auto devices = physicalDevices(ctx.instance);
  if (devices.empty())
    throw std::runtime_error("no Vulkan device found (on a machine without a GPU: apt-get install mesa-vulkan-drivers)");
  int chosen = -1;
  if (options.deviceIndex >= 0) {
    if (options.deviceIndex >= static_cast<int>(devices.size()))
      throw NoSuchDeviceError(options.deviceIndex, int(devices.size()));
    chosen = options.deviceIndex;
  } else {
    int bestRank = 1 << 30;
    for (size_t i = 0; i < devices.size(); ++i) {
      VkPhysicalDeviceProperties p;
      vkGetPhysicalDeviceProperties(devices[i], &p);
      if (p.apiVersion < VK_API_VERSION_1_3) continue;
      if (!servesWindow(ctx.instance, devices[i], options)) continue;
      if (typeRank(p.deviceType) < bestRank) {
        bestRank = typeRank(p.deviceType);
        chosen = static_cast<int>(i);
      }
    }
    if (chosen < 0)
      throw std::runtime_error(options.canPresent ? "no Vulkan 1.3 device can present to this display (see 'vkdemo devices')"
                                                  : "no Vulkan 1.3 device found (see 'vkdemo devices')");
  }
  ctx.physicalDevice = devices[chosen];
  vkGetPhysicalDeviceProperties(ctx.physicalDevice, &ctx.properties);
  vkGetPhysicalDeviceMemoryProperties(ctx.physicalDevice, &ctx.memoryProperties);
  ctx.deviceName = ctx.properties.deviceName;
  if (ctx.properties.apiVersion < VK_API_VERSION_1_3)
    throw std::runtime_error("device " + std::to_string(chosen) + " (" + ctx.deviceName +
                             ") does not support Vulkan 1.3");

  for (const char* e : options.deviceExtensions)
    if (!hasDeviceExtension(ctx.physicalDevice, e))
      throw std::runtime_error("device " + ctx.deviceName + " lacks " + e);
  const int family = chooseQueueFamily(ctx.instance, ctx.physicalDevice, options);
  if (family < 0)
    throw std::runtime_error("device " + ctx.deviceName +
                             (options.canPresent ? " has no graphics+compute queue that can present to this display"
                                                 : " has no graphics+compute queue"));
  ctx.queueFamily = uint32_t(family);
  {
    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(ctx.physicalDevice, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(ctx.physicalDevice, &count, families.data());
    ctx.timestamps = families[ctx.queueFamily].timestampValidBits > 0;
  }

  VkPhysicalDeviceFeatures supported;
  vkGetPhysicalDeviceFeatures(ctx.physicalDevice, &supported);
  VkPhysicalDeviceFeatures enabled{};
  ctx.tessellation = options.wantTessellation && supported.tessellationShader;
  enabled.tessellationShader = ctx.tessellation;
  // Mip generation by compute writes each texture format through one shader (mips.comp).
  ctx.storageWriteWithoutFormat = supported.shaderStorageImageWriteWithoutFormat;
  enabled.shaderStorageImageWriteWithoutFormat = ctx.storageWriteWithoutFormat;
  ctx.fillModeNonSolid = supported.fillModeNonSolid;
  enabled.fillModeNonSolid = ctx.fillModeNonSolid;

  VkPhysicalDeviceVulkan13Features supported13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  VkPhysicalDeviceFeatures2 features2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &supported13};
  vkGetPhysicalDeviceFeatures2(ctx.physicalDevice, &features2);
  if (!supported13.dynamicRendering || !supported13.synchronization2 || !supported13.maintenance4)
    throw std::runtime_error("device " + ctx.deviceName +
                             " lacks a Vulkan 1.3 feature vkdemo needs (dynamicRendering, synchronization2, maintenance4)");
  VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  v13.dynamicRendering = VK_TRUE;
  v13.synchronization2 = VK_TRUE;
  v13.maintenance4 = VK_TRUE; // glslang's SPIR-V 1.6 declares workgroup sizes with LocalSizeId
  float priority = 1.0f;
  VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queueInfo.queueFamilyIndex = ctx.queueFamily;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;
  VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &v13};
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queueInfo;
  info.pEnabledFeatures = &enabled;
  info.enabledExtensionCount = uint32_t(options.deviceExtensions.size());
  info.ppEnabledExtensionNames = options.deviceExtensions.data();
  VK_CHECK(vkCreateDevice(ctx.physicalDevice, &info, nullptr, &ctx.device));
  vkGetDeviceQueue(ctx.device, ctx.queueFamily, 0, &ctx.queue);

  VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  poolInfo.queueFamilyIndex = ctx.queueFamily;
  VK_CHECK(vkCreateCommandPool(ctx.device, &poolInfo, nullptr, &ctx.commandPool));
  VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VK_CHECK(vkCreateFence(ctx.device, &fenceInfo, nullptr, &ctx.oneShotFence));
  ctx.pipelineCache = createPipelineCache(ctx.device, ctx.properties);
}

void destroyContext(Context& ctx) {
  if (ctx.device) {
    vkDeviceWaitIdle(ctx.device);
    destroyPipelineCache(ctx.device, ctx.properties, ctx.pipelineCache);
    vkDestroyFence(ctx.device, ctx.oneShotFence, nullptr);
    vkDestroyCommandPool(ctx.device, ctx.commandPool, nullptr);
    vkDestroyDevice(ctx.device, nullptr);
  }
  if (ctx.messenger) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(ctx.instance, "vkDestroyDebugUtilsMessengerEXT"));
    destroy(ctx.instance, ctx.messenger, nullptr);
  }
  if (ctx.instance) vkDestroyInstance(ctx.instance, nullptr);
  ctx.device = VK_NULL_HANDLE;
  ctx.oneShotFence = VK_NULL_HANDLE;
  ctx.messenger = VK_NULL_HANDLE;
  ctx.instance = VK_NULL_HANDLE;
}

} // namespace vkdemo
