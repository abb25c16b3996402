#include "core/maps/normalmap_io.h"

#include "core/io/huge_pages.h"
#include "core/io/image_io.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <functional>
#include <utility>

namespace vkdemo {

namespace {

// One row of c in [0, 1]³ (3 floats a texel) into gradients, and what is wrong with it.
struct NormalRowDecode {
  int offUnit = 0;            // texels far from unit length
  int firstOff = -1;          // the first of them
  float firstOffLength = 0.0f;
  int firstNonFinite = -1;
};
NormalRowDecode decodeNormalRowImpl(const float* c, int w, float strength, float greenSign, float* gx, float* gy) {
  // |n| is checked on |n|², and the gradient needs no normalised vector: for n_z/|n| above
  // kMinNormalZ, −(n_x/|n|) / (S n_z/|n|) = −n_x / (S n_z), so one division a texel and a
  // square root only at the horizon (the loop the compiler vectorises).
  constexpr float lo = (1.0f - kNormalLengthTolerance) * (1.0f - kNormalLengthTolerance);
  constexpr float hi = (1.0f + kNormalLengthTolerance) * (1.0f + kNormalLengthTolerance);
  constexpr float minZ2 = kMinNormalZ * kMinNormalZ;
  const float s = strength, sy = greenSign;
  NormalRowDecode row;
  int off = 0, bad = 0;
  for (int x = 0; x < w; ++x) {
    const float nx = 2.0f * c[3 * x] - 1.0f, ny = 2.0f * c[3 * x + 1] - 1.0f, nz = 2.0f * c[3 * x + 2] - 1.0f;
    const float l2 = nx * nx + ny * ny + nz * nz;
    // Counts by comparisons (|v| ≤ FLT_MAX is false for ±inf and NaN), not branches.
    bad += int(!(std::fabs(nx) <= FLT_MAX)) | int(!(std::fabs(ny) <= FLT_MAX)) | int(!(std::fabs(nz) <= FLT_MAX));
    off += int(l2 < lo) | int(l2 > hi);
    // A zero vector is flat (its n_x = n_y = 0 give 0 over any non-zero denominator). Both
    // sides are computed and one kept, so the loop has no branch.
    const float horizon = l2 > 0.0f ? kMinNormalZ * std::sqrt(l2) : 1.0f;
    const float z = (int(nz > 0.0f) & int(nz * nz > minZ2 * l2)) ? nz : horizon;
    const float k = -1.0f / (s * z);
    gx[x] = nx * k;
    gy[x] = sy * ny * k;
  }
  if (bad > 0)
    for (int x = 0; x < w; ++x)
      if (!(std::isfinite(c[3 * x]) && std::isfinite(c[3 * x + 1]) && std::isfinite(c[3 * x + 2]))) {
        row.firstNonFinite = x;
        break;
      }
  if (off > 0) {
    row.offUnit = off;
    for (int x = 0; x < w; ++x) {
      const float nx = 2.0f * c[3 * x] - 1.0f, ny = 2.0f * c[3 * x + 1] - 1.0f, nz = 2.0f * c[3 * x + 2] - 1.0f;
      const float l2 = nx * nx + ny * ny + nz * nz;
      if (l2 < lo || l2 > hi) {
        row.firstOff = x;
        row.firstOffLength = std::sqrt(l2);
        break;
      }
    }
  }
  return row;
}

// Throws InputError naming `name` where more than kMaxOffUnitFraction of the texels were far
// from unit length (rows' counts and first such texels from decodeNormalRowImpl).
void checkUnitLength(const std::string& name, int w, int h, const std::vector<int>& offCount,
                     const std::vector<int>& firstOff, const std::vector<float>& firstOffLength) {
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
    throw InputError(name + ": " + detail);
  }
}

// The gradients of a normal map a band at a time: `start(w, h)` once the size is known; per band
// of rows [y0, y1), `rowsAt(y0, y1)` says where its gx and gy rows go (contiguous, w floats a row)
// and `done(y0, y1)` follows once they are there. Bands come in order, one at a time.
void decodeGradients(const std::string& path, float strength, Convention convention, const DecodeLimits& limits,
                     uint64_t keptBytesPerTexel, const std::function<void(int, int)>& start,
                     const std::function<std::pair<float*, float*>(int, int)>& rowsAt,
                     const std::function<void(int, int)>& done) {
  const float greenSign = convention == Convention::DirectX ? -1.0f : 1.0f;
  // Per row: texels far from unit length, and the first of them (−1: none); also the first
  // non-finite one. Rows are decoded in parallel, so each keeps its own.
  std::vector<int> offCount, firstOff, firstNonFinite;
  std::vector<float> firstOffLength;
  int w = 0, h = 0;
  readImageInBands(
      path, limits, keptBytesPerTexel, "normal maps",
      [&](const OIIO::ImageSpec& spec) {
        if (spec.nchannels < 3)
          throw InputError(path + ": " + std::to_string(spec.nchannels) + " channel" + (spec.nchannels == 1 ? "" : "s") +
                           ", but a normal map has 3 (RGB); is it a height image?");
        w = spec.width;
        h = spec.height;
        start(w, h);
        offCount.assign(size_t(h), 0);
        firstOff.assign(size_t(h), -1);
        firstNonFinite.assign(size_t(h), -1);
        firstOffLength.assign(size_t(h), 0.0f);
        return 3;
      },
      [&](int y0, int y1, const float* rows) {
        const std::pair<float*, float*> destination = rowsAt(y0, y1);
        tbb::parallel_for(y0, y1, [&](int y) {
          const size_t at = size_t(y - y0) * size_t(w);
          const NormalRowDecode row =
              decodeNormalRowImpl(rows + at * 3, w, strength, greenSign, destination.first + at, destination.second + at);
          firstNonFinite[size_t(y)] = row.firstNonFinite;
          offCount[size_t(y)] = row.offUnit;
          firstOff[size_t(y)] = row.firstOff;
          firstOffLength[size_t(y)] = row.firstOffLength;
        });
        for (int y = y0; y < y1; ++y)
          if (firstNonFinite[size_t(y)] >= 0)
            throw InputError(path + ": value is not a finite number at (" + std::to_string(firstNonFinite[size_t(y)]) +
                             ", " + std::to_string(y) + ")");
        done(y0, y1);
      });

  checkUnitLength(path, w, h, offCount, firstOff, firstOffLength);
}

} // namespace

PoissonProblem readNormalMapRhs(const std::string& path, float strength, Convention convention, Wrap wrap,
                                const DecodeLimits& limits, const std::function<float*(int, int)>& destination) {
  PoissonProblem problem;
  float* f = nullptr;
  int w = 0, h = 0;
  // A window of gradient rows: the last two rows of the band before, then this band's. Row r's f
  // needs gx of r and gy of r − 1, r, r + 1, so each band completes f up to its second-to-last
  // row; rows 0 and h − 1 (across the seam from each other with repeat) wait for the end, with
  // copies of rows 0 and 1.
  std::vector<float> gx, gy, firstGx, firstGy; // firstGy: rows 0 and 1
  int windowStart = 0;                          // the image row of the window's first row
  auto gxRow = [&](int r) { return gx.data() + size_t(r - windowStart) * size_t(w); };
  auto gyRow = [&](int r) { return gy.data() + size_t(r - windowStart) * size_t(w); };
  decodeGradients(
      path, strength, convention, limits, sizeof(float),
      [&](int width, int height) {
        w = width;
        h = height;
        problem = {w, h, destination ? std::vector<float>() : largeVector<float>(size_t(w) * size_t(h))};
        f = destination ? destination(w, h) : problem.f.data();
      },
      [&](int y0, int y1) {
        // Keep rows y0 − 2 and y0 − 1 (those there are) at the front, then room for the band.
        const int keep = std::min(y0, 2);
        if (keep > 0 && y0 - keep > windowStart) {
          std::copy(gxRow(y0 - keep), gxRow(y0), gx.begin());
          std::copy(gyRow(y0 - keep), gyRow(y0), gy.begin());
        }
        windowStart = y0 - keep;
        const size_t need = size_t(keep + y1 - y0) * size_t(w);
        if (gx.size() < need) gx.resize(need), gy.resize(need);
        return std::pair<float*, float*>(gxRow(y0), gyRow(y0));
      },
      [&](int y0, int y1) {
        if (y0 == 0) firstGx.assign(gxRow(0), gxRow(0) + w);
        for (int r = y0; r < std::min(y1, 2); ++r) // rows 0 and 1, from one band or two
          firstGy.insert(firstGy.end(), gyRow(r), gyRow(r) + w);
        tbb::parallel_for(std::max(y0 - 1, 1), y1 - 1, [&](int r) {
          poissonRhsRow(w, wrap, gxRow(r), gyRow(r - 1), gyRow(r), gyRow(r + 1), f + size_t(r) * w);
        });
      });
  // Rows 0 and h − 1: their pairs as poissonRhs makes them (none across the edge with clamp; none
  // at all along a one-row image; with two rows and repeat, the other row above and below).
  const bool repeat = wrap == Wrap::Repeat;
  const float* row1 = h > 1 ? firstGy.data() + w : nullptr;
  if (h > 1) {
    const float* last = gyRow(h - 1);
    poissonRhsRow(w, wrap, gxRow(h - 1), gyRow(h - 2), last, repeat ? firstGy.data() : nullptr,
                  f + size_t(h - 1) * w);
    poissonRhsRow(w, wrap, firstGx.data(), repeat ? last : nullptr, firstGy.data(), row1, f);
  } else {
    poissonRhsRow(w, wrap, firstGx.data(), nullptr, firstGy.data(), nullptr, f);
  }
  return problem;
}

GradientField decodeNormalMap(const std::string& name, int width, int height,
                              const std::function<void(int y, float* rgb)>& row, float strength, Convention convention) {
  const float greenSign = convention == Convention::DirectX ? -1.0f : 1.0f;
  GradientField g{width, height, largeVector<float>(size_t(width) * size_t(height)),
                  largeVector<float>(size_t(width) * size_t(height))};
  const size_t rows = size_t(height);
  std::vector<int> offCount(rows), firstOff(rows), firstNonFinite(rows);
  std::vector<float> firstOffLength(rows);
  tbb::parallel_for(0, height, [&](int y) {
    std::vector<float> rgb(size_t(width) * 3);
    row(y, rgb.data());
    const size_t at = size_t(y) * size_t(width);
    const NormalRowDecode r = decodeNormalRowImpl(rgb.data(), width, strength, greenSign, g.gx.data() + at, g.gy.data() + at);
    offCount[size_t(y)] = r.offUnit;
    firstOff[size_t(y)] = r.firstOff;
    firstOffLength[size_t(y)] = r.firstOffLength;
    firstNonFinite[size_t(y)] = r.firstNonFinite;
  });
  for (int y = 0; y < height; ++y)
    if (firstNonFinite[size_t(y)] >= 0)
      throw InputError(name + ": value is not a finite number at (" + std::to_string(firstNonFinite[size_t(y)]) + ", " +
                       std::to_string(y) + ")");
  checkUnitLength(name, width, height, offCount, firstOff, firstOffLength);
  return g;
}

} // namespace vkdemo
