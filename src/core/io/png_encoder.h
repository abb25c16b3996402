// A fast PNG encoder for vkdemo's 8- and 16-bit outputs. Rows are filtered (PNG filter "Up")
// and deflated in bands, all bands at once on every core, with Intel ISA-L at its level 2: faster
// than zlib at level 1, and the files are smaller (docs/benchmarks.md, "`vkdemo normals` against
// OpenCV").
// Each band is an independent piece of one zlib stream (byte-aligned by a full flush, so the
// next band starts a new deflate block with no history), so any PNG reader reads the result.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace vkdemo {

class OutputFile;

class PngEncoder {
public:
  // channels 1–4 (grey, grey + alpha, RGB, RGBA), bits 8 or 16. `bandRows` 0 picks bands of
  // about 4 MiB of image data; tests pass small values to cover many bands.
  PngEncoder(int width, int height, int channels, int bits, int bandRows = 0);
  ~PngEncoder();
  PngEncoder(const PngEncoder&) = delete;
  PngEncoder& operator=(const PngEncoder&) = delete;

  // Rows [y0, y1), in order: the first `channels` values of each pixel, `pixelStride` bytes
  // apart, 8- or 16-bit (native byte order) as `bits` says. A band is compressed as soon as
  // it is full, while later rows arrive.
  void addRows(int y0, int y1, const void* data, size_t pixelStride);
  // Waits for every band and writes the whole file into `file` from offset 0.
  void finish(OutputFile& file);

  int rowsPerBand() const { return bandRows_; }

private:
  struct Band;
  void startBand(int index);
  int width_, height_, channels_, bits_, bandRows_;
  size_t rowBytes_; // filtered row: filter byte + pixels
  int nextRow_ = 0;
  std::vector<std::unique_ptr<Band>> bands_;
  struct Tasks;
  std::unique_ptr<Tasks> tasks_;
};

} // namespace vkdemo
