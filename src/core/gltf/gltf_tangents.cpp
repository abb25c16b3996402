#include "core/gltf/gltf_tangents.h"

#include "core/gltf/gltf_access.h"
#include "core/io/checked_size.h"
#include "core/gltf/gltf_loader.h"
#include "core/io/image_io.h"
#include "core/io/memory_budget.h"
#include "core/io/output_file.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

namespace vkdemo {
namespace {

size_t alignUp(size_t n, size_t to) { return (n + to - 1) / to * to; }

std::string mimeTypeOf(const std::vector<unsigned char>& bytes) {
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0) return "image/png";
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) return "image/jpeg";
  if (bytes.size() >= 12 && std::memcmp(bytes.data(), "RIFF", 4) == 0 && std::memcmp(bytes.data() + 8, "WEBP", 4) == 0)
    return "image/webp";
  if (bytes.size() >= 4 && std::memcmp(bytes.data(), "\xABKTX", 4) == 0) return "image/ktx2";
  return "application/octet-stream";
}

// Appends bytes to `buffer` as a new buffer view (4-byte aligned, as every accessor needs).
int addView(tinygltf::Model& model, int buffer, const void* data, size_t bytes, int target, size_t stride = 0) {
  auto& b = model.buffers[size_t(buffer)].data;
  b.resize(alignUp(b.size(), 4), 0);
  const size_t offset = b.size();
  // Without data: the bytes are zeros, for the caller to fill.
  if (data) b.insert(b.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
  else b.resize(offset + bytes, 0);
  tinygltf::BufferView view;
  view.buffer = buffer;
  view.byteOffset = offset;
  view.byteLength = bytes;
  view.byteStride = stride;
  view.target = target;
  model.bufferViews.push_back(view);
  return int(model.bufferViews.size() - 1);
}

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
    const int view = addView(out, buffer, nullptr, origin.size() * stride, TINYGLTF_TARGET_ARRAY_BUFFER, stride == elem ? 0 : stride);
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

  int addAccessor(const void* data, size_t bytes, int target, int componentType, int type, size_t count) {
    tinygltf::Accessor a;
    a.bufferView = addView(out, buffer, data, bytes, target);
    a.componentType = componentType;
    a.type = type;
    a.count = count;
    out.accessors.push_back(a);
    return int(out.accessors.size() - 1);
  }
};

// Extensions that point into accessors or buffer views from places this code does not rewrite.
const std::set<std::string> kBufferReferencingExtensions = {"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                                            "KHR_meshopt_compression", "EXT_mesh_gpu_instancing"};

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
    image.bufferView = addView(model, int(model.buffers.size() - 1), bytes.data(), bytes.size(), 0);
    image.mimeType = mimeTypeOf(bytes);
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
        if (kBufferReferencingExtensions.count(name)) R.fail(what + ": uses " + name + ", which vkdemo tangents cannot rewrite");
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
      attributes["TANGENT"] = R.addAccessor(tangents.data(), tangents.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER,
                                            TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, m.vertices.size());
      p.attributes = std::move(attributes);

      // 16-bit indices while they fit (65535 is primitive restart); 32-bit beyond.
      if (m.vertices.size() <= 65535) {
        std::vector<uint16_t> small(m.indices.begin(), m.indices.end());
        p.indices = R.addAccessor(small.data(), small.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER,
                                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, small.size());
      } else {
        p.indices = R.addAccessor(m.indices.data(), m.indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER,
                                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, m.indices.size());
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

namespace {

// Drops the accessors and buffer views nothing refers to and packs every buffer into buffer 0.
void pack(tinygltf::Model& model, const std::string& file) {
  for (const std::string& ext : model.extensionsUsed)
    if (kBufferReferencingExtensions.count(ext))
      throw InputError(file + ": uses " + ext + ", whose references into the buffers vkdemo cannot rewrite");
  const size_t nAccessors = model.accessors.size(), nViews = model.bufferViews.size();
  auto checkAccessor = [&](int i) {
    if (i < -1 || i >= int(nAccessors)) throw InputError(file + ": accessor " + std::to_string(i) + " does not exist");
  };
  auto checkView = [&](int i) {
    if (i < -1 || i >= int(nViews)) throw InputError(file + ": buffer view " + std::to_string(i) + " does not exist");
  };
  // Every place the core specification names an accessor, each visited through `f`.
  auto forEachAccessorReference = [&](auto&& f) {
    for (auto& mesh : model.meshes)
      for (auto& p : mesh.primitives) {
        for (auto& [name, a] : p.attributes) f(a);
        f(p.indices);
        for (auto& target : p.targets)
          for (auto& [name, a] : target) f(a);
      }
    for (auto& skin : model.skins) f(skin.inverseBindMatrices);
    for (auto& animation : model.animations)
      for (auto& s : animation.samplers) {
        f(s.input);
        f(s.output);
      }
  };
  std::vector<int> newAccessor(nAccessors, -1), newView(nViews, -1);
  forEachAccessorReference([&](int& a) {
    checkAccessor(a);
    if (a >= 0) newAccessor[size_t(a)] = 0;
  });
  std::vector<tinygltf::Accessor> accessors;
  for (size_t i = 0; i < nAccessors; ++i)
    if (newAccessor[i] == 0) {
      newAccessor[i] = int(accessors.size());
      accessors.push_back(model.accessors[i]);
    }
  forEachAccessorReference([&](int& a) {
    if (a >= 0) a = newAccessor[size_t(a)];
  });
  auto forEachViewReference = [&](auto&& f) {
    for (auto& a : accessors) {
      f(a.bufferView);
      if (a.sparse.isSparse) {
        f(a.sparse.indices.bufferView);
        f(a.sparse.values.bufferView);
      }
    }
    for (auto& image : model.images) f(image.bufferView);
  };
  forEachViewReference([&](int& v) {
    checkView(v);
    if (v >= 0) newView[size_t(v)] = 0;
  });
  for (size_t i = 0; i < nViews; ++i) {
    if (newView[i] != 0) continue;
    const tinygltf::BufferView& view = model.bufferViews[i];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
      throw InputError(file + ": buffer view " + std::to_string(i) + ": buffer " + std::to_string(view.buffer) + " does not exist");
    if (!(CheckedSize(view.byteOffset) + view.byteLength).fitsIn(model.buffers[size_t(view.buffer)].data.size()))
      throw InputError(file + ": buffer view " + std::to_string(i) + " runs past the end of its buffer");
  }
  tinygltf::Buffer packed;
  packed.name = model.buffers.empty() ? "" : model.buffers[0].name;
  packed.extras = model.buffers.empty() ? tinygltf::Value() : model.buffers[0].extras;
  // Where the views in use already fill one buffer end to end, in order (the usual case after
  // addTangents: every primitive rewritten), that buffer is kept as it is, not copied.
  int whole = -1;
  size_t end = 0;
  for (size_t i = 0; i < nViews; ++i) {
    if (newView[i] != 0) continue;
    const tinygltf::BufferView& view = model.bufferViews[i];
    if (whole == -1) whole = view.buffer;
    if (view.buffer != whole || view.byteOffset != alignUp(end, 4)) {
      whole = -2;
      break;
    }
    end = view.byteOffset + view.byteLength;
  }
  if (whole >= 0 && alignUp(end, 4) == alignUp(model.buffers[size_t(whole)].data.size(), 4)) {
    packed.data = std::move(model.buffers[size_t(whole)].data);
  } else {
    whole = -1;
    // Views may overlap: their copies can add up to far more than the buffers hold.
    CheckedSize total = 0;
    for (size_t i = 0; i < nViews; ++i)
      if (newView[i] == 0) total = total + 3 + model.bufferViews[i].byteLength;
    MemoryBudget(file, decodeByteLimit({})).charge(total, "the packed buffer views");
    packed.data.reserve(size_t(total.value()));
  }
  std::vector<tinygltf::BufferView> views;
  for (size_t i = 0; i < nViews; ++i) {
    if (newView[i] != 0) continue;
    tinygltf::BufferView view = model.bufferViews[i];
    if (whole < 0) {
      const auto& data = model.buffers[size_t(view.buffer)].data;
      packed.data.resize(alignUp(packed.data.size(), 4), 0);
      const size_t offset = packed.data.size();
      packed.data.insert(packed.data.end(), data.begin() + std::ptrdiff_t(view.byteOffset),
                         data.begin() + std::ptrdiff_t(view.byteOffset + view.byteLength));
      view.byteOffset = offset;
    }
    view.buffer = 0;
    newView[i] = int(views.size());
    views.push_back(view);
  }
  forEachViewReference([&](int& v) {
    if (v >= 0) v = newView[size_t(v)];
  });
  packed.data.resize(alignUp(packed.data.size(), 4), 0);
  model.accessors = std::move(accessors);
  model.bufferViews = std::move(views);
  model.buffers.clear();
  if (!packed.data.empty()) model.buffers.push_back(std::move(packed));
}

void writeAll(OutputFile& f, const void* data, size_t size) {
  f.pwrite(data, size, f.size());
}

} // namespace

void checkGltfOutputPath(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string ext = p.extension().string();
  if (ext != ".glb" && ext != ".gltf") throw InputError(path + ": the output must end in .glb or .gltf");
  std::error_code ec;
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir, ec)) throw InputError(path + ": folder " + dir.string() + " does not exist");
}

namespace {

// NAME.bin, or NAME.N.bin (N = 1, 2 ...): the names this writer gives the buffer of NAME.gltf.
bool isBinaryNameFor(const std::string& name, const std::string& stem) {
  if (name == stem + ".bin") return true;
  const std::string head = stem + ".", tail = ".bin";
  if (name.size() <= head.size() + tail.size() || name.compare(0, head.size(), head) != 0 ||
      name.compare(name.size() - tail.size(), tail.size(), tail) != 0)
    return false;
  for (size_t i = head.size(); i < name.size() - tail.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return false;
  return true;
}

// The first of NAME.bin, NAME.1.bin, NAME.2.bin ... that is no file in `dir`: a name the .gltf
// being replaced cannot be using, so the old pair loads until the new .gltf takes its place.
std::string freshBinaryName(const std::filesystem::path& dir, const std::string& stem) {
  for (int n = 0;; ++n) {
    const std::string name = stem + (n ? "." + std::to_string(n) : "") + ".bin";
    std::error_code ec;
    if (std::filesystem::symlink_status(dir / name, ec).type() == std::filesystem::file_type::not_found) return name;
  }
}

// The buffers that the .gltf now at `path` has beside it under this writer's names: left over
// once a new .gltf replaces it. None where there is no such file or it holds no JSON (a file
// that cannot be read leaves its .bin where it is: a stray file, no harm to the new pair).
std::vector<std::string> binariesOf(const std::filesystem::path& path) {
  std::vector<std::string> found;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return found;
  nlohmann::json json;
  try {
    std::ifstream in(path, std::ios::binary);
    json = nlohmann::json::parse(in, nullptr, false);
  } catch (const std::exception&) { // a read error (libstdc++'s filebuf throws on EIO)
    return found;
  }
  if (!json.is_object() || !json.contains("buffers") || !json["buffers"].is_array()) return found;
  for (const nlohmann::json& buffer : json["buffers"])
    if (buffer.is_object() && buffer.contains("uri") && buffer["uri"].is_string() &&
        isBinaryNameFor(buffer["uri"].get<std::string>(), path.stem().string()))
      found.push_back((path.parent_path() / buffer["uri"].get<std::string>()).string());
  return found;
}

} // namespace

void writeGltfModel(tinygltf::Model& model, const std::string& path, OutputSet& outputs) {
  checkGltfOutputPath(path);
  const std::filesystem::path p(path);
  const std::string ext = p.extension().string();
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  for (size_t i = 0; i < model.images.size(); ++i)
    if (model.images[i].bufferView < 0)
      throw InputError(path + ": image " + std::to_string(i) + " is not in a buffer view (read the model with readGltfModel)");
  pack(model, path);

  // tinygltf writes the JSON, from the model with its buffer's bytes moved out (copying tens of
  // megabytes through its stream costs more than the tangents); the bytes go to the file as
  // they are: a .glb's BIN chunk, or a .bin beside a .gltf, named in buffer 0's uri.
  std::vector<unsigned char> bin;
  if (!model.buffers.empty()) bin.swap(model.buffers[0].data);
  tinygltf::TinyGLTF gltf;
  gltf.SetImageWriter(nullptr, nullptr); // images are in buffer views: nothing to write apart
  std::ostringstream stream;
  const bool serialised = gltf.WriteGltfSceneToStream(&model, stream, false, true);
  if (!model.buffers.empty()) model.buffers[0].data.swap(bin);
  if (!serialised) throw InputError(path + ": tinygltf could not serialise the model");
  const std::string glb = stream.str();
  uint32_t jsonLength;
  std::memcpy(&jsonLength, glb.data() + 12, 4);
  nlohmann::json json = nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + std::ptrdiff_t(jsonLength));
  const std::vector<unsigned char>& data = model.buffers.empty() ? bin : model.buffers[0].data;
  if (!data.empty()) json["buffers"][0]["byteLength"] = data.size();
  if (ext == ".gltf") {
    // The new .bin first, under a fresh name, then the .gltf that names it, then the old .bin
    // removed: at no instant does the .gltf on disk name a .bin it does not fit.
    const std::string binName = freshBinaryName(dir, p.stem().string());
    // (Never the new one: a broken .gltf may name a .bin that is not there, whose name it took.)
    for (const std::string& old : binariesOf(p))
      if (std::filesystem::path(old).filename() != binName) outputs.removeAfterPublishing(old);
    if (!data.empty()) json["buffers"][0]["uri"] = binName;
    const std::string text = json.dump(2) + "\n";
    if (!data.empty()) {
      auto binFile = std::make_unique<OutputFile>((dir / binName).string());
      writeAll(*binFile, data.data(), data.size());
      outputs.add(std::move(binFile));
    }
    auto gltfFile = std::make_unique<OutputFile>(path);
    writeAll(*gltfFile, text.data(), text.size());
    outputs.add(std::move(gltfFile));
    return;
  }
  // The .glb container (glTF §4.4): header, JSON chunk padded with spaces, BIN chunk (the
  // buffer is a multiple of 4 bytes already, pack() saw to it).
  std::string text = json.dump();
  text.resize(alignUp(text.size(), 4), ' ');
  const uint32_t total = uint32_t(12 + 8 + text.size() + (data.empty() ? 0 : 8 + data.size()));
  if (12 + 8 + text.size() + (data.empty() ? 0 : 8 + data.size()) > UINT32_MAX)
    throw InputError(path + ": more than 4 GiB, which a .glb cannot hold (write .gltf)");
  auto out = std::make_unique<OutputFile>(path);
  const uint32_t header[5] = {0x46546C67, 2, total, uint32_t(text.size()), 0x4E4F534A}; // "glTF", version, length; JSON
  writeAll(*out, header, sizeof header);
  writeAll(*out, text.data(), text.size());
  if (!data.empty()) {
    const uint32_t chunk[2] = {uint32_t(data.size()), 0x004E4942}; // "BIN\0"
    writeAll(*out, chunk, sizeof chunk);
    writeAll(*out, data.data(), data.size());
  }
  outputs.add(std::move(out));
}

void writeGltfModel(tinygltf::Model& model, const std::string& path) {
  OutputSet outputs;
  writeGltfModel(model, path, outputs);
  outputs.publish();
}

} // namespace vkdemo
