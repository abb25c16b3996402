// Checked access to a parsed glTF's accessors, shared by the loader (gltf_loader.cpp) and the
// tools that rewrite a file (gltf_tangents.cpp): every index, range and stride is checked
// against the views and buffers before a byte is read, and any problem is an InputError
// "FILE: what is wrong".
#pragma once
#include "core/io/checked_size.h"
#include "core/io/errors.h"
#include "core/io/memory_budget.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace vkdemo {

struct GltfAccess {
  const std::string& file;
  const tinygltf::Model& model;
  MemoryBudget* budget = nullptr; // charged for every copy of an accessor (none: unlimited)

  [[noreturn]] void fail(const std::string& what) const { throw InputError(file + ": " + what); }

  static int componentSize(int type) {
    switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
    }
  }

  // One component as a float: normalized integers map to [0, 1] or [−1, 1] (glTF §3.11).
  static double component(const uint8_t* p, int type, bool normalized) {
    switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    }
  }

  // The bytes of `count` elements of `elemSize` bytes with `stride`, starting `offset` into
  // buffer view `viewIndex`, all checked against the view and its buffer (CheckedSize: no sum
  // or product of declared numbers can wrap past a check).
  const uint8_t* viewData(int viewIndex, CheckedSize offset, CheckedSize count, size_t elemSize, size_t& stride,
                          const std::string& what) const {
    const tinygltf::BufferView& view = checkedView(viewIndex, what);
    const auto& data = model.buffers[size_t(view.buffer)].data;
    stride = view.byteStride ? size_t(view.byteStride) : elemSize;
    if (stride < elemSize) fail(what + ": byteStride " + std::to_string(stride) + " is smaller than an element");
    // The last element ends at offset + stride·(count − 1) + elemSize.
    if (!count.ok()) fail(what + ": count is out of range");
    const CheckedSize end = count.value() == 0 ? offset : offset + CheckedSize(stride) * (count.value() - 1) + elemSize;
    if (!end.fitsIn(view.byteLength))
      fail(what + ": needs " + (end.ok() ? std::to_string(end.value()) : std::string("more than 2^64")) + " bytes of buffer view " +
           std::to_string(viewIndex) + ", which has " + std::to_string(view.byteLength));
    return data.data() + view.byteOffset + offset.value();
  }

  // Buffer view `viewIndex`, checked to lie inside its buffer.
  const tinygltf::BufferView& checkedView(int viewIndex, const std::string& what) const {
    if (viewIndex < 0 || size_t(viewIndex) >= model.bufferViews.size())
      fail(what + ": buffer view " + std::to_string(viewIndex) + " does not exist");
    const tinygltf::BufferView& view = model.bufferViews[size_t(viewIndex)];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
      fail(what + ": buffer " + std::to_string(view.buffer) + " does not exist");
    const size_t size = model.buffers[size_t(view.buffer)].data.size();
    if (!(CheckedSize(view.byteOffset) + view.byteLength).fitsIn(size))
      fail(what + ": buffer view " + std::to_string(viewIndex) + " (offset " + std::to_string(view.byteOffset) + ", length " +
           std::to_string(view.byteLength) + ") runs past the end of buffer " + std::to_string(view.buffer) + " (" +
           std::to_string(size) + " bytes)");
    return view;
  }

  // An accessor's element count and size, checked; with `budget`, the `outBytesPerElement`
  // bytes a copy of it takes are charged before anything is allocated.
  struct Shape {
    size_t count, elemSize;
    int components, componentSize;
  };
  Shape shape(const tinygltf::Accessor& a, const std::string& name, size_t outBytesPerElement) const {
    const int n = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    const int csize = componentSize(a.componentType);
    if (n <= 0) fail(name + ": unknown type " + std::to_string(a.type));
    if (csize == 0) fail(name + ": unknown component type " + std::to_string(a.componentType));
    const Shape s{size_t(a.count), size_t(csize) * size_t(n), n, csize};
    if (a.bufferView >= 0) {
      size_t stride = 0; // the bytes that back every element exist: checked before any allocation
      viewData(a.bufferView, a.byteOffset, s.count, s.elemSize, stride, name);
    }
    if (budget) budget->charge(CheckedSize(s.count) * outBytesPerElement, name + " (" + std::to_string(a.count) + " elements)");
    return s;
  }

  // Sparse substitution (glTF §3.6.2.3): `store(target, valueBytes)` for each of its elements,
  // every index checked against `count`.
  template <class Store> void forEachSparse(const tinygltf::Accessor& a, const Shape& s, const std::string& name, Store&& store) const {
    const auto& sp = a.sparse;
    if (sp.count <= 0 || size_t(sp.count) > s.count) fail(name + ": sparse count " + std::to_string(sp.count) + " is out of range");
    // glTF §5.1.5: unsigned byte, short or int (a signed index could point before the array).
    if (sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(name + ": sparse indices have an invalid component type (glTF allows unsigned 8, 16 or 32-bit)");
    const int isize = componentSize(sp.indices.componentType);
    size_t istride = 0, vstride = 0;
    const uint8_t* idx = viewData(sp.indices.bufferView, sp.indices.byteOffset, sp.count, size_t(isize), istride, name + " sparse indices");
    const uint8_t* val = viewData(sp.values.bufferView, sp.values.byteOffset, sp.count, s.elemSize, vstride, name + " sparse values");
    for (size_t i = 0; i < size_t(sp.count); ++i) {
      const uint64_t target = uint64_t(component(idx + i * istride, sp.indices.componentType, false));
      if (target >= s.count) fail(name + ": sparse index " + std::to_string(target) + " is past its count");
      store(size_t(target), val + i * vstride);
    }
  }

  // Accessor `index` as `components` doubles per element (sparse substitution applied).
  // Any component type is accepted and converted: the core spec's normalized texcoords and
  // KHR_mesh_quantization's integer attributes alike.
  template <typename T = float> std::vector<T> read(int index, int components, const std::string& what) const {
    if (index < 0 || size_t(index) >= model.accessors.size())
      fail(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model.accessors[size_t(index)];
    const std::string name = what + " (accessor " + std::to_string(index) + ")";
    const int n = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    if (n != components)
      fail(name + ": has " + std::to_string(n) + " components per element, expected " + std::to_string(components));
    const Shape s = shape(a, name, sizeof(T) * size_t(n));
    const int csize = s.componentSize;
    std::vector<T> out(s.count * size_t(n), T(0));
    auto convert = [&](size_t i, const uint8_t* p) {
      for (int c = 0; c < n; ++c) out[i * size_t(n) + size_t(c)] = T(component(p + size_t(c * csize), a.componentType, a.normalized));
    };
    if (a.bufferView >= 0) {
      size_t stride = 0;
      const uint8_t* base = viewData(a.bufferView, a.byteOffset, s.count, s.elemSize, stride, name);
      constexpr int native = std::is_same_v<T, float> ? TINYGLTF_COMPONENT_TYPE_FLOAT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
      if (s.count > 0 && a.componentType == native && stride == s.elemSize) {
        std::memcpy(out.data(), base, s.count * s.elemSize); // the common case: tightly packed, no conversion
      } else {
        for (size_t i = 0; i < s.count; ++i) convert(i, base + i * stride);
      }
    }
    if (a.sparse.isSparse) forEachSparse(a, s, name, convert);
    if constexpr (std::is_same_v<T, float>)
      for (size_t i = 0; i < out.size(); ++i)
        if (!std::isfinite(out[i])) fail(name + ": element " + std::to_string(i / size_t(n)) + " is not a finite number");
    return out;
  }

  std::vector<uint32_t> readIndices(int index, const std::string& what) const {
    const tinygltf::Accessor& a = model.accessors.at(size_t(index)); // range checked by read()
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(what + ": indices must be unsigned 8, 16 or 32-bit integers");
    return read<uint32_t>(index, 1, what);
  }

  // Triangle list from a primitive's (or the implicit 0..n−1) index stream, strips and fans converted.
  static std::vector<uint32_t> triangleList(const std::vector<uint32_t>& in, int mode) {
    std::vector<uint32_t> out;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      out.assign(in.begin(), in.begin() + std::ptrdiff_t(in.size() / 3 * 3));
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 0; i + 2 < in.size(); ++i) {
        // Every other triangle of a strip has its first two corners swapped to keep the winding.
        if (i % 2 == 0) out.insert(out.end(), {in[i], in[i + 1], in[i + 2]});
        else out.insert(out.end(), {in[i + 1], in[i], in[i + 2]});
      }
    } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      for (size_t i = 1; i + 1 < in.size(); ++i) out.insert(out.end(), {in[i], in[i + 1], in[0]});
    }
    return out;
  }


  // Accessor `index`'s elements as they are stored (sparse substitution applied), tightly
  // packed: elementSize() bytes each. For copying an attribute of any type unchanged.
  std::vector<uint8_t> readRaw(int index, const std::string& what) const;
  static size_t elementSize(const tinygltf::Accessor& a) {
    return size_t(componentSize(a.componentType)) * size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
  }
};

} // namespace vkdemo
