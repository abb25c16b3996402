// The pieces behind the fault tests, in process: temporary names, the checked output file,
// the one numeric-option rule, the declared-size limits of the reader.
#include "cli/option_checks.h"
#include "core/image_io.h"
#include "core/output_file.h"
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
