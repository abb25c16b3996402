// Hostile glTF files (docs/promises.md): each class of crafted file that once
// crashed vkdemo, read memory it should not, read a file outside the model's folder or allocated
// what a count declared, refused with one line by the loader and by every command that reads
// models (render, tangents, bake), no output left. The files are written here with nlohmann's
// JSON, independently of vkdemo's own glTF writer.
#include "core/gltf/gltf_loader.h"
#include "core/gltf/gltf_tangents.h"
#include "core/gltf/gltf_writer.h"
#include "core/io/output_file.h"
#include "core/io/image_io.h"
#include "process_util.h"
#include "gltf_test_util.h"
#include "test_util.h"

#include <nlohmann/json.hpp>

#include <OpenImageIO/imagebuf.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>

namespace vkdemo::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void writeText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// A valid, textured unit quad: buffer 0 (positions, normals, uvs, indices) as a data URI,
// buffer view 4 holding a 2x2 PNG that image 0 (the base colour texture) uses. Each case
// breaks one thing in it.
struct Quad {
  json j;
  std::vector<uint8_t> buffer;

  Quad() {
    const std::vector<float> positions = {-1, 1, 0, -1, -1, 0, 1, -1, 0, 1, 1, 0};
    const std::vector<float> normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const std::vector<float> uvs = {0, 0, 0, 1, 1, 1, 1, 0};
    const std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
    append(buffer, positions);
    append(buffer, normals);
    append(buffer, uvs);
    append(buffer, indices);
    buffer.resize(buffer.size() + 2); // 4-byte alignment for the image's view
    const size_t png = buffer.size();
    append(buffer, pngBytes());
    j = json::parse(R"({"asset":{"version":"2.0"},
      "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":48},
                     {"buffer":0,"byteOffset":96,"byteLength":32},{"buffer":0,"byteOffset":128,"byteLength":12}],
      "accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]},
                   {"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"},
                   {"bufferView":2,"componentType":5126,"count":4,"type":"VEC2"},
                   {"bufferView":3,"componentType":5123,"count":6,"type":"SCALAR"}],
      "images":[{"bufferView":4,"mimeType":"image/png"}],
      "textures":[{"source":0}],
      "materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2},"indices":3,"material":0}]}],
      "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})");
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", png}, {"byteLength", buffer.size() - png}});
  }

  static std::vector<uint8_t> pngBytes() {
    const std::vector<uint8_t> rgba = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
    TempDir dir;
    OIIO::ImageBuf img(OIIO::ImageSpec(2, 2, 4, OIIO::TypeDesc::UINT8), const_cast<uint8_t*>(rgba.data()));
    EXPECT_TRUE(img.write(dir.path("t.png")));
    std::ifstream f(dir.path("t.png"), std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  }

  // The buffer as a data URI (the default) or as the file `binName` beside the model.
  void write(const std::string& path, const std::string& binName = "") {
    json out = j;
    if (binName.empty()) {
      out["buffers"] = json::array({{{"byteLength", buffer.size()}, {"uri", "data:application/octet-stream;base64," + base64(buffer)}}});
    } else {
      out["buffers"] = json::array({{{"byteLength", buffer.size()}, {"uri", binName}}});
      std::ofstream(fs::path(path).parent_path() / binName, std::ios::binary)
          .write(reinterpret_cast<const char*>(buffer.data()), std::streamsize(buffer.size()));
    }
    writeText(path, out.dump());
  }
};

// Refused, in process, with one line that names the file and says `says`.
void expectRefused(const std::string& path, const std::string& says, uint64_t maxBytes = 0) {
  try {
    loadGltf(path, nullptr, TangentMethod::MikkTSpace, maxBytes);
    ADD_FAILURE() << path << " was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path, 0), 0u) << "names the file: " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find(says), std::string::npos) << "should say '" << says << "': " << m;
  }
}

// One line, exit 1, nothing written: by the render, `tangents` and `bake` alike.
void expectEveryCommandRefuses(const TempDir& dir, const std::string& model, const std::string& says,
                               const std::string& cwd = "") {
  const std::vector<std::vector<std::string>> commands = {
      {"--model", model, "--mode", "normal", "--size", "16x16", "-o", dir.path("out.png")},
      {"tangents", model, "-o", dir.path("out.glb")},
      {"bake", "--high", model, "--low", model, "--size", "16", "-o", dir.path("out.png")},
  };
  for (const auto& args : commands) {
    FaultRun r = runVkdemoWith(args, {.timeoutSeconds = 60, .cwd = cwd});
    EXPECT_EQ(r.signal, 0) << args[0] << " " << model << ": died of signal " << r.signal << "\n" << r.err;
    EXPECT_EQ(r.exitCode, 1) << args[0] << " " << model << "\n" << r.err;
    EXPECT_EQ(r.errLines().size(), 1u) << args[0] << " " << model << "\n" << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args[0] << " should say '" << says << "': " << r.err;
    EXPECT_FALSE(fs::exists(dir.path("out.png")) || fs::exists(dir.path("out.glb"))) << args[0] << " " << model;
  }
}

} // namespace

// Why 1: offsets, lengths, strides and counts near 2^64 made `offset + length` wrap past the
// range checks (SIGSEGV, heap rendered as positions, heap bytes written into `tangents`' output).
TEST(HostileGltf, WrappingRangesAreRefused) {
  TempDir dir;
  const uint64_t nearTop = ~uint64_t(0) - 15; // 2^64 − 16: + 48 wraps to 32
  struct Case {
    std::string name;
    std::function<void(json&)> craft;
  };
  const std::vector<Case> cases = {
      {"view-offset", [&](json& j) { j["bufferViews"][0]["byteOffset"] = nearTop; }},
      {"accessor-offset", [&](json& j) { j["accessors"][0]["byteOffset"] = nearTop; }},
      {"count", [&](json& j) { j["accessors"][0]["count"] = ~uint64_t(0) / 12 + 2; }},
      {"stride", [&](json& j) { j["bufferViews"][0]["byteStride"] = nearTop; }},
      {"image-view-offset", [&](json& j) { j["bufferViews"][4]["byteOffset"] = nearTop; }},
  };
  for (const Case& c : cases) {
    Quad q;
    c.craft(q.j);
    const std::string path = dir.path(c.name + ".gltf");
    q.write(path);
    SCOPED_TRACE(c.name);
    try {
      loadGltf(path);
      ADD_FAILURE() << c.name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
    }
    expectEveryCommandRefuses(dir, path, path + ": ");
  }
}

// Why 2: sparse indices must be unsigned (glTF §5.1.5); a BYTE index −1 wrote before the array.
TEST(HostileGltf, SignedSparseIndicesAreRefused) {
  TempDir dir;
  for (int type : {5120, 5122, 5126}) { // BYTE, SHORT, FLOAT
    Quad q;
    // Index −1 (0xFF...) and one position, in new views at the buffer's end.
    const size_t at = q.buffer.size();
    q.buffer.insert(q.buffer.end(), 4, 0xFF);
    const std::vector<float> value = {5, 5, 5};
    append(q.buffer, value);
    q.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", 4}});
    q.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at + 4}, {"byteLength", 12}});
    q.j["accessors"][0]["sparse"] = {{"count", 1},
                                     {"indices", {{"bufferView", 5}, {"componentType", type}}},
                                     {"values", {{"bufferView", 6}}}};
    q.j["accessors"][0].erase("min");
    q.j["accessors"][0].erase("max");
    const std::string path = dir.path("sparse-" + std::to_string(type) + ".gltf");
    q.write(path);
    expectRefused(path, "sparse indices have an invalid component type");
    expectEveryCommandRefuses(dir, path, "sparse indices have an invalid component type");
  }
}

// Why 3: a URI names a file inside the model's folder or nothing. The secret beside the folder
// is never read: no command succeeds, and neither an output nor a message holds its bytes or its
// size, whichever way the URI leads out.
TEST(HostileGltf, FilesOutsideTheModelsFolderAreNeverRead) {
  TempDir dir;
  fs::create_directories(dir.path("model/sub"));
  fs::create_directories(dir.path("cwd"));
  const std::string secret(4567, 'S'); // its size would show in a size-mismatch message
  writeText(dir.path("secret.png"), secret);
  writeText(dir.path("cwd/only-here.png"), secret);
  fs::create_symlink("../secret.png", dir.path("model/link.png"));
  const std::vector<std::pair<std::string, std::string>> uris = {
      {"../secret.png", "leaves the model's folder"},
      {"sub/../../secret.png", "leaves the model's folder"},
      {"..%2Fsecret.png", "leaves the model's folder"},
      {"%2e%2e/secret.png", "leaves the model's folder"},
      {dir.path("secret.png"), "is an absolute path"},
      {"file:///etc/passwd", "is not a relative file name"},
      {"link.png", "leads outside the model's folder through a link"},
      {"only-here.png", "no such file"}, // run in cwd/, where that name exists
  };
  int n = 0;
  for (const auto& [uri, says] : uris) {
    SCOPED_TRACE(uri);
    for (const char* what : {"image", "buffer"}) {
      Quad q;
      if (std::string(what) == "image") {
        q.j["images"][0] = {{"uri", uri}};
      }
      const std::string path = dir.path("model/m" + std::to_string(n++) + ".gltf");
      q.write(path);
      if (std::string(what) == "buffer") {
        json j = json::parse(std::ifstream(path));
        j["buffers"][0]["uri"] = uri;
        writeText(path, j.dump());
      }
      expectRefused(path, says);
      // Every command for the first URI; `tangents`, which embeds what it reads, for all of them.
      std::vector<std::vector<std::string>> commands = {{"tangents", path, "-o", dir.path("out.gltf")}};
      if (n <= 2) {
        commands.push_back({"--model", path, "--mode", "normal", "--size", "16x16", "-o", dir.path("out.png")});
        commands.push_back({"bake", "--high", path, "--low", path, "--size", "16", "-o", dir.path("out.png")});
      }
      for (const auto& args : commands) {
        FaultRun r = runVkdemoWith(args, {.timeoutSeconds = 60, .cwd = dir.path("cwd")});
        EXPECT_EQ(r.exitCode, 1) << args[0] << " " << what << "\n" << r.err;
        EXPECT_EQ(r.errLines().size(), 1u) << r.err;
        EXPECT_NE(r.err.find(says), std::string::npos) << args[0] << " " << what << ": " << r.err;
        EXPECT_EQ(r.err.find("4567"), std::string::npos) << "the secret's size: " << r.err;
        EXPECT_EQ(r.err.find("SSSS"), std::string::npos) << r.err;
        for (const char* out : {"out.png", "out.gltf", "out.bin"}) EXPECT_FALSE(fs::exists(dir.path(out))) << args[0];
      }
    }
  }
  // A URI inside the folder is read as before (a buffer beside the model, an image in sub/).
  Quad good;
  good.j["images"][0] = {{"uri", "sub/../sub/t.png"}};
  const std::vector<uint8_t> png = Quad::pngBytes();
  std::ofstream(dir.path("model/sub/t.png"), std::ios::binary).write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  good.write(dir.path("model/good.gltf"), "good%20data.bin");
  // (the .bin's name percent-encoded: "good data.bin" on disk)
  fs::rename(dir.path("model/good%20data.bin"), dir.path("model/good data.bin"));
  const Scene scene = loadGltf(dir.path("model/good.gltf"));
  ASSERT_EQ(scene.images.size(), 1u);
  EXPECT_EQ(scene.images[0].width, 2);
}

// Images no material uses are never read by the renderer or the bake: a broken or escaping URI
// there changes nothing. `tangents` copies every image, so it refuses the same file.
TEST(HostileGltf, UnusedImagesAreNotRead) {
  TempDir dir;
  writeText(dir.path("secret.png"), std::string(4567, 'S'));
  fs::create_directories(dir.path("model"));
  Quad q;
  q.j["images"].push_back({{"uri", "../secret.png"}});
  q.j["images"].push_back({{"uri", "absent.png"}});
  const std::string path = dir.path("model/m.gltf");
  q.write(path);
  GltfLoadReport report;
  const Scene scene = loadGltf(path, &report);
  EXPECT_EQ(scene.images.size(), 3u);
  EXPECT_EQ(scene.images[1].width, 0) << "an unused image was decoded";
  RunResult render = runVkdemo({"--model", path, "--mode", "normal", "--size", "16x16", "-o", dir.path("out.png")});
  EXPECT_EQ(render.exitCode, 0) << render.err;
  fs::remove(dir.path("out.png"));
  FaultRun tangents = runVkdemoWith({"tangents", path, "-o", dir.path("out.glb")});
  EXPECT_EQ(tangents.exitCode, 1);
  EXPECT_NE(tangents.err.find("image 1 URI '../secret.png' leaves the model's folder"), std::string::npos) << tangents.err;
  EXPECT_FALSE(fs::exists(dir.path("out.glb")));
}

// Why 4: what a count declares is charged before anything of that size exists. A 400-byte file
// whose accessor has no buffer view (all zeros) and 2^26 elements; forty images naming one
// large file, each a copy for `tangents`.
TEST(HostileGltf, DeclaredSizesCountAgainstTheMemoryLimit) {
  TempDir dir;
  Quad q;
  for (int a = 0; a < 3; ++a) {
    q.j["accessors"][a].erase("bufferView");
    q.j["accessors"][a]["count"] = 1 << 26;
  }
  q.j["meshes"][0]["primitives"][0].erase("indices");
  const std::string zeros = dir.path("zeros.gltf");
  q.write(zeros);
  EXPECT_LT(fs::file_size(zeros), 1500u);
  expectRefused(zeros, "(--max-memory)", uint64_t(256) << 20);
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--model", zeros, "--size", "16x16", "--max-memory", "0.25", "-o", dir.path("out.png")},
           {"tangents", zeros, "--max-memory", "0.25", "-o", dir.path("out.glb")},
           {"bake", "--high", zeros, "--low", zeros, "--max-memory", "0.25", "-o", dir.path("out.png")}}) {
    FaultRun r = runVkdemoWith(args, {.timeoutSeconds = 60});
    EXPECT_EQ(r.exitCode, 1) << args[0] << "\n" << r.err;
    EXPECT_EQ(r.errLines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find(zeros + ": mesh 0 primitive 0 "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("needs "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("(--max-memory)"), std::string::npos) << r.err;
  }

  // Forty images naming one 8 MiB file: 320 MiB of copies for `tangents`, none read by a render.
  fs::create_directories(dir.path("many"));
  writeText(dir.path("many/big.png"), std::string(8 << 20, 'x'));
  Quad many;
  for (int i = 0; i < 40; ++i) many.j["images"].push_back({{"uri", "big.png"}});
  many.write(dir.path("many/m.gltf"));
  FaultRun tangents = runVkdemoWith({"tangents", dir.path("many/m.gltf"), "--max-memory", "0.25", "-o", dir.path("out.glb")});
  EXPECT_EQ(tangents.exitCode, 1) << tangents.err;
  EXPECT_NE(tangents.err.find("('big.png') needs 8.0 MiB"), std::string::npos) << tangents.err;
  EXPECT_FALSE(fs::exists(dir.path("out.glb")));
  RunResult render = runVkdemo({"--model", dir.path("many/m.gltf"), "--mode", "normal", "--size", "16x16", "--max-memory", "0.25",
                                "-o", dir.path("out.png")});
  EXPECT_EQ(render.exitCode, 0) << render.err;
}

// Why 8: a legal hierarchy of any depth loads (301 nodes were refused as a cycle); a node with
// two parents (which a chain of them would draw 2^n times) and a real cycle are refused.
TEST(HostileGltf, HierarchiesOfAnyDepthButNoCycles) {
  TempDir dir;
  for (int depth : {301, 20000}) {
    Quad q;
    q.j["nodes"] = json::array();
    for (int i = 0; i < depth; ++i) {
      json node = {{"translation", {0.001, 0, 0}}};
      if (i + 1 < depth) node["children"] = {i + 1};
      else node["mesh"] = 0;
      q.j["nodes"].push_back(node);
    }
    const std::string path = dir.path("deep" + std::to_string(depth) + ".gltf");
    q.write(path);
    const Scene scene = loadGltf(path);
    ASSERT_EQ(scene.objects.size(), 1u);
    EXPECT_NEAR(scene.objects[0].model[3][0], 0.001 * depth, 1e-3 * depth * 1e-3) << depth;
  }
  Quad twoParents;
  twoParents.j["nodes"] = json::parse(R"([{"children":[2]},{"children":[2]},{"mesh":0}])");
  twoParents.j["scenes"][0]["nodes"] = {0, 1};
  twoParents.write(dir.path("dag.gltf"));
  expectRefused(dir.path("dag.gltf"), "node 2 has more than one parent");
  Quad cycle;
  cycle.j["nodes"] = json::parse(R"([{"children":[1]},{"children":[0],"mesh":0}])");
  cycle.j["scenes"][0]["nodes"] = {0};
  cycle.write(dir.path("cycle.gltf"));
  expectRefused(dir.path("cycle.gltf"), "node 0 is its own ancestor (a cycle)");
}

// Why 8: a long value from the file is cut in the message (a broken 400 KB data URI was echoed whole).
TEST(HostileGltf, LongValuesAreCutInMessages) {
  TempDir dir;
  Quad q;
  q.write(dir.path("m.gltf"));
  json j = json::parse(std::ifstream(dir.path("m.gltf")));
  j["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@@" + std::string(400000, 'A');
  writeText(dir.path("m.gltf"), j.dump());
  FaultRun r = runVkdemoWith({"tangents", dir.path("m.gltf"), "-o", dir.path("out.glb")});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.errLines().size(), 1u);
  EXPECT_LT(r.err.size(), 300u) << r.err.substr(0, 400);
  Quad longName;
  longName.j["images"][0] = {{"uri", std::string(5000, 'n') + ".png"}};
  longName.write(dir.path("n.gltf"));
  FaultRun n = runVkdemoWith({"--model", dir.path("n.gltf"), "--size", "16x16", "-o", dir.path("out.png")});
  EXPECT_EQ(n.exitCode, 1);
  EXPECT_LT(n.err.size(), 300u) << n.err.substr(0, 400);
  EXPECT_NE(n.err.find("nnn..."), std::string::npos) << n.err.substr(0, 400);
}

// Every finding of the structure-aware fuzzer (tests/fuzz/gltf_struct/corpus/finding-*), read as
// `bake` and `tangents` read models, outside the sanitizers too: refused with an InputError and
// nothing else (tinygltf's own std::out_of_range on an empty BIN chunk among them).
TEST(HostileGltf, FuzzFindingsAreRefusedCleanly) {
  TempDir dir;
  fs::create_directories(dir.path("model/out"));
  const fs::path corpus = fs::path(VKDEMO_SOURCE_DIR) / "tests/fuzz/gltf_struct/corpus";
  int findings = 0;
  for (const auto& entry : fs::directory_iterator(corpus)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("finding-", 0) != 0) continue;
    ++findings;
    SCOPED_TRACE(name);
    const std::string path = dir.path("model/" + name);
    fs::copy_file(entry.path(), path, fs::copy_options::overwrite_existing);
    for (int reader = 0; reader < 2; ++reader) {
      try {
        if (reader == 0) {
          loadGltf(path, nullptr, TangentMethod::MikkTSpace, uint64_t(64) << 20);
        } else {
          tinygltf::Model m = readGltfModel(path, uint64_t(64) << 20);
          addTangents(m, TangentMethod::MikkTSpace, true, path, uint64_t(64) << 20);
          OutputSet outputs; // never published
          writeGltfModel(m, dir.path("model/out/o.glb"), outputs);
        }
      } catch (const InputError&) {
      } catch (const std::exception& e) {
        ADD_FAILURE() << (reader ? "tangents: " : "loader: ") << "not an InputError: " << e.what();
      }
    }
  }
  EXPECT_GE(findings, 10);
}

} // namespace vkdemo::test
