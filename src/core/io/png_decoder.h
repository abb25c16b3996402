// A fast reader for the PNGs vkdemo's tools pass between them: 8- and 16-bit grey, grey + alpha,
// RGB and RGBA, not interlaced. Intel ISA-L inflates the image data, rows are unfiltered here,
// and samples come out as floats exactly as OpenImageIO gives them (v / (2^bits − 1)). That is
// faster than libpng through OpenImageIO, which unpacks the whole image into a buffer of its own
// before handing over any row (docs/benchmarks.md, "`vkdemo normals` against OpenCV"). Every
// other PNG (palette, 1–4-bit, interlaced, tRNS, sBIT) is left to OpenImageIO.
#pragma once
#include <isa-l/igzip_lib.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vkdemo {

class PngDecoder {
public:
  // The file's bytes, or nullptr when they are not a PNG this decoder takes (or their header
  // chunks are damaged: OpenImageIO then says what is wrong, as for any other file).
  static std::unique_ptr<PngDecoder> open(std::vector<uint8_t> bytes);

  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  int bits() const { return bits_; }

  // The next `rows` rows, the first `channels` samples of each texel, as floats in [0, 1].
  // Throws std::runtime_error saying what is wrong with damaged or missing image data.
  void read(int rows, int channels, float* out);
  // The same as stored: every channel, 8-bit samples as 0..255, 16-bit ones as 0..65535.
  void readIntegers(int rows, uint16_t* out);

private:
  PngDecoder() = default;
  void inflateRows(int rows);
  void unfilterRows(int rows);
  template <typename T, typename Convert> void samples(int rows, int channels, T* out, Convert convert);
  bool nextImageData();
  std::vector<uint8_t> bytes_;
  size_t next_ = 0; // the next chunk after the image data read so far
  bool imageDataEnded_ = false;
  int width_ = 0, height_ = 0, channels_ = 0, bits_ = 0, row_ = 0;
  size_t rowBytes_ = 0; // filter byte + samples
  std::vector<uint8_t> raw_, previous_;
  inflate_state inflate_{};
};

} // namespace vkdemo
