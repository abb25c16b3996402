#include "core/gltf/gltf_tangents.h"

#include "core/gltf/gltf_access.h"
#include "core/gltf/gltf_loader.h"
#include "core/gltf/gltf_writer.h"
#include "core/io/image_io.h"
#include "core/io/memory_budget.h"

#include <chrono>
#include <cstring>
#include <map>
#include <stdexcept>

namespace vkdemo {
namespace {

size_t alignUp(size_t n, size_t to) { return (n + to - 1) / to * to; }

struct Rewriter : GltfAccess {
  tinygltf::Model& out; // the same model as GltfAccess::model, written to
  int buffer;           // where new data goes

  // Accessor `index` with its elements taken in the order of `origin` (element i of the result
  // is element origin[i]), as a new accessor of the same type. Vertex attributes keep each element
  // on a 4-byte boundary (glTF §3.6.2.4), so short elements get a byteStride.
  int gather(int index, const std::vector<uint32_t>& origin, const std::string& what) {
    if (index < 0 || size_t(index) >= model.accessors.size())
      fail(what + ": accessor " + std::to_string(index) + " does not exist");
    tinygltf::Accessor a = model.accessors[size_t(index)];
    const size_t elem = elementSize(a), stride = alignUp(elem, 4);
    if (elem == 0) fail(what + " (accessor " + std::to_string(index) + "): unknown component type or type");
    for (size_t i = 0; i < origin.size(); ++i)
      if (origin[i] >= a.count)
        fail(what + " (accessor " + std::to_string(index) + ") has " + std::to_string(a.count) + " elements, POSITION more");
    // The new view first: growing the buffer must not move what is read below.
    const int view =
        appendBufferView(out, buffer, nullptr, origin.size() * stride, TINYGLTF_TARGET_ARRAY_BUFFER, stride == elem ? 0 : stride);
    std::vector<uint8_t> raw;
    const uint8_t* src = nullptr;
    size_t srcStride = elem;
    if (a.sparse.isSparse || a.bufferView < 0) {
      raw = readRaw(index, what);
      src = raw.data();
    } else {
      src = viewData(a.bufferView, a.byteOffset, a.count, elem, srcStride, what + " (accessor " + std::to_string(index) + ")");
    }
    uint8_t* dst = out.buffers[size_t(buffer)].data.data() + out.bufferViews[size_t(view)].byteOffset;
    for (size_t i = 0; i < origin.size(); ++i) std::memcpy(dst + i * stride, src + size_t(origin[i]) * srcStride, elem);
    a.bufferView = view;
    a.byteOffset = 0;
    a.count = origin.size();
    a.sparse.isSparse = false;
    // Every original element is still there, none changed: min and max stay right.
    out.accessors.push_back(a);
    return int(out.accessors.size() - 1);
  }
};

} // namespace

tinygltf::Model readGltfModel(const std::string& path, uint64_t maxBytes) {
  ParsedGltf parsed = parseGltf(path, maxBytes);
  tinygltf::Model& model = parsed.model;
  // Every view is copied into the output, used or not: each must lie inside its buffer.
  const GltfAccess access{path, model};
  for (size_t v = 0; v < model.bufferViews.size(); ++v) access.checkedView(int(v), "buffer view " + std::to_string(v));
  for (size_t i = 0; i < model.images.size(); ++i) {
    tinygltf::Image& image = model.images[i];
    if (image.bufferView >= 0) continue;
    const auto& bytes = parsed.encodedImages[i];
    if (bytes.empty()) throw InputError(path + ": image " + std::to_string(i) + " could not be read");
    if (model.buffers.empty() || !model.buffers.back().uri.empty() || model.buffers.back().name != "vkdemo images") {
      model.buffers.emplace_back();
      model.buffers.back().name = "vkdemo images"; // packed into buffer 0 when written
    }
    image.bufferView = appendBufferView(model, int(model.buffers.size() - 1), bytes.data(), bytes.size(), 0);
    image.mimeType = imageMimeType(bytes);
    image.uri.clear();
  }
  return model;
}

GltfTangentReport addTangents(tinygltf::Model& model, TangentMethod method, bool force, const std::string& file,
                              uint64_t maxBytes) {
  GltfTangentReport report;
  model.buffers.emplace_back();
  MemoryBudget budget(file, decodeByteLimit(DecodeLimits{0, maxBytes}));
  Rewriter R{{file, model, &budget}, model, int(model.buffers.size() - 1)};
  for (size_t mi = 0; mi < model.meshes.size(); ++mi) {
    tinygltf::Mesh& mesh = model.meshes[mi];
    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      tinygltf::Primitive& p = mesh.primitives[pi];
      const std::string what = "mesh " + std::to_string(mi) + (mesh.name.empty() ? "" : " '" + mesh.name + "'") +
                               " primitive " + std::to_string(pi);
      auto skip = [&](const std::string& why) {
        ++report.primitivesSkipped;
        report.notes.push_back(file + ": " + what + ": " + why);
      };
      if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != TINYGLTF_MODE_TRIANGLE_STRIP && p.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        ++report.primitivesSkipped; // points and lines: no surface, no frame (not worth a line each)
        continue;
      }
      if (p.attributes.count("TANGENT") && !force) {
        ++report.primitivesKept;
        continue;
      }
      for (const auto& [name, value] : p.extensions)
        if (refersIntoBuffers(name)) R.fail(what + ": uses " + name + ", which vkdemo tangents cannot rewrite");
      int texCoord = 0;
      if (p.material >= 0) {
        if (size_t(p.material) >= model.materials.size()) R.fail(what + ": material " + std::to_string(p.material) + " does not exist");
        texCoord = std::max(0, model.materials[size_t(p.material)].normalTexture.texCoord);
      }
      const std::string uvName = "TEXCOORD_" + std::to_string(texCoord);
      auto pos = p.attributes.find("POSITION");
      if (pos == p.attributes.end()) R.fail(what + ": has no POSITION");
      if (!p.attributes.count("NORMAL")) {
        // glTF draws it with flat normals, which no shared vertex can carry: give it NORMAL first.
        skip("no NORMAL (drawn flat), so no tangent frame to add");
        continue;
      }
      if (!p.attributes.count(uvName)) {
        skip("no " + uvName + ": tangents need texture coordinates");
        continue;
      }
      const std::vector<float> positions = R.read(pos->second, 3, what + " POSITION");
      const std::vector<float> normals = R.read(p.attributes.at("NORMAL"), 3, what + " NORMAL");
      const std::vector<float> uvs = R.read(p.attributes.at(uvName), 2, what + " " + uvName);
      const size_t n = positions.size() / 3;
      if (normals.size() != 3 * n || uvs.size() != 2 * n)
        R.fail(what + ": NORMAL and " + uvName + " must have as many elements as POSITION (" + std::to_string(n) + ")");
      std::vector<uint32_t> indices;
      if (p.indices >= 0) indices = R.readIndices(p.indices, what + " indices");
      else {
        indices.resize(n);
        for (size_t i = 0; i < n; ++i) indices[i] = uint32_t(i);
      }
      for (size_t i = 0; i < indices.size(); ++i)
        if (indices[i] >= n)
          R.fail(what + ": index " + std::to_string(indices[i]) + " (at " + std::to_string(i) + ") is beyond the " +
                 std::to_string(n) + " vertices");
      Mesh m;
      m.indices = GltfAccess::triangleList(indices, p.mode);
      if (m.indices.empty()) {
        skip("no whole triangle");
        continue;
      }
      m.vertices.resize(n);
      for (size_t i = 0; i < n; ++i) {
        Vertex& v = m.vertices[i];
        v.position = glm::vec3(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
        const glm::vec3 normal(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
        const float len = glm::length(normal);
        v.normal = len > 0.0f ? normal / len : glm::vec3(0.0f);
        v.uv = glm::vec2(uvs[2 * i], uvs[2 * i + 1]);
      }
      // Each corner's vertex before the splits (for a list, the file's own indices).
      const std::vector<uint32_t> strip = p.mode == TINYGLTF_MODE_TRIANGLES ? std::vector<uint32_t>() : m.indices;
      const std::vector<uint32_t>& before = p.mode == TINYGLTF_MODE_TRIANGLES ? indices : strip;
      TangentReport t;
      const auto t0 = std::chrono::steady_clock::now();
      try {
        t = computeTangents(m, method);
        report.tangentsMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      } catch (const std::invalid_argument& e) {
        skip(e.what());
        continue;
      }
      // computeTangents appends copies and redirects corners, in corner order: each copy's
      // original is the vertex its first corner had before.
      std::vector<uint32_t> origin(m.vertices.size(), UINT32_MAX);
      for (uint32_t i = 0; i < n; ++i) origin[i] = i;
      for (size_t c = 0; c < m.indices.size(); ++c)
        if (origin[m.indices[c]] == UINT32_MAX) origin[m.indices[c]] = before[c];
      for (uint32_t o : origin)
        if (o == UINT32_MAX) throw std::logic_error(file + ": " + what + ": a vertex copy no corner uses");

      // Room for this primitive's new data at once (one growth, not one per attribute).
      size_t need = m.indices.size() * 4 + m.vertices.size() * 16;
      auto stridedSize = [&](int accessor) {
        return accessor >= 0 && size_t(accessor) < model.accessors.size()
                   ? alignUp(GltfAccess::elementSize(model.accessors[size_t(accessor)]), 4) * m.vertices.size() + 4
                   : 0;
      };
      for (const auto& [name, accessor] : p.attributes) need += stridedSize(accessor);
      for (const auto& target : p.targets)
        for (const auto& [name, accessor] : target) need += stridedSize(accessor);
      auto& bytes = model.buffers[size_t(R.buffer)].data;
      bytes.reserve(bytes.size() + need + 64);

      std::map<std::string, int> attributes;
      for (const auto& [name, accessor] : p.attributes)
        if (name != "TANGENT") attributes[name] = R.gather(accessor, origin, what + " " + name);
      for (size_t ti = 0; ti < p.targets.size(); ++ti) {
        // A target's TANGENT moves the file's frames, which are being replaced: it has no meaning for ours.
        p.targets[ti].erase("TANGENT");
        for (auto& [name, accessor] : p.targets[ti])
          accessor = R.gather(accessor, origin, what + " morph target " + std::to_string(ti) + " " + name);
      }
      std::vector<float> tangents(4 * m.vertices.size());
      for (size_t i = 0; i < m.vertices.size(); ++i)
        std::memcpy(&tangents[4 * i], &m.vertices[i].tangent, 4 * sizeof(float));
      attributes["TANGENT"] = appendAccessor(model, R.buffer, tangents.data(), m.vertices.size(), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                             TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
      p.attributes = std::move(attributes);

      // 16-bit indices while they fit (65535 is primitive restart); 32-bit beyond.
      if (m.vertices.size() <= 65535) {
        std::vector<uint16_t> small(m.indices.begin(), m.indices.end());
        p.indices = appendAccessor(model, R.buffer, small.data(), small.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                   TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      } else {
        p.indices = appendAccessor(model, R.buffer, m.indices.data(), m.indices.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                   TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      }
      if (p.mode != TINYGLTF_MODE_TRIANGLES) ++report.stripsConverted;
      p.mode = TINYGLTF_MODE_TRIANGLES;
      ++report.primitivesProcessed;
      report.verticesIn += n;
      report.verticesOut += m.vertices.size();
      report.verticesSplit += t.verticesAdded;
    }
  }
  return report;
}

} // namespace vkdemo
