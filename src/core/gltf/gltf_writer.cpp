#include "core/gltf/gltf_writer.h"

#include "core/gltf/gltf_access.h"
#include "core/io/checked_size.h"
#include "core/io/errors.h"
#include "core/io/image_io.h"
#include "core/io/memory_budget.h"
#include "core/io/output_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

namespace vkdemo {
namespace {

size_t alignUp(size_t n, size_t to) { return (n + to - 1) / to * to; }

// Extensions that point into accessors or buffer views from places this code does not rewrite.
const std::set<std::string> kBufferReferencingExtensions = {"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                                            "KHR_meshopt_compression", "EXT_mesh_gpu_instancing"};

} // namespace

bool refersIntoBuffers(const std::string& name) { return kBufferReferencingExtensions.count(name) != 0; }

int appendBufferView(tinygltf::Model& model, int buffer, const void* data, size_t bytes, int target, size_t stride) {
  auto& b = model.buffers[size_t(buffer)].data;
  b.resize(alignUp(b.size(), 4), 0);
  const size_t offset = b.size();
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

int appendAccessor(tinygltf::Model& model, int buffer, const void* data, size_t count, int componentType, int type,
                   int target) {
  tinygltf::Accessor a;
  a.componentType = componentType;
  a.type = type;
  a.count = count;
  a.bufferView = appendBufferView(model, buffer, data, count * GltfAccess::elementSize(a), target);
  model.accessors.push_back(a);
  return int(model.accessors.size() - 1);
}

std::string imageMimeType(const std::vector<unsigned char>& bytes) {
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0) return "image/png";
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) return "image/jpeg";
  if (bytes.size() >= 12 && std::memcmp(bytes.data(), "RIFF", 4) == 0 && std::memcmp(bytes.data() + 8, "WEBP", 4) == 0)
    return "image/webp";
  if (bytes.size() >= 4 && std::memcmp(bytes.data(), "\xABKTX", 4) == 0) return "image/ktx2";
  return "application/octet-stream";
}

GltfBuilder::GltfBuilder(const std::string& generator) {
  model_.asset.version = "2.0";
  model_.asset.generator = generator;
  model_.buffers.resize(1);
  model_.scenes.resize(1);
  model_.defaultScene = 0;
}

int GltfBuilder::addMesh(const Mesh& mesh, int material, GltfAttributes attributes) {
  if (mesh.vertices.empty() || mesh.indices.empty())
    throw std::invalid_argument("GltfBuilder::addMesh: a glTF accessor needs at least one element");
  // One Vertex member, as its own tightly packed accessor.
  auto add = [&](size_t offset, int components, int type, bool bounds) {
    std::vector<float> values(mesh.vertices.size() * size_t(components));
    std::vector<double> lo(size_t(components), HUGE_VAL), hi(size_t(components), -HUGE_VAL);
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      float* v = &values[i * size_t(components)];
      std::memcpy(v, reinterpret_cast<const char*>(&mesh.vertices[i]) + offset, size_t(components) * sizeof(float));
      for (size_t c = 0; c < size_t(components); ++c)
        lo[c] = std::min(lo[c], double(v[c])), hi[c] = std::max(hi[c], double(v[c]));
    }
    const int a = appendAccessor(model_, 0, values.data(), mesh.vertices.size(), TINYGLTF_COMPONENT_TYPE_FLOAT, type,
                                 TINYGLTF_TARGET_ARRAY_BUFFER);
    if (bounds) model_.accessors[size_t(a)].minValues = lo, model_.accessors[size_t(a)].maxValues = hi;
    return a;
  };
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] = add(offsetof(Vertex, position), 3, TINYGLTF_TYPE_VEC3, true);
  primitive.attributes["NORMAL"] = add(offsetof(Vertex, normal), 3, TINYGLTF_TYPE_VEC3, false);
  if (attributes.texcoord0) primitive.attributes["TEXCOORD_0"] = add(offsetof(Vertex, uv), 2, TINYGLTF_TYPE_VEC2, false);
  if (attributes.tangent) primitive.attributes["TANGENT"] = add(offsetof(Vertex, tangent), 4, TINYGLTF_TYPE_VEC4, false);
  primitive.indices = appendAccessor(model_, 0, mesh.indices.data(), mesh.indices.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                     TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  primitive.material = material;
  tinygltf::Mesh m;
  m.primitives.push_back(std::move(primitive));
  model_.meshes.push_back(std::move(m));
  return int(model_.meshes.size() - 1);
}

int GltfBuilder::addMaterial(const tinygltf::Material& material) {
  model_.materials.push_back(material);
  return int(model_.materials.size() - 1);
}

int GltfBuilder::addSampler(const tinygltf::Sampler& sampler) {
  model_.samplers.push_back(sampler);
  return int(model_.samplers.size() - 1);
}

int GltfBuilder::addImage(const std::vector<unsigned char>& encoded, const std::string& name) {
  tinygltf::Image image;
  image.name = name;
  image.mimeType = imageMimeType(encoded);
  image.bufferView = appendBufferView(model_, 0, encoded.data(), encoded.size(), 0);
  model_.images.push_back(std::move(image));
  return int(model_.images.size() - 1);
}

int GltfBuilder::addTexture(int image, int sampler) {
  tinygltf::Texture texture;
  texture.source = image;
  texture.sampler = sampler;
  model_.textures.push_back(texture);
  return int(model_.textures.size() - 1);
}

int GltfBuilder::addNode(int mesh, const std::string& name) {
  tinygltf::Node node;
  node.mesh = mesh;
  node.name = name;
  model_.nodes.push_back(std::move(node));
  const int index = int(model_.nodes.size() - 1);
  model_.scenes[0].nodes.push_back(index);
  return index;
}

tinygltf::Model GltfBuilder::finish() { return std::move(model_); }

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
