// Tiny image files written byte by byte, for headers no image library would write: absurd
// declared sizes, hundreds of channels. Shared by the fault tests and the fuzz corpus.
#pragma once
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace vkdemo::test {

inline void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

// A little-endian baseline TIFF: one strip, uncompressed, grey (MinIsBlack), `samples` channels
// of `bits` bits (SampleFormat 3, IEEE float, when `floating`), followed by `data`.
inline std::string craftTiff(uint32_t width, uint32_t height, uint16_t samples, uint16_t bits, bool floating,
                             const std::string& data) {
  struct Entry {
    uint16_t tag, type;
    uint32_t count, value;
  };
  std::string perSample; // BitsPerSample / SampleFormat arrays, stored after the directory
  auto shorts = [&](uint16_t v) {
    std::string s;
    for (uint16_t i = 0; i < samples; ++i) s += std::string{char(v & 0xff), char(v >> 8)};
    return s;
  };
  const uint16_t SHORT = 3, LONG = 4;
  std::vector<Entry> entries = {{256, LONG, 1, width}, {257, LONG, 1, height}, {258, SHORT, samples, bits},
                                {259, SHORT, 1, 1},    {262, SHORT, 1, 1},      {273, LONG, 1, 0},
                                {277, SHORT, 1, samples}, {278, LONG, 1, height}, {279, LONG, 1, uint32_t(data.size())},
                                {284, SHORT, 1, 1}};
  if (floating) entries.push_back({339, SHORT, samples, 3});
  const uint32_t ifdSize = 2 + 12 * uint32_t(entries.size()) + 4;
  uint32_t extra = 8 + ifdSize; // where the next out-of-line array goes
  std::string arrays;
  for (Entry& e : entries) {
    if ((e.tag == 258 || e.tag == 339) && samples > 2) {
      uint16_t v = uint16_t(e.value);
      e.value = extra + uint32_t(arrays.size());
      arrays += shorts(v);
    }
  }
  const uint32_t dataAt = extra + uint32_t(arrays.size());
  std::string out = "II";
  auto u16 = [&](uint16_t v) { out += std::string{char(v & 0xff), char(v >> 8)}; };
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) out += char((v >> (8 * i)) & 0xff);
  };
  u16(42);
  u32(8);
  u16(uint16_t(entries.size()));
  for (const Entry& e : entries) {
    u16(e.tag);
    u16(e.type);
    u32(e.count);
    uint32_t v = e.tag == 273 ? dataAt : e.value;
    if (e.type == SHORT && e.count <= 2) { // stored in the entry itself
      u16(uint16_t(v));
      u16(e.count == 2 ? uint16_t(v) : 0);
    } else {
      u32(v);
    }
  }
  u32(0);
  return out + arrays + data;
}

inline uint32_t crc32(const std::string& bytes) {
  uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

// A PNG of a header and no pixels: IHDR declaring width x height, 8-bit grey, an IDAT holding
// an empty zlib stream, IEND.
inline std::string craftPngHeader(uint32_t width, uint32_t height) {
  auto be32 = [](uint32_t v) {
    return std::string{char(v >> 24), char((v >> 16) & 0xff), char((v >> 8) & 0xff), char(v & 0xff)};
  };
  auto chunk = [&](const std::string& type, const std::string& data) {
    return be32(uint32_t(data.size())) + type + data + be32(crc32(type + data));
  };
  std::string ihdr = be32(width) + be32(height) + std::string{8, 0, 0, 0, 0};
  const std::string emptyZlib("\x78\x9c\x03\x00\x00\x00\x00\x01", 8);
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", emptyZlib) + chunk("IEND", "");
}

} // namespace vkdemo::test
