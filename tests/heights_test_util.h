// Helpers shared by the heights tests (test_heights_cpu.cpp, _gpu.cpp, _cli.cpp).
#pragma once
#include "core/maps/heights.h"
#include "core/maps/test_fields.h"
#include "test_util.h"

#include <cmath>
#include <cstdio>

namespace vkdemo::test {

// The exact gradient of `sine` at every texel centre (∂h/∂x, ∂h/∂y with y up).
inline GradientField analyticGradients(const SineField& sine) {
  GradientField g{sine.width, sine.height, std::vector<float>(size_t(sine.width) * sine.height),
                  std::vector<float>(size_t(sine.width) * sine.height)};
  for (int j = 0; j < sine.height; ++j)
    for (int i = 0; i < sine.width; ++i) {
      glm::dvec2 d = sine.gradientAt(i + 0.5, sine.height - j - 0.5);
      g.gx[size_t(j) * sine.width + i] = float(d.x);
      g.gy[size_t(j) * sine.width + i] = float(d.y);
    }
  return g;
}

// The gradients an encoded map (RGBA8/16/32F, OpenGL green) implies at `strength`.
inline GradientField mapGradients(int width, int height, Encoding e, const void* texels, float strength) {
  GradientField g{width, height, std::vector<float>(size_t(width) * height), std::vector<float>(size_t(width) * height)};
  for (size_t k = 0; k < g.gx.size(); ++k) {
    glm::dvec3 n = decodeTexel(e, texels, k);
    normalToGradient(float(n.x), float(n.y), float(n.z), strength, g.gx[k], g.gy[k]);
  }
  return g;
}

struct HeightError {
  double rms = 0, max = 0, range = 0; // of (recovered − original) with both means removed; range of the original
  double rmsOfRange() const { return rms / range; }
};

// Compares heights over texels with `inset` ≤ x < width − inset (likewise y); means removed over them.
inline HeightError heightError(const std::vector<float>& got, const std::vector<float>& want, int width, int height,
                               int inset = 0) {
  double mg = 0, mw = 0, n = 0, lo = 1e30, hi = -1e30;
  for (int y = inset; y < height - inset; ++y)
    for (int x = inset; x < width - inset; ++x) {
      size_t i = size_t(y) * width + x;
      mg += got[i];
      mw += want[i];
      lo = std::min(lo, double(want[i]));
      hi = std::max(hi, double(want[i]));
      n++;
    }
  mg /= n;
  mw /= n;
  HeightError e;
  double ss = 0;
  for (int y = inset; y < height - inset; ++y)
    for (int x = inset; x < width - inset; ++x) {
      size_t i = size_t(y) * width + x;
      double d = (got[i] - mg) - (want[i] - mw);
      ss += d * d;
      e.max = std::max(e.max, std::abs(d));
    }
  e.rms = std::sqrt(ss / n);
  e.range = hi - lo;
  return e;
}

inline void report(const char* what, const HeightError& e) {
  std::printf("%-52s rms %.3g (%.4f%% of range)  max %.3g (%.4f%%)\n", what, e.rms, 100 * e.rms / e.range, e.max,
              100 * e.max / e.range);
  ::testing::Test::RecordProperty(std::string(what) + " rms % of range", std::to_string(100 * e.rms / e.range));
}

} // namespace vkdemo::test
