// `vkdemo tangents`: every file it writes passes the Khronos glTF-Validator; the Khronos models
// and the Blender fixtures round-trip with everything but the primitives' data unchanged; split
// vertices carry every attribute of their original; recomputed TANGENT on NormalTangentMirrorTest
// matches the file's own.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "bake_fixture.h"
#include "core/gltf/gltf_access.h"
#include "core/gltf/gltf_loader.h"
#include "gltf_validator.h"
#include "test_util.h"

using namespace vkdemo;
using namespace vkdemo::test;
using nlohmann::json;

namespace {

std::string asset(const std::string& rel) { return std::string(VKDEMO_SOURCE_DIR) + "/assets/gltf/" + rel; }
std::string fixture(const std::string& name) { return std::string(VKDEMO_TEST_DATA) + "/tangents/" + name + ".glb"; }

const std::vector<std::string> kModels = {
    asset("NormalTangentTest/NormalTangentTest.glb"), asset("NormalTangentMirrorTest/NormalTangentMirrorTest.glb"),
    asset("TwoSidedPlane/TwoSidedPlane.gltf"),        asset("Avocado/Avocado.gltf"),
    fixture("uv_sphere"),                             fixture("mirrored_plane"),
    fixture("cylinder_seam"),                         fixture("zero_area_uvs"),
};

std::vector<uint8_t> readBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// The JSON of a .gltf, or of a .glb's first chunk.
json readJson(const std::string& path) {
  const std::vector<uint8_t> bytes = readBytes(path);
  if (bytes.size() >= 20 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
    uint32_t length;
    std::memcpy(&length, bytes.data() + 12, 4);
    return json::parse(bytes.begin() + 20, bytes.begin() + 20 + length);
  }
  return json::parse(bytes.begin(), bytes.end());
}

// What `vkdemo tangents` may change: the data of the primitives (accessors, views, buffers, the
// primitives' attributes, indices, targets and mode), where images' bytes live (embedded in the
// output), and what tinygltf writes for values the file left at their defaults.
json comparable(json j) {
  for (const char* key : {"accessors", "bufferViews", "buffers"}) j.erase(key);
  if (j.contains("images"))
    for (json& image : j["images"])
      for (const char* key : {"uri", "bufferView", "mimeType"}) image.erase(key);
  if (j.contains("meshes"))
    for (json& mesh : j["meshes"])
      for (json& p : mesh["primitives"])
        for (const char* key : {"attributes", "indices", "targets", "mode"}) p.erase(key);
  return j;
}

// Defaults tinygltf fills in or drops on the way through, removed from both sides.
void dropDefaults(json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      const json& v = it.value();
      const bool isDefault =
          (it.key() == "scale" && v == 1.0) || (it.key() == "strength" && v == 1.0) || (it.key() == "texCoord" && v == 0) ||
          (it.key() == "metallicFactor" && v == 1.0) || (it.key() == "roughnessFactor" && v == 1.0) ||
          (it.key() == "alphaCutoff" && v == 0.5) || (it.key() == "alphaMode" && v == "OPAQUE") ||
          (it.key() == "doubleSided" && v == false) || (it.key() == "emissiveFactor" && v == json({0, 0, 0})) ||
          (it.key() == "baseColorFactor" && v == json({1, 1, 1, 1})) || (it.key() == "wrapS" && v == 10497) ||
          (it.key() == "wrapT" && v == 10497) || (it.key() == "pbrMetallicRoughness" && v.empty());
      if (isDefault) it = j.erase(it);
      else {
        dropDefaults(it.value());
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (json& e : j) dropDefaults(e);
  }
}

json normalised(const std::string& path) {
  json j = comparable(readJson(path));
  dropDefaults(j);
  return j;
}

struct Loaded {
  Scene scene;
  GltfLoadReport report;
};
Loaded load(const std::string& path) {
  Loaded l;
  l.scene = loadGltf(path, &l.report);
  return l;
}

} // namespace

// The Khronos models and the Blender fixtures, TANGENT recomputed (--force) and written: valid,
// and everything else as it was. Triangle order is kept, so corner c of the output is corner c
// of the input: each corner keeps its position, normal and uvs, and has a tangent.
TEST(TangentsCli, RoundTripsKhronosModelsAndBlenderFixtures) {
  TempDir dir;
  for (const std::string& in : kModels) {
    SCOPED_TRACE(in);
    const std::string out = dir.path(std::filesystem::path(in).stem().string() + ".glb");
    RunResult r = runVkdemo({"tangents", in, "-o", out, "--force"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::printf("[ info ] %s", r.out.c_str());
    EXPECT_NE(r.out.find("wrote " + out), std::string::npos) << r.out;
    expectValid(out);
    EXPECT_EQ(normalised(in).dump(1), normalised(out).dump(1));

    const Loaded a = load(in), b = load(out);
    ASSERT_EQ(a.scene.objects.size(), b.scene.objects.size());
    for (size_t o = 0; o < a.scene.objects.size(); ++o) {
      EXPECT_TRUE(b.report.fileAttributes[o].tangents) << "object " << o << " was written without TANGENT";
      const Mesh &ma = a.scene.objects[o].mesh, &mb = b.scene.objects[o].mesh;
      ASSERT_EQ(ma.indices.size(), mb.indices.size());
      for (size_t c = 0; c < ma.indices.size(); ++c) {
        const Vertex &va = ma.vertices[ma.indices[c]], &vb = mb.vertices[mb.indices[c]];
        ASSERT_EQ(va.position, vb.position) << "corner " << c;
        ASSERT_EQ(va.normal, vb.normal) << "corner " << c;
        ASSERT_EQ(va.uv, vb.uv) << "corner " << c;
        ASSERT_EQ(va.uv1, vb.uv1) << "corner " << c;
      }
    }
    EXPECT_NE(r.out.find(" split)"), std::string::npos) << "the line says how many vertices were split";
  }
}

// The file's own TANGENT and ours on every corner of NormalTangentMirrorTest: the agreement bar
// of the tangent tests (mean ≤ 0.01°, p99 ≤ 0.05°, w equal), through the whole command.
TEST(TangentsCli, RecomputedTangentsMatchNormalTangentMirrorTest) {
  TempDir dir;
  const std::string in = asset("NormalTangentMirrorTest/NormalTangentMirrorTest.glb"), out = dir.path("mirror.glb");
  for (const char* method : {"mikktspace", "average"}) {
    SCOPED_TRACE(method);
    RunResult r = runVkdemo({"tangents", in, "-o", out, "--force", "--tangents", method});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Loaded a = load(in), b = load(out);
    ASSERT_TRUE(a.report.fileAttributes[0].tangents && b.report.fileAttributes[0].tangents);
    std::vector<double> degrees;
    size_t signs = 0;
    for (size_t o = 0; o < a.scene.objects.size(); ++o) {
      const Mesh &ma = a.scene.objects[o].mesh, &mb = b.scene.objects[o].mesh;
      for (size_t c = 0; c < ma.indices.size(); ++c) {
        const glm::vec4 ta = ma.vertices[ma.indices[c]].tangent, tb = mb.vertices[mb.indices[c]].tangent;
        degrees.push_back(angleDeg(glm::dvec3(ta), glm::dvec3(tb)));
        signs += ta.w != tb.w;
      }
    }
    const AngleStats s = angleStats(degrees);
    std::printf("[ info ] %s through vkdemo tangents: %zu corners, mean %.2e deg, p99 %.2e deg, w differs on %zu\n", method,
                degrees.size(), s.mean, s.p99, signs);
    const bool meets = s.mean <= 0.01 && s.p99 <= 0.05 && signs == 0;
    EXPECT_EQ(meets, std::string(method) == "mikktspace") << "only MikkTSpace reproduces the file's frames";
  }
}

// Without --force the file's TANGENT stays, byte for byte, and the line says so.
TEST(TangentsCli, KeepsTheFilesTangentsWithoutForce) {
  TempDir dir;
  const std::string in = asset("NormalTangentMirrorTest/NormalTangentMirrorTest.glb"), out = dir.path("kept.glb");
  RunResult r = runVkdemo({"tangents", in, "-o", out});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("0 primitives given TANGENT"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("kept the file's TANGENT"), std::string::npos) << r.out;
  expectValid(out);
  const Loaded a = load(in), b = load(out);
  for (size_t o = 0; o < a.scene.objects.size(); ++o) {
    const Mesh &ma = a.scene.objects[o].mesh, &mb = b.scene.objects[o].mesh;
    ASSERT_EQ(ma.vertices.size(), mb.vertices.size());
    for (size_t v = 0; v < ma.vertices.size(); ++v) ASSERT_EQ(ma.vertices[v].tangent, mb.vertices[v].tangent);
  }
}

namespace {

// A model with what a tangent tool must carry through a split: mirrored uvs (every vertex on
// the mirror line splits), COLOR_0 as normalized 16-bit VEC3 (6 bytes, padded to 8 in the
// output), a custom _ID attribute, a morph target, a triangle strip and a line primitive, an
// extension and extras. Written with tinygltf, not vkdemo's writer: the rewriter under test must
// get a file laid out the way other tools lay one out, not one its own writer has packed.
void writeCraftedModel(const std::string& path) {
  tinygltf::Model m;
  tinygltf::Buffer buffer;
  auto view = [&](const void* data, size_t bytes, int target, size_t stride = 0) {
    buffer.data.resize((buffer.data.size() + 3) / 4 * 4);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buffer.data.size();
    v.byteLength = bytes;
    v.byteStride = stride;
    v.target = target;
    buffer.data.insert(buffer.data.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
    m.bufferViews.push_back(v);
    return int(m.bufferViews.size() - 1);
  };
  auto accessor = [&](int v, int componentType, size_t count, int type, bool normalized = false) {
    tinygltf::Accessor a;
    a.bufferView = v;
    a.componentType = componentType;
    a.count = count;
    a.type = type;
    a.normalized = normalized;
    m.accessors.push_back(a);
    return int(m.accessors.size() - 1);
  };
  // A 4 × 2 grid of quads in the plane z = 0, u mirrored at x = 0 (u = |x|).
  std::vector<float> pos, nrm, uv, ids, delta;
  std::vector<uint16_t> color;
  const int nx = 5, ny = 3;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const float x = float(i - 2) * 0.5f, y = float(j) * 0.5f;
      pos.insert(pos.end(), {x, y, 0.0f});
      nrm.insert(nrm.end(), {0.0f, 0.0f, 1.0f});
      uv.insert(uv.end(), {std::abs(x), 1.0f - y});
      ids.push_back(float(j * nx + i));
      delta.insert(delta.end(), {0.0f, 0.0f, 0.01f * float(j * nx + i)});
      color.insert(color.end(), {uint16_t(1000 * i), uint16_t(2000 * j), uint16_t(7 * (j * nx + i))});
    }
  std::vector<uint16_t> idx;
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const uint16_t a = uint16_t(j * nx + i), b = uint16_t(a + 1), c = uint16_t(a + nx), d = uint16_t(c + 1);
      idx.insert(idx.end(), {a, b, d, a, d, c});
    }
  const size_t n = pos.size() / 3;
  const int p = accessor(view(pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, n,
                         TINYGLTF_TYPE_VEC3);
  m.accessors[size_t(p)].minValues = {-1, 0, 0};
  m.accessors[size_t(p)].maxValues = {1, 1, 0};
  const int q = accessor(view(nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, n,
                         TINYGLTF_TYPE_VEC3);
  const int t = accessor(view(uv.data(), uv.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, n,
                         TINYGLTF_TYPE_VEC2);
  const int id = accessor(view(ids.data(), ids.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, n,
                          TINYGLTF_TYPE_SCALAR);
  // 6-byte colours, stored with a stride of 8 as glTF asks of vertex attributes.
  std::vector<uint16_t> padded;
  for (size_t v = 0; v < n; ++v) padded.insert(padded.end(), {color[3 * v], color[3 * v + 1], color[3 * v + 2], 0});
  const int col = accessor(view(padded.data(), padded.size() * 2, TINYGLTF_TARGET_ARRAY_BUFFER, 8),
                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, n, TINYGLTF_TYPE_VEC3, true);
  const int dp = accessor(view(delta.data(), delta.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT,
                          n, TINYGLTF_TYPE_VEC3);
  m.accessors[size_t(dp)].minValues = {0, 0, 0};
  m.accessors[size_t(dp)].maxValues = {0, 0, double(delta.back())};
  const int ix = accessor(view(idx.data(), idx.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                          TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, idx.size(), TINYGLTF_TYPE_SCALAR);
  // A strip over the first row of quads: 0 5 1 6 2 7 3 8 4 9, counter-clockwise seen from +z.
  std::vector<uint16_t> strip;
  for (int i = 0; i < nx; ++i) strip.insert(strip.end(), {uint16_t(i + nx), uint16_t(i)});
  const int sx = accessor(view(strip.data(), strip.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                          TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, strip.size(), TINYGLTF_TYPE_SCALAR);
  const std::vector<uint16_t> line = {0, 4};
  const int lx = accessor(view(line.data(), line.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                          TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, line.size(), TINYGLTF_TYPE_SCALAR);
  m.buffers.push_back(std::move(buffer));

  tinygltf::Mesh mesh;
  tinygltf::Primitive tri;
  tri.attributes = {{"POSITION", p}, {"NORMAL", q}, {"TEXCOORD_0", t}, {"COLOR_0", col}, {"_ID", id}};
  tri.targets = {{{"POSITION", dp}}};
  tri.indices = ix;
  tri.mode = TINYGLTF_MODE_TRIANGLES;
  tri.material = 0;
  tri.extras = tinygltf::Value(tinygltf::Value::Object{{"note", tinygltf::Value(std::string("kept"))}});
  tinygltf::Primitive strips = tri;
  strips.indices = sx;
  strips.mode = TINYGLTF_MODE_TRIANGLE_STRIP;
  tinygltf::Primitive lines;
  lines.attributes = {{"POSITION", p}};
  lines.targets = tri.targets; // every primitive of a mesh has the same number of targets
  lines.indices = lx;
  lines.mode = TINYGLTF_MODE_LINE;
  mesh.primitives = {tri, strips, lines};
  mesh.weights = {0.5};
  mesh.name = "crafted";
  m.meshes.push_back(mesh);
  tinygltf::Material mat;
  mat.name = "mirrored";
  mat.pbrMetallicRoughness.baseColorFactor = {0.8, 0.5, 0.3, 1.0};
  mat.extensions["KHR_materials_emissive_strength"] =
      tinygltf::Value(tinygltf::Value::Object{{"emissiveStrength", tinygltf::Value(2.0)}});
  m.materials.push_back(mat);
  m.extensionsUsed = {"KHR_materials_emissive_strength"};
  tinygltf::Node node;
  node.mesh = 0;
  node.name = "crafted node";
  node.extras = tinygltf::Value(tinygltf::Value::Object{{"answer", tinygltf::Value(42)}});
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  m.asset.version = "2.0";
  m.asset.generator = "vkdemo tests";
  tinygltf::TinyGLTF writer;
  ASSERT_TRUE(writer.WriteGltfSceneToFile(&m, path, false, true, false, true));
}

// Every attribute of `prim` at each corner, as stored (sparse applied), by attribute name.
std::map<std::string, std::vector<std::vector<uint8_t>>> cornerAttributes(const tinygltf::Model& model, const std::string& file,
                                                                           const tinygltf::Primitive& prim,
                                                                           const std::vector<uint32_t>& corners) {
  GltfAccess access{file, model};
  std::map<std::string, std::vector<std::vector<uint8_t>>> out;
  auto take = [&](const std::string& name, int accessor) {
    if (name == "TANGENT") return;
    const std::vector<uint8_t> raw = access.readRaw(accessor, name);
    const size_t size = GltfAccess::elementSize(model.accessors[size_t(accessor)]);
    for (uint32_t v : corners) out[name].emplace_back(raw.begin() + std::ptrdiff_t(v * size), raw.begin() + std::ptrdiff_t((v + 1) * size));
  };
  for (const auto& [name, a] : prim.attributes) take(name, a);
  for (size_t t = 0; t < prim.targets.size(); ++t)
    for (const auto& [name, a] : prim.targets[t]) take("target " + std::to_string(t) + " " + name, a);
  return out;
}

std::vector<uint32_t> corners(const tinygltf::Model& model, const std::string& file, const tinygltf::Primitive& prim) {
  GltfAccess access{file, model};
  return GltfAccess::triangleList(access.readIndices(prim.indices, "indices"), prim.mode);
}

tinygltf::Model parse(const std::string& path) { return parseGltf(path).model; }

} // namespace

TEST(TangentsCli, SplitVerticesCarryEveryAttribute) {
  TempDir dir;
  const std::string in = dir.path("crafted.glb");
  writeCraftedModel(in);
  expectValid(in);
  for (const std::string& out : {dir.path("out.glb"), dir.path("out.gltf")}) {
    SCOPED_TRACE(out);
    RunResult r = runVkdemo({"tangents", in, "-o", out});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::printf("[ info ] %s", r.out.c_str());
    EXPECT_NE(r.out.find("2 primitives given TANGENT"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 left as they were"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 strips/fans now triangle lists"), std::string::npos) << r.out;
    expectValid(out);
    EXPECT_EQ(normalised(in).dump(1), normalised(out).dump(1));
    const tinygltf::Model a = parse(in), b = parse(out);
    ASSERT_EQ(b.meshes[0].primitives.size(), 3u);
    for (size_t pi = 0; pi < 2; ++pi) {
      SCOPED_TRACE(pi);
      const tinygltf::Primitive &pa = a.meshes[0].primitives[pi], &pb = b.meshes[0].primitives[pi];
      EXPECT_EQ(pb.mode, TINYGLTF_MODE_TRIANGLES);
      ASSERT_TRUE(pb.attributes.count("TANGENT"));
      const std::vector<uint32_t> ca = corners(a, in, pa), cb = corners(b, out, pb);
      ASSERT_EQ(ca.size(), cb.size());
      EXPECT_EQ(cornerAttributes(a, in, pa, ca), cornerAttributes(b, out, pb, cb));
      EXPECT_EQ(cornerAttributes(b, out, pb, cb).size(), 6u);
      // The mirror line x = 0 splits: its vertices (3 in the grid, 2 in the strip) each need a
      // frame of either handedness.
      const size_t vertices = b.accessors[size_t(pb.attributes.at("POSITION"))].count;
      EXPECT_EQ(vertices, a.accessors[size_t(pa.attributes.at("POSITION"))].count + (pi == 0 ? 3u : 2u));
    }
    // The line primitive is untouched.
    EXPECT_EQ(b.meshes[0].primitives[2].mode, TINYGLTF_MODE_LINE);
    EXPECT_FALSE(b.meshes[0].primitives[2].attributes.count("TANGENT"));
  }
  EXPECT_TRUE(std::filesystem::exists(dir.path("out.bin"))) << ".gltf writes its buffer beside it";
}

// Images come through byte for byte, embedded in the output wherever they were.
TEST(TangentsCli, ImagesSurviveByteForByte) {
  TempDir dir;
  const std::string in = asset("Avocado/Avocado.gltf"), out = dir.path("avocado.glb");
  ASSERT_EQ(runVkdemo({"tangents", in, "-o", out, "--force"}).exitCode, 0);
  const tinygltf::Model b = parse(out);
  const tinygltf::Model a = parse(in);
  ASSERT_EQ(a.images.size(), b.images.size());
  for (size_t i = 0; i < a.images.size(); ++i) {
    const std::vector<uint8_t> original = readBytes(asset("Avocado/" + a.images[i].uri));
    const tinygltf::BufferView& view = b.bufferViews.at(size_t(b.images[i].bufferView));
    const auto& data = b.buffers[size_t(view.buffer)].data;
    const std::vector<uint8_t> embedded(data.begin() + std::ptrdiff_t(view.byteOffset),
                                        data.begin() + std::ptrdiff_t(view.byteOffset + view.byteLength));
    EXPECT_EQ(original, embedded) << "image " << i;
    EXPECT_EQ(b.images[i].mimeType, "image/png");
  }
}

// Bad input or output: one line naming the file, a non-zero exit, no file left behind.
TEST(TangentsCli, BadInputLeavesNoFile) {
  TempDir dir;
  const std::string junk = dir.path("junk.glb"), truncated = dir.path("truncated.glb");
  {
    std::ofstream(junk) << "this is not glTF";
    const std::vector<uint8_t> whole = readBytes(asset("NormalTangentTest/NormalTangentTest.glb"));
    std::ofstream f(truncated, std::ios::binary);
    f.write(reinterpret_cast<const char*>(whole.data()), std::streamsize(whole.size() / 2));
  }
  const std::string out = dir.path("out.glb");
  const std::vector<std::vector<std::string>> cases = {
      {"tangents", dir.path("missing.glb"), "-o", out},
      {"tangents", junk, "-o", out},
      {"tangents", truncated, "-o", out},
      {"tangents", asset("NormalTangentTest/NormalTangentTest.glb"), "-o", dir.path("out.obj")},
      {"tangents", asset("NormalTangentTest/NormalTangentTest.glb"), "-o", dir.path("no/such/folder/out.glb")},
  };
  for (const auto& args : cases) {
    SCOPED_TRACE(args[1] + " -> " + args[3]);
    RunResult r = runVkdemo(args);
    EXPECT_NE(r.exitCode, 0);
    ASSERT_EQ(r.errLines().size(), 1u) << r.err;
    const std::string named = args[1].find("NormalTangentTest") != std::string::npos ? args[3] : args[1];
    EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
    const std::vector<std::string> left = dir.entries();
    EXPECT_EQ(left, (std::vector<std::string>{"junk.glb", "truncated.glb"}));
  }
}

// A file in which no primitive can get tangents (no TEXCOORD_0 anywhere) is an error naming the
// file and why, as the README says, with no output; it used to warn, exit 0 and write the model.
TEST(TangentsCli, NoPrimitiveThatCanGetTangentsIsAnError) {
  TempDir dir;
  const std::string in = dir.path("no_uvs.glb");
  writeMeshGlb(in, flatLowPoly(), false);
  for (const char* out : {"out.glb", "out.gltf"}) {
    RunResult r = runVkdemo({"tangents", in, "-o", dir.path(out)});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(r.err, "vkdemo: " + in + ": mesh 0 primitive 0: no TEXCOORD_0: tangents need texture coordinates; no primitive "
                     "can get tangents, so nothing was written\n");
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"no_uvs.glb"});
  }
}
