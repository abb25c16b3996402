#include "core/normalmap_io.h"

#include "core/huge_pages.h"
#include "core/image_io.h"

#include <tbb/parallel_for.h>

#include <cmath>

namespace vkdemo {

GradientField readNormalMapGradients(const std::string& path, float strength, Convention convention,
                                     const DecodeLimits& limits) {
  GradientField g;
  const float greenSign = convention == Convention::DirectX ? -1.0f : 1.0f;
  // Per row: texels far from unit length, and the first of them (−1: none); also the first
  // non-finite one. Rows are decoded in parallel, so each keeps its own.
  std::vector<int> offCount, firstOff, firstNonFinite;
  std::vector<float> firstOffLength;
  int w = 0, h = 0;
  readImageInBands(
      path, limits, 2 * sizeof(float), "normal maps",
      [&](const OIIO::ImageSpec& spec) {
        if (spec.nchannels < 3)
          throw InputError(path + ": " + std::to_string(spec.nchannels) + " channel" + (spec.nchannels == 1 ? "" : "s") +
                           ", but a normal map has 3 (RGB); is it a height image?");
        w = spec.width;
        h = spec.height;
        g = {w, h, largeVector<float>(size_t(w) * size_t(h)), largeVector<float>(size_t(w) * size_t(h))};
        offCount.assign(size_t(h), 0);
        firstOff.assign(size_t(h), -1);
        firstNonFinite.assign(size_t(h), -1);
        firstOffLength.assign(size_t(h), 0.0f);
        return 3;
      },
      [&](int y0, int y1, const float* rows) {
        tbb::parallel_for(y0, y1, [&](int y) {
          const float* c = rows + size_t(y - y0) * size_t(w) * 3;
          for (int x = 0; x < w; ++x, c += 3) {
            size_t i = size_t(y) * size_t(w) + size_t(x);
            if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
              if (firstNonFinite[size_t(y)] < 0) firstNonFinite[size_t(y)] = x;
              g.gx[i] = g.gy[i] = 0;
              continue;
            }
            float nx = 2.0f * c[0] - 1.0f, ny = 2.0f * c[1] - 1.0f, nz = 2.0f * c[2] - 1.0f;
            float length = std::sqrt(nx * nx + ny * ny + nz * nz);
            if (std::abs(length - 1.0f) > kNormalLengthTolerance) {
              if (offCount[size_t(y)]++ == 0) firstOff[size_t(y)] = x, firstOffLength[size_t(y)] = length;
            }
            if (length > 0) nx /= length, ny /= length, nz /= length;
            else nz = 1;
            normalToGradient(nx, greenSign * ny, nz, strength, g.gx[i], g.gy[i]);
          }
        });
        for (int y = y0; y < y1; ++y)
          if (firstNonFinite[size_t(y)] >= 0)
            throw InputError(path + ": value is not a finite number at (" + std::to_string(firstNonFinite[size_t(y)]) +
                             ", " + std::to_string(y) + ")");
      });

  size_t off = 0;
  int offRow = -1;
  for (int y = 0; y < h; ++y) {
    off += size_t(offCount[size_t(y)]);
    if (offRow < 0 && offCount[size_t(y)] > 0) offRow = y;
  }
  if (double(off) > kMaxOffUnitFraction * double(w) * double(h)) {
    char detail[160];
    std::snprintf(detail, sizeof detail,
                  "not a normal map: %.1f%% of texels decode to vectors far from unit length (|2c - 1| = %.2f at "
                  "(%d, %d)); normal maps store c = 0.5 n + 0.5 with |n| = 1",
                  100.0 * double(off) / (double(w) * h), firstOffLength[offRow], firstOff[offRow], offRow);
    throw InputError(path + ": " + detail);
  }
  return g;
}

} // namespace vkdemo
