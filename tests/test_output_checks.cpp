// The pieces behind the fault tests, in process: temporary names, the checked output file, sets
// of outputs published together, the one numeric-option rule, the declared-size limits of the reader.
#include "cli/option_checks.h"
#include "core/maps/height_image.h"
#include "core/io/output_file.h"
#include "crafted_images.h"
#include "process_util.h"
#include "test_util.h"

#include <climits>

using namespace vkdemo;
using namespace vkdemo::test;
namespace fs = std::filesystem;

TEST(TemporaryNames, HiddenBesideTheTargetWithItsExtensionAndAlwaysFit) {
  TempDir dir;
  fs::path shortName = temporaryNameFor(dir.path("normal.png"));
  EXPECT_EQ(shortName.parent_path(), dir.dir());
  EXPECT_EQ(shortName.filename().string(), ".normal.tmp" + std::to_string(::getpid()) + ".png");
  for (size_t length : {240u, 250u, 255u}) {
    std::string name = std::string(length - 4, 'x') + ".exr";
    fs::path temp = temporaryNameFor(dir.path(name));
    EXPECT_EQ(temp.parent_path(), dir.dir());
    EXPECT_LE(temp.filename().string().size(), size_t(NAME_MAX)) << length;
    EXPECT_EQ(temp.extension(), ".exr");
    EXPECT_EQ(temp.filename().string()[0], '.');
    EXPECT_NE(temp.filename().string(), name);
  }
  // Two long names differing only at the end get different temporary names.
  std::string a = std::string(251, 'y') + ".png", b = std::string(250, 'y') + "z.png";
  EXPECT_NE(temporaryNameFor(dir.path(a)), temporaryNameFor(dir.path(b)));
}

TEST(OutputFileTest, CommitRenamesAndAnAbandonedFileLeavesTheTargetAlone) {
  TempDir dir;
  const std::string target = dir.path("t.bin");
  {
    OutputFile f(target);
    f.pwrite("abc", 3, 0);
    f.pwrite("Z", 1, 1);
    char back[3] = {};
    EXPECT_EQ(f.pread(back, 3, 0), 3u);
    EXPECT_EQ(std::string(back, 3), "aZc");
    EXPECT_TRUE(fs::exists(f.temporaryPath()));
    f.commit();
  }
  EXPECT_EQ(readWhole(target), "aZc");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"t.bin"});
  {
    OutputFile f(target);
    f.pwrite("new", 3, 0);
  } // not committed
  EXPECT_EQ(readWhole(target), "aZc");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"t.bin"});
}

namespace {

std::unique_ptr<OutputFile> fileWith(const std::string& path, const std::string& bytes) {
  auto f = std::make_unique<OutputFile>(path);
  f->pwrite(bytes.data(), bytes.size(), 0);
  return f;
}

} // namespace

// A set whose third rename fails (a folder in the way) puts the first two targets back as they
// were: the one that existed byte for byte, the one that did not gone; no temporary or backup
// file is left. Without the undoing, a.txt would hold "new a" and b.txt would exist.
TEST(OutputSetTest, AFailedRenameUndoesTheEarlierOnes) {
  TempDir dir;
  writeBytes(dir.path("a.txt"), "old a");
  fs::create_directories(dir.path("c.txt"));
  writeBytes(dir.path("c.txt/inside"), "x");
  const auto before = dir.entries();
  {
    OutputSet set;
    set.add(fileWith(dir.path("a.txt"), "new a"));
    set.add(fileWith(dir.path("b.txt"), "new b"));
    set.add(fileWith(dir.path("c.txt"), "new c"));
    set.removeAfterPublishing(dir.path("a.txt")); // not reached: nothing is removed on failure
    try {
      set.publish();
      ADD_FAILURE() << "published over a folder";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(dir.path("c.txt") + ": cannot rename the finished file into place (", 0), 0u)
          << e.what();
    }
  }
  EXPECT_EQ(dir.entries(), before);
  EXPECT_EQ(readWhole(dir.path("a.txt")), "old a");
}

// Published: every target new, the backups gone, and what was to go after (a .gltf's old .bin)
// removed only then.
TEST(OutputSetTest, PublishedSetReplacesEveryTargetAndThenRemovesTheStale) {
  TempDir dir;
  writeBytes(dir.path("a.txt"), "old a");
  writeBytes(dir.path("stale.bin"), "old buffer");
  OutputSet set;
  set.add(fileWith(dir.path("a.txt"), "new a"));
  set.add(fileWith(dir.path("b.txt"), "new b"));
  set.removeAfterPublishing(dir.path("stale.bin"));
  EXPECT_TRUE(fs::exists(dir.path("stale.bin")));
  set.publish();
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.txt", "b.txt"}));
  EXPECT_EQ(readWhole(dir.path("a.txt")), "new a");
  EXPECT_EQ(readWhole(dir.path("b.txt")), "new b");
}

// A write error kept by a file fails add(), before anything of the set is renamed.
TEST(OutputSetTest, AWriteErrorFailsAddBeforeAnyRename) {
  TempDir dir;
  writeBytes(dir.path("a.txt"), "old a");
  OutputSet set;
  set.add(fileWith(dir.path("a.txt"), "new a"));
  auto broken = fileWith(dir.path("b.txt"), "new b");
  broken->pwrite("x", 1, -1); // EINVAL, kept
  ASSERT_TRUE(broken->failed());
  EXPECT_THROW(set.add(std::move(broken)), InputError);
  EXPECT_EQ(readWhole(dir.path("a.txt")), "old a");
  EXPECT_EQ(dir.entries().size(), 2u); // a.txt and a's temporary file, removed with the set
}

// One file, two options: refused as a usage error naming both, whatever the spelling of the path.
TEST(OutputSetTest, TwoOutputsWithOneNameAreRefused) {
  TempDir dir;
  fs::create_directories(dir.path("sub"));
  const std::string x = dir.path("x.png");
  EXPECT_NO_THROW(checkDistinctOutputs({{"-o", x}, {"--height", dir.path("y.png")}, {"--mask", ""}, {"--gltf", ""}}));
  for (const std::string& same : {x, dir.path("./x.png"), dir.path("sub/../x.png"), dir.path("sub//../x.png")}) {
    try {
      checkDistinctOutputs({{"-o", x}, {"--height", dir.path("h.png")}, {"--mask", same}});
      ADD_FAILURE() << same;
    } catch (const UsageError& e) {
      EXPECT_EQ(std::string(e.what()), "--mask " + same + ": the same file as -o " + x + " (each output needs a name of its own)");
    }
  }
}

TEST(OptionRule, FiniteWithinTheRange) {
  NumberRange closed{0, 1};
  for (const char* good : {"0", "1", "0.5", "1e-3"}) EXPECT_EQ(checkNumber(good, closed), "") << good;
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "infinity", "1.0000001", "-0.1", "1e400", "", "1x", "0x"})
    EXPECT_EQ(checkNumber(bad, closed), std::string("must be a finite number from 0 to 1, not ") + bad) << bad;
  NumberRange open{-90, 90, true, true, false, "elevation"};
  EXPECT_NE(checkNumber("90", open), "");
  EXPECT_NE(checkNumber("-90", open), "");
  EXPECT_EQ(checkNumber("89.9", open), "");
  NumberRange any{.what = "azimuth"};
  EXPECT_EQ(checkNumber("-1e30", any), "");
  EXPECT_EQ(checkNumber("nan", any), "azimuth must be a finite number, not nan");
  NumberRange whole{16, 8192, false, false, true};
  EXPECT_EQ(checkNumber("16.5", whole), "must be an integer from 16 to 8192, not 16.5");
  EXPECT_EQ(checkNumber("8192", whole), "");
}

TEST(DecodeLimitsTest, DeclaredSizeRefusedBeforeAllocation) {
  TempDir dir;
  writeBytes(dir.path("wide.tif"), craftTiff(70000, 70000, 1, 8, false, std::string(16, '\0')));
  DecodeLimits limits;
  try {
    readHeightField(dir.path("wide.tif"), Channel::Luma, limits);
    ADD_FAILURE() << "read a 70000x70000 image";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("declares 70000x70000 = 4900000000 texels"), std::string::npos) << e.what();
  }
  // Within the texel limit, over the byte limit: the message gives both the need and the limit.
  writeBytes(dir.path("ok.tif"), craftTiff(64, 64, 1, 8, false, std::string(64 * 64, '\x80')));
  limits.maxBytes = 1000;
  try {
    readHeightField(dir.path("ok.tif"), Channel::Luma, limits);
    ADD_FAILURE() << "read past the byte limit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("decoding needs 32.0 KiB"), std::string::npos) << e.what();
  }
  limits.maxBytes = 0;
  HeightField f = readHeightField(dir.path("ok.tif"), Channel::Luma, limits);
  EXPECT_EQ(f.width, 64);
  EXPECT_NEAR(f.at(5, 5), 128.0f / 255.0f, 1e-6f);
}
