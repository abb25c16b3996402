#include "core/io/png_encoder.h"

#include "core/io/output_file.h"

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
  std::vector<uint8_t> raw;        // the band's rows as given (native byte order, no padding); freed once compressed
  std::vector<uint8_t> above;      // the row before the band, the same way (empty for the first band: zeros)
  std::vector<uint8_t> compressed; // raw deflate blocks, byte-aligned at the end
  uint32_t adler = 1;              // Adler-32 of the filtered rows, for the zlib trailer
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
  // Only a copy here, on the caller's thread: filtering and compression run in the band's task.
  const size_t pixelBytes = size_t(channels_) * size_t(bits_ / 8), packed = rowBytes_ - 1;
  for (int y = y0; y < y1; ++y) {
    const uint8_t* src = static_cast<const uint8_t*>(data) + size_t(y - y0) * size_t(width_) * pixelStride;
    Band& band = *bands_[size_t(y / bandRows_)];
    const size_t at = band.raw.size();
    if (at == 0) band.raw.reserve(packed * size_t(band.rows));
    band.raw.resize(at + packed);
    uint8_t* out = &band.raw[at];
    if (pixelStride == pixelBytes) std::memcpy(out, src, packed);
    else
      for (int x = 0; x < width_; ++x) std::memcpy(out + size_t(x) * pixelBytes, src + size_t(x) * pixelStride, pixelBytes);
    nextRow_ = y + 1;
    if (band.raw.size() == packed * size_t(band.rows)) {
      if (!band.last) bands_[size_t(y / bandRows_) + 1]->above.assign(out, out + packed);
      startBand(y / bandRows_);
    }
  }
}

void PngEncoder::startBand(int index) {
  Band* band = bands_[size_t(index)].get();
  const size_t packed = rowBytes_ - 1;
  const bool wide = bits_ == 16;
  tasks_->group.run([band, packed, wide] {
    // PNG stores 16-bit samples big-endian; then "Up": each byte minus the one above it. On
    // normal maps Up compresses as well as Paeth and better than Sub, at a fraction of Paeth's
    // cost (docs/benchmarks.md, "`vkdemo normals` against OpenCV").
    auto bigEndian = [&](const uint8_t* in, uint8_t* out) {
      if (!wide) return std::memcpy(out, in, packed), void();
      for (size_t i = 0; i < packed; i += 2) out[i] = in[i + 1], out[i + 1] = in[i];
    };
    std::vector<uint8_t> filtered(size_t(band->rows) * (packed + 1));
    std::vector<uint8_t> previous(packed, 0), row(packed);
    if (!band->above.empty()) bigEndian(band->above.data(), previous.data());
    for (int y = 0; y < band->rows; ++y) {
      bigEndian(&band->raw[size_t(y) * packed], row.data());
      uint8_t* out = &filtered[size_t(y) * (packed + 1)];
      out[0] = kFilterUp;
      for (size_t i = 0; i < packed; ++i) out[1 + i] = uint8_t(row[i] - previous[i]);
      previous.swap(row);
    }
    std::vector<uint8_t>().swap(band->raw);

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
    band->compressed.resize(filtered.size() + filtered.size() / 8192 + 1024);
    z.next_in = filtered.data();
    z.avail_in = uint32_t(filtered.size());
    z.next_out = band->compressed.data();
    z.avail_out = uint32_t(band->compressed.size());
    if (int r = isal_deflate_stateless(&z); r != COMP_OK)
      throw std::runtime_error("PNG compression failed (ISA-L error " + std::to_string(r) + ")");
    band->compressed.resize(z.total_out);
    band->adler = isal_adler32(1, filtered.data(), filtered.size());
    band->filteredSize = filtered.size();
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
