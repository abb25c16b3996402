#include "gltf_fixture.h"

#include <cstring>
#include <stdexcept>

// Debian's libtinygltf-dev ships the implementation compiled in libtinygltf.so: the header is
// included without TINYGLTF_IMPLEMENTATION.
#include <tiny_gltf.h>

namespace vkdemo::test {
namespace {

// Images are never needed here: skip decoding them.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

// Element i of a float accessor of `components` floats, through its buffer view's stride.
struct FloatAccessor {
  const unsigned char* data = nullptr;
  size_t stride = 0, count = 0;
  const float* operator[](size_t i) const { return reinterpret_cast<const float*>(data + i * stride); }
};

FloatAccessor floatAccessor(const tinygltf::Model& model, int index, int type, const std::string& what,
                            const std::string& path) {
  const tinygltf::Accessor& a = model.accessors.at(size_t(index));
  if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || a.type != type || a.bufferView < 0)
    throw std::runtime_error(path + ": " + what + " is not a float accessor of the expected type");
  const tinygltf::BufferView& view = model.bufferViews.at(size_t(a.bufferView));
  FloatAccessor f;
  const size_t elementSize = size_t(tinygltf::GetNumComponentsInType(uint32_t(type))) * 4;
  f.stride = view.byteStride ? view.byteStride : elementSize;
  f.count = a.count;
  const std::vector<unsigned char>& buffer = model.buffers.at(size_t(view.buffer)).data;
  const size_t offset = view.byteOffset + a.byteOffset;
  if (a.count && offset + (a.count - 1) * f.stride + elementSize > buffer.size())
    throw std::runtime_error(path + ": " + what + " runs past the end of its buffer");
  f.data = buffer.data() + offset;
  return f;
}

std::vector<uint32_t> readIndices(const tinygltf::Model& model, int index, size_t vertexCount, const std::string& path) {
  std::vector<uint32_t> out;
  if (index < 0) {
    for (size_t i = 0; i < vertexCount; ++i) out.push_back(uint32_t(i));
    return out;
  }
  const tinygltf::Accessor& a = model.accessors.at(size_t(index));
  const tinygltf::BufferView& view = model.bufferViews.at(size_t(a.bufferView));
  const size_t size = a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                      : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                      : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                                   : 0;
  if (!size || a.type != TINYGLTF_TYPE_SCALAR) throw std::runtime_error(path + ": indices of an unsupported type");
  const size_t stride = view.byteStride ? view.byteStride : size;
  const std::vector<unsigned char>& buffer = model.buffers.at(size_t(view.buffer)).data;
  const size_t offset = view.byteOffset + a.byteOffset;
  if (a.count && offset + (a.count - 1) * stride + size > buffer.size())
    throw std::runtime_error(path + ": indices run past the end of their buffer");
  for (size_t i = 0; i < a.count; ++i) {
    uint32_t v = 0;
    std::memcpy(&v, buffer.data() + offset + i * stride, size); // little-endian, as glTF is
    if (v >= vertexCount) throw std::runtime_error(path + ": index " + std::to_string(v) + " out of range");
    out.push_back(v);
  }
  return out;
}

} // namespace

std::vector<FixturePrimitive> loadFixturePrimitives(const std::string& path) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skipImage, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = path.size() >= 4 && path.compare(path.size() - 4, 4, ".glb") == 0;
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok) throw std::runtime_error(path + ": " + (err.empty() ? "cannot be read as glTF" : err));
  std::vector<FixturePrimitive> out;
  for (const tinygltf::Mesh& mesh : model.meshes)
    for (const tinygltf::Primitive& p : mesh.primitives) {
      if (p.mode != TINYGLTF_MODE_TRIANGLES) continue;
      const auto attribute = [&](const char* name) {
        auto it = p.attributes.find(name);
        return it == p.attributes.end() ? -1 : it->second;
      };
      if (attribute("POSITION") < 0 || attribute("NORMAL") < 0)
        throw std::runtime_error(path + ": a triangle primitive without POSITION or NORMAL");
      const FloatAccessor position = floatAccessor(model, attribute("POSITION"), TINYGLTF_TYPE_VEC3, "POSITION", path);
      const FloatAccessor normal = floatAccessor(model, attribute("NORMAL"), TINYGLTF_TYPE_VEC3, "NORMAL", path);
      FixturePrimitive f;
      f.hasTexcoords = attribute("TEXCOORD_0") >= 0;
      f.hasTangents = attribute("TANGENT") >= 0;
      FloatAccessor uv, tangent;
      if (f.hasTexcoords) uv = floatAccessor(model, attribute("TEXCOORD_0"), TINYGLTF_TYPE_VEC2, "TEXCOORD_0", path);
      if (f.hasTangents) tangent = floatAccessor(model, attribute("TANGENT"), TINYGLTF_TYPE_VEC4, "TANGENT", path);
      if (normal.count != position.count || (f.hasTexcoords && uv.count != position.count) ||
          (f.hasTangents && tangent.count != position.count))
        throw std::runtime_error(path + ": attributes of different lengths in one primitive");
      for (size_t i = 0; i < position.count; ++i) {
        Vertex v{};
        v.position = glm::vec3(position[i][0], position[i][1], position[i][2]);
        v.normal = glm::vec3(normal[i][0], normal[i][1], normal[i][2]);
        if (f.hasTexcoords) v.uv = glm::vec2(uv[i][0], uv[i][1]);
        if (f.hasTangents) v.tangent = glm::vec4(tangent[i][0], tangent[i][1], tangent[i][2], tangent[i][3]);
        f.mesh.vertices.push_back(v);
      }
      f.mesh.indices = readIndices(model, p.indices, position.count, path);
      out.push_back(std::move(f));
    }
  if (out.empty()) throw std::runtime_error(path + ": no triangle primitive");
  return out;
}

} // namespace vkdemo::test
