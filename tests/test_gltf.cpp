// glTF models: the loader against files the tests write (exact expectations) and broken ones,
// and the renderer against Khronos' tangent test models, whose normal-mapped cells must match the
// real geometry beside them.
#include "core/scene/environment.h"
#include "core/gltf/gltf_loader.h"
#include "core/maps/height_image.h"
#include "core/io/output_file.h"
#include "gpu/render/frame.h"
#include "gltf_test_util.h"
#include "test_util.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cstring>
#include <fstream>
#include <functional>

namespace vkdemo::test {
namespace {

const std::string kAssets = std::string(VKDEMO_SOURCE_DIR) + "/assets/gltf/";
std::string asset(const std::string& model, const std::string& file) { return kAssets + model + "/" + file; }

// ---- writing small glTF files ----------------------------------------------------------------
void writeText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A unit quad in the XY plane facing +Z (two triangles), positions [-1,1]², uv (0,0) at the
// top-left (glTF), with the given TANGENT, a NEAREST-sampled normal texture `image` and the
// buffer as a data URI. `extra` patches the JSON (an accessor, a node...) for the bad-file tests.
struct QuadFile {
  std::vector<float> positions = {-1, 1, 0, -1, -1, 0, 1, -1, 0, 1, 1, 0};
  std::vector<float> normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  std::vector<float> uvs = {0, 0, 0, 1, 1, 1, 1, 0};
  std::vector<float> tangents = {1, 0, 0, -1, 1, 0, 0, -1, 1, 0, 0, -1, 1, 0, 0, -1};
  std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
  std::string image = "normal.png";
  std::string extensionsRequired; // e.g. "\"KHR_draco_mesh_compression\""
  int indexCountOverride = -1;
  int positionOffsetOverride = -1;
  bool normalTexture = true; // false: no texture at all (heights given on the command line shade it)

  std::string json() const {
    std::vector<uint8_t> buf;
    append(buf, positions);
    append(buf, normals);
    append(buf, uvs);
    append(buf, tangents);
    append(buf, indices);
    const size_t p = 0, n = positions.size() * 4, u = n + normals.size() * 4, t = u + uvs.size() * 4,
                 i = t + tangents.size() * 4;
    auto view = [](size_t offset, size_t length) {
      return "{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) + ",\"byteLength\":" + std::to_string(length) + "}";
    };
    const int indexCount = indexCountOverride >= 0 ? indexCountOverride : int(indices.size());
    const int positionOffset = positionOffsetOverride >= 0 ? positionOffsetOverride : 0;
    std::string s = "{\"asset\":{\"version\":\"2.0\"},";
    if (!extensionsRequired.empty())
      s += "\"extensionsUsed\":[" + extensionsRequired + "],\"extensionsRequired\":[" + extensionsRequired + "],";
    s += "\"buffers\":[{\"byteLength\":" + std::to_string(buf.size()) + ",\"uri\":\"data:application/octet-stream;base64," +
         base64(buf) + "\"}],";
    s += "\"bufferViews\":[" + view(p, n) + "," + view(n, u - n) + "," + view(u, t - u) + "," + view(t, i - t) + "," +
         view(i, buf.size() - i) + "],";
    s += "\"accessors\":["
         "{\"bufferView\":0,\"byteOffset\":" + std::to_string(positionOffset) +
         ",\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"min\":[-1,-1,0],\"max\":[1,1,0]},"
         "{\"bufferView\":1,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
         "{\"bufferView\":2,\"componentType\":5126,\"count\":4,\"type\":\"VEC2\"},"
         "{\"bufferView\":3,\"componentType\":5126,\"count\":4,\"type\":\"VEC4\"},"
         "{\"bufferView\":4,\"componentType\":5123,\"count\":" + std::to_string(indexCount) + ",\"type\":\"SCALAR\"}],";
    if (normalTexture)
      s += "\"images\":[{\"uri\":\"" + image + "\"}],\"samplers\":[{\"magFilter\":9728,\"minFilter\":9728}],"
           "\"textures\":[{\"source\":0,\"sampler\":0}],"
           "\"materials\":[{\"normalTexture\":{\"index\":0},\"pbrMetallicRoughness\":{\"metallicFactor\":0}}],";
    else
      s += "\"materials\":[{\"pbrMetallicRoughness\":{\"metallicFactor\":0,\"roughnessFactor\":0.6}}],";
    s +=
         "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TEXCOORD_0\":2,\"TANGENT\":3},"
         "\"indices\":4,\"material\":0}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0}";
    return s;
  }
};

// 4×4 normal texture with a different tangent-space normal in every texel (8-bit, SPEC.md §1).
std::vector<uint8_t> knownNormalTexels() {
  std::vector<uint8_t> rgba(4 * 4 * 4);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      glm::vec3 n = glm::normalize(glm::vec3(0.45f * (float(i) - 1.5f) / 1.5f, 0.4f * (float(j) - 1.5f) / 1.5f, 1.0f));
      uint8_t* p = &rgba[size_t(j * 4 + i) * 4];
      for (int c = 0; c < 3; ++c) p[c] = uint8_t(std::lround((0.5f * n[c] + 0.5f) * 255.0f));
      p[3] = 255;
    }
  return rgba;
}

void writeQuad(const TempDir& dir, const QuadFile& quad, const std::string& name = "quad.gltf") {
  auto texels = knownNormalTexels();
  OIIO::ImageBuf img(OIIO::ImageSpec(4, 4, 4, OIIO::TypeDesc::UINT8), texels.data());
  ASSERT_TRUE(img.write(dir.path("normal.png")));
  writeText(dir.path(name), quad.json());
}

// ---- rendering in-process ------------------------------------------------------------------------
class GltfRenderTest : public GpuTest {
protected:
  // The debug channel of `scene` from `view` (already aimed), as RGBA floats.
  std::vector<float> renderDebug(const Scene& scene, DebugChannel channel, const ViewSettings& view, uint32_t w,
                                 uint32_t h, bool seedFrame = false) {
    static EnvironmentImage sky = makeSkyEnvironment();
    FrameSetup setup;
    createFrameSetup(ctx, setup, scene, sky, 0.01f, w, h, true);
    RenderSettings s;
    s.view = view;
    s.debug = channel;
    s.seedFrame = seedFrame;
    Frame f = renderFrame(ctx, setup, {View{RenderMode::Normal, {{0, 0}, {w, h}}}}, s);
    destroyFrameSetup(ctx, setup);
    return f.values;
  }
  // A picture of `scene` in `mode` (sRGB RGBA8).
  std::vector<uint8_t> renderColour(const Scene& scene, RenderMode mode, const ViewSettings& view, uint32_t w, uint32_t h,
                                    float heightScale = 0.01f) {
    static EnvironmentImage sky = makeSkyEnvironment();
    FrameSetup setup;
    createFrameSetup(ctx, setup, scene, sky, heightScale, w, h);
    RenderSettings s;
    s.view = view;
    Frame f = renderFrame(ctx, setup, {View{mode, {{0, 0}, {w, h}}}}, s);
    destroyFrameSetup(ctx, setup);
    return f.rgba;
  }
  // `fovYDeg` small: nearly orthographic, so that every cell of a test panel is seen face-on
  // (a sphere of real geometry seen off-axis shows other normals at a pixel than a flat cell does).
  static ViewSettings frontView(const Scene& scene, float azimuth = 0.0f, float elevation = 0.0f, float fovYDeg = 40.0f) {
    ViewSettings v;
    v.light = kModelLight; // as `vkdemo --model` lights it
    v.fovYDeg = fovYDeg;
    v.camera = {azimuth, elevation, 0.0f};
    Bounds b = sceneBounds(scene);
    frameBounds(v, b.center(), b.radius(), 0.0f);
    return v;
  }
};

glm::vec3 decodedAt(const std::vector<float>& img, uint32_t w, int x, int y) {
  const float* p = &img[(size_t(y) * w + size_t(x)) * 4];
  return glm::vec3(p[0], p[1], p[2]) * 2.0f - 1.0f;
}

double angleDeg(glm::vec3 a, glm::vec3 b) {
  double c = glm::dot(glm::normalize(glm::dvec3(a)), glm::normalize(glm::dvec3(b)));
  return glm::degrees(std::acos(std::clamp(c, -1.0, 1.0)));
}

// Pixel of a world point in a w×h image seen through `view` (Vulkan: y down, pixel centres at +0.5).
glm::vec2 project(const ViewSettings& view, glm::vec3 p, uint32_t w, uint32_t h) {
  glm::vec4 clip = viewProjection(view, float(w) / float(h)) * glm::vec4(p, 1.0f);
  glm::vec2 ndc = glm::vec2(clip) / clip.w;
  return (ndc * 0.5f + 0.5f) * glm::vec2(float(w), float(h));
}

} // namespace

// ---- loading ---------------------------------------------------------------------------------------

TEST(GltfLoad, KhronosModels) {
  struct Case {
    std::string model, file;
    size_t withTangents, computed;
    bool doubleSided;
  };
  for (const Case& c : {Case{"NormalTangentTest", "NormalTangentTest.glb", 0, 1, true},
                        Case{"NormalTangentMirrorTest", "NormalTangentMirrorTest.glb", 1, 0, true},
                        Case{"TwoSidedPlane", "TwoSidedPlane.gltf", 1, 0, true}, Case{"Avocado", "Avocado.gltf", 1, 0, false}}) {
    GltfLoadReport report;
    Scene scene = loadGltf(asset(c.model, c.file), &report);
    std::printf("%-24s %zu triangles, %zu objects, %zu images, tangents: file %zu, computed %zu\n", c.model.c_str(),
                report.triangles, scene.objects.size(), scene.images.size(), report.primitivesWithTangents,
                report.primitivesTangentsComputed);
    EXPECT_GT(report.triangles, 0u) << c.model;
    EXPECT_EQ(report.primitivesWithTangents, c.withTangents) << c.model;
    EXPECT_EQ(report.primitivesTangentsComputed, c.computed) << c.model;
    ASSERT_FALSE(scene.objects.empty());
    const SceneMaterial& m = scene.materials[size_t(scene.objects[0].material)];
    EXPECT_TRUE(m.normal.present()) << c.model;
    EXPECT_TRUE(m.baseColor.present()) << c.model;
    EXPECT_EQ(m.doubleSided, c.doubleSided) << c.model;
    const SceneImage& normal = scene.images[size_t(m.normal.image)];
    EXPECT_GT(normal.width, 0);
    EXPECT_EQ(normal.rgba.size(), size_t(normal.width) * size_t(normal.height) * 4);
    for (const SceneObject& o : scene.objects)
      for (const Vertex& v : o.mesh.vertices) {
        ASSERT_NEAR(glm::length(v.normal), 1.0f, 1e-3f) << c.model;
        ASSERT_NEAR(glm::length(glm::vec3(v.tangent)), 1.0f, 1e-3f) << c.model;
        ASSERT_TRUE(v.tangent.w == 1.0f || v.tangent.w == -1.0f) << c.model;
      }
  }
}

// The file written here: every attribute read back exactly, the material, the sampler.
TEST(GltfLoad, QuadReadsBackExactly) {
  TempDir dir;
  QuadFile quad;
  writeQuad(dir, quad);
  Scene scene = loadGltf(dir.path("quad.gltf"));
  ASSERT_EQ(scene.objects.size(), 1u);
  const Mesh& m = scene.objects[0].mesh;
  ASSERT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(m.vertices[i].position, glm::vec3(quad.positions[3 * i], quad.positions[3 * i + 1], quad.positions[3 * i + 2]));
    EXPECT_EQ(m.vertices[i].uv, glm::vec2(quad.uvs[2 * i], quad.uvs[2 * i + 1]));
    EXPECT_EQ(m.vertices[i].tangent, glm::vec4(1, 0, 0, -1));
  }
  ASSERT_EQ(scene.samplers.size(), 1u);
  EXPECT_EQ(scene.samplers[0].mag, TexFilter::Nearest);
  EXPECT_FALSE(scene.samplers[0].useMipmaps);
  const SceneMaterial& mat = scene.materials[0];
  EXPECT_EQ(mat.metallicFactor, 0.0f);
  EXPECT_EQ(mat.roughnessFactor, 1.0f);
  auto texels = knownNormalTexels();
  const SceneImage& img = scene.images[size_t(mat.normal.image)];
  ASSERT_EQ(img.rgba.size(), texels.size());
  for (size_t i = 0; i < texels.size(); ++i) EXPECT_EQ(img.rgba[i], texels[i]) << i;
}

// Node transforms (TRS and matrix, nested), strips and fans, the default material, flat normals.
TEST(GltfLoad, HierarchyStripsFansAndFlatNormals) {
  TempDir dir;
  std::vector<uint8_t> buf;
  append(buf, std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  const std::string json =
      "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":48,\"uri\":\"data:application/octet-stream;base64," +
      base64(buf) +
      "\"}],\"bufferViews\":[{\"buffer\":0,\"byteLength\":48}],"
      "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"mode\":5},{\"attributes\":{\"POSITION\":0},\"mode\":6},"
      "{\"attributes\":{\"POSITION\":0},\"mode\":1}]}],"
      "\"nodes\":[{\"translation\":[10,0,0],\"scale\":[2,2,2],\"children\":[1]},"
      "{\"matrix\":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,5,0,1],\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]}";
  writeText(dir.path("h.gltf"), json);
  GltfLoadReport report;
  Scene scene = loadGltf(dir.path("h.gltf"), &report);
  ASSERT_EQ(scene.objects.size(), 2u); // the lines primitive is skipped, with a warning
  // Warned once each: no uvs to build tangents on, and the lines.
  ASSERT_EQ(report.warnings.size(), 2u);
  EXPECT_NE(report.warnings[0].find("no texture coordinates"), std::string::npos) << report.warnings[0];
  EXPECT_NE(report.warnings[1].find("lines"), std::string::npos) << report.warnings[1];
  for (const SceneObject& o : scene.objects)
    for (const Vertex& v : o.mesh.vertices) {
      EXPECT_NEAR(glm::length(glm::vec3(v.tangent)), 1.0f, 1e-5f);
      EXPECT_NEAR(glm::dot(glm::vec3(v.tangent), v.normal), 0.0f, 1e-5f);
    }
  // Parent (translate 10, scale 2) × child (translate y 5): vertex (1,1,0) lands at (12, 12, 0).
  glm::vec4 p = scene.objects[0].model * glm::vec4(1, 1, 0, 1);
  EXPECT_NEAR(p.x, 12.0f, 1e-5f);
  EXPECT_NEAR(p.y, 12.0f, 1e-5f);
  // Strip 0,1,2,3 → (0,1,2), (2,1,3): both counter-clockwise seen from +Z, so flat normals +Z.
  // Fan 0,1,2,3 → (1,2,0), (2,3,0): (2,3,0) is clockwise from +Z, its flat normal is −Z.
  const Mesh& strip = scene.objects[0].mesh;
  ASSERT_EQ(strip.indices.size(), 6u);
  for (const Vertex& v : strip.vertices) EXPECT_EQ(v.normal, glm::vec3(0, 0, 1));
  const Mesh& fan = scene.objects[1].mesh;
  ASSERT_EQ(fan.indices.size(), 6u);
  EXPECT_EQ(fan.vertices[fan.indices[0]].normal, glm::vec3(0, 0, 1));
  EXPECT_EQ(fan.vertices[fan.indices[3]].normal, glm::vec3(0, 0, -1));
  EXPECT_EQ(scene.objects[0].material, int(scene.materials.size()) - 1); // glTF's default material
  EXPECT_EQ(report.primitivesFlatNormals, 2u);
}

// Every broken file: one InputError naming the file and the problem, no crash.
TEST(GltfLoad, BadFilesAreRefusedWithOneLine) {
  TempDir dir;
  auto texels = knownNormalTexels();
  OIIO::ImageBuf img(OIIO::ImageSpec(4, 4, 4, OIIO::TypeDesc::UINT8), texels.data());
  ASSERT_TRUE(img.write(dir.path("normal.png")));
  struct Case {
    std::string name, contents, expect;
  };
  std::vector<Case> cases;
  QuadFile good;
  cases.push_back({"broken.gltf", good.json().substr(0, 200), ""});
  cases.push_back({"text.gltf", "this is not json", "not a glTF file"});
  cases.push_back({"empty.glb", "", "empty"});
  {
    QuadFile q;
    q.image = "missing.png";
    cases.push_back({"missing-image.gltf", q.json(), "missing.png"});
  }
  {
    QuadFile q;
    q.indices = {0, 1, 7, 0, 2, 3};
    cases.push_back({"index.gltf", q.json(), "beyond the 4 vertices"});
  }
  {
    QuadFile q;
    q.positions[4] = std::nanf("");
    cases.push_back({"nan.gltf", q.json(), "not a finite number"});
  }
  {
    QuadFile q;
    q.positions[0] = std::numeric_limits<float>::infinity();
    cases.push_back({"inf.gltf", q.json(), "not a finite number"});
  }
  {
    QuadFile q;
    q.indexCountOverride = 600;
    cases.push_back({"range.gltf", q.json(), "needs"});
  }
  {
    QuadFile q;
    q.positionOffsetOverride = 40;
    cases.push_back({"offset.gltf", q.json(), "needs"});
  }
  {
    QuadFile q;
    q.extensionsRequired = "\"KHR_draco_mesh_compression\"";
    cases.push_back({"draco.gltf", q.json(), "KHR_draco_mesh_compression"});
  }
  {
    QuadFile q;
    q.indices = {};
    q.indexCountOverride = 0;
    cases.push_back({"nothing.gltf", q.json(), "no triangles"});
  }
  {
    std::string s = good.json();
    const size_t from = s.find("\"uri\":\"data:"), to = s.find('"', from + 7);
    s.replace(from, to + 1 - from, "\"uri\":\"absent.bin\"");
    cases.push_back({"missing-buffer.gltf", s, "absent.bin"});
  }
  {
    // A .glb cut short: the real model, truncated in its binary chunk.
    std::ifstream f(asset("NormalTangentTest", "NormalTangentTest.glb"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    cases.push_back({"truncated.glb", bytes.substr(0, bytes.size() / 2), ""});
  }
  cases.push_back({"png-named.glb", std::string("\x89PNG\r\n\x1a\n", 8) + std::string(100, 'x'), "not a glTF file"});
  for (const Case& c : cases) {
    writeText(dir.path(c.name), c.contents);
    try {
      loadGltf(dir.path(c.name));
      ADD_FAILURE() << c.name << " was accepted";
    } catch (const InputError& e) {
      std::string message = e.what();
      std::printf("%-20s -> %s\n", c.name.c_str(), message.c_str());
      EXPECT_EQ(message.rfind(dir.path(c.name), 0), 0u) << "names the file: " << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      if (!c.expect.empty()) {
        EXPECT_NE(message.find(c.expect), std::string::npos) << c.name << ": " << message;
      }
    }
  }
}

// The command line: one line, a non-zero exit, no output file; and relief modes without heights.
TEST(GltfCli, BadModelGivesOneLineAndNoOutput) {
  TempDir dir;
  writeText(dir.path("bad.glb"), "glTF....");
  QuadFile q;
  writeQuad(dir, q);
  const std::vector<std::vector<std::string>> cases = {
      {"--model", dir.path("bad.glb"), "--mode", "normal"},
      {"--model", dir.path("absent.glb"), "--mode", "normal"},
      {"--model", dir.path("quad.gltf"), "--mode", "pom"},
      {"--model", dir.path("quad.gltf"), "--mode", "normal", "--height", dir.path("absent.png")},
      {"--height", dir.path("normal.png"), "--mode", "pom"},
      {"--model", dir.path("quad.gltf"), "--debug", "colour"},
  };
  for (auto args : cases) {
    args.insert(args.end(), {"--size", "32x32", "-o", dir.path("out.png")});
    auto r = runVkdemo(args);
    std::string joined;
    for (auto& a : args) joined += a + " ";
    EXPECT_NE(r.exitCode, 0) << joined;
    EXPECT_EQ(r.errLines().size(), 1u) << joined << "\n" << r.err;
    std::printf("-> %s", r.err.c_str());
    EXPECT_FALSE(std::filesystem::exists(dir.path("out.png"))) << joined;
  }
}

// ---- rendering ---------------------------------------------------------------------------------

// The quad written here, seen from the front with NEAREST sampling: at every texel, the world
// normal in --debug normal is exactly T·n.x + B·n.y + N·n.z with B = w·N×T = −Y (w = −1).
TEST_F(GltfRenderTest, KnownNormalTextureGivesExactWorldNormals) {
  TempDir dir;
  writeQuad(dir, QuadFile{});
  Scene scene = loadGltf(dir.path("quad.gltf"));
  const uint32_t w = 200, h = 200;
  ViewSettings view = frontView(scene);
  auto image = renderDebug(scene, DebugChannel::Normal, view, w, h);
  auto texels = knownNormalTexels();
  double worst = 0, worstIfWPositive = 180;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      // Texel (i, j): uv centre ((i+.5)/4, (j+.5)/4) → x = −1 + 2u, y = 1 − 2v on the quad.
      glm::vec3 world(-1.0f + 2.0f * (float(i) + 0.5f) / 4.0f, 1.0f - 2.0f * (float(j) + 0.5f) / 4.0f, 0.0f);
      glm::vec2 px = project(view, world, w, h);
      const uint8_t* t = &texels[size_t(j * 4 + i) * 4];
      glm::vec3 n = glm::normalize(glm::vec3(t[0], t[1], t[2]) / 255.0f * 2.0f - 1.0f);
      glm::vec3 expected = glm::normalize(glm::vec3(n.x, -n.y, n.z)); // T = +X, B = −Y, N = +Z
      glm::vec3 got = decodedAt(image, w, int(px.x), int(px.y));
      worst = std::max(worst, angleDeg(got, expected));
      // Every texel has n.y ≠ 0, so a bitangent of the wrong sign shows at each of them.
      worstIfWPositive = std::min(worstIfWPositive, angleDeg(got, n));
    }
  std::printf("worst angle to the expected world normal: %.4f°; nearest texel read as if w were +1: %.2f°\n", worst,
              worstIfWPositive);
  EXPECT_LT(worst, 0.05);
  EXPECT_GT(worstIfWPositive, 1.0);
}

namespace {

// The Khronos tangent test models: each normal-mapped cell shows a sphere like the real-geometry
// cell to its left. Geometry spheres are found in --debug geometry-normal (normals tilted from
// the panel's +Z); each normal-mapped partner sits `pitch` sphere diameters to the right.
// Each: x, y of the centre, radius in pixels, pixel count.
std::vector<glm::ivec4> findGeometrySpheres(const std::vector<float>& geometry, uint32_t w, uint32_t h) {
  std::vector<int> label(size_t(w) * h, 0);
  auto tilted = [&](int x, int y) {
    glm::vec3 n = decodedAt(geometry, w, x, y);
    const float* p = &geometry[(size_t(y) * w + size_t(x)) * 4];
    return p[3] > 0.5f && n.z < std::cos(glm::radians(8.0f));
  };
  std::vector<glm::ivec4> out;
  int next = 0;
  for (int y = 0; y < int(h); ++y)
    for (int x = 0; x < int(w); ++x) {
      if (label[size_t(y) * w + size_t(x)] || !tilted(x, y)) continue;
      ++next;
      int minX = x, maxX = x, minY = y, maxY = y, count = 0;
      std::vector<glm::ivec2> stack = {{x, y}};
      label[size_t(y) * w + size_t(x)] = next;
      while (!stack.empty()) {
        glm::ivec2 p = stack.back();
        stack.pop_back();
        ++count;
        minX = std::min(minX, p.x), maxX = std::max(maxX, p.x), minY = std::min(minY, p.y), maxY = std::max(maxY, p.y);
        for (glm::ivec2 d : {glm::ivec2(1, 0), glm::ivec2(-1, 0), glm::ivec2(0, 1), glm::ivec2(0, -1)}) {
          glm::ivec2 q = p + d;
          if (q.x < 0 || q.y < 0 || q.x >= int(w) || q.y >= int(h)) continue;
          int& l = label[size_t(q.y) * w + size_t(q.x)];
          if (!l && tilted(q.x, q.y)) {
            l = next;
            stack.push_back(q);
          }
        }
      }
      if (count > 200) out.push_back({(minX + maxX) / 2, (minY + maxY) / 2, (maxX - minX) / 2, count});
    }
  return out;
}

} // namespace

class KhronosCells : public GltfRenderTest {
protected:
  static constexpr uint32_t kSize = 600;
  // Mean angle, per geometry sphere, between its --debug normal and each partner's at the same
  // place in its cell (over the sphere's inner disc). Partners sit `offsets` row pitches to the
  // right (the row pitch measured between the geometry spheres of one column); the best of ±6 px
  // around each absorbs rounding, never a wrong frame. Returns the worst cell's mean.
  double worstCell(const Scene& scene, const std::vector<float>& offsets, const char* what, bool seedFrame = false) {
    ViewSettings view = frontView(scene, 0.0f, 0.0f, 4.0f);
    auto geometry = renderDebug(scene, DebugChannel::GeometryNormal, view, kSize, kSize, seedFrame);
    auto normals = renderDebug(scene, DebugChannel::Normal, view, kSize, kSize, seedFrame);
    auto spheres = findGeometrySpheres(geometry, kSize, kSize);
    std::vector<int> gaps;
    for (const glm::ivec4& a : spheres)
      for (const glm::ivec4& b : spheres)
        if (std::abs(a.x - b.x) <= 2 && b.y > a.y && b.y - a.y < 3 * a.z * 3) gaps.push_back(b.y - a.y);
    if (gaps.empty()) {
      ADD_FAILURE() << what << ": no column of geometry spheres found";
      return 180.0;
    }
    std::sort(gaps.begin(), gaps.end());
    const float pitch = float(gaps[gaps.size() / 2]);
    double worst = 0, sum = 0;
    int cells = 0;
    for (const glm::ivec4& s : spheres) {
      for (float offset : offsets) {
        double best = 180.0;
        for (int dx = int(std::lround(offset * pitch)) - 6; dx <= int(std::lround(offset * pitch)) + 6; ++dx) {
          double total = 0;
          int n = 0;
          const int r = s.z * 8 / 10; // inner disc: away from the sphere's silhouette
          for (int y = s.y - r; y <= s.y + r; ++y)
            for (int x = s.x - r; x <= s.x + r; ++x) {
              if ((x - s.x) * (x - s.x) + (y - s.y) * (y - s.y) > r * r || x + dx >= int(kSize)) continue;
              total += angleDeg(decodedAt(normals, kSize, x, y), decodedAt(normals, kSize, x + dx, y));
              ++n;
            }
          if (n) best = std::min(best, total / n);
        }
        worst = std::max(worst, best);
        sum += best;
        ++cells;
      }
    }
    std::printf("%-48s %zu geometry spheres, %d normal-mapped cells: mean %.2f°, worst cell %.2f°\n", what,
                spheres.size(), cells, cells ? sum / cells : 0.0, worst);
    EXPECT_GE(spheres.size(), 10u) << what;
    return worst;
  }
};

// NormalTangentTest (no TANGENT: vkdemo computes them) and NormalTangentMirrorTest (TANGENT with
// mirrored uv blocks). Correct, every cell is within kCellLimit of its geometry; with the green
// channel flipped, or w negated, some cell is far off.
TEST_F(KhronosCells, NormalMappedCellsMatchGeometry) {
  // Measured on lavapipe at 600², seen nearly orthographically: correct, the worst cell's mean is
  // 2.4° (NormalTangentTest) and 2.1° (mirror test): the maps' 8-bit quantisation and filtering
  // against the geometry spheres' own faceting. Each wrong variant puts every cell near 37°.
  constexpr double kCellLimit = 4.0, kWrongAtLeast = 30.0;
  struct Model {
    std::string name;
    std::vector<float> pitches; // partner offsets in row pitches (the models' layouts)
  };
  for (const Model& m : {Model{"NormalTangentTest", {0.803f}}, Model{"NormalTangentMirrorTest", {0.821f, 1.643f, 2.48f}}}) {
    Scene scene = loadGltf(asset(m.name, m.name + ".glb"));
    EXPECT_LT(worstCell(scene, m.pitches, (m.name + ", as loaded").c_str()), kCellLimit) << m.name;

    Scene flipped = scene;
    for (SceneImage& img : flipped.images)
      if (&img - flipped.images.data() == flipped.materials[0].normal.image)
        for (size_t i = 1; i < img.rgba.size(); i += 4) img.rgba[i] = uint16_t(255 - img.rgba[i]);
    EXPECT_GT(worstCell(flipped, m.pitches, (m.name + ", green channel flipped").c_str()), kWrongAtLeast) << m.name;

    Scene negated = scene;
    for (SceneObject& o : negated.objects)
      for (Vertex& v : o.mesh.vertices) v.tangent.w = -v.tangent.w;
    EXPECT_GT(worstCell(negated, m.pitches, (m.name + ", tangent w negated").c_str()), kWrongAtLeast) << m.name;
  }
}

// NormalTangentTest has no TANGENT: it passes the cell test with either method of making them,
// each shaded with its own transform (MikkTSpace's interpolated frame, the seed's Gram-Schmidt).
TEST_F(KhronosCells, GeneratedTangentsOfBothMethodsPass) {
  for (TangentMethod method : {TangentMethod::MikkTSpace, TangentMethod::Average}) {
    Scene scene = loadGltf(asset("NormalTangentTest", "NormalTangentTest.glb"), nullptr, method);
    const std::string what = std::string("NormalTangentTest, ") + toString(method);
    EXPECT_LT(worstCell(scene, {0.803f}, what.c_str(), method == TangentMethod::Average), 4.0) << what;
  }
}

// TwoSidedPlane seen from below: double-sided, so its back faces turn their whole frame over;
// their normals face the camera. Drawn as a second, reversed copy that keeps the front's
// normals (what a renderer that culls nothing and flips nothing shows), they face away.
TEST_F(GltfRenderTest, TwoSidedPlaneFromBelowFacesTheCamera) {
  Scene scene = loadGltf(asset("TwoSidedPlane", "TwoSidedPlane.gltf"));
  const uint32_t w = 160, h = 120;
  ViewSettings view = frontView(scene, 20.0f, -50.0f);
  const glm::vec3 eye = cameraPosition(view);
  auto facing = [&](const std::vector<float>& img) {
    int toward = 0, away = 0;
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        if (img[(size_t(y) * w + x) * 4 + 3] < 0.5f) continue;
        glm::vec3 n = decodedAt(img, w, int(x), int(y));
        // The plane is y = 0; its point under this pixel is close enough to the centre for the sign.
        (glm::dot(n, eye) > 0.0f ? toward : away)++;
      }
    return std::make_pair(toward, away);
  };
  auto [toward, away] = facing(renderDebug(scene, DebugChannel::Normal, view, w, h));
  std::printf("double-sided from below: %d pixels face the camera, %d face away\n", toward, away);
  EXPECT_GT(toward, int(w * h / 10));
  EXPECT_LT(away, toward / 100 + 1);

  Scene unflipped = scene;
  for (SceneMaterial& m : unflipped.materials) m.doubleSided = false;
  SceneObject reversed = unflipped.objects[0];
  for (size_t i = 0; i + 2 < reversed.mesh.indices.size(); i += 3) std::swap(reversed.mesh.indices[i + 1], reversed.mesh.indices[i + 2]);
  unflipped.objects.push_back(reversed);
  auto [towardU, awayU] = facing(renderDebug(unflipped, DebugChannel::Normal, view, w, h));
  std::printf("back faces not flipped: %d pixels face the camera, %d face away\n", towardU, awayU);
  EXPECT_GT(awayU, int(w * h / 10));
}

// alphaMode: MASK drops fragments below the cutoff; BLEND mixes with what lies behind, drawn
// after the opaque geometry whatever the objects' order.
TEST_F(GltfRenderTest, AlphaMaskAndBlend) {
  TempDir dir;
  writeQuad(dir, QuadFile{});
  Scene scene = loadGltf(dir.path("quad.gltf"));
  SceneObject front = scene.objects[0], back = scene.objects[0];
  back.model = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -0.5f));
  SceneMaterial red = scene.materials[0], blue = scene.materials[0];
  red.baseColorFactor = glm::vec4(0.9f, 0.1f, 0.1f, 1.0f);
  blue.baseColorFactor = glm::vec4(0.1f, 0.1f, 0.9f, 0.5f);
  scene.materials = {red, blue};
  back.material = 0;
  front.material = 1;
  const uint32_t w = 64, h = 64;
  ViewSettings view;
  view.camera = {0.0f, 0.0f, 4.0f};
  view.target = glm::vec3(0.0f);
  auto centre = [&](Scene s) {
    auto img = renderColour(s, RenderMode::Normal, view, w, h);
    const uint8_t* p = &img[(size_t(h / 2) * w + w / 2) * 4];
    return glm::ivec3(p[0], p[1], p[2]);
  };
  Scene onlyBack = scene;
  onlyBack.objects = {back};
  Scene opaqueFront = scene;
  opaqueFront.objects = {front, back}; // the front first: blending must not depend on the order
  opaqueFront.materials[1].baseColorFactor.a = 1.0f;
  const glm::ivec3 behind = centre(onlyBack), solid = centre(opaqueFront);
  Scene blended = scene;
  blended.objects = {front, back};
  blended.materials[1].alphaMode = AlphaMode::Blend;
  const glm::ivec3 mixed = centre(blended);
  Scene masked = blended;
  masked.materials[1].alphaMode = AlphaMode::Mask;
  masked.materials[1].alphaCutoff = 0.6f; // 0.5 < 0.6: the front quad is cut away
  const glm::ivec3 cut = centre(masked);
  masked.materials[1].alphaCutoff = 0.4f; // kept, and opaque
  const glm::ivec3 kept = centre(masked);
  std::printf("behind %d,%d,%d; opaque front %d,%d,%d; blended %d,%d,%d; masked away %d,%d,%d; mask kept %d,%d,%d\n", behind.r,
              behind.g, behind.b, solid.r, solid.g, solid.b, mixed.r, mixed.g, mixed.b, cut.r, cut.g, cut.b, kept.r, kept.g,
              kept.b);
  EXPECT_EQ(cut, behind);
  EXPECT_EQ(kept, solid);
  // Half of each, in sRGB-encoded values blended in linear light: strictly between the two.
  EXPECT_GT(mixed.r, solid.r + 10);
  EXPECT_LT(mixed.r, behind.r - 10);
  EXPECT_GT(mixed.b, behind.b + 10);
  EXPECT_LT(mixed.b, solid.b - 10);
}

// Goldens of the Khronos models as vkdemo renders them (lavapipe; VKDEMO_UPDATE_GOLDENS=1
// rewrites them), compared through OpenImageIO with the tolerance of the built-in goldens.
TEST_F(GltfRenderTest, KhronosModelsMatchTheirGoldens) {
  const bool update = updateGoldens();
  const uint32_t w = 240, h = 240;
  struct Case {
    std::string model, file, golden;
    float azimuth, elevation;
  };
  for (const Case& c : {Case{"NormalTangentTest", "NormalTangentTest.glb", "model-normal-tangent", 0, 0},
                        Case{"NormalTangentMirrorTest", "NormalTangentMirrorTest.glb", "model-normal-tangent-mirror", 0, 0},
                        Case{"Avocado", "Avocado.gltf", "model-avocado", 30, 20},
                        Case{"TwoSidedPlane", "TwoSidedPlane.gltf", "model-two-sided-plane", 20, -50}}) {
    Scene scene = loadGltf(asset(c.model, c.file));
    auto image = renderColour(scene, RenderMode::Normal, frontView(scene, c.azimuth, c.elevation), w, h);
    const std::string golden = std::string(VKDEMO_SOURCE_DIR) + "/tests/golden/" + c.golden + ".png";
    if (update) {
      encodeRgba8(golden, int(w), int(h), image.data())->commit();
      continue;
    }
    OIIO::ImageBuf expected(golden);
    ASSERT_TRUE(expected.read(0, 0, 0, 3, true, OIIO::TypeDesc::UINT8)) << golden << ": " << expected.geterror();
    OIIO::ImageBuf actual(OIIO::ImageSpec(int(w), int(h), 4, OIIO::TypeDesc::UINT8));
    actual.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT8, image.data());
    auto cmp = OIIO::ImageBufAlgo::compare(OIIO::ImageBufAlgo::channels(actual, 3, {0, 1, 2}), expected, 0.1f, 0.02f);
    std::printf("%-28s mean error %.5f, max %.3f, %zu pixels over 0.1\n", c.golden.c_str(), cmp.meanerror, cmp.maxerror,
                cmp.nfail);
    EXPECT_LT(cmp.meanerror, 0.004) << c.model;
    EXPECT_LT(double(cmp.nfail), 0.005 * w * h) << c.model;
  }
}

// Every mode on a model given heights (--height): a quad without a normal texture, so its
// normal map is made from the cobble heights as the built-in scene's is. Each relief mode
// changes the picture against diffuse, as on the built-in scene.
TEST(GltfCli, EveryModeOnAModelWithHeights) {
  TempDir dir;
  QuadFile quad;
  quad.normalTexture = false;
  quad.tangents = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1}; // B = +Y, up the image: not mirrored
  writeText(dir.path("quad.gltf"), quad.json());
  const std::string heights = std::string(VKDEMO_SOURCE_DIR) + "/assets/cobbles-height.png";
  auto run = [&](const std::string& mode) {
    const std::string out = dir.path(mode + ".png");
    auto r = runVkdemo({"--model", dir.path("quad.gltf"), "--height", heights, "--height-scale", "0.08", "--camera",
                        "20,35,2.2", "--mode", mode, "--size", "96x96", "-o", out, "--validate"});
    EXPECT_EQ(r.exitCode, 0) << mode << ": " << r.err;
    OIIO::ImageBuf img(out);
    std::vector<uint8_t> px(96 * 96 * 3);
    EXPECT_TRUE(img.get_pixels(OIIO::ROI(0, 96, 0, 96, 0, 1, 0, 3), OIIO::TypeDesc::UINT8, px.data())) << mode;
    return px;
  };
  auto diffuse = run("diffuse");
  for (const char* mode : {"normal", "bump", "parallax", "steep", "pom", "displacement", "compare"}) {
    auto px = run(mode);
    double d = 0;
    for (size_t i = 0; i < px.size(); ++i) d += std::abs(int(px[i]) - int(diffuse[i]));
    d /= double(px.size());
    std::printf("%-13s differs from diffuse by %.2f / 255\n", mode, d);
    EXPECT_GT(d, 2.0) << mode;
  }
}

// --height auto: heights integrated from the model's own normal map, with the relief depth the
// map implies. A normal map made here from the cobble heights at strength S describes relief
// S·(h_max − h_min) texels deep; on a quad 2 units wide over the whole texture, a texel is
// 2/512 units, so the depth must come out S·range·2/512.
TEST(GltfCli, HeightAutoIntegratesTheNormalMapToItsOwnDepth) {
  TempDir dir;
  const std::string heights = std::string(VKDEMO_SOURCE_DIR) + "/assets/cobbles-height.png";
  const float strength = 8.0f;
  auto n = runVkdemo({"normals", heights, "-o", dir.path("normal.png"), "--strength", "8", "--filter", "central4"});
  ASSERT_EQ(n.exitCode, 0) << n.err;
  HeightField field = readHeightField(heights);
  ASSERT_EQ(field.width, 512);
  const auto [lo, hi] = std::minmax_element(field.h.begin(), field.h.end());
  const double expected = strength * double(*hi - *lo) * 2.0 / 512.0;
  QuadFile quad;
  quad.tangents = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1}; // B = +Y: up the image
  writeText(dir.path("quad.gltf"), quad.json());
  auto r = runVkdemo({"--model", dir.path("quad.gltf"), "--height", "auto", "--mode", "pom", "--size", "48x48", "-o",
                      dir.path("pom.png"), "--validate"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const size_t at = r.out.find("relief depth ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double depth = std::stod(r.out.substr(at + 13));
  std::printf("relief depth from the normal map: %.5f, from the heights it was made of: %.5f\n", depth, expected);
  EXPECT_NEAR(depth, expected, 0.03 * expected);
  EXPECT_NE(r.out.find("heights from the normal map"), std::string::npos) << r.out;
}


// --height auto decodes the model's normal texture as `vkdemo heights` decodes a file, with its
// checks: a texture that is no normal map (here a height image in its place) is refused, naming it.
TEST(GltfCli, HeightAutoRefusesATextureThatIsNoNormalMap) {
  TempDir dir;
  std::filesystem::copy_file(std::string(VKDEMO_SOURCE_DIR) + "/assets/cobbles-height.png", dir.path("normal.png"));
  QuadFile quad;
  writeText(dir.path("quad.gltf"), quad.json());
  auto r = runVkdemo({"--model", dir.path("quad.gltf"), "--height", "auto", "--mode", "pom", "--size", "48x48", "-o",
                      dir.path("pom.png")});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find(dir.path("quad.gltf") + ": image 0 ('normal.png'): not a normal map"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path("pom.png")));
}

} // namespace vkdemo::test
