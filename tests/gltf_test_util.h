// Writing small glTF files in the tests, independently of vkdemo's own writer: data URIs and
// buffers.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace vkdemo::test {

inline std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = uint32_t(bytes[i]) << 16 | (i + 1 < bytes.size() ? uint32_t(bytes[i + 1]) << 8 : 0) |
                 (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[v & 63] : '=';
  }
  return out;
}

// Appends `values`' bytes to `buf`; returns where they start.
template <typename T> size_t append(std::vector<uint8_t>& buf, const std::vector<T>& values) {
  const size_t at = buf.size();
  buf.resize(at + values.size() * sizeof(T));
  std::memcpy(buf.data() + at, values.data(), values.size() * sizeof(T));
  return at;
}

} // namespace vkdemo::test
