// libFuzzer target: the glTF loader on arbitrary bytes, as .glb or .gltf, never touching the
// file system (no base folder: external buffers and images are refused). A refused file is an
// InputError; anything else escaping, a crash or a sanitizer report is a finding.
#include "core/gltf_loader.h"
#include "core/image_io.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> bytes(data, data + size);
  try {
    vkdemo::loadGltfFromMemory(bytes, "fuzz-input", "");
  } catch (const vkdemo::InputError&) {
  }
  return 0;
}
