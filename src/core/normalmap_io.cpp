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
        // |n| is checked on |n|², and the gradient needs no normalised vector: for n_z/|n| above
        // kMinNormalZ, −(n_x/|n|) / (S n_z/|n|) = −n_x / (S n_z), so one division a texel and a
        // square root only at the horizon (the loop the compiler vectorises).
        constexpr float lo = (1.0f - kNormalLengthTolerance) * (1.0f - kNormalLengthTolerance);
        constexpr float hi = (1.0f + kNormalLengthTolerance) * (1.0f + kNormalLengthTolerance);
        constexpr float minZ2 = kMinNormalZ * kMinNormalZ;
        const float s = strength, sy = greenSign;
        tbb::parallel_for(y0, y1, [&](int y) {
          const float* c = rows + size_t(y - y0) * size_t(w) * 3;
          float* gx = g.gx.data() + size_t(y) * size_t(w);
          float* gy = g.gy.data() + size_t(y) * size_t(w);
          int off = 0, bad = 0;
          for (int x = 0; x < w; ++x) {
            const float nx = 2.0f * c[3 * x] - 1.0f, ny = 2.0f * c[3 * x + 1] - 1.0f, nz = 2.0f * c[3 * x + 2] - 1.0f;
            const float l2 = nx * nx + ny * ny + nz * nz;
            bad += !(std::isfinite(nx) && std::isfinite(ny) && std::isfinite(nz));
            off += l2 < lo || l2 > hi;
            // A zero vector is flat (its n_x = n_y = 0 give 0 over any non-zero denominator).
            const float z = nz > 0.0f && nz * nz > minZ2 * l2 ? nz : l2 > 0.0f ? kMinNormalZ * std::sqrt(l2) : 1.0f;
            const float k = -1.0f / (s * z);
            gx[x] = nx * k;
            gy[x] = sy * ny * k;
          }
          if (bad > 0)
            for (int x = 0; x < w; ++x)
              if (!(std::isfinite(c[3 * x]) && std::isfinite(c[3 * x + 1]) && std::isfinite(c[3 * x + 2]))) {
                firstNonFinite[size_t(y)] = x;
                break;
              }
          if (off > 0) {
            offCount[size_t(y)] = off;
            for (int x = 0; x < w; ++x) {
              const float nx = 2.0f * c[3 * x] - 1.0f, ny = 2.0f * c[3 * x + 1] - 1.0f, nz = 2.0f * c[3 * x + 2] - 1.0f;
              const float l2 = nx * nx + ny * ny + nz * nz;
              if (l2 < lo || l2 > hi) {
                firstOff[size_t(y)] = x;
                firstOffLength[size_t(y)] = std::sqrt(l2);
                break;
              }
            }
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
