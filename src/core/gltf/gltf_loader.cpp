#include "core/gltf/gltf_loader.h"

#include "core/io/checked_size.h"
#include "core/gltf/gltf_access.h"
#include "core/io/image_io.h"
#include "core/io/input_file.h"
#include "core/io/memory_budget.h"
#include "core/io/png_decoder.h"
#include "core/mesh/tangents.h"

// tinygltf (Debian's shared library) parses; images are kept encoded by the loader callback
// below and decoded through readImageInBands (core/io/image_io.h), never by tinygltf's stb_image.
#include <tiny_gltf.h>


#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <type_traits>

#include <tbb/parallel_for.h>

namespace vkdemo {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// Extensions whose meaning vkdemo implements; any other in extensionsRequired is refused.
const std::set<std::string> kSupportedExtensions = {"KHR_materials_emissive_strength", "KHR_mesh_quantization"};

struct Loader : GltfAccess {
  GltfLoadReport& report;
  TangentMethod tangentMethod;
  bool warnedNoTexcoords = false;

  void warn(const std::string& what) const { report.warnings.push_back(file + ": " + what); }

  // One glTF primitive as a Mesh; false when it has no triangles to draw (points, lines).
  bool primitive(const tinygltf::Primitive& p, const std::string& what, Mesh& mesh, int normalTexCoord,
                 GltfFileAttributes& had) {
    auto pos = p.attributes.find("POSITION");
    if (pos == p.attributes.end()) fail(what + ": has no POSITION");
    if (pos->second < 0 || size_t(pos->second) >= model.accessors.size())
      fail(what + ": POSITION accessor " + std::to_string(pos->second) + " does not exist");
    // The mesh's vertices first: a count the file declares (backed by bytes or not) is refused
    // here, before the first array of that size exists.
    budget->charge(CheckedSize(model.accessors[size_t(pos->second)].count) * sizeof(Vertex), what + " (vertices)");
    std::vector<float> positions = read(pos->second, 3, what + " POSITION");
    const size_t n = positions.size() / 3;
    std::vector<uint32_t> indices;
    if (p.indices >= 0) indices = readIndices(p.indices, what + " indices");
    else {
      budget->charge(CheckedSize(n) * sizeof(uint32_t), what + " (implicit indices)");
      indices.resize(n);
      for (size_t i = 0; i < n; ++i) indices[i] = uint32_t(i);
    }
    for (size_t i = 0; i < indices.size(); ++i)
      if (indices[i] >= n)
        fail(what + ": index " + std::to_string(indices[i]) + " (at " + std::to_string(i) + ") is beyond the " +
             std::to_string(n) + " vertices");
    // A strip or fan's triangle list has up to three indices for each of its own.
    budget->charge(CheckedSize(indices.size()) * 3 * sizeof(uint32_t), what + " (triangles)");
    mesh.indices = triangleList(indices, p.mode);
    if (mesh.indices.empty()) return false;

    mesh.vertices.resize(n);
    for (size_t i = 0; i < n; ++i) mesh.vertices[i].position = glm::vec3(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
    auto attribute = [&](const char* name, int components, auto&& store) {
      auto it = p.attributes.find(name);
      if (it == p.attributes.end()) return false;
      std::vector<float> v = read(it->second, components, what + " " + name);
      if (v.size() != n * size_t(components))
        fail(what + ": " + name + " has " + std::to_string(v.size() / size_t(components)) + " elements, POSITION has " +
             std::to_string(n));
      for (size_t i = 0; i < n; ++i) store(mesh.vertices[i], &v[i * size_t(components)]);
      return true;
    };
    const bool hasNormals = attribute("NORMAL", 3, [](Vertex& v, const float* d) { v.normal = glm::vec3(d[0], d[1], d[2]); });
    const bool hasTexcoords = p.attributes.count(normalTexCoord == 1 ? "TEXCOORD_1" : "TEXCOORD_0") > 0;
    attribute("TEXCOORD_0", 2, [](Vertex& v, const float* d) { v.uv = glm::vec2(d[0], d[1]); });
    attribute("TEXCOORD_1", 2, [](Vertex& v, const float* d) { v.uv1 = glm::vec2(d[0], d[1]); });
    bool hasTangents = attribute("TANGENT", 4, [](Vertex& v, const float* d) {
      v.tangent = glm::vec4(d[0], d[1], d[2], d[3] < 0.0f ? -1.0f : 1.0f);
    });

    if (!hasNormals) {
      // Flat normals (glTF: "client implementations MUST calculate flat normals"): one vertex per corner.
      Mesh flat;
      budget->charge(CheckedSize(mesh.indices.size()) * (sizeof(Vertex) + sizeof(uint32_t)), what + " (flat-shaded vertices)");
      flat.vertices.reserve(mesh.indices.size());
      for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        Vertex c[3] = {mesh.vertices[mesh.indices[t]], mesh.vertices[mesh.indices[t + 1]], mesh.vertices[mesh.indices[t + 2]]};
        glm::vec3 fn = glm::cross(c[1].position - c[0].position, c[2].position - c[0].position);
        float len = glm::length(fn);
        fn = len > 0.0f ? fn / len : glm::vec3(0.0f, 0.0f, 1.0f);
        for (Vertex& v : c) {
          v.normal = fn;
          flat.indices.push_back(uint32_t(flat.vertices.size()));
          flat.vertices.push_back(v);
        }
      }
      mesh = std::move(flat);
      hasTangents = false; // the file's tangents belonged to the shared vertices
      ++report.primitivesFlatNormals;
    }
    for (Vertex& v : mesh.vertices) {
      float len = glm::length(v.normal);
      v.normal = len > 0.0f ? v.normal / len : glm::vec3(0.0f);
    }
    had = {hasNormals, hasTexcoords, hasTangents};
    if (hasTangents) {
      ++report.primitivesWithTangents;
    } else {
      auto t0 = Clock::now();
      // Tangents follow the normal texture's texture coordinates.
      if (normalTexCoord == 1)
        for (Vertex& v : mesh.vertices) std::swap(v.uv, v.uv1);
      try {
        report.verticesSplitForTangents += computeTangents(mesh, tangentMethod).verticesAdded;
      } catch (const std::invalid_argument&) {
        // No texture coordinates: no frame can follow them. Any frame ⟂ N serves (a normal
        // texture, if there is one, reads a single texel everywhere).
        if (!hasTexcoords && !warnedNoTexcoords) warn(what + ": no texture coordinates, so no tangent frame follows them");
        warnedNoTexcoords = true;
        for (Vertex& v : mesh.vertices) {
          const glm::vec3 a = std::abs(v.normal.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
          const glm::vec3 t = glm::normalize(a - glm::dot(a, v.normal) * v.normal);
          v.tangent = glm::vec4(std::isfinite(t.x) ? t : a, 1.0f);
        }
      }
      if (normalTexCoord == 1)
        for (Vertex& v : mesh.vertices) std::swap(v.uv, v.uv1);
      report.tangentsMs += msSince(t0);
      ++report.primitivesTangentsComputed;
    }
    return true;
  }

  // ---- materials --------------------------------------------------------------------
  TextureRef texture(int index, int texCoord, const std::string& what) const {
    TextureRef ref;
    if (index < 0) return ref;
    if (size_t(index) >= model.textures.size()) fail(what + ": texture " + std::to_string(index) + " does not exist");
    const tinygltf::Texture& t = model.textures[size_t(index)];
    if (t.source < 0) {
      warn(what + ": texture " + std::to_string(index) + " has no image vkdemo can read (ignored)");
      return ref;
    }
    if (size_t(t.source) >= model.images.size()) fail(what + ": image " + std::to_string(t.source) + " does not exist");
    if (t.sampler >= 0 && size_t(t.sampler) >= model.samplers.size())
      fail(what + ": sampler " + std::to_string(t.sampler) + " does not exist");
    ref.image = t.source;
    ref.sampler = t.sampler;
    ref.texCoord = texCoord;
    if (texCoord < 0 || texCoord > 1) {
      warn(what + ": TEXCOORD_" + std::to_string(texCoord) + " is not supported (only 0 and 1); using TEXCOORD_0");
      ref.texCoord = 0;
    }
    return ref;
  }

  SceneMaterial material(const tinygltf::Material& m, size_t index) const {
    const std::string what = "material " + std::to_string(index) + (m.name.empty() ? "" : " '" + m.name + "'");
    SceneMaterial out;
    out.name = m.name;
    const auto& pbr = m.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() == 4)
      out.baseColorFactor = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2], pbr.baseColorFactor[3]);
    out.baseColor = texture(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, what + " baseColorTexture");
    out.metallicFactor = float(pbr.metallicFactor);
    out.roughnessFactor = float(pbr.roughnessFactor);
    out.metallicRoughness =
        texture(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, what + " metallicRoughnessTexture");
    out.normal = texture(m.normalTexture.index, m.normalTexture.texCoord, what + " normalTexture");
    out.normalScale = float(m.normalTexture.scale);
    out.occlusion = texture(m.occlusionTexture.index, m.occlusionTexture.texCoord, what + " occlusionTexture");
    out.occlusionStrength = float(m.occlusionTexture.strength);
    if (m.emissiveFactor.size() == 3) out.emissiveFactor = glm::vec3(m.emissiveFactor[0], m.emissiveFactor[1], m.emissiveFactor[2]);
    out.emissive = texture(m.emissiveTexture.index, m.emissiveTexture.texCoord, what + " emissiveTexture");
    if (auto it = m.extensions.find("KHR_materials_emissive_strength"); it != m.extensions.end()) {
      const auto& s = it->second.Get("emissiveStrength");
      if (s.IsNumber()) out.emissiveFactor *= float(s.GetNumberAsDouble());
    }
    if (m.alphaMode == "MASK") out.alphaMode = AlphaMode::Mask;
    else if (m.alphaMode == "BLEND") out.alphaMode = AlphaMode::Blend;
    else if (!m.alphaMode.empty() && m.alphaMode != "OPAQUE") fail(what + ": unknown alphaMode '" + m.alphaMode + "'");
    out.alphaCutoff = float(m.alphaCutoff);
    out.doubleSided = m.doubleSided;
    // vkdemo's own relief (written by `vkdemo bake --gltf`): a height texture in the normal
    // texture's uv space, with its depth in model units.
    if (m.extras.Has(kHeightExtrasKey)) {
      const tinygltf::Value& h = m.extras.Get(kHeightExtrasKey);
      const tinygltf::Value& index = h.Get("index");
      const tinygltf::Value& scale = h.Get("scale");
      if (!index.IsInt() || !scale.IsNumber() || !std::isfinite(scale.GetNumberAsDouble()) || scale.GetNumberAsDouble() < 0)
        fail(what + ": extras." + kHeightExtrasKey + " needs an integer index and a finite scale of at least 0");
      out.height = texture(index.GetNumberAsInt(), out.normal.present() ? out.normal.texCoord : 0, what + " height texture");
      out.heightScale = float(scale.GetNumberAsDouble());
    }
    for (float f : {out.metallicFactor, out.roughnessFactor, out.normalScale, out.occlusionStrength, out.alphaCutoff})
      if (!std::isfinite(f)) fail(what + ": a factor is not a finite number");
    return out;
  }

  static SceneSampler sampler(const tinygltf::Sampler& s) {
    SceneSampler out;
    auto wrap = [](int w) {
      return w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? Wrap3D::ClampToEdge
             : w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? Wrap3D::MirroredRepeat
                                                          : Wrap3D::Repeat;
    };
    out.wrapS = wrap(s.wrapS);
    out.wrapT = wrap(s.wrapT);
    out.mag = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? TexFilter::Nearest : TexFilter::Linear;
    switch (s.minFilter) {
    case TINYGLTF_TEXTURE_FILTER_NEAREST: out.min = TexFilter::Nearest; out.useMipmaps = false; break;
    case TINYGLTF_TEXTURE_FILTER_LINEAR: out.min = TexFilter::Linear; out.useMipmaps = false; break;
    case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST: out.min = TexFilter::Nearest; out.mipmap = TexFilter::Nearest; break;
    case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST: out.min = TexFilter::Linear; out.mipmap = TexFilter::Nearest; break;
    case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR: out.min = TexFilter::Nearest; out.mipmap = TexFilter::Linear; break;
    default: break; // LINEAR_MIPMAP_LINEAR or unspecified: trilinear
    }
    return out;
  }

  // ---- nodes ----------------------------------------------------------------------------
  glm::mat4 localMatrix(const tinygltf::Node& n, int index) const {
    if (n.matrix.size() == 16) {
      glm::dmat4 m;
      std::memcpy(glm::value_ptr(m), n.matrix.data(), sizeof(double) * 16); // column-major, as GLM
      return glm::mat4(m);
    }
    if (!n.matrix.empty()) fail("node " + std::to_string(index) + ": matrix must have 16 numbers");
    glm::dmat4 m(1.0);
    if (n.translation.size() == 3) m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    if (n.rotation.size() == 4) m *= glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
    if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    return glm::mat4(m);
  }
};

// Percent-decoding as tinygltf does it (dlib's urldecode: '+' is a space), so that a buffer URI
// read from the JSON names the same file tinygltf then asks for.
std::string urlDecode(const std::string& s) {
  auto hex = [](unsigned char c) -> unsigned char {
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : 0;
  };
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') out += ' ';
    else if (s[i] == '%' && i + 2 < s.size()) {
      out += char((hex(static_cast<unsigned char>(s[i + 1])) << 4) | hex(static_cast<unsigned char>(s[i + 2])));
      i += 2;
    } else out += s[i];
  }
  return out;
}

bool isDataUri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

// A model's external files (docs/promises.md): a URI names a file inside the
// model's own folder, or it is refused before anything is opened. Buffers are read by tinygltf
// through the callbacks below; images only once the materials say they are used (readImage).
// Every file read is charged to the budget first.
struct ModelFiles {
  std::string name;                // the model, for messages
  std::string folder;              // empty: no external file at all (a model from memory)
  MemoryBudget& budget;
  std::map<std::string, int> bufferUris; // decoded, from the JSON: what tinygltf may ask to read
  std::string refusal;             // the first refused URI, reported instead of tinygltf's "not found"
  std::vector<std::vector<unsigned char>> encoded; // images' bytes by index, as the file has them

  // The path of `uri` (decoded) inside the folder; throws InputError saying why it is refused.
  std::string resolve(const std::string& uri, const std::string& what) const {
    const std::string shown = "'" + clipped(uri, 80) + "'";
    if (folder.empty()) throw InputError(name + ": " + what + " names the file " + shown + ", and a model read from memory has no folder");
    if (uri.empty() || uri.find('\0') != std::string::npos) throw InputError(name + ": " + what + " has an empty or invalid URI");
    auto refuse = [&](const char* why) {
      throw InputError(name + ": " + what + " URI " + shown + " " + why + " (vkdemo reads only files inside the model's folder)");
    };
    if (uri[0] == '/') refuse("is an absolute path");
    if (const size_t colon = uri.find(':'); colon != std::string::npos && uri.find('/') > colon) refuse("is not a relative file name");
    std::filesystem::path rel;
    int depth = 0;
    for (size_t at = 0; at <= uri.size();) {
      const size_t slash = std::min(uri.find('/', at), uri.size());
      const std::string part = uri.substr(at, slash - at);
      at = slash + 1;
      if (part.empty() || part == ".") continue;
      if (part == "..") {
        if (--depth < 0) refuse("leaves the model's folder");
        rel = rel.parent_path();
      } else {
        ++depth;
        rel /= part;
      }
    }
    if (rel.empty()) refuse("names the folder itself");
    std::error_code ec;
    const std::filesystem::path root = std::filesystem::canonical(folder, ec);
    if (ec) throw InputError(name + ": its folder cannot be resolved (" + ec.message() + ")");
    const std::filesystem::path target = std::filesystem::weakly_canonical(root / rel, ec);
    if (ec) throw InputError(name + ": " + what + " URI " + shown + " cannot be resolved (" + ec.message() + ")");
    // A link inside the folder may lead out of it: what counts is where the file really is.
    const std::string r = root.string(), t = target.string();
    if (t.size() <= r.size() || t.compare(0, r.size(), r) != 0 || (r.back() != '/' && t[r.size()] != '/'))
      refuse("leads outside the model's folder through a link");
    return t;
  }

  // The whole of the regular file `uri` names, charged to the budget.
  std::vector<unsigned char> read(const std::string& uri, const std::string& what) const {
    const std::string path = resolve(uri, what), shown = name + ": " + what + " '" + clipped(uri, 80) + "'";
    const uint64_t size = requireRegularFile(path, shown);
    budget.charge(size, what + " ('" + clipped(uri, 80) + "')");
    std::ifstream f(path, std::ios::binary);
    std::vector<unsigned char> out(static_cast<size_t>(size));
    if (!f.read(reinterpret_cast<char*>(out.data()), std::streamsize(size)) || f.gcount() != std::streamsize(size))
      throw InputError(shown + ": cannot be read");
    return out;
  }

  std::string folderPrefix() const { return folder.back() == '/' ? folder : folder + "/"; }
  // The buffer whose URI gives `path` as tinygltf joins it (FOLDER/URI), or −1: never ./URI,
  // never an image (those are read later, if a material uses them).
  int bufferAt(const std::string& path) const {
    if (folder.empty() || path.compare(0, folderPrefix().size(), folderPrefix()) != 0) return -1;
    auto it = bufferUris.find(path.substr(folderPrefix().size()));
    return it == bufferUris.end() ? -1 : it->second;
  }

  // Image `i`'s bytes, read from its file if it has one and it was not read yet.
  void readImage(const tinygltf::Image& image, size_t i) {
    if (!encoded[i].empty() || image.bufferView >= 0 || image.uri.empty() || isDataUri(image.uri)) return;
    encoded[i] = read(urlDecode(image.uri), "image " + std::to_string(i));
  }
};

// Decodes `bytes` through the guard every image reader shares (readImageInBands) into `out`:
// RGBA of the file's 8 or 16 bits (grey, grey + alpha, RGB and RGBA alike). The decoded texels
// and the decoder's band are charged to `budget` once the header gives the size.
void decodeImage(const std::vector<unsigned char>& bytes, SceneImage& out, MemoryBudget& budget, const std::string& what) {
  int channels = 0;
  float max = 255.0f;
  readImageInBands(
      what, bytes, DecodeLimits{uint64_t(kMaxTextureTexels), uint64_t(1) << 62}, 4 * sizeof(uint16_t), "textures",
      [&](const OIIO::ImageSpec& spec) {
        if (spec.width > kMaxTextureSide || spec.height > kMaxTextureSide)
          throw InputError(what + ": " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                           " is larger than vkdemo's texture limit (" + std::to_string(kMaxTextureSide) + " a side, " +
                           std::to_string(kMaxTextureTexels) + " texels)");
        channels = std::min(spec.nchannels, 4);
        budget.charge(CheckedSize(spec.width) * spec.height * (4 * sizeof(uint16_t)),
                      what + " (" + std::to_string(spec.width) + "x" + std::to_string(spec.height) + ")");
        out.width = spec.width;
        out.height = spec.height;
        out.bits = spec.format.size() > 1 ? 16 : 8;
        max = out.bits == 16 ? 65535.0f : 255.0f;
        out.rgba.resize(size_t(out.width) * size_t(out.height) * 4);
        return channels;
      },
      [&](int y0, int y1, const float* rows) {
        // Samples come as v / (2^bits − 1): rounding gives the stored integers back exactly.
        auto stored = [&](float v) { return uint16_t(v * max + 0.5f); };
        const uint16_t opaque = uint16_t(max);
        const size_t first = size_t(y0) * size_t(out.width), n = size_t(y1 - y0) * size_t(out.width);
        for (size_t k = 0; k < n; ++k) {
          const float* s = rows + k * size_t(channels);
          uint16_t* d = &out.rgba[4 * (first + k)];
          d[0] = stored(s[0]);
          d[1] = channels >= 3 ? stored(s[1]) : d[0];
          d[2] = channels >= 3 ? stored(s[2]) : d[0];
          d[3] = channels == 2 ? stored(s[1]) : channels >= 4 ? stored(s[3]) : opaque;
        }
      });
}

Scene build(const std::string& file, const tinygltf::Model& model, ModelFiles& files, GltfLoadReport& report,
            TangentMethod tangents) {
  Loader L{{file, model, &files.budget}, report, tangents};
  for (const std::string& ext : model.extensionsRequired)
    if (!kSupportedExtensions.count(ext)) L.fail("requires the extension " + clipped(ext, 80) + ", which vkdemo does not implement");
  for (const std::string& ext : model.extensionsUsed)
    if (!kSupportedExtensions.count(ext)) L.warn("uses the extension " + clipped(ext, 80) + ", which vkdemo ignores");

  Scene scene;
  for (const auto& s : model.samplers) scene.samplers.push_back(Loader::sampler(s));
  for (size_t i = 0; i < model.materials.size(); ++i) scene.materials.push_back(L.material(model.materials[i], i));
  const int defaultMaterial = int(scene.materials.size());
  scene.materials.push_back(SceneMaterial{}); // glTF's default material, for primitives without one
  scene.materials.back().name = "default";

  // Read and decode the images materials use, in parallel; unused ones are never read.
  auto t0 = Clock::now();
  scene.images.resize(model.images.size());
  std::vector<bool> used(model.images.size(), false);
  for (const SceneMaterial& m : scene.materials)
    for (const TextureRef* t : {&m.baseColor, &m.metallicRoughness, &m.normal, &m.occlusion, &m.emissive, &m.height})
      if (t->present()) used[size_t(t->image)] = true;
  std::vector<std::string> errors(model.images.size());
  files.encoded.resize(model.images.size());
  for (size_t i = 0; i < model.images.size(); ++i) {
    const tinygltf::Image& image = model.images[i];
    if (!used[i]) continue;
    if (image.bufferView < 0) {
      files.readImage(image, i);
      continue;
    }
    if (size_t(image.bufferView) >= model.bufferViews.size())
      L.fail("image " + std::to_string(i) + ": buffer view " + std::to_string(image.bufferView) + " does not exist");
    const size_t length = model.bufferViews[size_t(image.bufferView)].byteLength;
    size_t stride = 0;
    const uint8_t* bytes = L.viewData(image.bufferView, 0, length, 1, stride, "image " + std::to_string(i));
    files.budget.charge(CheckedSize(length), "image " + std::to_string(i));
    files.encoded[i].assign(bytes, bytes + length);
  }
  tbb::parallel_for(size_t(0), model.images.size(), [&](size_t i) {
    const tinygltf::Image& image = model.images[i];
    scene.images[i].name = "image " + std::to_string(i) + (image.uri.empty() || isDataUri(image.uri) ? "" : " ('" + clipped(image.uri, 80) + "')");
    if (!used[i]) return;
    try {
      if (files.encoded[i].empty()) throw InputError(file + ": " + scene.images[i].name + ": could not be read");
      decodeImage(files.encoded[i], scene.images[i], files.budget, file + ": " + scene.images[i].name);
    } catch (const InputError& e) {
      errors[i] = e.what();
    }
    files.encoded[i] = {};
  });
  for (const std::string& e : errors)
    if (!e.empty()) throw InputError(e);
  // Height textures become grey height fields (their first channel, SPEC.md §1 heights).
  std::vector<bool> colour(model.images.size(), false), grey(model.images.size(), false);
  for (const SceneMaterial& m : scene.materials) {
    for (const TextureRef* t : {&m.baseColor, &m.metallicRoughness, &m.normal, &m.occlusion, &m.emissive})
      if (t->present()) colour[size_t(t->image)] = true;
    if (m.height.present()) grey[size_t(m.height.image)] = true;
  }
  for (size_t i = 0; i < grey.size(); ++i) {
    if (!grey[i]) continue;
    if (colour[i]) L.fail(scene.images[i].name + ": used both as a height texture and as a colour or normal texture");
    SceneImage& image = scene.images[i];
    const float max = image.bits == 16 ? 65535.0f : 255.0f;
    image.grey.resize(size_t(image.width) * image.height);
    for (size_t k = 0; k < image.grey.size(); ++k) image.grey[k] = float(image.rgba[4 * k]) / max;
    image.rgba = {};
  }
  report.imagesMs = msSince(t0);

  // Roots: the default scene, else scene 0, else every node that is nobody's child.
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    int s = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (size_t(s) >= model.scenes.size()) L.fail("default scene " + std::to_string(s) + " does not exist");
    roots = model.scenes[size_t(s)].nodes;
  } else {
    std::vector<bool> child(model.nodes.size(), false);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < child.size()) child[size_t(c)] = true;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!child[i]) roots.push_back(int(i));
  }

  bool skippedNonTriangles = false, ignoredSkins = false;
  t0 = Clock::now();
  auto drawNode = [&](int index, const glm::mat4& world) {
    const tinygltf::Node& node = model.nodes[size_t(index)];
    if (node.skin >= 0) ignoredSkins = true;
    if (node.mesh < 0) return;
    if (size_t(node.mesh) >= model.meshes.size()) L.fail("node " + std::to_string(index) + ": mesh " + std::to_string(node.mesh) + " does not exist");
    const tinygltf::Mesh& mesh = model.meshes[size_t(node.mesh)];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = mesh.primitives[p];
      const std::string what = "mesh " + std::to_string(node.mesh) + (mesh.name.empty() ? "" : " '" + clipped(mesh.name, 80) + "'") +
                               " primitive " + std::to_string(p);
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          prim.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        skippedNonTriangles = true;
        continue;
      }
      if (prim.material >= int(model.materials.size())) L.fail(what + ": material " + std::to_string(prim.material) + " does not exist");
      const int material = prim.material >= 0 ? prim.material : defaultMaterial;
      SceneObject object;
      object.name = what;
      object.model = world;
      object.material = material;
      GltfFileAttributes had;
      if (!L.primitive(prim, what, object.mesh, scene.materials[size_t(material)].normal.texCoord, had)) continue;
      report.fileAttributes.push_back(had);
      report.triangles += object.mesh.indices.size() / 3;
      scene.objects.push_back(std::move(object));
    }
  };
  // Depth first with a stack of its own (a legal hierarchy may be any depth); a node met again
  // while it is on the path from the root is its own ancestor.
  struct Step {
    int node;
    glm::mat4 world;
    size_t child; // the next child to visit
  };
  // glTF §3.5.3: nodes form disjoint trees, a node has at most one parent. A node listed as a
  // child twice would be drawn twice, and a chain of them 2^n times.
  std::vector<uint8_t> hasParent(model.nodes.size(), 0);
  for (size_t i = 0; i < model.nodes.size(); ++i)
    for (int c : model.nodes[i].children)
      if (c >= 0 && size_t(c) < model.nodes.size() && hasParent[size_t(c)]++)
        L.fail("node " + std::to_string(c) + " has more than one parent (glTF nodes form trees)");
  std::vector<uint8_t> onPath(model.nodes.size(), 0);
  for (int r : roots) {
    std::vector<Step> path;
    auto enter = [&](int index, const glm::mat4& parent) {
      if (index < 0 || size_t(index) >= model.nodes.size()) L.fail("node " + std::to_string(index) + " does not exist");
      if (onPath[size_t(index)]) L.fail("node " + std::to_string(index) + " is its own ancestor (a cycle)");
      onPath[size_t(index)] = 1;
      const glm::mat4 world = parent * L.localMatrix(model.nodes[size_t(index)], index);
      drawNode(index, world);
      path.push_back({index, world, 0});
    };
    enter(r, glm::mat4(1.0f));
    while (!path.empty()) {
      Step& top = path.back();
      const std::vector<int>& children = model.nodes[size_t(top.node)].children;
      if (top.child < children.size()) {
        const glm::mat4 world = top.world;
        enter(children[top.child++], world);
      } else {
        onPath[size_t(top.node)] = 0;
        path.pop_back();
      }
    }
  }
  report.meshesMs = msSince(t0) - report.tangentsMs;
  if (skippedNonTriangles) L.warn("points and lines are not drawn (only triangles)");
  if (ignoredSkins) L.warn("skins are ignored: meshes are drawn in their bind pose");
  if (scene.objects.empty()) L.fail("has no triangles to draw");
  for (const SceneObject& o : scene.objects)
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(o.model[c][r])) L.fail(o.name + ": its node transform is not finite");
  return scene;
}

// The buffers' URIs (decoded) from the JSON itself, before tinygltf reads anything: the only
// files it may then open (images are read later, only if used, by ModelFiles::readImage).
std::map<std::string, int> bufferUris(const char* json, size_t size) {
  std::map<std::string, int> uris;
  const nlohmann::json j = nlohmann::json::parse(json, json + size, nullptr, false);
  if (!j.is_object() || !j.contains("buffers") || !j["buffers"].is_array()) return uris;
  for (size_t i = 0; i < j["buffers"].size(); ++i) {
    const auto& b = j["buffers"][i];
    if (b.is_object() && b.contains("uri") && b["uri"].is_string() && !isDataUri(b["uri"].get<std::string>()))
      uris.emplace(urlDecode(b["uri"].get<std::string>()), int(i));
  }
  return uris;
}

void parseWith(const std::string& name, const std::function<bool(tinygltf::TinyGLTF&, tinygltf::Model&, std::string&, std::string&)>& parse,
               tinygltf::Model& model, ModelFiles& files) {
  tinygltf::TinyGLTF gltf;
  // Images are kept encoded, by index, and decoded once the materials say which are used.
  gltf.SetImageLoader(
      [](tinygltf::Image* image, const int index, std::string*, std::string*, int, int, const unsigned char* bytes,
         int size, void* user) {
        auto* f = static_cast<ModelFiles*>(user);
        if (index < 0 || size < 0) return false;
        if (f->encoded.size() <= size_t(index)) f->encoded.resize(size_t(index) + 1);
        // An image in a buffer view: tinygltf 2.7 hands over the view's range unchecked against
        // its buffer, so its bytes are taken later, through the loader's checked view access.
        if (image->bufferView < 0) f->encoded[size_t(index)].assign(bytes, bytes + size);
        return true;
      },
      &files);
  // External files through our own callbacks. tinygltf asks for FOLDER/URI, then ./URI: only
  // the first, only a buffer's URI, only inside the folder (ModelFiles::resolve), never with
  // shell expansion (tinygltf's default uses wordexp), never writing.
  tinygltf::FsCallbacks fs{};
  fs.FileExists = [](const std::string& path, void* user) { return static_cast<ModelFiles*>(user)->bufferAt(path) >= 0; };
  fs.ExpandFilePath = [](const std::string& path, void*) { return path; };
  fs.ReadWholeFile = [](std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    auto* f = static_cast<ModelFiles*>(user);
    try {
      const int buffer = f->bufferAt(path);
      if (buffer < 0) throw InputError(f->name + ": tinygltf asked for a file that is no buffer's");
      *out = f->read(path.substr(f->folderPrefix().size()), "buffer " + std::to_string(buffer));
      return true;
    } catch (const InputError& e) {
      if (f->refusal.empty()) f->refusal = e.what();
      if (err) *err += "refused\n";
      return false;
    }
  };
  fs.WriteWholeFile = [](std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "loading never writes files\n";
    return false;
  };
  fs.user_data = &files;
  gltf.SetFsCallbacks(fs);
  std::string err, warn;
  bool ok = false;
  try {
    ok = parse(gltf, model, err, warn);
  } catch (const std::exception& e) {
    // tinygltf 2.7 can throw on a damaged .glb (std::out_of_range on an empty BIN; the fuzzer).
    throw InputError(name + ": not a valid glTF file (its parser failed: " + clipped(e.what(), 120) + ")");
  }
  if (!files.refusal.empty()) throw InputError(files.refusal);
  if (!ok) {
    // tinygltf's messages can span lines; the first line says what is wrong.
    std::string first = err.empty() ? std::string("not a glTF 2.0 file") : err.substr(0, err.find('\n'));
    // The JSON parser quotes what it last read, which can be a whole base64 buffer.
    if (auto quote = first.find("; last read:"); quote != std::string::npos) first.resize(quote);
    while (!first.empty() && (first.back() == ' ' || first.back() == '\r')) first.pop_back();
    throw InputError(name + ": " + clipped(first, 160));
  }
}

bool isGlb(const std::vector<uint8_t>& bytes) { return bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0; }

// The .glb container's header and chunk lengths against the bytes there really are: tinygltf
// 2.7 trusts the chunk lengths and reads past the end of a file that claims more than it has.
void checkGlbContainer(const std::vector<uint8_t>& bytes, const std::string& name) {
  auto word = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  auto fail = [&](const std::string& what) { throw InputError(name + ": " + what); };
  if (bytes.size() < 20) fail("truncated .glb (no room for its header)");
  if (word(4) != 2) fail(".glb version " + std::to_string(word(4)) + " (vkdemo reads glTF 2.0)");
  const uint64_t length = word(8);
  if (length != bytes.size())
    fail(".glb header says " + std::to_string(length) + " bytes, the file has " + std::to_string(bytes.size()));
  const uint32_t jsonLength = word(12);
  if (std::memcmp(bytes.data() + 16, "JSON", 4) != 0) fail(".glb's first chunk is not JSON");
  const CheckedSize bin = CheckedSize(20) + jsonLength;
  if (!bin.fitsIn(length)) fail(".glb's JSON chunk runs past the end of the file");
  if (bin.value() == length) return;
  if (!(bin + 8).fitsIn(length)) fail(".glb has a cut chunk header after its JSON");
  const uint32_t binLength = word(size_t(bin.value()));
  if (std::memcmp(bytes.data() + bin.value() + 4, "BIN\0", 4) != 0) fail(".glb's second chunk is not BIN");
  if (!(bin + 8 + binLength).fitsIn(length)) fail(".glb's BIN chunk runs past the end of the file");
}

// The container checked, then parsed (external files inside `files.folder`; none if it is empty).
void parseBytes(const std::vector<uint8_t>& bytes, tinygltf::Model& model, ModelFiles& files) {
  const std::string& name = files.name;
  if (bytes.empty()) throw InputError(name + ": is empty");
  const bool glb = isGlb(bytes);
  if (glb) checkGlbContainer(bytes, name);
  if (!glb && bytes[0] != '{' && bytes[0] != ' ' && bytes[0] != '\n' && bytes[0] != '\r' && bytes[0] != '\t' && bytes[0] != 0xEF)
    throw InputError(name + ": not a glTF file (neither JSON nor the binary .glb format)");
  uint32_t jsonLength = 0;
  if (glb) std::memcpy(&jsonLength, bytes.data() + 12, 4);
  const char* json = reinterpret_cast<const char*>(bytes.data()) + (glb ? 20 : 0);
  files.bufferUris = bufferUris(json, glb ? jsonLength : bytes.size());
  parseWith(name, [&](tinygltf::TinyGLTF& g, tinygltf::Model& m, std::string& err, std::string& warn) {
    if (glb) return g.LoadBinaryFromMemory(&m, &err, &warn, bytes.data(), unsigned(bytes.size()), files.folder);
    return g.LoadASCIIFromString(&m, &err, &warn, json, unsigned(bytes.size()), files.folder);
  }, model, files);
}

// The whole of a regular file, read in one call and charged to the budget.
std::vector<uint8_t> readFileBytes(const std::string& path, MemoryBudget& budget) {
  const uint64_t size = requireRegularFile(path);
  if (size > (uint64_t(1) << 31)) throw InputError(path + ": larger than 2 GiB, more than a .glb can hold");
  budget.charge(size, "the file itself");
  std::ifstream f(path, std::ios::binary);
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  if (!f.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size)) || f.gcount() != std::streamsize(size))
    throw InputError(path + ": cannot be read");
  return bytes;
}

std::string folderOf(const std::string& path) {
  const std::string base = std::filesystem::path(path).parent_path().string();
  return base.empty() ? "." : base;
}

Scene loadWithBudget(const std::vector<uint8_t>& bytes, ModelFiles& files, GltfLoadReport* reportOut, TangentMethod tangents) {
  GltfLoadReport local;
  GltfLoadReport& report = reportOut ? *reportOut : local;
  tinygltf::Model model;
  auto t0 = Clock::now();
  parseBytes(bytes, model, files);
  report.parseMs = msSince(t0);
  return build(files.name, model, files, report, tangents);
}

} // namespace

Scene loadGltf(const std::string& path, GltfLoadReport* report, TangentMethod tangents, uint64_t maxBytes) {
  MemoryBudget budget(path, decodeByteLimit(DecodeLimits{0, maxBytes}));
  ModelFiles files{path, folderOf(path), budget};
  return loadWithBudget(readFileBytes(path, budget), files, report, tangents);
}

Scene loadGltfFromMemory(const std::vector<uint8_t>& bytes, const std::string& name, const std::string& baseDir,
                         GltfLoadReport* report, TangentMethod tangents, uint64_t maxBytes) {
  MemoryBudget budget(name, decodeByteLimit(DecodeLimits{0, maxBytes}));
  ModelFiles files{name, baseDir, budget};
  return loadWithBudget(bytes, files, report, tangents);
}

ParsedGltf parseGltf(const std::string& path, uint64_t maxBytes) {
  ParsedGltf parsed;
  MemoryBudget budget(path, decodeByteLimit(DecodeLimits{0, maxBytes}));
  ModelFiles files{path, folderOf(path), budget};
  parseBytes(readFileBytes(path, budget), parsed.model, files);
  files.encoded.resize(parsed.model.images.size());
  // A rewritten model carries every image as it is, used or not.
  for (size_t i = 0; i < parsed.model.images.size(); ++i) files.readImage(parsed.model.images[i], i);
  parsed.encodedImages = std::move(files.encoded);
  parsed.budgetUsed = budget.used();
  return parsed;
}

} // namespace vkdemo
