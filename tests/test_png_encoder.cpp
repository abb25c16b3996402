// vkdemo's PNG encoder against two readers: libpng (through OpenImageIO) and a plain zlib
// inflate of the IDAT stream with the chunk CRCs and the stream's Adler-32 checked here, in
// every colour type, both depths, and band splits from one row per band to the default.
#include "core/io/image_io.h"
#include "core/io/output_file.h"
#include "core/io/png_encoder.h"
#include "process_util.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <zlib.h>

#include <cstring>
#include <random>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

uint32_t bigEndian(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

// The file's samples as 16-bit values (8-bit ones widened), decoded without libpng: chunks
// walked and CRC-checked, IDAT inflated by zlib (which checks the Adler-32), rows unfiltered.
std::vector<uint16_t> decodeWithZlib(const std::string& bytes, int& width, int& height, int& channels, int& bits,
                                     size_t& idatChunks) {
  const auto* b = reinterpret_cast<const uint8_t*>(bytes.data());
  EXPECT_EQ(bytes.compare(0, 8, "\x89PNG\r\n\x1a\n"), 0);
  std::string idat;
  idatChunks = 0;
  size_t at = 8;
  bool ended = false;
  while (at + 12 <= bytes.size() && !ended) {
    const uint32_t length = bigEndian(b + at);
    const std::string type = bytes.substr(at + 4, 4);
    EXPECT_LE(at + 12 + length, bytes.size());
    const uint32_t crc = uint32_t(crc32(0, b + at + 4, 4 + length));
    EXPECT_EQ(crc, bigEndian(b + at + 8 + length)) << type << " chunk CRC";
    if (type == "IHDR") {
      width = int(bigEndian(b + at + 8));
      height = int(bigEndian(b + at + 12));
      bits = b[at + 16];
      const int colourType = b[at + 17];
      channels = colourType == 0 ? 1 : colourType == 4 ? 2 : colourType == 2 ? 3 : colourType == 6 ? 4 : 0;
    } else if (type == "IDAT") {
      idat.append(bytes, at + 8, length);
      ++idatChunks;
    } else if (type == "IEND") {
      ended = true;
    }
    at += 12 + length;
  }
  EXPECT_TRUE(ended);
  EXPECT_EQ(at, bytes.size()) << "bytes after IEND";
  const size_t sampleBytes = size_t(bits / 8), rowBytes = 1 + size_t(width) * size_t(channels) * sampleBytes;
  std::vector<uint8_t> raw(rowBytes * size_t(height));
  uLongf rawSize = raw.size();
  EXPECT_EQ(uncompress(raw.data(), &rawSize, reinterpret_cast<const Bytef*>(idat.data()), idat.size()), Z_OK);
  EXPECT_EQ(rawSize, raw.size());
  std::vector<uint16_t> samples;
  std::vector<uint8_t> previous(rowBytes - 1, 0), row(rowBytes - 1);
  for (int y = 0; y < height; ++y) {
    const uint8_t* in = &raw[size_t(y) * rowBytes];
    EXPECT_LE(in[0], 4) << "filter type";
    for (size_t i = 0; i < row.size(); ++i) {
      // The encoder uses "Up" (2); the other types are decoded too, so a change of filter is seen
      // as a different file, not a broken one.
      const int a = i >= size_t(channels) * sampleBytes ? row[i - size_t(channels) * sampleBytes] : 0;
      const int up = previous[i];
      const int c = i >= size_t(channels) * sampleBytes ? previous[i - size_t(channels) * sampleBytes] : 0;
      int predictor = 0;
      switch (in[0]) {
      case 1: predictor = a; break;
      case 2: predictor = up; break;
      case 3: predictor = (a + up) / 2; break;
      case 4: {
        const int p = a + up - c, pa = std::abs(p - a), pb = std::abs(p - up), pc = std::abs(p - c);
        predictor = pa <= pb && pa <= pc ? a : pb <= pc ? up : c;
        break;
      }
      }
      row[i] = uint8_t(in[1 + i] + predictor);
    }
    for (size_t i = 0; i < row.size(); i += sampleBytes)
      samples.push_back(sampleBytes == 2 ? uint16_t(row[i] << 8 | row[i + 1]) : row[i]);
    previous = row;
  }
  return samples;
}

} // namespace

TEST(PngEncoder, EveryColourTypeDepthAndBandSplitReadsBackExactly) {
  TempDir dir;
  std::mt19937 rng(7);
  struct Size {
    int w, h;
  };
  for (Size size : {Size{1, 1}, Size{7, 5}, Size{33, 17}})
    for (int channels = 1; channels <= 4; ++channels)
      for (int bits : {8, 16})
        for (int bandRows : {1, 2, 3, 0}) {
          SCOPED_TRACE(std::to_string(size.w) + "x" + std::to_string(size.h) + ", " + std::to_string(channels) +
                       " channels, " + std::to_string(bits) + " bits, bands of " + std::to_string(bandRows));
          // Smooth ramps with noise: runs for the matcher to find and bytes it cannot predict.
          const int stride = channels + 1; // one extra sample per pixel, which the encoder must skip
          std::vector<uint16_t> wide(size_t(size.w) * size_t(size.h) * size_t(stride));
          for (size_t i = 0; i < wide.size(); ++i)
            wide[i] = uint16_t((i * 37 + rng() % 5) & (bits == 8 ? 0xff : 0xffff));
          std::vector<uint8_t> narrow(wide.begin(), wide.end());
          const void* data = bits == 8 ? static_cast<const void*>(narrow.data()) : wide.data();
          const size_t pixelStride = size_t(stride) * size_t(bits / 8);
          const std::string path = dir.path("e.png");
          {
            PngEncoder encoder(size.w, size.h, channels, bits, bandRows);
            // In two calls, split inside a band: rows may arrive in any grouping.
            const int half = size.h / 2;
            encoder.addRows(0, half, data, pixelStride);
            encoder.addRows(half, size.h, static_cast<const uint8_t*>(data) + size_t(half) * size_t(size.w) * pixelStride,
                            pixelStride);
            OutputFile file(path);
            encoder.finish(file);
            file.commit();
          }
          std::vector<uint16_t> expected;
          for (size_t p = 0; p < size_t(size.w) * size_t(size.h); ++p)
            for (int c = 0; c < channels; ++c) expected.push_back(wide[p * size_t(stride) + size_t(c)]);

          int w = 0, h = 0, nc = 0, b = 0;
          size_t idatChunks = 0;
          EXPECT_EQ(decodeWithZlib(readWhole(path), w, h, nc, b, idatChunks), expected);
          EXPECT_EQ(w, size.w);
          EXPECT_EQ(h, size.h);
          EXPECT_EQ(nc, channels);
          EXPECT_EQ(b, bits);
          const int rowsPerBand = bandRows > 0 ? bandRows : size.h;
          EXPECT_EQ(idatChunks, size_t((size.h + rowsPerBand - 1) / rowsPerBand));

          // As stored: OpenImageIO would otherwise premultiply colour by alpha.
          OIIO::ImageSpec config;
          config.attribute("oiio:UnassociatedAlpha", 1);
          auto in = OIIO::ImageInput::open(path, &config);
          ASSERT_TRUE(in) << OIIO::geterror();
          ASSERT_EQ(in->spec().format, bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16);
          ASSERT_EQ(in->spec().nchannels, channels);
          std::vector<uint16_t> viaLibpng(expected.size());
          ASSERT_TRUE(in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT16, viaLibpng.data())) << in->geterror();
          if (bits == 8)
            for (uint16_t& v : viaLibpng) v = uint16_t(v / 257); // OpenImageIO widens 8-bit samples by 257
          EXPECT_EQ(viaLibpng, expected);
        }
}

TEST(PngEncoder, RowsOutOfOrderOrMissingAreAnError) {
  std::vector<uint8_t> row(4 * 3, 0);
  PngEncoder encoder(4, 3, 3, 8);
  EXPECT_THROW(encoder.addRows(1, 2, row.data(), 3), std::logic_error);
  encoder.addRows(0, 1, row.data(), 3);
  TempDir dir;
  OutputFile file(dir.path("x.png"));
  EXPECT_THROW(encoder.finish(file), std::logic_error); // rows 1 and 2 never came
  EXPECT_THROW(PngEncoder(0, 1, 3, 8), std::invalid_argument);
  EXPECT_THROW(PngEncoder(1, 1, 5, 8), std::invalid_argument);
  EXPECT_THROW(PngEncoder(1, 1, 3, 12), std::invalid_argument);
}

TEST(PngEncoder, TheImageWriterUsesItForPngAndTheBandsCoverALargeImage) {
  // 1100 rows of 1000 RGB16 texels: 6 MB, two default bands. Written through the image writer
  // every command uses, and read back by libpng.
  TempDir dir;
  const int w = 1000, h = 1100;
  std::vector<uint16_t> rgba(size_t(w) * h * 4);
  for (size_t i = 0; i < rgba.size(); ++i) rgba[i] = uint16_t(i * 2654435761u >> 16);
  const std::string path = dir.path("big.png");
  ImageFileWriter writer(path, w, h, 3, OIIO::TypeDesc::UINT16);
  writer.writeRows(0, h, rgba.data(), 8);
  writer.commit();
  int rw = 0, rh = 0, nc = 0, bits = 0;
  size_t chunks = 0;
  std::vector<uint16_t> back = decodeWithZlib(readWhole(path), rw, rh, nc, bits, chunks);
  EXPECT_EQ(chunks, 2u);
  ASSERT_EQ(back.size(), size_t(w) * h * 3);
  size_t wrong = 0;
  for (size_t p = 0; p < size_t(w) * h; ++p)
    for (int c = 0; c < 3; ++c) wrong += back[p * 3 + size_t(c)] != rgba[p * 4 + size_t(c)];
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"big.png"});
}
