// Nothing lost, nothing silent: the binary under write faults, hostile images, non-finite
// options and signals. Each case failed before vkdemo checked for it.
#include "crafted_images.h"
#include "process_util.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <fstream>
#include <sys/stat.h>

using namespace vkdemo::test;
namespace fs = std::filesystem;

namespace {

// Every format vkdemo writes: those whose OpenImageIO writer goes through a checked file.
const char* const kOutputFormats[] = {"png", "bmp", "jpg", "tif", "exr", "hdr", "tga", "ppm", "webp", "dpx", "jp2", "gif"};

// Heights with no structure, as a 16-bit PNG: its normal map compresses badly in every format,
// so any output passes a small file-size limit.
void writeNoiseHeights(const std::string& path, int size) {
  std::vector<uint16_t> h(size_t(size) * size);
  uint32_t seed = 7;
  for (auto& v : h) v = uint16_t((seed = seed * 1664525u + 1013904223u) >> 16);
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out && out->open(path, OIIO::ImageSpec(size, size, 1, OIIO::TypeDesc::UINT16)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT16, h.data()));
  out->close();
}

void writeFloatTiff(const std::string& path, int w, int h, const std::vector<float>& v) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out && out->open(path, OIIO::ImageSpec(w, h, 1, OIIO::TypeDesc::FLOAT)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, v.data()));
  out->close();
}

std::string describe(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += a + " ";
  return s;
}

// One line, "vkdemo: " and the named thing in it, a failing exit (not a signal, not a hang).
void expectOneLineFailure(const FaultRun& r, const std::string& mentions, const std::string& what) {
  EXPECT_FALSE(r.timedOut) << what << ": hung";
  EXPECT_EQ(r.signal, 0) << what << ": died of signal " << r.signal << "\n" << r.err;
  EXPECT_GT(r.exitCode, 0) << what << "\n" << r.err;
  EXPECT_EQ(r.errLines().size(), 1u) << what << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("vkdemo: ", 0), 0u) << what << ": " << r.err;
  EXPECT_NE(r.err.find(mentions), std::string::npos) << what << ": should say '" << mentions << "': " << r.err;
  EXPECT_EQ(r.out.find("wrote"), std::string::npos) << what << ": claims success: " << r.out;
}

// The folder holds exactly `expected` (names, hidden temporaries included), and `keep` (if
// given) still has the contents `keepBytes` it had before the run.
void expectFolder(const TempDir& dir, const std::vector<std::string>& expected, const std::string& what) {
  EXPECT_EQ(dir.entries(), expected) << what << ": a temporary or partial file was left";
}

} // namespace

// Why 1: on a full disk (writes fail with EFBIG past the limit, or from the first byte) every
// format fails with the file and the OS error named, no temporary file left, and the earlier
// file of that name untouched.
TEST(WriteFaults, EveryOutputFormatReportsAFailedWrite) {
  TempDir dir;
  writeNoiseHeights(dir.path("h.png"), 128);
  for (const char* ext : kOutputFormats) {
    const std::string target = dir.path(std::string("n.") + ext);
    writeBytes(target, "earlier contents");
    const auto before = dir.entries();
    for (long limit : {8L << 10, 0L}) {
      std::vector<std::string> args = {"normals", dir.path("h.png"), "-o", target, "--cpu", "--bits", "8"};
      std::string what = std::string(ext) + " with writes failing past " + std::to_string(limit) + " bytes";
      FaultRun r = runVkdemoWith(args, {.fileSizeLimit = limit});
      expectOneLineFailure(r, target + ": cannot write (File too large)", what);
      expectFolder(dir, before, what);
      EXPECT_EQ(readWhole(target), "earlier contents") << what;
    }
    fs::remove(target);
    // And without the fault, it is written: the failure above was the fault's.
    FaultRun ok = runVkdemoWith({"normals", dir.path("h.png"), "-o", target, "--cpu", "--bits", "8"});
    EXPECT_EQ(ok.exitCode, 0) << ext << ": " << ok.err;
    EXPECT_GT(fs::file_size(target), uintmax_t(8 << 10)) << ext << ": too small to meet the limit above";
    fs::remove(target);
  }
}

// Why 1: renders and `vkdemo material` write through the same checked file.
TEST(WriteFaults, RenderAndMaterialReportAFailedWrite) {
  TempDir dir;
  const std::vector<std::vector<std::string>> runs = {
      {"--mode", "normal", "--size", "160x90", "--texture-size", "64", "-o", dir.path("r.png")},
      {"--mode", "pom", "--size", "160x90", "--texture-size", "64", "-o", dir.path("r.jpg")},
      {"material", "--size", "64", "-o", dir.path("m.png")},
      {"material", "--size", "64", "-o", dir.path("m.exr")},
  };
  for (const auto& args : runs) {
    FaultRun r = runVkdemoWith(args, {.fileSizeLimit = 1024});
    expectOneLineFailure(r, "cannot write (File too large)", describe(args));
    EXPECT_NE(r.err.find(dir.path("")), std::string::npos) << r.err;
    expectFolder(dir, {}, describe(args));
  }
}

// Why 1: a rename that fails (the target is a folder with files in it) and a flush to disk
// that fails (fsync returning EIO, from the shim) are reported too, leaving nothing behind.
TEST(WriteFaults, FailedRenameAndFsyncAreReported) {
  TempDir dir;
  writeNoiseHeights(dir.path("h.png"), 32);
  fs::create_directories(dir.path("taken.png"));
  writeBytes(dir.path("taken.png/inside"), "x");
  auto before = dir.entries();
  FaultRun rename = runVkdemoWith({"normals", dir.path("h.png"), "-o", dir.path("taken.png"), "--cpu"});
  expectOneLineFailure(rename, dir.path("taken.png") + ": cannot rename the finished file into place", "rename");
  expectFolder(dir, before, "rename");

  Faults eio{.env = {"LD_PRELOAD=" VKDEMO_FAULT_SHIM, "VKDEMO_SHIM_FSYNC_EIO=1"}};
  FaultRun fsync = runVkdemoWith({"normals", dir.path("h.png"), "-o", dir.path("n.tif"), "--cpu"}, eio);
  expectOneLineFailure(fsync, dir.path("n.tif") + ": cannot flush it to disk (Input/output error)", "fsync");
  expectFolder(dir, before, "fsync");
}

// Why 2 and 3: headers that declare more than the machine can hold, or whose sizes overflow
// 32-bit arithmetic, are refused before anything is allocated, naming the file and why.
TEST(HostileImages, DeclaredSizesAreCheckedBeforeDecoding) {
  TempDir dir;
  // 16777216 x 1 texels of 256 channels: (1 << 22) / (width * channels) was a division by 0.
  writeBytes(dir.path("channels.tif"), craftTiff(16777216, 1, 256, 8, false, std::string(64, '\0')));
  // 1073741824 x 4 floats in 150 bytes: 16 GiB allocated, then death inside the decoder.
  writeBytes(dir.path("tall.tif"), craftTiff(1073741824, 4, 1, 32, true, std::string(16, '\0')));
  writeBytes(dir.path("huge.png"), craftPngHeader(100000, 100000));
  EXPECT_LT(fs::file_size(dir.path("channels.tif")), 1300u);
  EXPECT_LT(fs::file_size(dir.path("tall.tif")), 200u);
  const struct {
    std::string file, says;
  } cases[] = {
      {"channels.tif", "channels.tif: declares 16777216x1 texels of 256 channel(s): decoding needs 16.1 GiB"},
      {"tall.tif", "tall.tif: declares 1073741824x4 = 4294967296 texels, more than the limit of 1073741824"},
      {"huge.png", "huge.png: declares 100000x100000 = 10000000000 texels, more than the limit"},
  };
  for (const auto& c : cases) {
    FaultRun r = runVkdemoWith({"normals", dir.path(c.file), "-o", dir.path("out.png"), "--cpu"}, {.timeoutSeconds = 30});
    expectOneLineFailure(r, c.says, c.file);
  }
  // The limits are options: a small one refuses an ordinary image, and says so.
  writeNoiseHeights(dir.path("small.png"), 64);
  FaultRun texels = runVkdemoWith({"normals", dir.path("small.png"), "-o", dir.path("o.png"), "--cpu", "--max-texels", "4000"});
  expectOneLineFailure(texels, "small.png: declares 64x64 = 4096 texels, more than the limit of 4000 (raise it with --max-texels)",
                       "--max-texels");
  FaultRun memory =
      runVkdemoWith({"normals", dir.path("small.png"), "-o", dir.path("o.png"), "--cpu", "--max-memory", "0.00001"});
  expectOneLineFailure(memory, "more than the limit of 10.5 KiB (raise it with --max-memory)", "--max-memory");
  EXPECT_EQ(runVkdemoWith({"normals", dir.path("small.png"), "-o", dir.path("o.png"), "--cpu", "--max-texels", "4096"}).exitCode, 0);
}

// An OpenEXR header whose attribute claims 2 GB (found by the fuzzer: OpenEXR allocates and
// clears what the header claims before reading it, seconds of work for a 300-byte file).
TEST(HostileImages, ExrAttributeSizesAreCheckedAgainstTheFile) {
  TempDir dir;
  const std::string input = readWhole(std::string(VKDEMO_SOURCE_DIR) + "/tests/fuzz/image/corpus/exr-attribute-claims-2gb");
  writeBytes(dir.path("claims.exr"), input.substr(1)); // the fuzzer's first byte picks the extension
  // The environment reader once skipped this check: the same file took 2.2 GB there.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"normals", dir.path("claims.exr"), "-o", dir.path("out.png"), "--cpu"},
        std::vector<std::string>{"--environment", dir.path("claims.exr"), "--size", "16x16", "-o", dir.path("out.png")}}) {
    FaultRun r = runVkdemoWith(args, {.timeoutSeconds = 30});
    expectOneLineFailure(r, "claims.exr: not a valid OpenEXR file (attribute 'capDate' claims 2020175872 bytes", args[0]);
  }
}

// A 65536x1 TIFF of 256 one-byte channels (found by the fuzzer): OpenImageIO's scanline reader
// converts through a buffer of its own "read_chunk" (256) rows whatever band is asked for, here
// 4 GiB. That buffer is counted against --max-memory before anything is read.
TEST(HostileImages, ReaderChunksCountAgainstTheMemoryLimit) {
  TempDir dir;
  const std::string input = readWhole(std::string(VKDEMO_SOURCE_DIR) + "/tests/fuzz/image/corpus/tiff-strips-claim-4gb");
  writeBytes(dir.path("wide.tif"), input.substr(1)); // the fuzzer's first byte picks the extension
  FaultRun r = runVkdemoWith({"normals", dir.path("wide.tif"), "-o", dir.path("out.png"), "--cpu", "--max-memory", "1"},
                             {.timeoutSeconds = 30});
  expectOneLineFailure(r, "wide.tif: declares 65536x1 texels of 256 channel(s): its reader decodes 256 rows of 16.0 MiB at "
                          "once, more than the limit of 1.0 GiB (raise it with --max-memory)", "--max-memory 1");
  EXPECT_FALSE(std::filesystem::exists(dir.path("out.png")));
}

// OpenImageIO 2.4's DPX reader allocates what the header claims inside open() (2.8 GB for this
// fuzzed file), before any size can be checked: DPX is refused by its magic number, either byte
// order, for heights and normal maps alike.
TEST(HostileImages, DpxIsRefusedBeforeItsReaderAllocates) {
  TempDir dir;
  const std::string input = readWhole(std::string(VKDEMO_SOURCE_DIR) + "/tests/fuzz/image/corpus/dpx-claims-2gb");
  std::string swapped = input.substr(1);
  ASSERT_EQ(swapped.substr(0, 4), "XPDS"); // little-endian; big-endian files begin "SDPX"
  swapped.replace(0, 4, "SDPX");
  writeBytes(dir.path("claims.dpx"), input.substr(1)); // the fuzzer's first byte picks the extension
  writeBytes(dir.path("swapped.dpx"), swapped);
  for (const char* file : {"claims.dpx", "swapped.dpx"})
    for (const char* command : {"normals", "heights", "--environment"}) {
      std::vector<std::string> args = {command, dir.path(file), "-o", dir.path("out.png")};
      args.push_back(std::string(command) == "--environment" ? "--size=16x16" : "--cpu");
      FaultRun r = runVkdemoWith(args, {.timeoutSeconds = 30});
      expectOneLineFailure(r, std::string(file) + ": DPX files are not read (convert to PNG, TIFF or EXR)", file);
      EXPECT_FALSE(std::filesystem::exists(dir.path("out.png"))) << file;
    }
}

// OpenImageIO 2.4's GIF reader throws std::length_error from open() on this 33-byte file (found
// by the fuzzer): it is reported as a damaged file, named, for heights, normal maps and
// environment maps alike, not as the bare "vector::_M_default_append" that reached the user before.
TEST(HostileImages, ReaderExceptionsAreReportedAsDamagedFiles) {
  TempDir dir;
  const std::string input =
      readWhole(std::string(VKDEMO_SOURCE_DIR) + "/tests/fuzz/image/corpus/gif-reader-throws-length-error");
  writeBytes(dir.path("damaged.gif"), input.substr(1)); // the fuzzer's first byte picks the extension
  for (const char* command : {"normals", "heights"}) {
    FaultRun r = runVkdemoWith({command, dir.path("damaged.gif"), "-o", dir.path("out.png"), "--cpu"}, {.timeoutSeconds = 30});
    expectOneLineFailure(r, "damaged.gif: damaged or unreadable image (its reader failed: ", "damaged.gif");
    EXPECT_FALSE(std::filesystem::exists(dir.path("out.png"))) << command;
  }
  // The same file as a render's environment map (read by core/scene/environment.cpp).
  FaultRun r = runVkdemoWith({"--environment", dir.path("damaged.gif"), "-o", dir.path("out.png")}, {.timeoutSeconds = 60});
  expectOneLineFailure(r, "damaged.gif: damaged or unreadable image (its reader failed: ", "--environment damaged.gif");
  EXPECT_FALSE(std::filesystem::exists(dir.path("out.png")));
}

// `vkdemo heights` reads normal maps through the same checks and limits as `normals` reads heights.
TEST(HostileImages, NormalMapsForHeightsAreCheckedBeforeDecoding) {
  TempDir dir;
  // (The texel count is checked first, before the channel count says it is no normal map.)
  writeBytes(dir.path("tall.tif"), craftTiff(1073741824, 4, 1, 32, true, std::string(16, '\0')));
  writeBytes(dir.path("huge.png"), craftPngHeader(100000, 100000));
  for (const std::string file : {"tall.tif", "huge.png"}) {
    FaultRun r = runVkdemoWith({"heights", dir.path(file), "-o", dir.path("out.png"), "--cpu"}, {.timeoutSeconds = 30});
    expectOneLineFailure(r, file + ": declares ", file);
    EXPECT_NE(r.err.find("texels, more than the limit of 1073741824"), std::string::npos) << r.err;
  }
  writeNoiseHeights(dir.path("h.png"), 64);
  ASSERT_EQ(runVkdemoWith({"normals", dir.path("h.png"), "-o", dir.path("n.png"), "--cpu", "--strength", "4"}).exitCode, 0);
  FaultRun texels = runVkdemoWith({"heights", dir.path("n.png"), "-o", dir.path("o.png"), "--cpu", "--max-texels", "4000"});
  expectOneLineFailure(texels, "n.png: declares 64x64 = 4096 texels, more than the limit of 4000 (raise it with --max-texels)",
                       "--max-texels");
  FaultRun memory = runVkdemoWith({"heights", dir.path("n.png"), "-o", dir.path("o.png"), "--cpu", "--max-memory", "0.00001"});
  expectOneLineFailure(memory, "(raise it with --max-memory)", "--max-memory");
  EXPECT_EQ(runVkdemoWith({"heights", dir.path("n.png"), "-o", dir.path("o.png"), "--cpu", "--max-texels", "4096"}).exitCode, 0);
}

// Why 5: devices and pipes have no end; the input must be a regular file.
TEST(HostileImages, OnlyRegularFilesAreRead) {
  TempDir dir;
  ASSERT_EQ(::mkfifo(dir.path("fifo").c_str(), 0600), 0);
  std::filesystem::create_directories(dir.path("folder"));
  // The same words from every reader: heights, normal maps, environments and models.
  for (const std::string& input : std::vector<std::string>{"/dev/zero", "/dev/urandom", dir.path("fifo"), dir.path("folder")}) {
    const std::string says = input + (input == dir.path("folder") ? ": is a folder, not a file" : ": is not a regular file");
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"normals", input, "-o", dir.path("out.png"), "--cpu"},
             {"heights", input, "-o", dir.path("out.png"), "--cpu"},
             {"--environment", input, "--size", "16x16", "-o", dir.path("out.png")},
             {"--model", input, "--size", "16x16", "-o", dir.path("out.png")},
             {"tangents", input, "-o", dir.path("out.glb")}}) {
      FaultRun r = runVkdemoWith(args, {.timeoutSeconds = 30});
      expectOneLineFailure(r, says, args[0] + " " + input);
    }
  }
}

// Why 4: a crash while stderr is held for the decoder's messages still reaches the real stderr.
TEST(HostileImages, CrashOutputDuringDecodingIsNotSwallowed) {
  TempDir dir;
  writeNoiseHeights(dir.path("h.png"), 16);
  Faults crash{.env = {"LD_PRELOAD=" VKDEMO_FAULT_SHIM, "VKDEMO_SHIM_ABORT_IN_DECODE=1"}};
  FaultRun r = runVkdemoWith({"normals", dir.path("h.png"), "-o", dir.path("out.png"), "--cpu"}, crash);
  EXPECT_EQ(r.signal, SIGABRT) << r.err;
  EXPECT_NE(r.err.find("fault shim: the decoder crashed here"), std::string::npos) << "stderr: '" << r.err << "'";
}

// Why 9: a finite height step so steep that its normal overflows float arithmetic is refused
// with the texel named, on the GPU as on the CPU (it used to write (128,128,128), a zero normal).
TEST(HostileImages, OverflowingGradientIsRefusedWithTheTexel) {
  TempDir dir;
  const int W = 16, H = 8;
  std::vector<float> h(W * H, 0.0f);
  for (int y = 0; y < H; ++y)
    for (int x = 9; x < W; ++x) h[y * W + x] = 1e20f;
  writeFloatTiff(dir.path("cliff.tif"), W, H, h);
  for (bool cpu : {true, false}) {
    std::vector<std::string> args = {"normals", dir.path("cliff.tif"), "-o", dir.path("n.png"), "--wrap", "clamp"};
    if (cpu) args.push_back("--cpu");
    FaultRun r = runVkdemoWith(args);
    // Texel (7, 0): central4 reaches two texels right, so the cliff at x = 9 shows there first.
    expectOneLineFailure(r, "cliff.tif: the height step at texel (7, 0) is too steep for strength 8", describe(args));
    expectFolder(dir, {"cliff.tif"}, describe(args));
  }
}

// Why 6 and 10: NaN and infinity fail every option's check with its name and range; azimuths
// may wrap but must be finite; bad values are answered in a short line.
TEST(OptionChecks, NonFiniteAndOutOfRangeNumbersAreRefused) {
  TempDir dir;
  writeNoiseHeights(dir.path("h.png"), 16);
  const std::string h = dir.path("h.png"), out = dir.path("n.png");
  const struct {
    std::vector<std::string> args;
    std::string says;
  } cases[] = {
      {{"--camera", "25,nan,4.6"}, "--camera: elevation must be a finite number in (-90, 90), not nan"},
      {{"--camera", "inf,28,4.6"}, "--camera: azimuth must be a finite number, not inf"},
      {{"--camera", "25,28,nan"}, "--camera: distance must be a finite number in (0, 10000000), not nan"},
      {{"--light", "-40,nan"}, "--light: elevation must be a finite number from -90 to 90, not nan"},
      {{"--light", "-inf,35"}, "--light: azimuth must be a finite number, not -inf"},
      {{"--height-scale", "nan"}, "--height-scale: must be a finite number from 0 to 1000000, not nan"},
      {{"--edge-px", "nan"}, "--edge-px: must be a finite number from 0.5 to 1000, not nan"},
      {{"--tess-level", "nan"}, "--tess-level: must be a finite number from 1 to 64, not nan"},
      {{"--tess-level", "inf"}, "--tess-level: must be a finite number from 1 to 64, not inf"},
      {{"--layers", "8,nan"}, "--layers: must be an integer from 1 to 256, not nan"},
      {{"--texture-size", "1e9"}, "--texture-size: must be an integer from 16 to 8192, not 1e9"},
      {{"--device", "-1"}, "--device: must be an integer from 0 to 2147483647, not -1"},
      {{"normals", h, "-o", out, "--strength", "nan"}, "--strength: must be a finite number from 0.001 to 10000, not nan"},
      {{"normals", h, "-o", out, "--filter", "laplace"}, "--filter: laplace not in {auto,central,central4,sobel,scharr}"},
      {{"normals", h, "-o", out, "--max-texels", "nan"}, "--max-texels: must be an integer"},
      {{"material", "--size", "inf"}, "--size: must be an integer from 16 to 8192, not inf"},
  };
  for (const auto& c : cases) {
    FaultRun r = runVkdemoWith(c.args);
    expectOneLineFailure(r, c.says, describe(c.args));
    EXPECT_EQ(r.exitCode, 2) << describe(c.args) << ": a mistake on the command line";
    EXPECT_LT(r.err.size(), 160u) << r.err;
  }
  expectFolder(dir, {"h.png"}, "options");
}

// Mistakes that only show once the options are parsed (a size that is no size, a mode that is
// none, options that do not go together) are the parser's kind of error too: one line, exit
// status 2, as CLI11's own (an unknown option, the last case). They exited 1, as bad files do.
TEST(OptionChecks, MistakesFoundAfterParsingExitWithStatus2) {
  TempDir dir;
  const std::string mesh = dir.path("none.glb"), out = dir.path("out.png");
  const struct {
    std::vector<std::string> args;
    std::string says;
  } cases[] = {
      {{"bake", "--high", mesh, "--low", mesh, "-o", out, "--size", "abc"}, "--size abc: expected N or WxH"},
      {{"bake", "--high", mesh, "--low", mesh, "-o", out, "--size", "0x8"}, "--size 0x8: width and height must be at least 1"},
      {{"bake", "--high", mesh, "--low", mesh, "-o", out, "--size", "40000"}, "--size 40000: at most 32768 texels a side"},
      {{"compare-report", "--modes", "bogus"}, "--modes bogus: unknown mode"},
      {{"compare-report", "--modes", "compare"}, "--modes compare: not a mode of its own"},
      {{"--size", "abc"}, "--size abc: expected WxH"},
      {{"--size", "0x9"}, "--size 0x9: width and height must be at least 1"},
      {{"--mode", "compare", "--size", "1x1"}, "--size 1x1: compare needs at least 2x2"},
      {{"--mode", "bogus"}, "--mode bogus: unknown mode"},
      {{"--layers", "9,8"}, "--layers: need MIN <= MAX"},
      {{"--camera", "0,0,500"}, "--camera: distance must be within (0.1, 100) world units on the built-in scene"},
      {{"--height", "h.png"}, "--height h.png: only with --model"},
      {{"--preset", "grazing", "--model", mesh}, "--preset grazing: only for the built-in scene"},
      {{"--frames", "3"}, "--frames, --screenshot, --resize-at, --no-ui and --no-vsync apply only with --window"},
      {{"--no-such-option"}, "The following argument was not expected: --no-such-option"},
  };
  for (const auto& c : cases) {
    FaultRun r = runVkdemoWith(c.args, {.timeoutSeconds = 60});
    expectOneLineFailure(r, c.says, describe(c.args));
    EXPECT_EQ(r.exitCode, 2) << describe(c.args);
  }
  EXPECT_TRUE(dir.entries().empty());
}

// Why 7: SIGINT, SIGTERM and SIGHUP during a run remove the temporary file, leave the earlier
// output alone, and end the process by that signal (a shell reports 128 + its number).
TEST(Signals, InterruptedRunLeavesNoTemporaryFile) {
  TempDir dir;
  writeNoiseHeights(dir.path("h.png"), 1024);
  const std::string target = dir.path("n.png");
  writeBytes(target, "earlier contents");
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    bool sent = false;
    Faults f;
    // Once the temporary file exists: stop the run, signal it, let it go on to receive it.
    f.watch = [&](pid_t pid) {
      for (const auto& name : dir.entries())
        if (name.find(".tmp") != std::string::npos) {
          ::kill(pid, SIGSTOP);
          ::kill(pid, sig);
          ::kill(pid, SIGCONT);
          return sent = true;
        }
      return false;
    };
    FaultRun r = runVkdemoWith({"normals", dir.path("h.png"), "-o", target, "--cpu", "--bits", "16"}, f);
    ASSERT_TRUE(sent) << "the run ended before its temporary file was seen: " << r.out;
    EXPECT_EQ(r.signal, sig) << r.err;
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"h.png", "n.png"})) << "signal " << sig;
    EXPECT_EQ(readWhole(target), "earlier contents");
  }
}

// Why 8: the longest legal name (255 bytes) works; the temporary name is shortened to fit.
TEST(OutputNames, LongestLegalNameIsWritten) {
  TempDir dir;
  writeNoiseHeights(dir.path("h.png"), 16);
  for (size_t length : {250u, 255u}) {
    const std::string name = std::string(length - 4, 'n') + ".png";
    FaultRun r = runVkdemoWith({"normals", dir.path("h.png"), "-o", dir.path(name), "--cpu"});
    EXPECT_EQ(r.exitCode, 0) << length << ": " << r.err;
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"h.png", name}));
    fs::remove(dir.path(name));
  }
}
