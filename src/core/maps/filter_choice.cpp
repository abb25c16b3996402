#include "core/maps/filter_choice.h"

#include <glm/gtc/packing.hpp>
#include <tbb/parallel_reduce.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vkdemo {
namespace {

constexpr GradientFilter kFixedFilters[] = {GradientFilter::Central, GradientFilter::Central4, GradientFilter::Sobel,
                                            GradientFilter::Scharr};
// The reference reaches 4 texels out; samples stay that far from the edges, so that no edge mode
// (clamp's one-sided differences, a repeat seam) is mistaken for detail.
constexpr int kReach = 4;
// About 64K samples: the estimates' own noise is then a few percent, and the cost is small beside
// decoding the image (docs/normal-maps.md, "`--filter auto`, the default").
constexpr int kMaxSampleRows = 256;
constexpr size_t kTargetSamples = 1 << 16;

// Eighth-order central difference (nine taps): its error on 16-texel detail is 10⁻⁵ of the slope,
// far below every fixed filter's, so F − R stands for F's own truncation error.
glm::dvec2 referenceGradient(const HeightField& f, int x, int y, Wrap wrap) {
  static constexpr double c[4] = {4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0};
  auto h = [&](int dx, int dy) {
    return double(f.at(wrapIndex(x + dx, f.width, wrap), wrapIndex(y + dy, f.height, wrap)));
  };
  double gx = 0, gRow = 0;
  for (int k = 1; k <= 4; ++k) {
    gx += c[k - 1] * (h(k, 0) - h(-k, 0));
    gRow += c[k - 1] * (h(0, k) - h(0, -k));
  }
  return {gx, -gRow};
}

struct KernelNorms {
  double filter = 0;       // ‖F‖², x and y components together
  double vsReference = 0;  // ‖F − R‖²
};

// The weights are read off the real filters by running them on an impulse, so the estimate
// cannot drift from what gradientAt (and the shader, which agrees with it) computes.
KernelNorms kernelNorms(GradientFilter filter) {
  const int n = 2 * kReach + 1;
  HeightField impulse{n, n, 32, std::vector<float>(size_t(n) * n, 0.0f)};
  impulse.h[size_t(kReach) * n + kReach] = 1.0f;
  KernelNorms norms;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      glm::dvec2 g(gradientAt(impulse, x, y, filter, Wrap::Repeat));
      glm::dvec2 d = g - referenceGradient(impulse, x, y, Wrap::Repeat);
      norms.filter += glm::dot(g, g);
      norms.vsReference += glm::dot(d, d);
    }
  return norms;
}

unsigned long long gcd(unsigned long long a, unsigned long long b) { return std::gcd(a, b); }

} // namespace

double quantisationStep(const HeightField& field) {
  const size_t count = field.h.size();
  const size_t step = std::max<size_t>(1, count / 65536); // a sample is enough to see the grid
  if (field.sourceBits <= 16) {
    const double maxCode = double((1u << field.sourceBits) - 1);
    const long long first = std::llround(double(field.h[0]) * maxCode);
    unsigned long long divisor = 0;
    for (size_t i = 0; i < count; i += step) {
      double code = double(field.h[i]) * maxCode;
      // Off the grid (the luma of a colour image mixes channels): steps of one code, roughly.
      // A code read back as code / maxCode in float is within 0.004 of an integer at 16 bits.
      if (std::abs(code - std::round(code)) > 0.02) return 1.0 / maxCode;
      divisor = gcd(divisor, (unsigned long long)std::llabs(std::llround(code) - first));
    }
    return double(std::max<unsigned long long>(divisor, 1)) / maxCode;
  }
  // Float sources: half floats (EXR's usual storage) step by 2^-11 of their magnitude, which at
  // h ≈ 0.5 is coarser than 16-bit; single floats have no step worth counting.
  double sumSquares = 0;
  size_t samples = 0;
  for (size_t i = 0; i < count; i += step) {
    float v = field.h[i];
    if (glm::unpackHalf1x16(glm::packHalf1x16(v)) != v) return 0.0;
    int exponent;
    std::frexp(std::max(std::abs(v), 6.1e-5f), &exponent); // below 2^-14 halfs are subnormal, one fixed step
    double ulp = std::ldexp(1.0, exponent - 11);
    sumSquares += ulp * ulp;
    samples++;
  }
  return std::sqrt(sumSquares / double(std::max<size_t>(samples, 1)));
}

FilterChoice chooseFilter(const HeightField& field, float strength, Wrap wrap) {
  FilterChoice choice;
  choice.quantisationStep = quantisationStep(field);
  if (field.width < 4 * kReach || field.height < 4 * kReach) {
    // Too small to tell detail from noise: the rule by file type (smoothing for 8-bit steps).
    choice.filter = field.sourceBits > 8 ? GradientFilter::Central4 : GradientFilter::Scharr;
    return choice;
  }
  const double variance = choice.quantisationStep * choice.quantisationStep / 12.0; // uniform rounding error
  const double s2 = double(strength) * strength;
  const int rows = field.height - 2 * kReach;
  const int columns = field.width - 2 * kReach;
  const int sampleRows = std::min(rows, std::clamp(int(kTargetSamples / size_t(columns)), 8, kMaxSampleRows));
  const int columnStep = std::max(1, int(size_t(columns) * sampleRows / kTargetSamples));

  // Per sample row: Σ w |(F − R) ∗ h|² for each filter, Σ w, and the sample count.
  struct Sums {
    std::array<double, 4> error{};
    double weight = 0;
    double samples = 0;
    Sums operator+(const Sums& o) const {
      Sums s;
      for (int k = 0; k < 4; ++k) s.error[k] = error[k] + o.error[k];
      s.weight = weight + o.weight;
      s.samples = samples + o.samples;
      return s;
    }
  };
  Sums sums = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, sampleRows), Sums{},
      [&](const tbb::blocked_range<int>& range, Sums acc) {
        for (int r = range.begin(); r < range.end(); ++r) {
          int y = kReach + int(int64_t(r) * rows / sampleRows);
          for (int x = kReach; x < field.width - kReach; x += columnStep) {
            glm::dvec2 ref = referenceGradient(field, x, y, wrap);
            // How much a gradient error tilts the normal here: d(atan(S g))/dg = S / (1 + S² g²).
            double w = 1.0 / (1.0 + s2 * glm::dot(ref, ref));
            for (GradientFilter f : kFixedFilters) {
              glm::dvec2 d = glm::dvec2(gradientAt(field, x, y, f, wrap)) - ref;
              acc.error[int(f)] += w * glm::dot(d, d);
            }
            acc.weight += w;
            acc.samples += 1;
          }
        }
        return acc;
      },
      std::plus<Sums>{});

  const double meanWeight = sums.weight / sums.samples;
  double best = INFINITY;
  for (GradientFilter f : kFixedFilters) {
    KernelNorms norms = kernelNorms(f);
    // The measured difference holds the noise of F − R too; what is left is F's truncation.
    double truncation = std::max(0.0, sums.error[int(f)] / sums.samples - variance * norms.vsReference * meanWeight);
    double noise = variance * norms.filter * meanWeight;
    double meanSquareAngle = s2 * (truncation + noise); // radians², small-angle
    choice.rmsErrorDeg[int(f)] = std::sqrt(meanSquareAngle) * (180.0 / 3.14159265358979323846);
    if (meanSquareAngle < best) {
      best = meanSquareAngle;
      choice.filter = f;
    }
  }
  choice.estimated = true;
  return choice;
}

} // namespace vkdemo
