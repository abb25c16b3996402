// A VkPipelineCache kept on disk between runs, one file per device and driver, so that a run
// does not compile again the pipelines an earlier run compiled. Where it lives:
// $VKDEMO_PIPELINE_CACHE (a folder; "off": nothing is read or written), else
// $XDG_CACHE_HOME/vkdemo, else ~/.cache/vkdemo. A file that is truncated, corrupt or made by
// another device or driver is ignored (and replaced at exit); a failure to write is silent: the
// cache only ever saves time, it never fails a run.
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vkdemo {

// The cache file for this device and driver; empty when caching on disk is off or no folder is known.
std::string pipelineCacheFile(const VkPhysicalDeviceProperties& device);

// Whether `data` starts with the VkPipelineCacheHeaderVersionOne of this device and driver
// (Vulkan spec, "Pipeline Cache": the header is little-endian whatever the host's byte order).
bool pipelineCacheHeaderMatches(const std::vector<uint8_t>& data, const VkPhysicalDeviceProperties& device);

// The driver's data stored in `file`, or nothing where the file is missing, not a regular file,
// cut short, altered (its length and checksum are stored with it), or of another device or driver.
std::vector<uint8_t> readPipelineCacheFile(const std::string& file, const VkPhysicalDeviceProperties& device);
// Writes `data` to `file` atomically (temporary name, then rename): a concurrent run reads either
// the old file or the new one. Throws on failure.
void writePipelineCacheFile(const std::string& file, const std::vector<uint8_t>& data);

struct PipelineCache {
  VkPipelineCache handle = VK_NULL_HANDLE;
  std::string file;     // empty: not kept on disk
  uint64_t loadedHash = 0; // of the data read at start: unchanged data is not written back
};

// The cache of `device`, from the file where it holds valid data.
PipelineCache createPipelineCache(VkDevice device, const VkPhysicalDeviceProperties& properties);
// Writes the cache back where it changed, then destroys it. Never throws.
void destroyPipelineCache(VkDevice device, const VkPhysicalDeviceProperties& properties, PipelineCache& cache);

} // namespace vkdemo
