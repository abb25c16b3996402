// `vkdemo normals` end to end through the binary: files in, files out, errors.
#include "core/maps/heightfield.h"
#include "core/maps/test_fields.h"
#include "normals_test_util.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

// Writes `channels` interleaved values in [0, 1] as an image of `type`; in tiles of tile×tile
// texels when `tile` is not 0 (TIFF and EXR).
void writeImage(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type, const std::vector<float>& v,
                int tile = 0) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  OIIO::ImageSpec spec(w, h, channels, type);
  spec.tile_width = spec.tile_height = tile;
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, v.data())) << out->geterror();
  out->close();
}

struct Image {
  OIIO::ImageSpec spec;
  std::vector<float> pixels; // as stored, converted to float in [0, 1]
};

Image readImage(const std::string& path) {
  Image im;
  auto in = OIIO::ImageInput::open(path);
  if (!in) return im;
  im.spec = in->spec();
  im.pixels.resize(size_t(im.spec.width) * im.spec.height * im.spec.nchannels);
  in->read_image(0, 0, 0, im.spec.nchannels, OIIO::TypeDesc::FLOAT, im.pixels.data());
  in->close();
  return im;
}

// The RGB of a normal-map file as a float RGBA32F map, so test_util's decoding applies.
std::vector<float> asRgba(const Image& im) {
  size_t n = size_t(im.spec.width) * im.spec.height;
  std::vector<float> rgba(4 * n);
  for (size_t k = 0; k < n; ++k)
    for (int c = 0; c < 4; ++c) rgba[4 * k + c] = c < 3 ? im.pixels[k * im.spec.nchannels + c] : 1.0f;
  return rgba;
}

AngleStats fileError(const std::string& path, const SineField& sine, double strength) {
  Image im = readImage(path);
  EXPECT_EQ(im.spec.width, sine.width);
  EXPECT_EQ(im.spec.height, sine.height);
  if (im.spec.width != sine.width || im.spec.height != sine.height) return {1e9, 1e9, 1e9};
  auto rgba = asRgba(im);
  return normalMapError(sine.width, sine.height, Encoding::Float32, rgba.data(),
                        [&](int i, int j) { return sine.normalAtTexel(i, j, strength); });
}

// Values in [0, 1) with no structure, so a texel read from the wrong place shows.
std::vector<float> noise(size_t count, unsigned seed) {
  std::vector<float> v(count);
  for (auto& x : v) {
    seed = seed * 1664525u + 1013904223u;
    x = float(seed >> 8) / float(1u << 24);
  }
  return v;
}

void expectSuccess(const RunResult& r) {
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

// Map from the CPU reference on `field`, as the file would hold it (RGBA, values in [0, 1]).
std::vector<float> referenceRgba(const HeightField& field, const NormalMapSettings& s) {
  size_t n = size_t(field.width) * field.height;
  std::vector<uint16_t> texels(4 * n);
  normalMapCpu(field, s, Encoding::Unorm16, texels.data());
  std::vector<float> rgba(4 * n);
  for (size_t k = 0; k < 4 * n; ++k) rgba[k] = texels[k] / 65535.0f;
  return rgba;
}

} // namespace

// A 16-bit PNG height through the binary (default filter auto, default bits) on GPU and --cpu:
// precision loss, a row flip or a channel swap anywhere on the file path shows as error here.
TEST(NormalsCli, Png16SmoothFieldMatchesAnalyticNormals) {
  TempDir dir;
  SineField sine = smoothSineField();
  HeightField field = sine.sample();
  writeImage(dir.path("height.png"), 1024, 1024, 1, OIIO::TypeDesc::UINT16, field.h);
  for (bool cpu : {false, true}) {
    std::vector<std::string> args = {"normals", dir.path("height.png"), "-o", dir.path("normal.png")};
    if (cpu) args.push_back("--cpu");
    RunResult r = runVkdemo(args);
    expectSuccess(r);
    // 16-bit steps against slow relief: the data calls for Sobel (FilterChoice's matrix, smooth/8/16).
    EXPECT_NE(r.out.find("filter sobel (auto)"), std::string::npos) << "default filter for this input: " << r.out;
    Image im = readImage(dir.path("normal.png"));
    EXPECT_EQ(im.spec.format, OIIO::TypeDesc::UINT16) << "16-bit input gives 16-bit output by default";
    EXPECT_EQ(im.spec.nchannels, 3);
    AngleStats a = fileError(dir.path("normal.png"), sine, 8.0);
    report(cpu ? "cli --cpu png16 -> png16 (auto)" : "cli gpu png16 -> png16 (auto)", a);
    EXPECT_LE(a.mean, 0.02);
    EXPECT_LE(a.p99, 0.045);
  }
  RunResult r = runVkdemo({"normals", dir.path("height.png"), "-o", dir.path("normal8.png"), "--bits", "8"});
  expectSuccess(r);
  AngleStats a = fileError(dir.path("normal8.png"), sine, 8.0);
  report("cli gpu png16 -> png8 (auto)", a);
  EXPECT_LE(a.mean, 0.2);
  EXPECT_LE(a.p99, 0.35);
}

// The case: a 1024² 16-bit PNG of smooth relief at --strength 128, where central4 (the old
// default) had twice Sobel's error. The default now comes within 10% of the best fixed filter,
// measured here from the file the binary wrote, on the GPU and with --cpu.
TEST(NormalsCli, DefaultFilterOnSmooth16BitAtStrength128IsNearTheBest) {
  TempDir dir;
  const double strength = 128.0;
  SineField sine = makeSineField(1024, 1024, 100.0, strength, 25.0);
  HeightField field = sine.sample();
  writeImage(dir.path("height.png"), 1024, 1024, 1, OIIO::TypeDesc::UINT16, field.h);
  double best = 1e9;
  for (const char* filter : {"central", "central4", "sobel", "scharr"}) {
    RunResult r = runVkdemo({"normals", dir.path("height.png"), "-o", dir.path("fixed.png"), "--strength", "128",
                             "--filter", filter});
    expectSuccess(r);
    best = std::min(best, fileError(dir.path("fixed.png"), sine, strength).mean);
  }
  for (bool cpu : {false, true}) {
    std::vector<std::string> args = {"normals", dir.path("height.png"), "-o", dir.path("auto.png"), "--strength", "128"};
    if (cpu) args.push_back("--cpu");
    RunResult r = runVkdemo(args);
    expectSuccess(r);
    EXPECT_NE(r.out.find("(auto)"), std::string::npos) << r.out;
    AngleStats a = fileError(dir.path("auto.png"), sine, strength);
    report(cpu ? "cli --cpu smooth png16 strength 128 (auto)" : "cli gpu smooth png16 strength 128 (auto)", a);
    std::printf("best fixed filter: mean %.5f deg\n", best);
    EXPECT_LE(a.mean, 1.1 * best);
  }
}

TEST(NormalsCli, FloatExrSmoothFieldCentral4) {
  TempDir dir;
  SineField sine = smoothSineField();
  HeightField field = sine.sample();
  writeImage(dir.path("height.exr"), 1024, 1024, 1, OIIO::TypeDesc::FLOAT, field.h);
  for (bool cpu : {false, true}) {
    std::vector<std::string> args = {"normals", dir.path("height.exr"), "-o", dir.path("normal.exr")};
    if (cpu) args.push_back("--cpu");
    RunResult r = runVkdemo(args);
    expectSuccess(r);
    // Float heights have no steps to smooth: auto keeps the most accurate derivative.
    EXPECT_NE(r.out.find("filter central4 (auto)"), std::string::npos) << r.out;
    EXPECT_EQ(readImage(dir.path("normal.exr")).spec.format, OIIO::TypeDesc::FLOAT);
    AngleStats a = fileError(dir.path("normal.exr"), sine, 8.0);
    report(cpu ? "cli --cpu exr -> exr (central4)" : "cli gpu exr -> exr (central4)", a);
    EXPECT_LE(a.mean, 0.006);
    EXPECT_LE(a.p99, 0.045);
  }
}

TEST(NormalsCli, EightBitInputGivesEightBitOutputAndASmoothingFilter) {
  TempDir dir;
  SineField sine = makeSineField(64, 48, 16.0, 8.0, 25.0);
  HeightField field = sine.sample();
  writeImage(dir.path("h8.png"), 64, 48, 1, OIIO::TypeDesc::UINT8, field.h);
  RunResult r = runVkdemo({"normals", dir.path("h8.png"), "-o", dir.path("n8.png")});
  expectSuccess(r);
  // 8-bit steps at strength 8 outweigh the 3×3 kernels' blur of 16-texel detail.
  EXPECT_TRUE(r.out.find("filter sobel (auto)") != std::string::npos ||
              r.out.find("filter scharr (auto)") != std::string::npos)
      << "default filter for an 8-bit input: " << r.out;
  EXPECT_EQ(readImage(dir.path("n8.png")).spec.format, OIIO::TypeDesc::UINT8);
}

// Tiled files (every mip-mapped EXR, many TIFFs) are read by tiles, and give the map the same
// heights give from an untiled file. 4101 is not a multiple of the 16-texel tiles; readHeightField
// reads 4 MiB bands of whole tile rows (1008 rows at one channel, 336 at three), so each file has
// a band boundary inside the image and a last band that ends inside a tile row.
TEST(NormalsCli, TiledTiffAndExrReadAsUntiled) {
  TempDir dir;
  const int W = 4101;
  struct Case {
    const char* tiled;
    const char* untiled;
    int height, channels;
    OIIO::TypeDesc type;
  };
  const Case cases[] = {{"tiled.tif", "untiled.png", 700, 3, OIIO::TypeDesc::UINT16},
                        {"tiled.exr", "untiled.exr", 1100, 1, OIIO::TypeDesc::FLOAT}};
  for (const Case& c : cases) {
    auto heights = noise(size_t(W) * c.height * c.channels, unsigned(c.height));
    writeImage(dir.path(c.tiled), W, c.height, c.channels, c.type, heights, 16);
    writeImage(dir.path(c.untiled), W, c.height, c.channels, c.type, heights);
    auto tiledSpec = OIIO::ImageInput::open(dir.path(c.tiled))->spec();
    ASSERT_EQ(tiledSpec.tile_width, 16) << c.tiled << " should be tiled";
    for (const char* input : {c.tiled, c.untiled}) {
      RunResult r = runVkdemo({"normals", dir.path(input), "-o", dir.path(std::string(input) + ".png")});
      expectSuccess(r);
    }
    Image fromTiled = readImage(dir.path(std::string(c.tiled) + ".png"));
    Image fromUntiled = readImage(dir.path(std::string(c.untiled) + ".png"));
    EXPECT_EQ(fromTiled.spec.width, W);
    EXPECT_EQ(fromTiled.spec.height, c.height);
    EXPECT_TRUE(fromTiled.pixels == fromUntiled.pixels) << c.tiled << ": differs from the map of " << c.untiled;
  }
}

// A colour image becomes heights by Rec. 709 luma of its stored values; --channel g picks green.
// R, G and B are unrelated fields, so any other weighting or channel shows.
TEST(NormalsCli, ColourImageUsesRec709LumaOrChosenChannel) {
  TempDir dir;
  const int W = 48, H = 40;
  HeightField r = makeSineField(W, H, 12.0, 8.0, 30.0, 1).sample();
  HeightField g = makeSineField(W, H, 12.0, 8.0, 30.0, 2).sample();
  HeightField b = makeSineField(W, H, 12.0, 8.0, 30.0, 3).sample();
  std::vector<float> rgb(3 * W * H);
  for (int k = 0; k < W * H; ++k) {
    // Store 16-bit values, and compute the expected heights from what is stored.
    rgb[3 * k] = std::round(r.h[k] * 65535.0f) / 65535.0f;
    rgb[3 * k + 1] = std::round(g.h[k] * 65535.0f) / 65535.0f;
    rgb[3 * k + 2] = std::round(b.h[k] * 65535.0f) / 65535.0f;
  }
  writeImage(dir.path("colour.png"), W, H, 3, OIIO::TypeDesc::UINT16, rgb);
  HeightField luma{W, H, 16, std::vector<float>(W * H)}, green{W, H, 16, std::vector<float>(W * H)};
  for (int k = 0; k < W * H; ++k) {
    luma.h[k] = 0.2126f * rgb[3 * k] + 0.7152f * rgb[3 * k + 1] + 0.0722f * rgb[3 * k + 2];
    green.h[k] = rgb[3 * k + 1];
  }
  NormalMapSettings s;
  s.filter = GradientFilter::Central4;
  for (auto [channel, expectedField] : {std::pair{"luma", &luma}, std::pair{"g", &green}}) {
    RunResult run = runVkdemo(
        {"normals", dir.path("colour.png"), "-o", dir.path("n.png"), "--channel", channel, "--filter", "central4"});
    expectSuccess(run);
    auto got = asRgba(readImage(dir.path("n.png")));
    auto expected = referenceRgba(*expectedField, s);
    ASSERT_EQ(got.size(), expected.size());
    double worst = 0;
    for (size_t k = 0; k < got.size(); ++k) worst = std::max(worst, std::abs(double(got[k]) - expected[k]) * 65535.0);
    std::printf("--channel %s: largest difference from the CPU reference on the expected heights %.0f LSB\n", channel,
                worst);
    EXPECT_LE(worst, 1.0) << "--channel " << channel;
  }
}

// ---- bad input: exit code != 0, one line on stderr naming the file, nothing left behind ----

namespace {

struct BadCase {
  std::vector<std::string> args;
  std::string mentions; // the file (or option) the message must name
};

void expectCleanFailure(const TempDir& dir, const BadCase& c, const std::vector<std::string>& before) {
  RunResult r = runVkdemo(c.args);
  std::string what = c.args.size() > 1 ? c.args[1] : c.args[0];
  for (size_t k = 2; k < c.args.size(); ++k) what += " " + c.args[k];
  std::printf("%s\n  -> exit %d, stderr: %s", what.c_str(), r.exitCode, r.err.c_str());
  EXPECT_NE(r.exitCode, 0) << what;
  auto lines = r.errLines();
  EXPECT_EQ(lines.size(), 1u) << what << "\n" << r.err;
  EXPECT_NE(r.err.find(c.mentions), std::string::npos) << what << ": message should name " << c.mentions;
  EXPECT_EQ(dir.entries(), before) << what << ": an output or temporary file was left behind";
}

} // namespace

TEST(NormalsCli, BadInputFailsCleanly) {
  TempDir dir;
  // A real 16-bit PNG, and the same file cut in half.
  std::vector<float> h(64 * 64);
  for (size_t k = 0; k < h.size(); ++k) h[k] = float((k * 7919) % 1000) / 1000.0f;
  writeImage(dir.path("good.png"), 64, 64, 1, OIIO::TypeDesc::UINT16, h);
  {
    std::ifstream in(dir.path("good.png"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir.path("truncated.png"), std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
    std::ofstream(dir.path("garbage.png"), std::ios::binary) << "this is not an image, whatever its name says\n";
    // OpenImageIO cannot write a 0×0 image; a PGM header that claims one is the nearest.
    std::ofstream(dir.path("empty.pgm"), std::ios::binary) << "P5\n0 0\n255\n";
  }
  const std::vector<std::string> before = dir.entries();
  const std::string out = dir.path("out.png");
  const BadCase cases[] = {
      {{"normals", dir.path("missing.png"), "-o", out}, "missing.png"},
      {{"normals", dir.path("garbage.png"), "-o", out}, "garbage.png"},
      {{"normals", dir.path("truncated.png"), "-o", out}, "truncated.png"},
      {{"normals", dir.path("empty.pgm"), "-o", out}, "empty.pgm"},
      {{"normals", dir.path("good.png"), "-o", out, "--filter", "foo"}, "--filter"},
      {{"normals", dir.path("good.png"), "-o", out, "--wrap", "x"}, "--wrap"},
      {{"normals", dir.path("good.png"), "-o", out, "--bits", "12"}, "--bits"},
      {{"normals", dir.path("good.png"), "-o", dir.path("no/such/folder/out.png")}, "no/such/folder"},
      {{"normals", dir.path("good.png"), "-o", dir.path("out.xyz")}, "out.xyz"},
      {{"normals", dir.path("good.png"), "-o", out, "--channel", "a"}, "good.png"},
  };
  for (const auto& c : cases) expectCleanFailure(dir, c, before);
}

// A NaN or infinite height has no gradient: refused with the texel named, not turned into a map.
TEST(NormalsCli, NonFiniteHeightsFailCleanly) {
  TempDir dir;
  const int W = 8, H = 8;
  std::vector<float> nan(W * H, 0.5f), inf(W * H, 0.5f);
  nan[3 * W + 5] = std::numeric_limits<float>::quiet_NaN();
  inf[6 * W + 2] = std::numeric_limits<float>::infinity();
  writeImage(dir.path("nan.exr"), W, H, 1, OIIO::TypeDesc::FLOAT, nan);
  writeImage(dir.path("inf.exr"), W, H, 1, OIIO::TypeDesc::FLOAT, inf);
  const std::vector<std::string> before = dir.entries();
  const std::string out = dir.path("out.png");
  expectCleanFailure(dir, {{"normals", dir.path("nan.exr"), "-o", out}, "nan.exr: height is not a finite number at (5, 3)"},
                     before);
  expectCleanFailure(dir, {{"normals", dir.path("inf.exr"), "-o", out}, "inf.exr: height is not a finite number at (2, 6)"},
                     before);
  expectCleanFailure(dir, {{"normals", dir.path("inf.exr"), "-o", out, "--cpu"}, "inf.exr: height is not a finite"},
                     before);
}

// --strength outside [0.001, 10000], infinite or NaN: one short line with the range, not DBL_MAX's 309 digits.
TEST(NormalsCli, StrengthOutOfRangeFailsReadably) {
  TempDir dir;
  writeImage(dir.path("h.png"), 8, 8, 1, OIIO::TypeDesc::UINT8, std::vector<float>(64, 0.5f));
  const std::vector<std::string> before = dir.entries();
  for (const char* strength : {"inf", "nan", "0", "-1", "1e5", "x"}) {
    expectCleanFailure(dir, {{"normals", dir.path("h.png"), "-o", dir.path("n.png"), "--strength", strength}, "--strength"},
                       before);
    RunResult r = runVkdemo({"normals", dir.path("h.png"), "-o", dir.path("n.png"), "--strength", strength});
    EXPECT_NE(r.err.find("from 0.001 to 10000"), std::string::npos) << r.err;
    EXPECT_LT(r.err.size(), 120u) << r.err;
  }
  for (const char* strength : {"0.001", "10000"}) {
    expectSuccess(runVkdemo({"normals", dir.path("h.png"), "-o", dir.path("n.png"), "--strength", strength}));
  }
}

// The widest image `normals --help` promises (838860 texels: one row of float heights and its 4
// halo rows fill a 16 MiB band), in the CLI's default bands: one row each, so 5 bands, every
// output row made from halo rows of other bands. One texel wider fails cleanly.
TEST(NormalsCli, WidestImageInDefaultBands) {
  TempDir dir;
  const int W = 838860, H = 5;
  HeightField field{W, H, 32, noise(size_t(W) * H, 11)};
  writeImage(dir.path("wide.exr"), W, H, 1, OIIO::TypeDesc::FLOAT, field.h);
  RunResult r = runVkdemo({"normals", dir.path("wide.exr"), "-o", dir.path("wide.png"), "--filter", "central4"});
  expectSuccess(r);
  EXPECT_NE(r.out.find("(5 bands)"), std::string::npos) << r.out;
  NormalMapSettings s;
  s.filter = GradientFilter::Central4;
  auto got = asRgba(readImage(dir.path("wide.png")));
  auto expected = referenceRgba(field, s);
  ASSERT_EQ(got.size(), expected.size());
  long worst = 0;
  for (size_t k = 0; k < got.size(); ++k)
    worst = std::max(worst, std::abs(std::lround(got[k] * 65535.0) - std::lround(expected[k] * 65535.0)));
  EXPECT_LE(worst, 1) << "largest difference from the CPU reference, in 16-bit LSB";

  std::filesystem::remove(dir.path("wide.png"));
  std::vector<float> wider(size_t(W + 1) * H, 0.5f);
  writeImage(dir.path("wider.exr"), W + 1, H, 1, OIIO::TypeDesc::FLOAT, wider);
  expectCleanFailure(dir, {{"normals", dir.path("wider.exr"), "-o", dir.path("wider.png")}, "at most 838860 texels wide"},
                     dir.entries());
  // The message names the file it is about.
  RunResult named = runVkdemo({"normals", dir.path("wider.exr"), "-o", dir.path("wider.png")});
  EXPECT_NE(named.err.find("wider.exr: image is 838861 texels wide"), std::string::npos) << named.err;
}

// The kernel benchmark times one band; a --size beyond it is refused up front, naming the largest.
TEST(NormalsCli, BenchSizeBeyondOneBandFailsCleanly) {
  RunResult r = runVkdemo({"bench", "normals", "--size", "16384", "--reps", "1", "--no-cpu", "--no-end-to-end"});
  EXPECT_NE(r.exitCode, 0);
  EXPECT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("holds at most 8192x8192"), std::string::npos) << r.err; // lavapipe: 2^27 words, 8 bytes a texel
}
