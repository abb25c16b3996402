// `vkdemo normals` end to end through the binary: files in, files out, errors.
#include "core/heightfield.h"
#include "core/test_fields.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <fstream>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

// Writes `channels` interleaved values in [0, 1] as an image of `type`.
void writeImage(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type, const std::vector<float>& v) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  OIIO::ImageSpec spec(w, h, channels, type);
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

void report(const char* what, const AngleStats& a) {
  std::printf("%-44s mean %.5f deg  p99 %.5f deg  max %.5f deg\n", what, a.mean, a.p99, a.max);
  ::testing::Test::RecordProperty(std::string(what) + " mean", std::to_string(a.mean));
  ::testing::Test::RecordProperty(std::string(what) + " p99", std::to_string(a.p99));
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

// A 16-bit PNG height through the binary (default filter, default bits) on GPU and --cpu:
// precision loss, a row flip or a channel swap anywhere on the file path shows as error here.
TEST(NormalsCli, Png16SmoothFieldMatchesAnalyticNormals) {
  TempDir dir;
  SineField sine = makeSineField(1024, 1024, 100.0, 8.0, 25.0);
  HeightField field = sine.sample();
  writeImage(dir.path("height.png"), 1024, 1024, 1, OIIO::TypeDesc::UINT16, field.h);
  for (bool cpu : {false, true}) {
    std::vector<std::string> args = {"normals", dir.path("height.png"), "-o", dir.path("normal.png")};
    if (cpu) args.push_back("--cpu");
    RunResult r = runVkdemo(args);
    expectSuccess(r);
    EXPECT_NE(r.out.find("central4"), std::string::npos) << "default filter for a 16-bit input: " << r.out;
    Image im = readImage(dir.path("normal.png"));
    EXPECT_EQ(im.spec.format, OIIO::TypeDesc::UINT16) << "16-bit input gives 16-bit output by default";
    EXPECT_EQ(im.spec.nchannels, 3);
    AngleStats a = fileError(dir.path("normal.png"), sine, 8.0);
    report(cpu ? "cli --cpu png16 -> png16 (central4)" : "cli gpu png16 -> png16 (central4)", a);
    EXPECT_LE(a.mean, 0.02);
    EXPECT_LE(a.p99, 0.045);
  }
  RunResult r = runVkdemo({"normals", dir.path("height.png"), "-o", dir.path("normal8.png"), "--bits", "8"});
  expectSuccess(r);
  AngleStats a = fileError(dir.path("normal8.png"), sine, 8.0);
  report("cli gpu png16 -> png8 (central4)", a);
  EXPECT_LE(a.mean, 0.2);
  EXPECT_LE(a.p99, 0.35);
}

TEST(NormalsCli, FloatExrSmoothFieldCentral4) {
  TempDir dir;
  SineField sine = makeSineField(1024, 1024, 100.0, 8.0, 25.0);
  HeightField field = sine.sample();
  writeImage(dir.path("height.exr"), 1024, 1024, 1, OIIO::TypeDesc::FLOAT, field.h);
  for (bool cpu : {false, true}) {
    std::vector<std::string> args = {"normals", dir.path("height.exr"), "-o", dir.path("normal.exr")};
    if (cpu) args.push_back("--cpu");
    RunResult r = runVkdemo(args);
    expectSuccess(r);
    EXPECT_NE(r.out.find("central4"), std::string::npos) << r.out;
    EXPECT_EQ(readImage(dir.path("normal.exr")).spec.format, OIIO::TypeDesc::FLOAT);
    AngleStats a = fileError(dir.path("normal.exr"), sine, 8.0);
    report(cpu ? "cli --cpu exr -> exr (central4)" : "cli gpu exr -> exr (central4)", a);
    EXPECT_LE(a.mean, 0.006);
    EXPECT_LE(a.p99, 0.045);
  }
}

TEST(NormalsCli, EightBitInputGivesEightBitOutputAndScharr) {
  TempDir dir;
  SineField sine = makeSineField(64, 48, 16.0, 8.0, 25.0);
  HeightField field = sine.sample();
  writeImage(dir.path("h8.png"), 64, 48, 1, OIIO::TypeDesc::UINT8, field.h);
  RunResult r = runVkdemo({"normals", dir.path("h8.png"), "-o", dir.path("n8.png")});
  expectSuccess(r);
  EXPECT_NE(r.out.find("scharr"), std::string::npos) << "default filter for an 8-bit input: " << r.out;
  EXPECT_EQ(readImage(dir.path("n8.png")).spec.format, OIIO::TypeDesc::UINT8);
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
    RunResult run = runVkdemo({"normals", dir.path("colour.png"), "-o", dir.path("n.png"), "--channel", channel});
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
