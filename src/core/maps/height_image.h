// Height images: any image OpenImageIO reads, as the height field SPEC.md §1 describes.
#pragma once
#include "core/io/image_io.h"
#include "core/maps/heightfield.h"

#include <string>

namespace vkdemo {

enum class Channel { Luma, R, G, B, A };

// Any format OpenImageIO reads, from a regular file. Grey images are heights directly; colour
// images by Rec. 709 luminance of the stored values, or one chosen channel. Keeps 16-bit and
// float precision. Throws InputError naming the file and the problem.
HeightField readHeightField(const std::string& path, Channel channel = Channel::Luma, const DecodeLimits& limits = {});

// readHeightField with what the decoding libraries print folded into the one error line (libpng
// prints its own "libpng error: ..." before a read fails). Should the process die while stderr
// is held (an abort, a sanitizer report), what was held is passed on to the real stderr.
HeightField readHeightFieldOneLine(const std::string& path, Channel channel = Channel::Luma,
                                   const DecodeLimits& limits = {});

} // namespace vkdemo
