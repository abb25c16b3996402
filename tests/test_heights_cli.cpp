// `vkdemo heights` end to end through the binary: height PNG → `vkdemo normals` → `vkdemo heights`,
// the printed relief scale, and every bad input.
#include "core/maps/test_fields.h"
#include "crafted_images.h"
#include "heights_test_util.h"

#include <OpenImageIO/imageio.h>

#include <fstream>
#include <limits>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

void writeImage(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type, const std::vector<float>& v) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  OIIO::ImageSpec spec(w, h, channels, type);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, v.data())) << out->geterror();
  out->close();
}

std::vector<float> readGrey(const std::string& path, int& w, int& h, OIIO::TypeDesc& format) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return {};
  w = in->spec().width;
  h = in->spec().height;
  format = in->spec().format;
  std::vector<float> v(size_t(w) * h * in->spec().nchannels);
  in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, v.data());
  return v;
}

// The number after `key` in the command's output.
double printed(const std::string& out, const std::string& key) {
  auto at = out.find(key);
  return at == std::string::npos ? std::nan("") : std::atof(out.c_str() + at + key.size());
}

} // namespace

// The round trip through files: a 16-bit height PNG, `vkdemo normals` (defaults), then
// `vkdemo heights` on the GPU and with --cpu. The output is normalised to [0, 1]; times the range
// it prints it is the original relief up to a constant: RMS ≤ 0.1% of the relief range.
TEST(HeightsCli, RoundTripThroughTheBinaryGivesTheHeightsBack) {
  TempDir dir;
  for (double wavelength : {100.0, 16.0}) {
    SineField sine = makeSineField(1024, 1024, wavelength, 8.0, 25.0);
    HeightField field = sine.sample();
    writeImage(dir.path("height.png"), 1024, 1024, 1, OIIO::TypeDesc::UINT16, field.h);
    RunResult n = runVkdemo({"normals", dir.path("height.png"), "-o", dir.path("normal.png")});
    ASSERT_EQ(n.exitCode, 0) << n.err;
    std::vector<float> outputs[2];
    for (bool cpu : {false, true}) {
      std::vector<std::string> args = {"heights", dir.path("normal.png"), "-o", dir.path("back.png")};
      if (cpu) args.push_back("--cpu");
      RunResult r = runVkdemo(args);
      ASSERT_EQ(r.exitCode, 0) << r.err;
      EXPECT_EQ(r.err, "");
      double range = printed(r.out, "heights span ");
      double depth = printed(r.out, "relief depth ");
      EXPECT_NEAR(depth, 8.0 * range, 1e-4 * depth) << r.out;
      int w = 0, h = 0;
      OIIO::TypeDesc format;
      std::vector<float> back = readGrey(dir.path("back.png"), w, h, format);
      ASSERT_EQ(w, 1024);
      ASSERT_EQ(h, 1024);
      EXPECT_EQ(format, OIIO::TypeDesc::UINT16);
      EXPECT_EQ(*std::min_element(back.begin(), back.end()), 0.0f);
      EXPECT_EQ(*std::max_element(back.begin(), back.end()), 1.0f);
      for (float& v : back) v = float(v * range);
      HeightError e = heightError(back, field.h, w, h);
      std::string what = std::string("cli ") + (cpu ? "--cpu " : "gpu ") + (wavelength > 50 ? "smooth" : "fine") +
                         " png16 -> normals -> heights";
      report(what.c_str(), e);
      EXPECT_LE(e.rmsOfRange(), 1e-3) << what;
      // The printed range is the relief's own: the scale a renderer needs.
      EXPECT_NEAR(range, e.range, 2e-3 * e.range) << what;
      outputs[cpu] = std::move(back);
    }
    double worst = 0;
    for (size_t k = 0; k < outputs[0].size(); ++k) worst = std::max(worst, double(std::abs(outputs[0][k] - outputs[1][k])));
    EXPECT_LE(worst, 1e-6 + 1.0 / 65535.0 * 1.01 * (*std::max_element(outputs[0].begin(), outputs[0].end())))
        << "GPU and --cpu files differ by more than 1 LSB";
  }
}

// A map made with --convention directx, read back with --convention directx, gives the same
// heights as the OpenGL pair; read with the wrong convention it does not.
TEST(HeightsCli, DirectXConvention) {
  TempDir dir;
  SineField sine = makeSineField(128, 96, 16.0, 8.0, 25.0);
  writeImage(dir.path("h.png"), 128, 96, 1, OIIO::TypeDesc::UINT16, sine.sample().h);
  for (const char* c : {"opengl", "directx"}) {
    ASSERT_EQ(runVkdemo({"normals", dir.path("h.png"), "-o", dir.path(std::string(c) + "-n.png"), "--convention", c})
                  .exitCode,
              0);
    ASSERT_EQ(runVkdemo({"heights", dir.path(std::string(c) + "-n.png"), "-o", dir.path(std::string(c) + "-h.png"),
                         "--convention", c, "--cpu"})
                  .exitCode,
              0);
  }
  ASSERT_EQ(runVkdemo({"heights", dir.path("directx-n.png"), "-o", dir.path("wrong-h.png"), "--cpu"}).exitCode, 0);
  int w, h;
  OIIO::TypeDesc f;
  auto gl = readGrey(dir.path("opengl-h.png"), w, h, f), dx = readGrey(dir.path("directx-h.png"), w, h, f),
       wrong = readGrey(dir.path("wrong-h.png"), w, h, f);
  EXPECT_LE(heightError(dx, gl, w, h).max, 2.0 / 65535.0);
  EXPECT_GE(heightError(wrong, gl, w, h).rms, 0.05);
}

// ---- bad input: exit code != 0, one line on stderr naming the file, nothing left behind ----

TEST(HeightsCli, BadInputFailsCleanly) {
  TempDir dir;
  const int W = 32, H = 32;
  // A real normal map (flat), a grey height image, colour noise, a map with a NaN.
  writeImage(dir.path("flat.png"), W, H, 3, OIIO::TypeDesc::UINT8,
             [&] {
               std::vector<float> v(size_t(W) * H * 3);
               for (size_t k = 0; k < v.size(); ++k) v[k] = k % 3 == 2 ? 1.0f : 0.5f;
               return v;
             }());
  writeImage(dir.path("grey.png"), W, H, 1, OIIO::TypeDesc::UINT16, std::vector<float>(size_t(W) * H, 0.3f));
  std::vector<float> noise(size_t(W) * H * 3);
  unsigned state = 5;
  for (float& v : noise) {
    state = state * 1664525u + 1013904223u;
    v = float(state >> 8) / float(1u << 24);
  }
  writeImage(dir.path("photo.png"), W, H, 3, OIIO::TypeDesc::UINT8, noise);
  std::vector<float> nan(size_t(W) * H * 3, 0.5f);
  for (size_t k = 2; k < nan.size(); k += 3) nan[k] = 1.0f;
  nan[3 * (5 * W + 7)] = std::numeric_limits<float>::quiet_NaN();
  writeImage(dir.path("nan.exr"), W, H, 3, OIIO::TypeDesc::FLOAT, nan);
  {
    std::ifstream in(dir.path("flat.png"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir.path("truncated.png"), std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
    std::ofstream(dir.path("garbage.png"), std::ios::binary) << "not an image\n";
  }
  // A header alone, of an RGB image whose multigrid levels (4/3 of 10100² floats) exceed
  // lavapipe's texel buffers (2^27 elements): refused once the header is read, naming the file.
  writeBytes(dir.path("wide.tif"), craftTiff(10100, 10100, 3, 8, false, std::string(64, '\0')));
  const std::vector<std::string> before = dir.entries();
  const std::string out = dir.path("out.png");
  struct Case {
    std::vector<std::string> args;
    std::string mentions;
  };
  const Case cases[] = {
      {{"heights", dir.path("missing.png"), "-o", out}, "missing.png: no such file"},
      {{"heights", dir.path("garbage.png"), "-o", out}, "garbage.png"},
      {{"heights", dir.path("truncated.png"), "-o", out}, "truncated.png"},
      {{"heights", dir.path("grey.png"), "-o", out}, "grey.png: 1 channel, but a normal map has 3"},
      {{"heights", dir.path("photo.png"), "-o", out}, "photo.png: not a normal map"},
      {{"heights", dir.path("nan.exr"), "-o", out}, "nan.exr: value is not a finite number at (7, 5)"},
      {{"heights", dir.path("nan.exr"), "-o", out, "--cpu"}, "nan.exr: value is not a finite number"},
      {{"heights", dir.path("wide.tif"), "-o", out},
       dir.path("wide.tif") + ": image of 10100x10100 texels: its multigrid levels exceed the device's texel buffers "
                              "(134217728 floats); use --cpu"},
      {{"heights", dir.path("flat.png"), "-o", out, "--wrap", "mirror"}, "--wrap"},
      {{"heights", dir.path("flat.png"), "-o", out, "--bits", "12"}, "--bits"},
      {{"heights", dir.path("flat.png"), "-o", out, "--strength", "0"}, "--strength"},
      {{"heights", dir.path("flat.png"), "-o", dir.path("no/such/folder/out.png")}, "no/such/folder"},
      {{"heights", dir.path("flat.png"), "-o", dir.path("out.xyz")}, "out.xyz"},
  };
  for (const Case& c : cases) {
    RunResult r = runVkdemo(c.args);
    std::string what;
    for (const auto& a : c.args) what += a + " ";
    std::printf("%s\n  -> exit %d, stderr: %s", what.c_str(), r.exitCode, r.err.c_str());
    EXPECT_NE(r.exitCode, 0) << what;
    EXPECT_EQ(r.errLines().size(), 1u) << what << "\n" << r.err;
    EXPECT_NE(r.err.find(c.mentions), std::string::npos) << what << ": message should say " << c.mentions;
    EXPECT_EQ(dir.entries(), before) << what << ": an output or temporary file was left behind";
  }
  // The flat map itself is fine: a flat height field, all zeros, relief depth 0.
  RunResult ok = runVkdemo({"heights", dir.path("flat.png"), "-o", out});
  EXPECT_EQ(ok.exitCode, 0) << ok.err;
  EXPECT_NE(ok.out.find("relief depth 0 texels"), std::string::npos) << ok.out;
}
