#include "core/gltf_access.h"

namespace vkdemo {

std::vector<uint8_t> GltfAccess::readRaw(int index, const std::string& what) const {
  if (index < 0 || size_t(index) >= model.accessors.size())
    fail(what + ": accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& a = model.accessors[size_t(index)];
  const std::string name = what + " (accessor " + std::to_string(index) + ")";
  const size_t elemSize = elementSize(a);
  if (elemSize == 0) fail(name + ": unknown component type " + std::to_string(a.componentType) + " or type " + std::to_string(a.type));
  if (uint64_t(a.count) > (uint64_t(1) << 28)) fail(name + ": count " + std::to_string(a.count) + " is out of range");
  const size_t count = size_t(a.count);
  std::vector<uint8_t> out(count * elemSize, 0); // no buffer view: zeros (glTF §3.6.2.3)
  if (a.bufferView >= 0) {
    size_t stride = 0;
    const uint8_t* base = viewData(a.bufferView, a.byteOffset, count, elemSize, stride, name);
    if (stride == elemSize) {
      if (count) std::memcpy(out.data(), base, count * elemSize);
    } else {
      for (size_t i = 0; i < count; ++i) std::memcpy(out.data() + i * elemSize, base + i * stride, elemSize);
    }
  }
  if (a.sparse.isSparse) {
    const auto& sp = a.sparse;
    if (sp.count <= 0 || size_t(sp.count) > a.count) fail(name + ": sparse count " + std::to_string(sp.count) + " is out of range");
    const int isize = componentSize(sp.indices.componentType);
    if (isize == 0 || sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
      fail(name + ": sparse indices have an invalid component type");
    size_t istride = 0, vstride = 0;
    const uint8_t* idx = viewData(sp.indices.bufferView, size_t(sp.indices.byteOffset), size_t(sp.count), size_t(isize),
                                  istride, name + " sparse indices");
    const uint8_t* val =
        viewData(sp.values.bufferView, size_t(sp.values.byteOffset), size_t(sp.count), elemSize, vstride, name + " sparse values");
    for (size_t i = 0; i < size_t(sp.count); ++i) {
      const double target = component(idx + i * size_t(isize), sp.indices.componentType, false);
      if (target >= double(count)) fail(name + ": sparse index " + std::to_string(size_t(target)) + " is past its count");
      std::memcpy(out.data() + size_t(target) * elemSize, val + i * elemSize, elemSize);
    }
  }
  return out;
}

} // namespace vkdemo
