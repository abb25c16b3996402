#include "core/maps/height_image.h"

#include "core/io/huge_pages.h"

#include <cmath>

namespace vkdemo {

HeightField readHeightField(const std::string& path, Channel channel, const DecodeLimits& limits) {
  HeightField field;
  int nc = 0, pick = -1; // a single channel, or -1 for luminance
  readImageInBands(
      path, limits, sizeof(float), "height fields",
      [&](const OIIO::ImageSpec& spec) {
        field.width = spec.width;
        field.height = spec.height;
        field.sourceBits = spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF ||
                                   spec.format.basetype == OIIO::TypeDesc::DOUBLE
                               ? 32
                               : static_cast<int>(spec.format.size() * 8);
        nc = spec.nchannels;
        int alpha = spec.alpha_channel >= 0 ? spec.alpha_channel : (nc == 2 || nc == 4 ? nc - 1 : -1);
        int colour = (alpha >= 0 ? nc - 1 : nc); // channels that carry colour or grey
        switch (channel) {
        case Channel::Luma: pick = colour >= 3 ? -1 : 0; break;
        case Channel::R: pick = 0; break;
        case Channel::G:
        case Channel::B:
          if (colour < 3) pick = 0; // a grey image's one channel is every colour channel
          else pick = channel == Channel::G ? 1 : 2;
          break;
        case Channel::A:
          if (alpha < 0) throw InputError(path + ": --channel a, but the image has no alpha channel");
          pick = alpha;
          break;
        }
        field.h = largeVector<float>(size_t(spec.width) * size_t(spec.height));
        return nc;
      },
      [&](int y0, int y1, const float* rows) {
        const size_t width = size_t(field.width);
        float* dst = field.h.data() + size_t(y0) * width;
        const size_t count = size_t(y1 - y0) * width;
        for (size_t i = 0; i < count; ++i) {
          const float* p = &rows[i * size_t(nc)];
          dst[i] = pick >= 0 ? p[pick] : 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
          // A NaN or infinite height has no gradient: it would turn its neighbours' normals into NaN,
          // which no encoding can store (the float-to-integer conversion of NaN is undefined).
          if (!std::isfinite(dst[i]))
            throw InputError(path + ": height is not a finite number at (" + std::to_string(i % width) + ", " +
                             std::to_string(size_t(y0) + i / width) + ")");
        }
      });
  return field;
}

HeightField readHeightFieldOneLine(const std::string& path, Channel channel, const DecodeLimits& limits) {
  return foldingLibraryStderr([&] { return readHeightField(path, channel, limits); });
}

} // namespace vkdemo
