#include "core/bake/baked_gltf.h"

#include "core/gltf/gltf_loader.h"
#include "core/gltf/gltf_writer.h"
#include "core/io/image_io.h"

#include <tiny_gltf.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace vkdemo {
namespace {

// A 16-bit PNG in memory (glTF images are PNG or JPEG; 16 bits keep the bake's precision).
std::vector<unsigned char> encodePng16(int width, int height, int channels, const std::vector<uint16_t>& texels) {
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  auto out = OIIO::ImageOutput::create("memory.png");
  OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT16);
  spec.attribute("png:compressionLevel", 1);
  if (!out || !out->set_ioproxy(&proxy) || !out->open("memory.png", spec) ||
      !out->write_image(OIIO::TypeDesc::UINT16, texels.data()) || !out->close())
    throw std::runtime_error("cannot encode a PNG in memory (" + OIIO::geterror() + ")");
  return bytes;
}

uint16_t unorm16(float c) { return uint16_t(std::floor(std::clamp(c, 0.0f, 1.0f) * 65535.0f + 0.5f)); }

// Appends `bytes` to buffer 0, 4-byte aligned, as a new buffer view; returns its index.
int addView(tinygltf::Model& model, const void* bytes, size_t size, int target) {
  auto& data = model.buffers[0].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  data.insert(data.end(), static_cast<const unsigned char*>(bytes), static_cast<const unsigned char*>(bytes) + size);
  model.bufferViews.push_back(view);
  return int(model.bufferViews.size() - 1);
}

template <int N>
int addFloatAccessor(tinygltf::Model& model, const Mesh& mesh, size_t offset, bool bounds) {
  std::vector<float> values(mesh.vertices.size() * N);
  std::vector<double> lo(N, HUGE_VAL), hi(N, -HUGE_VAL);
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    std::memcpy(&values[i * N], reinterpret_cast<const char*>(&mesh.vertices[i]) + offset, N * sizeof(float));
    for (int c = 0; c < N; ++c) lo[c] = std::min(lo[c], double(values[i * N + c])), hi[c] = std::max(hi[c], double(values[i * N + c]));
  }
  tinygltf::Accessor a;
  a.bufferView = addView(model, values.data(), values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.count = mesh.vertices.size();
  a.type = N == 2 ? TINYGLTF_TYPE_VEC2 : N == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4;
  if (bounds) a.minValues = lo, a.maxValues = hi;
  model.accessors.push_back(a);
  return int(model.accessors.size() - 1);
}

int addImageTexture(tinygltf::Model& model, const std::vector<unsigned char>& png, const std::string& name) {
  tinygltf::Image image;
  image.name = name;
  image.mimeType = "image/png";
  image.bufferView = addView(model, png.data(), png.size(), 0);
  model.images.push_back(image);
  tinygltf::Texture texture;
  texture.source = int(model.images.size() - 1);
  texture.sampler = 0;
  model.textures.push_back(texture);
  return int(model.textures.size() - 1);
}

} // namespace

void checkBakedGltfPath(const std::string& path) {
  std::filesystem::path p(path);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw InputError(path + ": folder " + dir.string() + " does not exist");
  if (p.extension() != ".glb") throw InputError(path + ": --gltf writes a binary glTF, name it .glb");
}

namespace {

// The mesh as the model's only primitive (material 0), node and scene.
tinygltf::Model meshModel(const Mesh& low) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "vkdemo";
  model.buffers.resize(1);

  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] = addFloatAccessor<3>(model, low, offsetof(Vertex, position), true);
  primitive.attributes["NORMAL"] = addFloatAccessor<3>(model, low, offsetof(Vertex, normal), false);
  primitive.attributes["TEXCOORD_0"] = addFloatAccessor<2>(model, low, offsetof(Vertex, uv), false);
  primitive.attributes["TANGENT"] = addFloatAccessor<4>(model, low, offsetof(Vertex, tangent), false);
  tinygltf::Accessor indices;
  indices.bufferView = addView(model, low.indices.data(), low.indices.size() * sizeof(uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  indices.count = low.indices.size();
  indices.type = TINYGLTF_TYPE_SCALAR;
  model.accessors.push_back(indices);
  primitive.indices = int(model.accessors.size() - 1);
  primitive.material = 0;
  tinygltf::Material material;
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.5;
  model.materials.push_back(material);

  tinygltf::Mesh mesh;
  mesh.primitives.push_back(primitive);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  return model;
}

} // namespace

void writeMeshGlb(const std::string& path, const Mesh& mesh) {
  tinygltf::Model model = meshModel(mesh);
  writeGltfModel(model, path);
}

void writeBakedGltf(OutputSet& outputs, const std::string& path, const Mesh& low, const BakeResult& bake,
                    const std::vector<float>& heights, float heightScale) {
  tinygltf::Model model = meshModel(low);
  // Bilinear, mip-mapped, clamped: the bake's padding is what keeps filtering inside the islands.
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  model.samplers.push_back(sampler);

  const size_t texels = size_t(bake.width) * bake.height;
  std::vector<uint16_t> rgb(3 * texels);
  for (size_t k = 0; k < texels; ++k)
    for (int c = 0; c < 3; ++c) rgb[3 * k + c] = unorm16(0.5f * bake.normals[k][c] + 0.5f);
  tinygltf::Material& material = model.materials[0];
  material.name = "baked";
  material.normalTexture.index = addImageTexture(model, encodePng16(bake.width, bake.height, 3, rgb), "normal");
  if (!heights.empty()) {
    std::vector<uint16_t> grey(texels);
    for (size_t k = 0; k < texels; ++k) grey[k] = unorm16(heights[k]);
    const int texture = addImageTexture(model, encodePng16(bake.width, bake.height, 1, grey), "height");
    tinygltf::Value::Object height;
    height["index"] = tinygltf::Value(texture);
    height["scale"] = tinygltf::Value(double(heightScale));
    tinygltf::Value::Object extras;
    extras[kHeightExtrasKey] = tinygltf::Value(height);
    material.extras = tinygltf::Value(extras);
  }
  writeGltfModel(model, path, outputs);
}

} // namespace vkdemo
