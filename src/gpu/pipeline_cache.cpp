#include "gpu/pipeline_cache.h"

#include "core/io/output_file.h"
#include "gpu/vk_check.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace vkdemo {
namespace {

// Our file: this magic, the driver's data length and its FNV-1a hash (both 64-bit little-endian),
// then the driver's data. The driver's own header says whose data it is, not whether all of it
// arrived: a file cut short by a crash of an older version, or altered, must not reach the driver.
constexpr char kMagic[8] = {'V', 'K', 'D', 'P', 'C', 'A', 'C', '1'};
constexpr size_t kFileHeaderSize = 24;
// The Vulkan header: headerSize, headerVersion, vendorID, deviceID (uint32 each), then the UUID.
constexpr size_t kVulkanHeaderSize = 16 + VK_UUID_SIZE;
// Larger files are not read: no driver's cache of vkdemo's few dozen pipelines comes near it.
constexpr uintmax_t kMaxFileSize = uintmax_t(256) << 20;

uint64_t fnv1a(const std::vector<uint8_t>& data) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (uint8_t b : data) h = (h ^ b) * 0x100000001b3ull;
  return h;
}

uint64_t readLittleEndian(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

void appendLittleEndian(std::vector<uint8_t>& out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

std::string hex(uint64_t v, int digits) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%0*llx", digits, static_cast<unsigned long long>(v));
  return buf;
}

std::vector<uint8_t> driverData(VkDevice device, VkPipelineCache cache) {
  std::vector<uint8_t> data;
  for (;;) {
    size_t size = 0;
    VK_CHECK(vkGetPipelineCacheData(device, cache, &size, nullptr));
    data.resize(size);
    // VK_INCOMPLETE: it grew between the two calls (not here, where one thread makes pipelines).
    VkResult r = vkGetPipelineCacheData(device, cache, &size, data.data());
    VK_CHECK(r);
    if (r == VK_SUCCESS) {
      data.resize(size);
      return data;
    }
  }
}

} // namespace

std::string pipelineCacheFile(const VkPhysicalDeviceProperties& device) {
  fs::path dir;
  if (const char* v = std::getenv("VKDEMO_PIPELINE_CACHE"); v && *v) {
    if (std::strcmp(v, "off") == 0) return "";
    dir = v;
  } else if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && fs::path(xdg).is_absolute()) {
    dir = fs::path(xdg) / "vkdemo"; // the XDG spec: a relative value is to be ignored
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    dir = fs::path(home) / ".cache" / "vkdemo";
  } else {
    return "";
  }
  // One file per device and driver build: a machine with a GPU and lavapipe keeps both.
  std::string uuid;
  for (uint8_t b : device.pipelineCacheUUID) uuid += hex(b, 2);
  return (dir / ("pipelines-" + hex(device.vendorID, 4) + "-" + hex(device.deviceID, 4) + "-" + uuid + ".bin")).string();
}

bool pipelineCacheHeaderMatches(const std::vector<uint8_t>& data, const VkPhysicalDeviceProperties& device) {
  if (data.size() < kVulkanHeaderSize) return false;
  const uint8_t* p = data.data();
  const uint64_t headerSize = readLittleEndian(p, 4);
  return headerSize >= kVulkanHeaderSize && headerSize <= data.size() &&
         readLittleEndian(p + 4, 4) == VK_PIPELINE_CACHE_HEADER_VERSION_ONE &&
         readLittleEndian(p + 8, 4) == device.vendorID && readLittleEndian(p + 12, 4) == device.deviceID &&
         std::memcmp(p + 16, device.pipelineCacheUUID, VK_UUID_SIZE) == 0;
}

std::vector<uint8_t> readPipelineCacheFile(const std::string& file, const VkPhysicalDeviceProperties& device) {
  std::error_code ec;
  if (file.empty() || !fs::is_regular_file(file, ec)) return {};
  const uintmax_t size = fs::file_size(file, ec);
  if (ec || size < kFileHeaderSize || size > kMaxFileSize) return {};
  std::ifstream in(file, std::ios::binary);
  std::vector<uint8_t> bytes(size);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size))) return {};
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) return {};
  const uint64_t length = readLittleEndian(bytes.data() + 8, 8);
  const uint64_t hash = readLittleEndian(bytes.data() + 16, 8);
  if (length != size - kFileHeaderSize) return {};
  std::vector<uint8_t> data(bytes.begin() + kFileHeaderSize, bytes.end());
  if (fnv1a(data) != hash || !pipelineCacheHeaderMatches(data, device)) return {};
  return data;
}

void writePipelineCacheFile(const std::string& file, const std::vector<uint8_t>& data) {
  fs::create_directories(fs::path(file).parent_path());
  std::vector<uint8_t> header(kMagic, kMagic + sizeof kMagic);
  appendLittleEndian(header, data.size(), 8);
  appendLittleEndian(header, fnv1a(data), 8);
  OutputFile out(file);
  out.pwrite(header.data(), header.size(), 0);
  out.pwrite(data.data(), data.size(), int64_t(header.size()));
  out.commit();
}

PipelineCache createPipelineCache(VkDevice device, const VkPhysicalDeviceProperties& properties) {
  PipelineCache cache;
  cache.file = pipelineCacheFile(properties);
  const std::vector<uint8_t> initial = readPipelineCacheFile(cache.file, properties);
  cache.loadedHash = initial.empty() ? 0 : fnv1a(initial);
  VkPipelineCacheCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  info.initialDataSize = initial.size();
  info.pInitialData = initial.data();
  VK_CHECK(vkCreatePipelineCache(device, &info, nullptr, &cache.handle));
  return cache;
}

void destroyPipelineCache(VkDevice device, const VkPhysicalDeviceProperties& properties, PipelineCache& cache) {
  if (!cache.handle) return;
  try {
    if (!cache.file.empty()) {
      const std::vector<uint8_t> data = driverData(device, cache.handle);
      // Unchanged (every warm run, and always on lavapipe, whose cache is its header alone): no
      // write, so that the many short runs of a test suite do not each rewrite and fsync it.
      if (pipelineCacheHeaderMatches(data, properties) && fnv1a(data) != cache.loadedHash)
        writePipelineCacheFile(cache.file, data);
    }
  } catch (const std::exception&) {
    // A read-only or full cache folder costs the next run its compile time, nothing more.
  }
  vkDestroyPipelineCache(device, cache.handle, nullptr);
  cache.handle = VK_NULL_HANDLE;
}

} // namespace vkdemo
