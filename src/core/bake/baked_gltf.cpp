#include "core/bake/baked_gltf.h"

#include "core/gltf/gltf_loader.h"
#include "core/gltf/gltf_writer.h"
#include "core/io/image_io.h"

#include <tiny_gltf.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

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

} // namespace

void checkBakedGltfPath(const std::string& path) {
  std::filesystem::path p(path);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw InputError(path + ": folder " + dir.string() + " does not exist");
  if (p.extension() != ".glb") throw InputError(path + ": --gltf writes a binary glTF, name it .glb");
}

namespace {

// The mesh as the model's only primitive (material 0, metallic 0, roughness 0.5), node and scene.
GltfBuilder meshModel(const Mesh& low) {
  GltfBuilder builder;
  tinygltf::Material material;
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.5;
  builder.addNode(builder.addMesh(low, builder.addMaterial(material)));
  return builder;
}

} // namespace

void writeMeshGlb(const std::string& path, const Mesh& mesh) {
  tinygltf::Model model = meshModel(mesh).finish();
  writeGltfModel(model, path);
}

void writeBakedGltf(OutputSet& outputs, const std::string& path, const Mesh& low, const BakeResult& bake,
                    const std::vector<float>& heights, float heightScale) {
  GltfBuilder builder = meshModel(low);
  // Bilinear, mip-mapped, clamped: the bake's padding is what keeps filtering inside the islands.
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  const int clamped = builder.addSampler(sampler);

  const size_t texels = size_t(bake.width) * bake.height;
  std::vector<uint16_t> rgb(3 * texels);
  for (size_t k = 0; k < texels; ++k)
    for (int c = 0; c < 3; ++c) rgb[3 * k + c] = unorm16(0.5f * bake.normals[k][c] + 0.5f);
  const int normal = builder.addTexture(builder.addImage(encodePng16(bake.width, bake.height, 3, rgb), "normal"), clamped);
  tinygltf::Material& material = builder.model().materials[0];
  material.name = "baked";
  material.normalTexture.index = normal;
  if (!heights.empty()) {
    std::vector<uint16_t> grey(texels);
    for (size_t k = 0; k < texels; ++k) grey[k] = unorm16(heights[k]);
    const int texture = builder.addTexture(builder.addImage(encodePng16(bake.width, bake.height, 1, grey), "height"), clamped);
    tinygltf::Value::Object height;
    height["index"] = tinygltf::Value(texture);
    height["scale"] = tinygltf::Value(double(heightScale));
    tinygltf::Value::Object extras;
    extras[kHeightExtrasKey] = tinygltf::Value(height);
    material.extras = tinygltf::Value(extras);
  }
  tinygltf::Model model = builder.finish();
  writeGltfModel(model, path, outputs);
}

} // namespace vkdemo
