// The pipeline cache on disk (src/gpu/pipeline_cache.h): where it lives, what is accepted from a
// file, that a damaged or foreign file is replaced, and that writing it never fails a run.
#include "core/io/image_io.h"
#include "gpu/passes/normalmap_pass.h"
#include "gpu/pipeline_cache.h"
#include "test_util.h"

#include <csignal>
#include <optional>
#include <cstring>
#include <sys/resource.h>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

VkPhysicalDeviceProperties someDevice() {
  VkPhysicalDeviceProperties p{};
  p.vendorID = 0x10005;
  p.deviceID = 0x1234;
  for (uint32_t i = 0; i < VK_UUID_SIZE; ++i) p.pipelineCacheUUID[i] = uint8_t(0xa0 + i);
  return p;
}

void put32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

// What a driver of `device` returns: the spec's header, written least significant byte first, then its own data.
std::vector<uint8_t> driverData(const VkPhysicalDeviceProperties& device, size_t extra = 100, uint32_t headerSize = 32,
                                uint32_t version = VK_PIPELINE_CACHE_HEADER_VERSION_ONE) {
  std::vector<uint8_t> d;
  put32(d, headerSize);
  put32(d, version);
  put32(d, device.vendorID);
  put32(d, device.deviceID);
  d.insert(d.end(), device.pipelineCacheUUID, device.pipelineCacheUUID + VK_UUID_SIZE);
  for (size_t i = 0; i < extra; ++i) d.push_back(uint8_t(i * 7));
  return d;
}

std::vector<uint8_t> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// Sets environment variables for the scope, restoring what was there.
class ScopedEnv {
public:
  void set(const char* name, const char* value) {
    const char* old = std::getenv(name);
    saved_.push_back({name, old ? std::optional<std::string>(old) : std::nullopt});
    if (value) setenv(name, value, 1);
    else unsetenv(name);
  }
  ~ScopedEnv() {
    for (auto it = saved_.rbegin(); it != saved_.rend(); ++it) {
      if (it->second) setenv(it->first.c_str(), it->second->c_str(), 1);
      else unsetenv(it->first.c_str());
    }
  }

private:
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

} // namespace

TEST(PipelineCache, HeaderMustBeThisDevicesAndDrivers) {
  const VkPhysicalDeviceProperties device = someDevice();
  EXPECT_TRUE(pipelineCacheHeaderMatches(driverData(device), device));
  EXPECT_TRUE(pipelineCacheHeaderMatches(driverData(device, 0), device)) << "a header alone (lavapipe's whole cache)";

  VkPhysicalDeviceProperties other = device;
  other.pipelineCacheUUID[15] ^= 1; // the same device, another driver build
  EXPECT_FALSE(pipelineCacheHeaderMatches(driverData(other), device));
  other = device;
  other.vendorID = 0x10de;
  EXPECT_FALSE(pipelineCacheHeaderMatches(driverData(other), device));
  other = device;
  other.deviceID = 0x4321;
  EXPECT_FALSE(pipelineCacheHeaderMatches(driverData(other), device));

  EXPECT_FALSE(pipelineCacheHeaderMatches(driverData(device, 100, 32, 2), device)) << "unknown header version";
  EXPECT_FALSE(pipelineCacheHeaderMatches(driverData(device, 100, 16), device)) << "header shorter than its fields";
  EXPECT_FALSE(pipelineCacheHeaderMatches(driverData(device, 0, 33), device)) << "header longer than the data";
  std::vector<uint8_t> cut = driverData(device, 0);
  cut.pop_back();
  EXPECT_FALSE(pipelineCacheHeaderMatches(cut, device));
  EXPECT_FALSE(pipelineCacheHeaderMatches({}, device));

  // Byte order is the spec's (least significant first), not the host's read of a big-endian header.
  std::vector<uint8_t> bigEndian = driverData(device);
  for (size_t field = 0; field < 16; field += 4) std::reverse(bigEndian.begin() + field, bigEndian.begin() + field + 4);
  EXPECT_FALSE(pipelineCacheHeaderMatches(bigEndian, device));
}

TEST(PipelineCache, FileRoundTripsAndDamageIsIgnored) {
  TempDir dir;
  const VkPhysicalDeviceProperties device = someDevice();
  const std::string file = dir.path("sub/cache.bin");
  const std::vector<uint8_t> data = driverData(device, 5000);
  writePipelineCacheFile(file, data); // makes the folder
  EXPECT_EQ(readPipelineCacheFile(file, device), data);
  const std::vector<uint8_t> good = readBytes(file);

  EXPECT_TRUE(readPipelineCacheFile(dir.path("missing.bin"), device).empty());
  EXPECT_TRUE(readPipelineCacheFile(dir.path("sub"), device).empty()) << "a folder";
  EXPECT_TRUE(readPipelineCacheFile("", device).empty());

  std::vector<uint8_t> bytes = good;
  bytes.resize(bytes.size() - 1);
  writeBytes(file, bytes);
  EXPECT_TRUE(readPipelineCacheFile(file, device).empty()) << "cut by one byte";
  bytes = good;
  bytes.resize(40); // inside the driver's header
  writeBytes(file, bytes);
  EXPECT_TRUE(readPipelineCacheFile(file, device).empty()) << "cut inside the header";
  bytes = good;
  bytes.push_back(0);
  writeBytes(file, bytes);
  EXPECT_TRUE(readPipelineCacheFile(file, device).empty()) << "a byte too many";
  bytes = good;
  bytes[bytes.size() - 10] ^= 0x40; // the driver's data altered, its header intact
  writeBytes(file, bytes);
  EXPECT_TRUE(readPipelineCacheFile(file, device).empty()) << "one bit flipped in the data";
  bytes = good;
  bytes[0] = 'X';
  writeBytes(file, bytes);
  EXPECT_TRUE(readPipelineCacheFile(file, device).empty()) << "not our magic";
  writeBytes(file, std::vector<uint8_t>(good.size(), 0x5a));
  EXPECT_TRUE(readPipelineCacheFile(file, device).empty()) << "garbage";

  VkPhysicalDeviceProperties other = device;
  other.pipelineCacheUUID[0] ^= 0xff;
  writePipelineCacheFile(file, driverData(other, 5000));
  EXPECT_TRUE(readPipelineCacheFile(file, device).empty()) << "another driver's cache, intact";
  EXPECT_FALSE(readPipelineCacheFile(file, other).empty());
}

TEST(PipelineCache, AFailedWriteLeavesTheEarlierFile) {
  TempDir dir;
  const VkPhysicalDeviceProperties device = someDevice();
  const std::string file = dir.path("cache.bin");
  const std::vector<uint8_t> before = driverData(device, 100);
  writePipelineCacheFile(file, before);
  // Writes past 8 KiB fail with EFBIG, as on a full disk (SIGXFSZ ignored so it is an error, not a death).
  auto* oldHandler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit oldLimit{};
  getrlimit(RLIMIT_FSIZE, &oldLimit);
  rlimit limit = oldLimit;
  limit.rlim_cur = 8192;
  setrlimit(RLIMIT_FSIZE, &limit);
  bool threw = false;
  try {
    writePipelineCacheFile(file, driverData(device, 100000));
  } catch (const std::exception&) {
    threw = true;
  }
  setrlimit(RLIMIT_FSIZE, &oldLimit);
  std::signal(SIGXFSZ, oldHandler);
  EXPECT_TRUE(threw);
  EXPECT_EQ(readPipelineCacheFile(file, device), before) << "the write must go to a temporary name, then be renamed";
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"cache.bin"}) << "no temporary file left";
}

TEST(PipelineCache, LocationFollowsTheEnvironment) {
  const VkPhysicalDeviceProperties device = someDevice();
  const std::string name = "pipelines-10005-1234-a0a1a2a3a4a5a6a7a8a9aaabacadaeaf.bin";
  ScopedEnv env;
  env.set("VKDEMO_PIPELINE_CACHE", "/somewhere/cache");
  env.set("XDG_CACHE_HOME", "/xdg");
  env.set("HOME", "/home/someone");
  EXPECT_EQ(pipelineCacheFile(device), "/somewhere/cache/" + name);
  env.set("VKDEMO_PIPELINE_CACHE", "off");
  EXPECT_EQ(pipelineCacheFile(device), "");
  env.set("VKDEMO_PIPELINE_CACHE", nullptr);
  EXPECT_EQ(pipelineCacheFile(device), "/xdg/vkdemo/" + name);
  env.set("VKDEMO_PIPELINE_CACHE", "");
  EXPECT_EQ(pipelineCacheFile(device), "/xdg/vkdemo/" + name) << "empty is unset";
  env.set("XDG_CACHE_HOME", "relative/cache"); // the XDG spec says to ignore it
  EXPECT_EQ(pipelineCacheFile(device), "/home/someone/.cache/vkdemo/" + name);
  env.set("XDG_CACHE_HOME", nullptr);
  EXPECT_EQ(pipelineCacheFile(device), "/home/someone/.cache/vkdemo/" + name);
  env.set("HOME", nullptr);
  EXPECT_EQ(pipelineCacheFile(device), "") << "nowhere to keep it";
  VkPhysicalDeviceProperties other = device;
  other.pipelineCacheUUID[3] = 0;
  env.set("VKDEMO_PIPELINE_CACHE", "/c");
  EXPECT_NE(pipelineCacheFile(other), pipelineCacheFile(device)) << "one file per driver build";
}

// Through contexts on the real device: the file is written at the end, a damaged or foreign one is
// replaced by this driver's, "off" writes nothing, and an unwritable folder is harmless.
TEST(PipelineCacheGpu, ContextsReplaceADamagedCacheAndNeverFailOnIt) {
  TempDir dir;
  ScopedEnv env;
  env.set("VKDEMO_PIPELINE_CACHE", dir.path("cache").c_str());
  auto runContext = [](VkPhysicalDeviceProperties* props = nullptr) {
    Context ctx;
    ContextOptions options;
    options.validate = true;
    createContext(ctx, options);
    // A pipeline through the cache, so that a driver that keeps pipelines has one to keep.
    NormalMapPass pass;
    createNormalMapPass(ctx, pass);
    EXPECT_NE(normalMapPipeline(ctx, pass, GradientFilter::Sobel, Wrap::Repeat, Encoding::Unorm8, true), VK_NULL_HANDLE);
    destroyNormalMapPass(ctx, pass);
    if (props) *props = ctx.properties;
    const std::string file = ctx.pipelineCache.file;
    destroyContext(ctx);
    EXPECT_EQ(ctx.validationErrors.load(), 0);
    return file;
  };
  VkPhysicalDeviceProperties device{};
  const std::string file = runContext(&device);
  EXPECT_EQ(file, pipelineCacheFile(device));
  const std::vector<uint8_t> first = readPipelineCacheFile(file, device);
  ASSERT_FALSE(first.empty()) << file;
  EXPECT_TRUE(pipelineCacheHeaderMatches(first, device));

  const std::vector<uint8_t> good = readBytes(file);
  std::vector<uint8_t> cut(good.begin(), good.begin() + 40);
  VkPhysicalDeviceProperties foreign = device;
  foreign.pipelineCacheUUID[7] ^= 0x10;
  for (int damage = 0; damage < 3; ++damage) {
    SCOPED_TRACE(damage == 0 ? "garbage" : damage == 1 ? "truncated" : "another driver's");
    if (damage == 0) writeBytes(file, std::vector<uint8_t>(4096, 0xee));
    if (damage == 1) writeBytes(file, cut);
    if (damage == 2) writePipelineCacheFile(file, driverData(foreign));
    runContext();
    EXPECT_FALSE(readPipelineCacheFile(file, device).empty()) << "rewritten for this device";
  }

  env.set("VKDEMO_PIPELINE_CACHE", "off");
  EXPECT_EQ(runContext(), "");
  // A folder that cannot be made (a regular file is in the way): the run goes on as without a cache.
  writeBytes(dir.path("plain-file"), {1, 2, 3});
  env.set("VKDEMO_PIPELINE_CACHE", dir.path("plain-file/cache").c_str());
  EXPECT_NO_THROW(runContext());
}
