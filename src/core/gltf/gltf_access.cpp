#include "core/gltf/gltf_access.h"

namespace vkdemo {

std::vector<uint8_t> GltfAccess::readRaw(int index, const std::string& what) const {
  if (index < 0 || size_t(index) >= model.accessors.size())
    fail(what + ": accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& a = model.accessors[size_t(index)];
  const std::string name = what + " (accessor " + std::to_string(index) + ")";
  const Shape s = shape(a, name, elementSize(a));
  std::vector<uint8_t> out(s.count * s.elemSize, 0); // no buffer view: zeros (glTF §3.6.2.3)
  if (a.bufferView >= 0) {
    size_t stride = 0;
    const uint8_t* base = viewData(a.bufferView, a.byteOffset, s.count, s.elemSize, stride, name);
    if (stride == s.elemSize) {
      if (s.count) std::memcpy(out.data(), base, s.count * s.elemSize);
    } else {
      for (size_t i = 0; i < s.count; ++i) std::memcpy(out.data() + i * s.elemSize, base + i * stride, s.elemSize);
    }
  }
  if (a.sparse.isSparse)
    forEachSparse(a, s, name, [&](size_t target, const uint8_t* value) { std::memcpy(out.data() + target * s.elemSize, value, s.elemSize); });
  return out;
}

} // namespace vkdemo
