// libFuzzer target: the glTF loader on arbitrary bytes, as .glb or .gltf, never touching the
// file system (no base folder: external buffers and images are refused). A refused file is an
// InputError; anything else escaping, a crash or a sanitizer report is a finding.
#include "core/gltf/gltf_loader.h"
#include "core/io/image_io.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> bytes(data, data + size);
  try {
    // A limit well below run.sh's -malloc_limit_mb, so that what the loader refuses is never a finding.
    vkdemo::loadGltfFromMemory(bytes, "fuzz-input", "", nullptr, vkdemo::TangentMethod::MikkTSpace, uint64_t(64) << 20);
  } catch (const vkdemo::InputError&) {
  }
  return 0;
}
