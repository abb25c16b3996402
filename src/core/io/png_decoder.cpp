#include "core/io/png_decoder.h"

#include <tbb/parallel_for.h>
#include <zlib.h>

#include <cstring>
#include <stdexcept>

namespace vkdemo {
namespace {

uint32_t bigEndian(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

// A chunk at `at`: its type and data, if the whole of it (length, type, data, CRC) is there and
// its CRC is right.
struct Chunk {
  char type[5] = {};
  const uint8_t* data = nullptr;
  uint32_t length = 0;
  size_t end = 0; // offset of the next chunk
};
bool chunkAt(const std::vector<uint8_t>& b, size_t at, Chunk& c) {
  if (at + 12 > b.size()) return false;
  c.length = bigEndian(&b[at]);
  if (c.length > b.size() - at - 12) return false;
  std::memcpy(c.type, &b[at + 4], 4);
  c.data = &b[at + 8];
  c.end = at + 12 + c.length;
  return uint32_t(crc32(0, &b[at + 4], 4 + c.length)) == bigEndian(&b[at + 8 + c.length]);
}

// One isal_inflate call, its failures as errors that say what is wrong with the file.
void inflateChecked(inflate_state& state) {
  const int r = isal_inflate(&state);
  if (r == ISAL_INCORRECT_CHECKSUM) throw std::runtime_error("its image data fails the Adler-32 check (the file is damaged)");
  if (r == ISAL_NEED_DICT) throw std::runtime_error("its image data asks for a preset dictionary, which PNG does not allow");
  if (r < 0) throw std::runtime_error("its image data is not a valid zlib stream (inflate error " + std::to_string(r) + ")");
}

} // namespace

std::unique_ptr<PngDecoder> PngDecoder::open(std::vector<uint8_t> bytes) {
  static const uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 8 || std::memcmp(bytes.data(), signature, 8) != 0) return nullptr;
  Chunk c;
  if (!chunkAt(bytes, 8, c) || std::strcmp(c.type, "IHDR") != 0 || c.length != 13) return nullptr;
  std::unique_ptr<PngDecoder> d(new PngDecoder());
  const uint32_t w = bigEndian(c.data), h = bigEndian(c.data + 4);
  const int bits = c.data[8], colourType = c.data[9];
  const bool standard = c.data[10] == 0 && c.data[11] == 0 && c.data[12] == 0; // deflate, filter set 0, no interlace
  const int channels = colourType == 0 ? 1 : colourType == 4 ? 2 : colourType == 2 ? 3 : colourType == 6 ? 4 : 0;
  if (w == 0 || h == 0 || w > 0x7fffffffu || h > 0x7fffffffu || (bits != 8 && bits != 16) || channels == 0 || !standard)
    return nullptr;
  // Chunks before the image data: any that changes what the samples mean goes to OpenImageIO.
  // The image data's own chunks are checked as they are read, so that damage there is reported
  // as such.
  size_t at = c.end;
  for (;;) {
    if (at + 8 <= bytes.size() && std::memcmp(&bytes[at + 4], "IDAT", 4) == 0) break;
    if (!chunkAt(bytes, at, c)) return nullptr;
    if (!std::strcmp(c.type, "tRNS") || !std::strcmp(c.type, "sBIT") || !std::strcmp(c.type, "PLTE") ||
        !std::strcmp(c.type, "IEND"))
      return nullptr;
    at = c.end;
  }
  d->width_ = int(w);
  d->height_ = int(h);
  d->bits_ = bits;
  d->channels_ = channels;
  d->rowBytes_ = 1 + size_t(w) * size_t(channels) * size_t(bits / 8);
  d->bytes_ = std::move(bytes);
  d->next_ = at; // the first IDAT, read by nextImageData()
  isal_inflate_init(&d->inflate_);
  d->inflate_.crc_flag = ISAL_ZLIB; // the zlib header is parsed and the Adler-32 checked
  return d; // nothing the size of a row is allocated before the caller has checked the size
}

// Hands the next IDAT chunk's data to the inflater; false when the image data has ended.
bool PngDecoder::nextImageData() {
  Chunk c;
  if (!chunkAt(bytes_, next_, c)) {
    if (next_ + 12 > bytes_.size() || bigEndian(&bytes_[next_]) > bytes_.size() - next_ - 12)
      throw std::runtime_error("the file ends inside its image data");
    throw std::runtime_error("a chunk's CRC is wrong (the file is damaged)");
  }
  if (std::strcmp(c.type, "IDAT") != 0) return false;
  inflate_.next_in = const_cast<uint8_t*>(c.data);
  inflate_.avail_in = c.length;
  next_ = c.end;
  return true;
}

void PngDecoder::inflateRows(int rows) {
  raw_.resize(size_t(rows) * rowBytes_);
  inflate_.next_out = raw_.data();
  inflate_.avail_out = uint32_t(raw_.size());
  auto rowsDone = [&] { return std::to_string(row_ + (raw_.size() - inflate_.avail_out) / rowBytes_); };
  while (inflate_.avail_out > 0) {
    if (inflate_.block_state == ISAL_BLOCK_FINISH)
      throw std::runtime_error("its image data holds " + rowsDone() + " of " + std::to_string(height_) + " rows");
    if (inflate_.avail_in == 0 && !imageDataEnded_) imageDataEnded_ = !nextImageData();
    // Called even with no input left: the inflater may still hold decoded bytes of its own.
    const uint32_t before = inflate_.avail_out;
    inflateChecked(inflate_);
    if (inflate_.avail_out == before && inflate_.avail_in == 0 && imageDataEnded_)
      throw std::runtime_error("its image data ends after " + rowsDone() + " of " + std::to_string(height_) + " rows");
  }
}

void PngDecoder::unfilterRows(int rows) {
  if (rows < 0 || row_ + rows > height_) throw std::logic_error("PngDecoder: rows " + std::to_string(row_) + " + " + std::to_string(rows));
  if (rows == 0) return;
  if (previous_.empty()) previous_.assign(rowBytes_, 0);
  // Inflating a band at a time (not a row) keeps ISA-L in its fast loop.
  inflateRows(rows);
  const size_t bpp = size_t(channels_) * size_t(bits_ / 8), n = rowBytes_ - 1;
  for (int y = 0; y < rows; ++y) {
    uint8_t* row = &raw_[size_t(y) * rowBytes_];
    const uint8_t* up = y == 0 ? previous_.data() + 1 : row - rowBytes_ + 1;
    uint8_t* cur = row + 1;
    switch (row[0]) {
    case 0: break;
    case 1:
      for (size_t i = bpp; i < n; ++i) cur[i] = uint8_t(cur[i] + cur[i - bpp]);
      break;
    case 2:
      for (size_t i = 0; i < n; ++i) cur[i] = uint8_t(cur[i] + up[i]);
      break;
    case 3:
      for (size_t i = 0; i < n; ++i) cur[i] = uint8_t(cur[i] + ((i >= bpp ? cur[i - bpp] : 0) + up[i]) / 2);
      break;
    case 4:
      for (size_t i = 0; i < n; ++i) {
        const int a = i >= bpp ? cur[i - bpp] : 0, b = up[i], c = i >= bpp ? up[i - bpp] : 0;
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        cur[i] = uint8_t(cur[i] + (pa <= pb && pa <= pc ? a : pb <= pc ? b : c));
      }
      break;
    default:
      throw std::runtime_error("row " + std::to_string(row_ + y) + " has filter type " + std::to_string(row[0]) +
                               " (PNG has 0 to 4; the file is damaged)");
    }
  }
  std::memcpy(previous_.data(), &raw_[size_t(rows - 1) * rowBytes_], rowBytes_);
  row_ += rows;
  if (row_ == height_) {
    // The stream's end, so that its Adler-32 is checked (data past the last row is ignored, as
    // libpng ignores it).
    uint8_t spare[256];
    while (inflate_.block_state != ISAL_BLOCK_FINISH) {
      if (inflate_.avail_in == 0 && !imageDataEnded_) imageDataEnded_ = !nextImageData();
      inflate_.next_out = spare;
      inflate_.avail_out = sizeof spare;
      inflateChecked(inflate_);
      if (inflate_.avail_out == sizeof spare && inflate_.avail_in == 0 && imageDataEnded_) break;
    }
  }
}

template <typename T, typename Convert>
void PngDecoder::samples(int rows, int channels, T* out, Convert convert) {
  if (channels < 1 || channels > channels_) throw std::logic_error("PngDecoder: " + std::to_string(channels) + " channels");
  unfilterRows(rows);
  const size_t sampleBytes = size_t(bits_ / 8), bpp = size_t(channels_) * sampleBytes;
  // Rows on every core: unlike inflating and unfiltering, converting a row needs no other.
  tbb::parallel_for(0, rows, [&](int y) {
    const uint8_t* cur = &raw_[size_t(y) * rowBytes_ + 1];
    T* o = out + size_t(y) * size_t(width_) * size_t(channels);
    for (int x = 0; x < width_; ++x) {
      const uint8_t* s = cur + size_t(x) * bpp;
      for (int k = 0; k < channels; ++k)
        o[size_t(x) * size_t(channels) + size_t(k)] =
            convert(sampleBytes == 2 ? uint32_t(s[2 * k]) << 8 | s[2 * k + 1] : uint32_t(s[k]));
    }
  });
}

void PngDecoder::read(int rows, int channels, float* out) {
  // OpenImageIO converts integers to float by multiplying by the reciprocal of the largest value.
  const float scale = 1.0f / float((1u << bits_) - 1u);
  samples(rows, channels, out, [scale](uint32_t v) { return float(v) * scale; });
}

void PngDecoder::readIntegers(int rows, uint16_t* out) {
  samples(rows, channels_, out, [](uint32_t v) { return uint16_t(v); });
}

} // namespace vkdemo
