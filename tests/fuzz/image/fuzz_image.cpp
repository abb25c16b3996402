// libFuzzer target: readHeightField on arbitrary bytes. Refusing an input (InputError) is the
// expected answer to garbage; anything else escaping, a crash, a sanitizer report, a hang past
// -timeout or memory past -rss_limit_mb is a finding.
#include "core/maps/height_image.h"
#include "formats.h"

#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace {

std::string folder;

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Each input becomes a file: readHeightField reads paths, and must see a regular file.
  char pattern[] = "/tmp/vkdemo-fuzz-image-XXXXXX";
  if (!::mkdtemp(pattern)) std::abort();
  folder = pattern;
  // One thread: a finding reproduces, and the 2-core machine is not oversubscribed.
  OIIO::attribute("threads", 1);
  OIIO::attribute("exr_threads", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string path = folder + "/input." + vkdemo::fuzz::kExtensions[data[0] % vkdemo::fuzz::kExtensionCount];
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  std::fwrite(data + 1, 1, size - 1, f);
  std::fclose(f);
  // Small limits: the refusal path is what a hostile header should reach, quickly.
  vkdemo::DecodeLimits limits;
  limits.maxTexels = uint64_t(1) << 22;
  limits.maxBytes = uint64_t(256) << 20;
  try {
    vkdemo::readHeightField(path, vkdemo::Channel::Luma, limits);
  } catch (const vkdemo::InputError&) {
  }
  ::unlink(path.c_str());
  return 0;
}
