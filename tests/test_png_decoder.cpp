// vkdemo's PNG decoder against OpenImageIO (libpng) as the reference, on files written by libpng
// itself (its adaptive filtering uses all five filter types) and by vkdemo's encoder; the PNGs
// it must leave to OpenImageIO; and damaged image data.
#include "core/maps/height_image.h"
#include "core/io/png_decoder.h"
#include "process_util.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <zlib.h>

#include <cstring>
#include <fstream>
#include <random>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

std::vector<uint8_t> bytesOf(const std::string& path) {
  std::string s = readWhole(path);
  return std::vector<uint8_t>(s.begin(), s.end());
}

// Written by libpng through OpenImageIO (not through vkdemo's writer): smooth ramps, noise and
// flat runs, so that libpng's filter heuristic picks different filters on different rows.
void writeWithLibpng(const std::string& path, int w, int h, int channels, OIIO::TypeDesc format, uint32_t seed) {
  std::mt19937 rng(seed);
  const uint32_t top = format == OIIO::TypeDesc::UINT8 ? 255 : 65535;
  std::vector<uint16_t> v(size_t(w) * size_t(h) * size_t(channels));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c) {
        const size_t i = (size_t(y) * size_t(w) + size_t(x)) * size_t(channels) + size_t(c);
        const uint32_t ramp = uint32_t((x * 977 + y * 131 + c * 4000) % (top + 1));
        v[i] = uint16_t(y % 3 == 0 ? ramp : y % 3 == 1 ? rng() % (top + 1) : (x < w / 2 ? top / 2 : ramp));
      }
  std::vector<uint8_t> narrow(v.begin(), v.end());
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  OIIO::ImageSpec spec(w, h, channels, format);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(format, format == OIIO::TypeDesc::UINT8 ? static_cast<void*>(narrow.data()) : v.data()));
  ASSERT_TRUE(out->close());
}

std::vector<float> readWithOiio(const std::string& path, int& channels) {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  EXPECT_TRUE(in) << OIIO::geterror();
  if (!in) return {};
  channels = in->spec().nchannels;
  std::vector<float> f(size_t(in->spec().width) * size_t(in->spec().height) * size_t(channels));
  EXPECT_TRUE(in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, f.data()));
  return f;
}

// Sets the CRC of the chunk at `at` right again after its bytes were changed.
void fixCrc(std::vector<uint8_t>& b, size_t at) {
  const uint32_t length = uint32_t(b[at]) << 24 | uint32_t(b[at + 1]) << 16 | uint32_t(b[at + 2]) << 8 | b[at + 3];
  const uint32_t crc = uint32_t(crc32(0, &b[at + 4], 4 + length));
  for (int k = 0; k < 4; ++k) b[at + 8 + length + size_t(k)] = uint8_t(crc >> (24 - 8 * k));
}

size_t findChunk(const std::vector<uint8_t>& b, const char* type) {
  for (size_t at = 8; at + 12 <= b.size();) {
    const uint32_t length = uint32_t(b[at]) << 24 | uint32_t(b[at + 1]) << 16 | uint32_t(b[at + 2]) << 8 | b[at + 3];
    if (std::memcmp(&b[at + 4], type, 4) == 0) return at;
    at += 12 + length;
  }
  return std::string::npos;
}

} // namespace

TEST(PngDecoder, MatchesLibpngBitForBitOnEveryColourTypeAndDepth) {
  TempDir dir;
  for (int channels = 1; channels <= 4; ++channels)
    for (OIIO::TypeDesc format : {OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT16})
      for (int writer = 0; writer < 2; ++writer) {
        const bool viaLibpng = writer == 0;
        SCOPED_TRACE(std::to_string(channels) + " channels, " + format.c_str() + (viaLibpng ? ", libpng" : ", vkdemo"));
        const std::string path = dir.path("d.png");
        const int w = 61, h = 47;
        if (viaLibpng) {
          writeWithLibpng(path, w, h, channels, format, uint32_t(channels));
        } else {
          int nc = 0;
          writeWithLibpng(dir.path("src.png"), w, h, channels, format, 99);
          std::vector<float> f = readWithOiio(dir.path("src.png"), nc);
          std::vector<uint16_t> q(f.size());
          const float top = format == OIIO::TypeDesc::UINT8 ? 255.0f : 65535.0f;
          for (size_t i = 0; i < f.size(); ++i) q[i] = uint16_t(std::lround(f[i] * top));
          std::vector<uint8_t> q8(q.begin(), q.end());
          ImageFileWriter out(path, w, h, channels, format);
          out.writeRows(0, h, format == OIIO::TypeDesc::UINT8 ? static_cast<void*>(q8.data()) : q.data(),
                        size_t(channels) * format.size());
          out.commit();
        }
        int nc = 0;
        const std::vector<float> expected = readWithOiio(path, nc);
        ASSERT_EQ(nc, channels);
        auto d = PngDecoder::open(bytesOf(path));
        ASSERT_TRUE(d);
        EXPECT_EQ(d->width(), w);
        EXPECT_EQ(d->height(), h);
        EXPECT_EQ(d->channels(), channels);
        EXPECT_EQ(d->bits(), int(format.size() * 8));
        // In uneven bands, as readImageInBands asks for them.
        std::vector<float> got(expected.size());
        int y = 0;
        for (int rows : {1, 7, 13, 26}) {
          d->read(rows, channels, got.data() + size_t(y) * size_t(w) * size_t(channels));
          y += rows;
        }
        ASSERT_EQ(y, h);
        size_t differ = 0;
        for (size_t i = 0; i < got.size(); ++i) differ += std::memcmp(&got[i], &expected[i], sizeof(float)) != 0;
        EXPECT_EQ(differ, 0u);
        // As stored (what the glTF loader takes): the same samples as integers.
        auto again = PngDecoder::open(bytesOf(path));
        std::vector<uint16_t> integers(expected.size());
        again->readIntegers(h, integers.data());
        const float top = format == OIIO::TypeDesc::UINT8 ? 255.0f : 65535.0f;
        differ = 0;
        for (size_t i = 0; i < integers.size(); ++i) differ += float(integers[i]) * (1.0f / top) != expected[i];
        EXPECT_EQ(differ, 0u);
      }
}

TEST(PngDecoder, ReadsAFewOfTheChannelsAndLeavesUnusualPngsToOpenImageIO) {
  TempDir dir;
  writeWithLibpng(dir.path("rgba.png"), 9, 4, 4, OIIO::TypeDesc::UINT16, 3);
  int nc = 0;
  const std::vector<float> all = readWithOiio(dir.path("rgba.png"), nc);
  auto d = PngDecoder::open(bytesOf(dir.path("rgba.png")));
  ASSERT_TRUE(d);
  std::vector<float> rgb(9 * 4 * 3);
  d->read(4, 3, rgb.data());
  for (size_t t = 0; t < 36; ++t)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(rgb[t * 3 + size_t(c)], all[t * 4 + size_t(c)]) << t;

  std::vector<uint8_t> png = bytesOf(dir.path("rgba.png"));
  // Interlaced (Adam7): the IHDR's last byte.
  std::vector<uint8_t> interlaced = png;
  interlaced[8 + 8 + 12] = 1;
  fixCrc(interlaced, 8);
  EXPECT_FALSE(PngDecoder::open(interlaced));
  // A tRNS chunk (colour key transparency) before the image data.
  writeWithLibpng(dir.path("rgb.png"), 9, 4, 3, OIIO::TypeDesc::UINT8, 3);
  std::vector<uint8_t> rgbPng = bytesOf(dir.path("rgb.png"));
  const size_t idat = findChunk(rgbPng, "IDAT");
  ASSERT_NE(idat, std::string::npos);
  std::vector<uint8_t> trns = {0, 0, 0, 6, 't', 'R', 'N', 'S', 0, 1, 0, 2, 0, 3, 0, 0, 0, 0};
  rgbPng.insert(rgbPng.begin() + std::ptrdiff_t(idat), trns.begin(), trns.end());
  fixCrc(rgbPng, idat);
  EXPECT_FALSE(PngDecoder::open(rgbPng));
  // 4-bit grey, and not a PNG at all.
  std::vector<uint8_t> grey4 = png;
  grey4[8 + 8 + 8] = 4;
  grey4[8 + 8 + 9] = 0;
  fixCrc(grey4, 8);
  EXPECT_FALSE(PngDecoder::open(grey4));
  EXPECT_FALSE(PngDecoder::open(std::vector<uint8_t>(100, 'x')));
  // A damaged IHDR is OpenImageIO's to report.
  std::vector<uint8_t> badHeader = png;
  badHeader[20] ^= 1;
  EXPECT_FALSE(PngDecoder::open(badHeader));
}

TEST(PngDecoder, DamagedImageDataIsAnErrorThatSaysSo) {
  TempDir dir;
  writeWithLibpng(dir.path("g.png"), 64, 32, 1, OIIO::TypeDesc::UINT16, 5);
  const std::vector<uint8_t> png = bytesOf(dir.path("g.png"));
  const size_t idat = findChunk(png, "IDAT");
  ASSERT_NE(idat, std::string::npos);
  const uint32_t length = uint32_t(png[idat]) << 24 | uint32_t(png[idat + 1]) << 16 | uint32_t(png[idat + 2]) << 8 | png[idat + 3];
  auto readAll = [](std::vector<uint8_t> bytes) {
    auto d = PngDecoder::open(std::move(bytes));
    if (!d) return std::string("not taken");
    std::vector<float> f(size_t(d->width()) * size_t(d->height()));
    try {
      d->read(d->height(), 1, f.data());
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("read");
  };
  EXPECT_EQ(readAll(png), "read");
  std::vector<uint8_t> flipped = png;
  flipped[idat + 8 + length / 2] ^= 0x40;
  EXPECT_NE(readAll(flipped).find("CRC is wrong"), std::string::npos);
  // The same damage with a CRC that matches it: the inflater or the Adler-32 catches it.
  fixCrc(flipped, idat);
  const std::string inflated = readAll(flipped);
  EXPECT_TRUE(inflated.find("Adler-32") != std::string::npos || inflated.find("zlib stream") != std::string::npos ||
              inflated.find("filter type") != std::string::npos || inflated.find("rows") != std::string::npos)
      << inflated;
  std::vector<uint8_t> cut(png.begin(), png.begin() + std::ptrdiff_t(idat + 8 + length / 2));
  EXPECT_NE(readAll(cut).find("ends inside its image data"), std::string::npos);
  // The Adler-32 alone wrong (the stream's last 4 bytes).
  std::vector<uint8_t> adler = png;
  adler[idat + 8 + length - 1] ^= 1;
  fixCrc(adler, idat);
  EXPECT_NE(readAll(adler).find("Adler-32"), std::string::npos);

  // Through the reader every command uses: one line naming the file.
  const std::string path = dir.path("cut.png");
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(cut.data()), std::streamsize(cut.size()));
  try {
    readHeightField(path);
    FAIL() << "a cut file was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": truncated or corrupt image data (the file ends inside its image data)"),
              std::string::npos)
        << e.what();
  }
}
