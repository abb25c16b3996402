#include "core/png_encoder.h"

#include "core/output_file.h"

#include <isa-l/igzip_lib.h>
#include <tbb/task_group.h>
#include <zlib.h>

#include <cstring>
#include <stdexcept>
#include <string>

namespace vkdemo {
namespace {

constexpr size_t kBandBytes = size_t(4) << 20;
constexpr uint8_t kFilterUp = 2;
constexpr uint8_t kZlibHeader[2] = {0x78, 0x01}; // deflate, 32 KiB window, "fastest" level hint

void putBigEndian(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v >> 24);
  p[1] = uint8_t(v >> 16);
  p[2] = uint8_t(v >> 8);
  p[3] = uint8_t(v);
}

} // namespace

struct PngEncoder::Band {
  int rows = 0;
  bool last = false;
  std::vector<uint8_t> filtered;   // filter byte + row, for each row; freed once compressed
  std::vector<uint8_t> compressed; // raw deflate blocks, byte-aligned at the end
  uint32_t adler = 1;              // Adler-32 of `filtered`, for the zlib trailer
  size_t filteredSize = 0;
};

struct PngEncoder::Tasks {
  tbb::task_group group;
};

PngEncoder::PngEncoder(int width, int height, int channels, int bits, int bandRows)
    : width_(width), height_(height), channels_(channels), bits_(bits), tasks_(std::make_unique<Tasks>()) {
  if (width < 1 || height < 1 || channels < 1 || channels > 4 || (bits != 8 && bits != 16))
    throw std::invalid_argument("PngEncoder: " + std::to_string(width) + "x" + std::to_string(height) + ", " +
                                std::to_string(channels) + " channels of " + std::to_string(bits) + " bits");
  rowBytes_ = 1 + size_t(width) * size_t(channels) * size_t(bits / 8);
  bandRows_ = bandRows > 0 ? bandRows : int(std::max<size_t>(1, kBandBytes / rowBytes_));
  previousRow_.assign(rowBytes_ - 1, 0);
  const int count = (height + bandRows_ - 1) / bandRows_;
  for (int i = 0; i < count; ++i) {
    auto band = std::make_unique<Band>();
    band->rows = std::min(bandRows_, height - i * bandRows_);
    band->last = i + 1 == count;
    bands_.push_back(std::move(band));
  }
}

PngEncoder::~PngEncoder() {
  // Tasks hold pointers into the bands: they must end before the bands go.
  try {
    tasks_->group.wait();
  } catch (...) {
  }
}

void PngEncoder::addRows(int y0, int y1, const void* data, size_t pixelStride) {
  if (y0 != nextRow_ || y1 < y0 || y1 > height_)
    throw std::logic_error("PngEncoder: rows " + std::to_string(y0) + " to " + std::to_string(y1) + " out of order");
  const size_t samples = size_t(width_) * size_t(channels_);
  std::vector<uint8_t> row(rowBytes_ - 1);
  for (int y = y0; y < y1; ++y) {
    const uint8_t* src = static_cast<const uint8_t*>(data) + size_t(y - y0) * size_t(width_) * pixelStride;
    // PNG stores 16-bit samples big-endian.
    if (bits_ == 8) {
      for (int x = 0; x < width_; ++x)
        std::memcpy(&row[size_t(x) * size_t(channels_)], src + size_t(x) * pixelStride, size_t(channels_));
    } else {
      for (int x = 0; x < width_; ++x)
        for (int c = 0; c < channels_; ++c) {
          uint16_t v;
          std::memcpy(&v, src + size_t(x) * pixelStride + size_t(c) * 2, 2);
          uint8_t* out = &row[(size_t(x) * size_t(channels_) + size_t(c)) * 2];
          out[0] = uint8_t(v >> 8);
          out[1] = uint8_t(v);
        }
    }
    // "Up": each byte minus the one above it. On a 4096² 16-bit normal map it compresses as well
    // as Paeth (49.5 against 49.8 MB) and better than Sub (54.7 MB), at a fraction of Paeth's cost.
    Band& band = *bands_[size_t(y / bandRows_)];
    const size_t at = band.filtered.size();
    if (at == 0) band.filtered.reserve(rowBytes_ * size_t(band.rows));
    band.filtered.resize(at + rowBytes_);
    uint8_t* out = &band.filtered[at];
    out[0] = kFilterUp;
    for (size_t i = 0; i < samples * size_t(bits_ / 8); ++i) out[1 + i] = uint8_t(row[i] - previousRow_[i]);
    previousRow_.swap(row);
    nextRow_ = y + 1;
    if (band.filtered.size() == rowBytes_ * size_t(band.rows)) startBand(y / bandRows_);
  }
}

void PngEncoder::startBand(int index) {
  Band* band = bands_[size_t(index)].get();
  tasks_->group.run([band] {
    std::vector<uint8_t> levelBuffer(ISAL_DEF_LVL2_DEFAULT);
    isal_zstream z;
    isal_deflate_stateless_init(&z);
    z.level = 2;
    z.level_buf = levelBuffer.data();
    z.level_buf_size = uint32_t(levelBuffer.size());
    z.gzip_flag = IGZIP_DEFLATE;
    // Every band but the last ends on a byte boundary with no final block, so the next band's
    // blocks follow it in the same stream.
    z.end_of_stream = band->last ? 1 : 0;
    z.flush = band->last ? NO_FLUSH : FULL_FLUSH;
    // Stored blocks bound the expansion: 5 bytes per 64 KiB, plus the flush marker.
    band->compressed.resize(band->filtered.size() + band->filtered.size() / 8192 + 1024);
    z.next_in = band->filtered.data();
    z.avail_in = uint32_t(band->filtered.size());
    z.next_out = band->compressed.data();
    z.avail_out = uint32_t(band->compressed.size());
    if (int r = isal_deflate_stateless(&z); r != COMP_OK)
      throw std::runtime_error("PNG compression failed (ISA-L error " + std::to_string(r) + ")");
    band->compressed.resize(z.total_out);
    band->adler = isal_adler32(1, band->filtered.data(), band->filtered.size());
    band->filteredSize = band->filtered.size();
    std::vector<uint8_t>().swap(band->filtered);
  });
}

void PngEncoder::finish(OutputFile& file) {
  if (nextRow_ != height_)
    throw std::logic_error("PngEncoder: " + std::to_string(nextRow_) + " of " + std::to_string(height_) + " rows given");
  tasks_->group.wait();

  int64_t offset = 0;
  auto put = [&](const void* data, size_t size) {
    file.pwrite(data, size, offset);
    offset += int64_t(size);
  };
  // One chunk: length, type, data (in up to three pieces), CRC-32 of type and data.
  auto chunk = [&](const char* type, const uint8_t* a, size_t na, const uint8_t* b = nullptr, size_t nb = 0,
                   const uint8_t* c = nullptr, size_t nc = 0) {
    uint8_t head[8];
    putBigEndian(head, uint32_t(na + nb + nc));
    std::memcpy(head + 4, type, 4);
    uLong crc = crc32(0, head + 4, 4);
    // (zlib's crc32 of a null buffer is its initial value, not a no-op: hence the tests on sizes.)
    if (na) crc = crc32_z(crc, a, na);
    if (nb) crc = crc32_z(crc, b, nb);
    if (nc) crc = crc32_z(crc, c, nc);
    uint8_t tail[4];
    putBigEndian(tail, uint32_t(crc));
    put(head, 8);
    if (na) put(a, na);
    if (nb) put(b, nb);
    if (nc) put(c, nc);
    put(tail, 4);
  };

  static const uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  put(signature, 8);
  static const uint8_t colourType[5] = {0, 0, 4, 2, 6}; // by channel count: grey, grey + alpha, RGB, RGBA
  uint8_t ihdr[13];
  putBigEndian(ihdr, uint32_t(width_));
  putBigEndian(ihdr + 4, uint32_t(height_));
  ihdr[8] = uint8_t(bits_);
  ihdr[9] = colourType[channels_];
  ihdr[10] = ihdr[11] = ihdr[12] = 0; // deflate, adaptive filtering per row, no interlace
  chunk("IHDR", ihdr, sizeof ihdr);

  uLong adler = 1;
  for (const auto& band : bands_) adler = adler32_combine(adler, band->adler, z_off_t(band->filteredSize));
  uint8_t trailer[4];
  putBigEndian(trailer, uint32_t(adler));
  for (size_t i = 0; i < bands_.size(); ++i) {
    const Band& band = *bands_[i];
    const bool first = i == 0;
    chunk("IDAT", first ? kZlibHeader : band.compressed.data(), first ? 2 : band.compressed.size(),
          first ? band.compressed.data() : (band.last ? trailer : nullptr),
          first ? band.compressed.size() : (band.last ? 4 : 0), first && band.last ? trailer : nullptr,
          first && band.last ? 4 : 0);
  }
  chunk("IEND", nullptr, 0);
}

} // namespace vkdemo
