// Commands that write several files (`bake` with --height, --mask and --gltf; `material` with
// --albedo) leave all of them old or all new: under a write failure at the second output, a
// folder in the way of a later one, and SIGTERM between two renames (the fault shim's
// VKDEMO_SHIM_SIGTERM_AT_RENAME).
#include "bake_fixture.h"
#include "crafted_images.h"
#include "process_util.h"
#include "test_util.h"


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
