// GltfBuilder and writeGltfModel (core/gltf/gltf_writer.h), the writer of every glTF file vkdemo
// makes: what the builder makes passes the Khronos glTF-Validator, as .glb and as .gltf + .bin,
// and loads back through loadGltf as the meshes, materials and images it was given.
#include "core/gltf/gltf_loader.h"
#include "core/gltf/gltf_writer.h"
#include "core/io/errors.h"
#include "core/io/image_io.h"
#include "core/io/output_file.h"
#include "core/mesh/shapes.h"
#include "core/mesh/tangents.h"
#include "gltf_validator.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <set>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

// The built-in scene's shapes with their tangent frames: a slab (one uv island) and a cylinder
// (a seam of split vertices, a cap, a hard rim).
std::vector<Mesh> shapesWithTangents() {
  std::vector<Mesh> meshes = {makeSlab(2.0f, 1.0f, 4, 2, 0.5f), makeCylinder(0.5f, 1.0f, 12, 3, 0.5f)};
  for (Mesh& m : meshes) computeTangents(m);
  return meshes;
}

// A 16 × 8 RGBA PNG as encoded bytes (vkdemo's own encoder, through a file).
std::vector<unsigned char> pngBytes(const TempDir& dir) {
  std::vector<uint8_t> rgba(16 * 8 * 4);
  for (size_t i = 0; i < rgba.size(); ++i) rgba[i] = uint8_t(i * 7);
  const std::string path = dir.path("image.png");
  encodeRgba8(path, 16, 8, rgba.data(), true)->commit();
  std::ifstream in(path, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void expectSameMesh(const Mesh& want, const Mesh& got, bool tangents) {
  ASSERT_EQ(got.vertices.size(), want.vertices.size());
  EXPECT_EQ(got.indices, want.indices);
  for (size_t i = 0; i < want.vertices.size(); ++i) {
    const Vertex &a = want.vertices[i], &b = got.vertices[i];
    EXPECT_EQ(b.position, a.position) << "vertex " << i;
    EXPECT_LT(glm::length(b.normal - a.normal), 1e-6f) << "vertex " << i;
    EXPECT_EQ(b.uv, a.uv) << "vertex " << i;
    if (tangents) {
      EXPECT_LT(glm::length(glm::vec3(b.tangent) - glm::vec3(a.tangent)), 1e-6f) << "vertex " << i;
      EXPECT_EQ(b.tangent.w, a.tangent.w) << "vertex " << i;
    }
  }
}

} // namespace

// Two meshes, two materials (one with a normal texture in a clamped sampler), two nodes: valid,
// and loadGltf gives back every position, normal, uv, tangent and index, the materials and the
// image's bytes. POSITION's min and max are the mesh's bounds.
TEST(GltfWriter, BuiltModelPassesTheValidatorAndLoadsBack) {
  TempDir dir;
  const std::vector<Mesh> meshes = shapesWithTangents();
  const std::vector<unsigned char> png = pngBytes(dir);
  for (const char* name : {"model.glb", "model.gltf"}) {
    SCOPED_TRACE(name);
    GltfBuilder builder("vkdemo tests");
    tinygltf::Material plain;
    plain.name = "plain";
    plain.pbrMetallicRoughness.roughnessFactor = 0.25;
    tinygltf::Sampler clamped;
    clamped.wrapS = clamped.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    tinygltf::Material mapped;
    mapped.name = "mapped";
    mapped.normalTexture.index = builder.addTexture(builder.addImage(png, "normal"), builder.addSampler(clamped));
    builder.addNode(builder.addMesh(meshes[0], builder.addMaterial(plain)), "slab");
    builder.addNode(builder.addMesh(meshes[1], builder.addMaterial(mapped)), "cylinder");
    tinygltf::Model model = builder.finish();
    const std::string path = dir.path(name);
    writeGltfModel(model, path);
    expectValid(path);

    GltfLoadReport report;
    const Scene scene = loadGltf(path, &report);
    EXPECT_EQ(report.primitivesWithTangents, 2u);
    ASSERT_EQ(scene.objects.size(), 2u);
    for (size_t o = 0; o < 2; ++o) {
      SCOPED_TRACE("object " + std::to_string(o));
      expectSameMesh(meshes[o], scene.objects[o].mesh, true);
    }
    const SceneMaterial &a = scene.materials[size_t(scene.objects[0].material)],
                        &b = scene.materials[size_t(scene.objects[1].material)];
    EXPECT_EQ(a.name, "plain");
    EXPECT_EQ(a.roughnessFactor, 0.25f);
    EXPECT_FALSE(a.normal.present());
    EXPECT_EQ(b.name, "mapped");
    ASSERT_TRUE(b.normal.present());
    EXPECT_EQ(scene.images[size_t(b.normal.image)].width, 16);
    EXPECT_EQ(scene.images[size_t(b.normal.image)].height, 8);
    ASSERT_GE(b.normal.sampler, 0);
    EXPECT_EQ(scene.samplers[size_t(b.normal.sampler)].wrapS, Wrap3D::ClampToEdge);

    const tinygltf::Model parsed = parseGltf(path).model;
    ASSERT_EQ(parsed.images.size(), 1u);
    EXPECT_EQ(parsed.images[0].mimeType, "image/png");
    const tinygltf::BufferView& view = parsed.bufferViews[size_t(parsed.images[0].bufferView)];
    const auto& data = parsed.buffers[size_t(view.buffer)].data;
    EXPECT_EQ(std::vector<unsigned char>(data.begin() + std::ptrdiff_t(view.byteOffset),
                                         data.begin() + std::ptrdiff_t(view.byteOffset + view.byteLength)),
              png);
    const tinygltf::Accessor& position = parsed.accessors[size_t(parsed.meshes[1].primitives[0].attributes.at("POSITION"))];
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const Vertex& v : meshes[1].vertices) lo = glm::min(lo, v.position), hi = glm::max(hi, v.position);
    EXPECT_EQ(position.minValues, (std::vector<double>{lo.x, lo.y, lo.z}));
    EXPECT_EQ(position.maxValues, (std::vector<double>{hi.x, hi.y, hi.z}));
  }
}

// Attributes left out are not in the file: loadGltf then computes the tangents.
TEST(GltfWriter, AttributesLeftOutAreNotWritten) {
  TempDir dir;
  const Mesh slab = shapesWithTangents()[0];
  GltfBuilder builder;
  builder.addNode(builder.addMesh(slab, -1, {.texcoord0 = true, .tangent = false}));
  builder.addNode(builder.addMesh(slab, -1, {.texcoord0 = false, .tangent = false}));
  tinygltf::Model model = builder.finish();
  const std::string path = dir.path("partial.glb");
  writeGltfModel(model, path);
  expectValid(path);
  const tinygltf::Model parsed = parseGltf(path).model;
  ASSERT_EQ(parsed.meshes.size(), 2u);
  std::set<std::string> first, second;
  for (const auto& [name, accessor] : parsed.meshes[0].primitives[0].attributes) first.insert(name);
  for (const auto& [name, accessor] : parsed.meshes[1].primitives[0].attributes) second.insert(name);
  EXPECT_EQ(first, (std::set<std::string>{"POSITION", "NORMAL", "TEXCOORD_0"}));
  EXPECT_EQ(second, (std::set<std::string>{"POSITION", "NORMAL"}));
  GltfLoadReport report;
  const Scene scene = loadGltf(path, &report);
  EXPECT_EQ(report.primitivesWithTangents, 0u);
  ASSERT_EQ(scene.objects.size(), 2u);
  expectSameMesh(slab, scene.objects[0].mesh, false);
}

// glTF has no empty accessor: a mesh without vertices or indices is the caller's mistake.
TEST(GltfWriter, EmptyMeshIsRefused) {
  GltfBuilder builder;
  EXPECT_THROW(builder.addMesh(Mesh{}), std::invalid_argument);
  Mesh noTriangles = shapesWithTangents()[0];
  noTriangles.indices.clear();
  EXPECT_THROW(builder.addMesh(noTriangles), std::invalid_argument);
}

// The image types glTF names, told by their signatures.
TEST(GltfWriter, ImageMimeTypes) {
  auto bytes = [](const std::string& s) { return std::vector<unsigned char>(s.begin(), s.end()); };
  EXPECT_EQ(imageMimeType(bytes(std::string("\x89PNG\r\n\x1a\n", 8) + "rest")), "image/png");
  EXPECT_EQ(imageMimeType(bytes("\xFF\xD8\xFF\xE0")), "image/jpeg");
  EXPECT_EQ(imageMimeType(bytes(std::string("RIFF\x10\x00\x00\x00WEBPVP8 ", 16))), "image/webp");
  EXPECT_EQ(imageMimeType(bytes("\xABKTX 20\xBB")), "image/ktx2");
  EXPECT_EQ(imageMimeType(bytes("GIF89a")), "application/octet-stream");
}

// The writer's errors name the file.
TEST(GltfWriter, ErrorsNameTheFile) {
  TempDir dir;
  GltfBuilder builder;
  builder.addNode(builder.addMesh(shapesWithTangents()[0]));
  tinygltf::Model model = builder.finish();
  for (const std::string& path : {dir.path("model.obj"), dir.path("missing/model.glb")}) {
    try {
      writeGltfModel(model, path);
      ADD_FAILURE() << path << " was written";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
    }
  }
  EXPECT_TRUE(dir.entries().empty());
}
