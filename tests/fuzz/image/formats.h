// A fuzz input is one byte choosing the file's extension (so the format OpenImageIO tries
// first), then the file. Shared by the fuzzer and the seed maker.
#pragma once
#include <cstddef>

namespace vkdemo::fuzz {

inline const char* const kExtensions[] = {"png", "tif", "exr", "jpg", "bmp", "hdr", "tga", "pgm",
                                          "ppm", "gif", "webp", "dpx", "psd", "sgi", "jp2", "img"};
constexpr size_t kExtensionCount = sizeof kExtensions / sizeof kExtensions[0];

} // namespace vkdemo::fuzz
