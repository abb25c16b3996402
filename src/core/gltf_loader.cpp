#include "core/gltf_loader.h"

#include "core/baked_gltf.h"
#include "core/gltf_access.h"
#include "core/image_io.h"
#include "core/png_decoder.h"
#include "core/tangents.h"

// tinygltf (Debian's shared library) parses; images are decoded by OpenImageIO through the
// loader callback below, never by tinygltf's stb_image.
#include <tiny_gltf.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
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
    std::vector<float> positions = read(pos->second, 3, what + " POSITION");
    const size_t n = positions.size() / 3;
    std::vector<uint32_t> indices;
    if (p.indices >= 0) indices = readIndices(p.indices, what + " indices");
    else {
      indices.resize(n);
      for (size_t i = 0; i < n; ++i) indices[i] = uint32_t(i);
    }
    for (size_t i = 0; i < indices.size(); ++i)
      if (indices[i] >= n)
        fail(what + ": index " + std::to_string(indices[i]) + " (at " + std::to_string(i) + ") is beyond the " +
             std::to_string(n) + " vertices");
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

// Images tinygltf found (embedded, data URI or external file) are kept encoded by the loader
// callback, then the ones a material uses are decoded by OpenImageIO in parallel. Sizes are
// checked from the header, before decoding.
struct ImageSink {
  std::vector<std::vector<unsigned char>> encoded;
  std::vector<std::string> names;
};

std::string sniffExtension(const unsigned char* bytes, size_t size) {
  if (size >= 8 && std::memcmp(bytes, "\x89PNG\r\n\x1a\n", 8) == 0) return "png";
  if (size >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) return "jpg";
  if (size >= 12 && std::memcmp(bytes, "RIFF", 4) == 0 && std::memcmp(bytes + 8, "WEBP", 4) == 0) return "webp";
  return "";
}

// Decodes `bytes` into `out` (RGBA of 8 or 16 bits); returns an error message, empty on success.
std::string decodeImage(const std::vector<unsigned char>& bytes, SceneImage& out) {
  const std::string ext = sniffExtension(bytes.data(), bytes.size());
  if (ext.empty()) return "not a PNG, JPEG or WebP image";
  // Grey, grey + alpha, RGB and RGBA all become RGBA.
  auto expand = [&](const auto* px, int nc, uint16_t opaque) {
    const size_t texels = size_t(out.width) * size_t(out.height);
    out.rgba.resize(texels * 4);
    for (size_t i = 0; i < texels; ++i) {
      const auto* s = px + i * size_t(nc);
      uint16_t* d = &out.rgba[4 * i];
      d[0] = s[0];
      d[1] = nc >= 3 ? s[1] : s[0];
      d[2] = nc >= 3 ? s[2] : s[0];
      d[3] = nc == 2 ? s[1] : nc >= 4 ? s[3] : opaque;
    }
  };
  auto tooLarge = [](int64_t w, int64_t h) {
    return w > kMaxTextureSide || h > kMaxTextureSide || w * h > kMaxTextureTexels
               ? std::to_string(w) + "x" + std::to_string(h) + " is larger than vkdemo's texture limit (" +
                     std::to_string(kMaxTextureSide) + " a side, " + std::to_string(kMaxTextureTexels) + " texels)"
               : std::string();
  };
  if (ext == "png")
    if (auto png = PngDecoder::open(bytes)) { // the common PNGs, several times faster than through libpng
      if (std::string e = tooLarge(png->width(), png->height()); !e.empty()) return e;
      out.width = png->width();
      out.height = png->height();
      out.bits = png->bits();
      std::vector<uint16_t> px(size_t(out.width) * size_t(out.height) * size_t(png->channels()));
      try {
        png->readIntegers(out.height, px.data());
      } catch (const std::runtime_error& e) {
        return std::string("cannot decode (") + e.what() + ")";
      }
      expand(px.data(), png->channels(), png->bits() == 8 ? 255 : 65535);
      return "";
    }
  OIIO::Filesystem::IOMemReader reader(bytes.data(), bytes.size());
  auto in = OIIO::ImageInput::open("memory." + ext, nullptr, &reader);
  if (!in) return "cannot decode (" + OIIO::geterror() + ")";
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) return "has zero size";
  if (std::string e = tooLarge(spec.width, spec.height); !e.empty()) return e;
  const int nc = spec.nchannels;
  const bool deep = spec.format.size() > 1;
  const size_t texels = size_t(spec.width) * size_t(spec.height);
  out.width = spec.width;
  out.height = spec.height;
  out.bits = deep ? 16 : 8;
  if (deep) {
    std::vector<uint16_t> px(texels * size_t(nc));
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::UINT16, px.data())) return "cannot decode (" + in->geterror() + ")";
    expand(px.data(), nc, 65535);
  } else {
    std::vector<uint8_t> px(texels * size_t(nc));
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::UINT8, px.data())) return "cannot decode (" + in->geterror() + ")";
    expand(px.data(), nc, 255);
  }
  return "";
}

Scene build(const std::string& file, const tinygltf::Model& model, ImageSink& sink, GltfLoadReport& report,
            TangentMethod tangents) {
  Loader L{{file, model}, report, tangents};
  for (const std::string& ext : model.extensionsRequired)
    if (!kSupportedExtensions.count(ext)) L.fail("requires the extension " + ext + ", which vkdemo does not implement");
  for (const std::string& ext : model.extensionsUsed)
    if (!kSupportedExtensions.count(ext)) L.warn("uses the extension " + ext + ", which vkdemo ignores");

  Scene scene;
  for (const auto& s : model.samplers) scene.samplers.push_back(Loader::sampler(s));
  for (size_t i = 0; i < model.materials.size(); ++i) scene.materials.push_back(L.material(model.materials[i], i));
  const int defaultMaterial = int(scene.materials.size());
  scene.materials.push_back(SceneMaterial{}); // glTF's default material, for primitives without one
  scene.materials.back().name = "default";

  // Decode the images materials use, in parallel; unused ones are never decoded.
  auto t0 = Clock::now();
  scene.images.resize(model.images.size());
  std::vector<bool> used(model.images.size(), false);
  for (const SceneMaterial& m : scene.materials)
    for (const TextureRef* t : {&m.baseColor, &m.metallicRoughness, &m.normal, &m.occlusion, &m.emissive, &m.height})
      if (t->present()) used[size_t(t->image)] = true;
  std::vector<std::string> errors(model.images.size());
  sink.encoded.resize(model.images.size());
  for (size_t i = 0; i < model.images.size(); ++i) {
    const tinygltf::Image& image = model.images[i];
    if (!used[i] || image.bufferView < 0) continue;
    if (size_t(image.bufferView) >= model.bufferViews.size())
      L.fail("image " + std::to_string(i) + ": buffer view " + std::to_string(image.bufferView) + " does not exist");
    const size_t length = model.bufferViews[size_t(image.bufferView)].byteLength;
    size_t stride = 0;
    const uint8_t* bytes = L.viewData(image.bufferView, 0, length, 1, stride, "image " + std::to_string(i));
    sink.encoded[i].assign(bytes, bytes + length);
  }
  tbb::parallel_for(size_t(0), model.images.size(), [&](size_t i) {
    const tinygltf::Image& image = model.images[i];
    scene.images[i].name = "image " + std::to_string(i) +
                           (image.uri.empty() || image.uri.rfind("data:", 0) == 0 ? "" : " (" + image.uri + ")");
    if (!used[i]) return;
    if (sink.encoded[i].empty()) errors[i] = "could not be read";
    else errors[i] = decodeImage(sink.encoded[i], scene.images[i]);
    sink.encoded[i] = {};
  });
  for (size_t i = 0; i < errors.size(); ++i)
    if (!errors[i].empty()) L.fail(scene.images[i].name + ": " + errors[i]);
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
  std::vector<int> visiting(model.nodes.size(), 0);
  t0 = Clock::now();
  std::function<void(int, const glm::mat4&, int)> visit = [&](int index, const glm::mat4& parent, int depth) {
    if (index < 0 || size_t(index) >= model.nodes.size()) L.fail("node " + std::to_string(index) + " does not exist");
    if (visiting[size_t(index)] || depth > 256) L.fail("node " + std::to_string(index) + " is its own ancestor (a cycle)");
    visiting[size_t(index)] = 1;
    const tinygltf::Node& node = model.nodes[size_t(index)];
    const glm::mat4 world = parent * L.localMatrix(node, index);
    if (node.skin >= 0) ignoredSkins = true;
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model.meshes.size()) L.fail("node " + std::to_string(index) + ": mesh " + std::to_string(node.mesh) + " does not exist");
      const tinygltf::Mesh& mesh = model.meshes[size_t(node.mesh)];
      for (size_t p = 0; p < mesh.primitives.size(); ++p) {
        const tinygltf::Primitive& prim = mesh.primitives[p];
        const std::string what = "mesh " + std::to_string(node.mesh) + (mesh.name.empty() ? "" : " '" + mesh.name + "'") +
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
    }
    for (int c : node.children) visit(c, world, depth + 1);
    visiting[size_t(index)] = 0;
  };
  for (int r : roots) visit(r, glm::mat4(1.0f), 0);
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

void parseWith(const std::string& name, bool allowExternalFiles,
               const std::function<bool(tinygltf::TinyGLTF&, tinygltf::Model&, std::string&, std::string&)>& parse,
               tinygltf::Model& model, ImageSink& sink) {
  tinygltf::TinyGLTF gltf;
  // Images are kept encoded, by index, and decoded once the materials say which are used.
  gltf.SetImageLoader(
      [](tinygltf::Image* image, const int index, std::string*, std::string*, int, int, const unsigned char* bytes,
         int size, void* user) {
        auto* s = static_cast<ImageSink*>(user);
        if (index < 0 || size < 0) return false;
        if (s->encoded.size() <= size_t(index)) s->encoded.resize(size_t(index) + 1);
        // An image in a buffer view: tinygltf 2.7 hands over the view's range unchecked against
        // its buffer, so its bytes are taken later, through the loader's checked view access.
        if (image->bufferView < 0) s->encoded[size_t(index)].assign(bytes, bytes + size);
        return true;
      },
      &sink);
  // External files through our own callbacks: regular files only, no shell expansion of names
  // (tinygltf's default expands them with wordexp), nothing ever written, and none at all when
  // there is no folder to resolve them against (the fuzz target).
  struct Files {
    bool allowed;
  } files{allowExternalFiles};
  tinygltf::FsCallbacks fs{};
  fs.FileExists = [](const std::string& path, void* user) {
    std::error_code ec;
    return static_cast<Files*>(user)->allowed && std::filesystem::is_regular_file(path, ec);
  };
  fs.ExpandFilePath = [](const std::string& path, void*) { return path; };
  fs.ReadWholeFile = [](std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    std::error_code ec;
    if (!static_cast<Files*>(user)->allowed || !std::filesystem::is_regular_file(path, ec)) {
      if (err) *err += "not a regular file: " + path + "\n";
      return false;
    }
    const auto size = std::filesystem::file_size(path, ec);
    if (ec || size > (uintmax_t(1) << 31)) {
      if (err) *err += "cannot read (or larger than 2 GiB): " + path + "\n";
      return false;
    }
    std::ifstream f(path, std::ios::binary);
    out->resize(size_t(size));
    if (!f.read(reinterpret_cast<char*>(out->data()), std::streamsize(size))) {
      if (err) *err += "cannot read: " + path + "\n";
      return false;
    }
    return true;
  };
  fs.WriteWholeFile = [](std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "loading never writes files\n";
    return false;
  };
  fs.user_data = &files;
  gltf.SetFsCallbacks(fs);
  std::string err, warn;
  bool ok = parse(gltf, model, err, warn);
  if (!ok) {
    // tinygltf's messages can span lines; the first line says what is wrong.
    std::string first = err.empty() ? std::string("not a glTF 2.0 file") : err.substr(0, err.find('\n'));
    // The JSON parser quotes what it last read, which can be a whole base64 buffer.
    if (auto quote = first.find("; last read:"); quote != std::string::npos) first.resize(quote);
    while (!first.empty() && (first.back() == ' ' || first.back() == '\r')) first.pop_back();
    throw InputError(name + ": " + first);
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
  const uint64_t jsonLength = word(12);
  if (std::memcmp(bytes.data() + 16, "JSON", 4) != 0) fail(".glb's first chunk is not JSON");
  if (20 + jsonLength > length) fail(".glb's JSON chunk runs past the end of the file");
  const uint64_t bin = 20 + jsonLength;
  if (bin == length) return;
  if (bin + 8 > length) fail(".glb has a cut chunk header after its JSON");
  const uint64_t binLength = word(size_t(bin));
  if (std::memcmp(bytes.data() + bin + 4, "BIN\0", 4) != 0) fail(".glb's second chunk is not BIN");
  if (bin + 8 + binLength > length) fail(".glb's BIN chunk runs past the end of the file");
}

// The container checked, then parsed (external files found relative to `baseDir`; none if empty).
void parseBytes(const std::vector<uint8_t>& bytes, const std::string& name, const std::string& baseDir,
                tinygltf::Model& model, ImageSink& sink) {
  if (bytes.empty()) throw InputError(name + ": is empty");
  const bool glb = isGlb(bytes);
  if (glb) checkGlbContainer(bytes, name);
  if (!glb && bytes[0] != '{' && bytes[0] != ' ' && bytes[0] != '\n' && bytes[0] != '\r' && bytes[0] != '\t' && bytes[0] != 0xEF)
    throw InputError(name + ": not a glTF file (neither JSON nor the binary .glb format)");
  parseWith(name, !baseDir.empty(), [&](tinygltf::TinyGLTF& g, tinygltf::Model& m, std::string& err, std::string& warn) {
    if (glb) return g.LoadBinaryFromMemory(&m, &err, &warn, bytes.data(), unsigned(bytes.size()), baseDir);
    return g.LoadASCIIFromString(&m, &err, &warn, reinterpret_cast<const char*>(bytes.data()), unsigned(bytes.size()), baseDir);
  }, model, sink);
}

// The whole of a regular file, read in one call.
std::vector<uint8_t> readFileBytes(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot be read (" + ec.message() + ")");
  if (size > (uintmax_t(1) << 31)) throw InputError(path + ": larger than 2 GiB, more than a .glb can hold");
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

} // namespace

Scene loadGltf(const std::string& path, GltfLoadReport* report, TangentMethod tangents) {
  return loadGltfFromMemory(readFileBytes(path), path, folderOf(path), report, tangents);
}

Scene loadGltfFromMemory(const std::vector<uint8_t>& bytes, const std::string& name, const std::string& baseDir,
                         GltfLoadReport* reportOut, TangentMethod tangents) {
  GltfLoadReport local;
  GltfLoadReport& report = reportOut ? *reportOut : local;
  tinygltf::Model model;
  ImageSink sink;
  auto t0 = Clock::now();
  parseBytes(bytes, name, baseDir, model, sink);
  report.parseMs = msSince(t0);
  return build(name, model, sink, report, tangents);
}

ParsedGltf parseGltf(const std::string& path) {
  ParsedGltf parsed;
  ImageSink sink;
  parseBytes(readFileBytes(path), path, folderOf(path), parsed.model, sink);
  parsed.encodedImages = std::move(sink.encoded);
  parsed.encodedImages.resize(parsed.model.images.size());
  return parsed;
}

} // namespace vkdemo
