// Commands that write several files (`bake` with --height, --mask and --gltf; `tangents` to a
// .gltf and its .bin; `material` with --albedo) leave all of them old or all new: under a write
// failure at the second output, a folder in the way of a later one, and SIGTERM between two
// renames (the fault shim's VKDEMO_SHIM_SIGTERM_AT_RENAME). A .gltf on disk always loads.
#include "bake_fixture.h"
#include "core/gltf/gltf_loader.h"
#include "core/gltf/gltf_writer.h"
#include "crafted_images.h"
#include "process_util.h"
#include "test_util.h"

#include <tiny_gltf.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <map>

using namespace vkdemo;
using namespace vkdemo::test;
namespace fs = std::filesystem;

namespace {

// The lines of stderr that are vkdemo's messages (a bake in a pipe also prints its progress).
std::vector<std::string> messages(const FaultRun& r) {
  std::vector<std::string> lines;
  for (const std::string& line : r.errLines())
    if (line.rfind("vkdemo: ", 0) == 0) lines.push_back(line);
  return lines;
}

std::string describe(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += a + " ";
  return s;
}

// Names and contents of every entry (hidden ones included; a folder as "<folder>").
std::map<std::string, std::string> snapshot(const TempDir& dir) {
  std::map<std::string, std::string> files;
  for (const std::string& name : dir.entries())
    files[name] = fs::is_directory(dir.path(name)) ? "<folder>" : readWhole(dir.path(name));
  return files;
}

struct BakeFiles {
  TempDir dir;
  std::string low = dir.path("low.glb"), high = dir.path("high.glb");
  BakeFiles() {
    writeMeshGlb(low, flatLowPoly());
    writeMeshGlb(high, displacedGrid(64), false);
  }
  std::vector<std::string> args(const std::vector<std::string>& outputs) const {
    std::vector<std::string> a = {"bake", "--high", high, "--low", low, "--size", "128", "--cage-offset", "0.05", "--bits", "8"};
    a.insert(a.end(), outputs.begin(), outputs.end());
    return a;
  }
};

// The outputs' sizes from a run that succeeds (in a folder of their own), so that a file-size
// limit can fall between the first output and the second.
std::vector<uintmax_t> outputSizes(const BakeFiles& f, const std::vector<std::string>& names,
                                   const std::vector<std::string>& options) {
  TempDir scratch;
  std::vector<std::string> outputs;
  for (size_t i = 0; i < names.size(); ++i) outputs.insert(outputs.end(), {options[i], scratch.path(names[i])});
  FaultRun r = runVkdemoWith(f.args(outputs));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  std::vector<uintmax_t> sizes;
  for (const std::string& name : names) sizes.push_back(fs::exists(scratch.path(name)) ? fs::file_size(scratch.path(name)) : 0);
  return sizes;
}

} // namespace

// Writes failing past a limit that the first output (the normal map) fits under and the second
// does not (the heights, or the --gltf model): the run fails naming the second, and every file
// is as it was, byte for byte, with no temporary file left. The first output was complete and
// could have been renamed; before OutputSet it was (the encoders finished at commit, one by one).
TEST(OutputSets, BakeWriteFailureAtTheSecondOutputChangesNothing) {
  BakeFiles f;
  const struct {
    std::vector<std::string> names, options;
  } cases[] = {
      {{"n.png", "h.exr", "m.png"}, {"-o", "--height", "--mask"}},
      {{"n.png", "b.glb"}, {"-o", "--gltf"}},
  };
  for (const auto& c : cases) {
    const std::vector<uintmax_t> sizes = outputSizes(f, c.names, c.options);
    ASSERT_LT(sizes[0] + 4096, sizes[1]) << c.names[1] << " must be the larger for the limit to fall between";
    std::vector<std::string> outputs;
    for (size_t i = 0; i < c.names.size(); ++i) {
      writeBytes(f.dir.path(c.names[i]), "earlier " + c.names[i]);
      outputs.insert(outputs.end(), {c.options[i], f.dir.path(c.names[i])});
    }
    const auto before = snapshot(f.dir);
    const std::vector<std::string> args = f.args(outputs);
    FaultRun r = runVkdemoWith(args, {.fileSizeLimit = long(sizes[0] + 2048)});
    EXPECT_GT(r.exitCode, 0) << describe(args) << r.err;
    EXPECT_EQ(messages(r).size(), 1u) << r.err;
    EXPECT_NE(r.err.find(f.dir.path(c.names[1]) + ": cannot write (File too large)"), std::string::npos) << r.err;
    EXPECT_EQ(snapshot(f.dir), before) << describe(args);
  }
}

// A folder in the way of the second or third output: its rename fails after the ones before it
// succeeded, and those are undone (the earlier normal map and heights back, byte for byte).
TEST(OutputSets, BakeFolderInTheWayOfALaterOutputUndoesTheEarlierRenames) {
  BakeFiles f;
  for (const std::string inTheWay : {"h.png", "m.png"}) {
    writeBytes(f.dir.path("n.png"), "earlier normals");
    writeBytes(f.dir.path("h.png"), "earlier heights");
    fs::remove(f.dir.path("m.png"));
    fs::remove(f.dir.path(inTheWay));
    fs::create_directories(f.dir.path(inTheWay));
    writeBytes(f.dir.path(inTheWay + "/inside"), "x");
    const auto before = snapshot(f.dir);
    const std::vector<std::string> args =
        f.args({"-o", f.dir.path("n.png"), "--height", f.dir.path("h.png"), "--mask", f.dir.path("m.png")});
    FaultRun r = runVkdemoWith(args);
    EXPECT_GT(r.exitCode, 0) << r.err;
    EXPECT_EQ(messages(r).size(), 1u) << r.err;
    EXPECT_NE(r.err.find(f.dir.path(inTheWay) + ": cannot rename the finished file into place"), std::string::npos) << r.err;
    EXPECT_EQ(snapshot(f.dir), before) << inTheWay << " in the way";
    fs::remove_all(f.dir.path(inTheWay));
  }
}

// SIGTERM at the second rename, raised in the renaming thread or received by another thread:
// the set is all new (the signal waits until the renames are done, then ends the process by
// itself), with no temporary or backup file. Without the wait, n.png was new and h.png old.
TEST(OutputSets, BakeSigtermBetweenRenamesLeavesAllOldOrAllNew) {
  BakeFiles f;
  const std::vector<std::string> names = {"n.png", "h.png", "m.png"};
  for (bool otherThread : {false, true})
    for (const char* at : {"2", "3"}) {
      SCOPED_TRACE(std::string("SIGTERM at rename ") + at + (otherThread ? " from another thread" : ""));
      for (const std::string& name : names) writeBytes(f.dir.path(name), "earlier " + name);
      const auto entriesBefore = f.dir.entries();
      Faults shim{.env = {"LD_PRELOAD=" VKDEMO_FAULT_SHIM, std::string("VKDEMO_SHIM_SIGTERM_AT_RENAME=") + at}};
      if (otherThread) shim.env.push_back("VKDEMO_SHIM_SIGTERM_THREAD=1");
      FaultRun r = runVkdemoWith(f.args({"-o", f.dir.path("n.png"), "--height", f.dir.path("h.png"), "--mask", f.dir.path("m.png")}),
                                 shim);
      EXPECT_EQ(r.signal, SIGTERM) << r.err;
      EXPECT_EQ(f.dir.entries(), entriesBefore);
      size_t old = 0;
      for (const std::string& name : names) old += readWhole(f.dir.path(name)) == "earlier " + name;
      EXPECT_TRUE(old == 0 || old == names.size()) << old << " of " << names.size() << " outputs still old";
    }
}

// `material` writes its height and albedo as one set too.
TEST(OutputSets, MaterialFolderInTheWayOfTheAlbedoLeavesTheHeightAlone) {
  TempDir dir;
  writeBytes(dir.path("h.png"), "earlier heights");
  fs::create_directories(dir.path("a.png"));
  writeBytes(dir.path("a.png/inside"), "x");
  const auto before = snapshot(dir);
  FaultRun r = runVkdemoWith({"material", "--size", "64", "-o", dir.path("h.png"), "--albedo", dir.path("a.png")});
  EXPECT_GT(r.exitCode, 0);
  EXPECT_NE(r.err.find(dir.path("a.png") + ": cannot rename the finished file into place"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(dir), before);
}

// Two outputs with one name, however spelled, are a mistake on the command line: exit status 2,
// one line naming both options, before any work (the meshes named do not even exist).
TEST(OutputSets, TwoOutputsWithOneNameAreRefusedFirst) {
  TempDir dir;
  const std::string x = dir.path("x.png");
  const std::vector<std::string> bake = {"bake", "--high", dir.path("none.glb"), "--low", dir.path("none.glb"), "-o", x};
  const struct {
    std::vector<std::string> extra;
    std::string says;
  } cases[] = {
      {{"--height", x}, "--height " + x + ": the same file as -o " + x},
      {{"--mask", dir.path("./x.png")}, "--mask " + dir.path("./x.png") + ": the same file as -o " + x},
      {{"--height", dir.path("h.png"), "--mask", dir.path("h.png")}, "--mask " + dir.path("h.png") + ": the same file as --height"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = bake;
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    FaultRun r = runVkdemoWith(args);
    EXPECT_EQ(r.exitCode, 2) << describe(args) << r.err;
    EXPECT_EQ(r.errLines().size(), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("vkdemo: " + c.says, 0), 0u) << r.err;
  }
  FaultRun m = runVkdemoWith({"material", "--size", "16", "-o", x, "--albedo", dir.path("./x.png")});
  EXPECT_EQ(m.exitCode, 2) << m.err;
  EXPECT_EQ(m.err.rfind("vkdemo: --albedo " + dir.path("./x.png") + ": the same file as --height " + x, 0), 0u) << m.err;
  EXPECT_TRUE(dir.entries().empty());
}

namespace {

// A quad as m.gltf + m.bin: POSITION, NORMAL, TEXCOORD_0, no TANGENT, and `jsonPadding` bytes
// of extras, so that the .gltf can be made larger than its .bin.
const float kQuad[4][3] = {{0, 0, 0}, {2, 0, 0}, {2, 3, 0}, {0, 3, 0}};
void writeQuadGltf(const std::string& path, size_t jsonPadding) {
  Mesh quad;
  for (const auto& p : kQuad) {
    Vertex v{};
    v.position = glm::vec3(p[0], p[1], p[2]);
    v.normal = glm::vec3(0, 0, 1);
    v.uv = glm::vec2(p[0] / 2, p[1] / 3);
    quad.vertices.push_back(v);
  }
  quad.indices = {0, 1, 2, 0, 2, 3};
  GltfBuilder builder("vkdemo tests");
  builder.addNode(builder.addMesh(quad, -1, {.texcoord0 = true, .tangent = false}));
  if (jsonPadding) {
    tinygltf::Value::Object extras;
    extras["padding"] = tinygltf::Value(std::string(jsonPadding, 'p'));
    builder.model().asset.extras = tinygltf::Value(extras);
  }
  tinygltf::Model m = builder.finish();
  writeGltfModel(m, path);
}

// The model at `path` loads, and is the quad: every vertex at one of its corners.
void expectLoadsTheQuad(const std::string& path) {
  Scene scene;
  try {
    scene = loadGltf(path);
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << " no longer loads: " << e.what();
    return;
  }
  ASSERT_EQ(scene.objects.size(), 1u);
  ASSERT_EQ(scene.objects[0].mesh.indices.size(), 6u);
  for (const Vertex& v : scene.objects[0].mesh.vertices) {
    bool corner = false;
    for (const auto& p : kQuad) corner = corner || glm::length(v.position - glm::vec3(p[0], p[1], p[2])) < 1e-6f;
    EXPECT_TRUE(corner) << path << ": a vertex at (" << v.position.x << ", " << v.position.y << ", " << v.position.z << ")";
  }
}

// The .bin the .gltf at `path` names.
std::string binaryOf(const std::string& path) {
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  EXPECT_TRUE(loader.LoadASCIIFromFile(&m, &err, &warn, path)) << err;
  return m.buffers.empty() ? "" : m.buffers[0].uri;
}

} // namespace

// In place, the new buffer takes a name that no file has (m.1.bin beside m.bin, then m.bin
// again), the .gltf follows, and the old buffer goes last. Nothing but the pair is left.
TEST(OutputSets, TangentsInPlaceAlternatesTheBinaryName) {
  TempDir dir;
  const std::string m = dir.path("m.gltf");
  writeQuadGltf(m, 0);
  for (const char* expected : {"m.1.bin", "m.bin", "m.1.bin"}) {
    FaultRun r = runVkdemoWith({"tangents", m, "-o", m, "--force"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(binaryOf(m), expected);
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{expected, "m.gltf"}));
    expectLoadsTheQuad(m);
  }
  // A file of the name that is not the replaced model's buffer is left alone.
  writeBytes(dir.path("out.bin"), "someone else's");
  FaultRun r = runVkdemoWith({"tangents", m, "-o", dir.path("out.gltf")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(binaryOf(dir.path("out.gltf")), "out.1.bin");
  EXPECT_EQ(readWhole(dir.path("out.bin")), "someone else's");
}

// `tangents m.gltf -o m.gltf --force` on a full disk (writes failing past a limit the new .bin
// fits under and the .gltf does not): both files as they were, and the model loads. Before,
// m.bin was renamed first and the old m.gltf then described a buffer it no longer had.
TEST(OutputSets, TangentsInPlaceWriteFailureLeavesTheModelLoadable) {
  TempDir dir;
  const std::string m = dir.path("m.gltf");
  writeQuadGltf(m, 200000);
  ASSERT_GT(fs::file_size(m), 150000u);
  ASSERT_LT(fs::file_size(dir.path("m.bin")), 1000u);
  const auto before = snapshot(dir);
  FaultRun r = runVkdemoWith({"tangents", m, "-o", m, "--force"}, {.fileSizeLimit = 100000});
  EXPECT_GT(r.exitCode, 0);
  EXPECT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find(m + ": cannot write (File too large)"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(dir), before);
  expectLoadsTheQuad(m);
}

// SIGTERM at the .bin's rename or at the .gltf's, in the renaming thread or another: the model
// in place still loads, and the folder holds the pair and nothing else.
TEST(OutputSets, TangentsInPlaceSigtermLeavesTheModelLoadable) {
  TempDir dir;
  const std::string m = dir.path("m.gltf");
  for (bool otherThread : {false, true})
    for (const char* at : {"1", "2"}) {
      SCOPED_TRACE(std::string("SIGTERM at rename ") + at + (otherThread ? " from another thread" : ""));
      for (const std::string& name : dir.entries()) fs::remove(dir.path(name));
      writeQuadGltf(m, 0);
      Faults shim{.env = {"LD_PRELOAD=" VKDEMO_FAULT_SHIM, std::string("VKDEMO_SHIM_SIGTERM_AT_RENAME=") + at}};
      if (otherThread) shim.env.push_back("VKDEMO_SHIM_SIGTERM_THREAD=1");
      FaultRun r = runVkdemoWith({"tangents", m, "-o", m, "--force"}, shim);
      EXPECT_EQ(r.signal, SIGTERM) << r.err;
      expectLoadsTheQuad(m);
      EXPECT_EQ(dir.entries(), (std::vector<std::string>{binaryOf(m), "m.gltf"}));
    }
}

// A folder in the way of the .gltf: its rename fails after the .bin's, which is undone.
TEST(OutputSets, TangentsFolderInTheWayOfTheGltfLeavesNoBinary) {
  TempDir dir;
  const std::string m = dir.path("m.gltf");
  writeQuadGltf(m, 0);
  fs::create_directories(dir.path("out.gltf"));
  writeBytes(dir.path("out.gltf/inside"), "x");
  const auto before = snapshot(dir);
  FaultRun r = runVkdemoWith({"tangents", m, "-o", dir.path("out.gltf")});
  EXPECT_GT(r.exitCode, 0);
  EXPECT_NE(r.err.find(dir.path("out.gltf") + ": cannot rename the finished file into place"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(dir), before);
}
