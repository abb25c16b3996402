// Helpers shared by the normal-map tests (test_normals_cpu.cpp, _gpu.cpp, _cli.cpp).
#pragma once
#include "core/maps/heightfield.h"
#include "core/maps/test_fields.h"
#include "test_util.h"

#include <cstdio>
#include <functional>
#include <string>

namespace vkdemo::test {

constexpr GradientFilter kFilters[] = {GradientFilter::Central, GradientFilter::Central4, GradientFilter::Sobel,
                                       GradientFilter::Scharr};
constexpr Wrap kWraps[] = {Wrap::Repeat, Wrap::Clamp, Wrap::Mirror};

// Prints an error figure and records it in the test's XML report, where runs can be compared.
inline void report(const char* what, const AngleStats& a) {
  std::printf("%-44s mean %.5f deg  p99 %.5f deg  max %.5f deg\n", what, a.mean, a.p99, a.max);
  ::testing::Test::RecordProperty(std::string(what) + " mean", std::to_string(a.mean));
  ::testing::Test::RecordProperty(std::string(what) + " p99", std::to_string(a.p99));
}

// The two analytic fields at 1024²: wavelengths from 100 texels (smooth) or from 16
// texels (fine), slopes up to 25° at strength 8.
inline SineField smoothSineField() { return makeSineField(1024, 1024, 100.0, 8.0, 25.0); }
inline SineField fineSineField() { return makeSineField(1024, 1024, 16.0, 8.0, 25.0); }

// A way of making a whole encoded map: the CPU reference or the compute pass.
using MapMaker = std::function<std::vector<uint8_t>(const HeightField&, const NormalMapSettings&, Encoding)>;

inline AngleStats mapError(const MapMaker& make, const SineField& sine, const HeightField& field,
                           const NormalMapSettings& s, Encoding e) {
  auto texels = make(field, s, e);
  return normalMapError(field.width, field.height, e, texels.data(),
                        [&](int i, int j) { return sine.normalAtTexel(i, j, s.strength); });
}

// SPEC.md §2 on the smooth field with central4 (the default for 16-bit and float sources,
// checked through the CLI): the same limits hold for every way of making the map.
inline void expectSmoothFieldAccuracy(const std::string& who, const MapMaker& make) {
  SineField sine = smoothSineField();
  HeightField field = sine.sample();
  NormalMapSettings s;
  s.filter = GradientFilter::Central4;
  AngleStats e16 = mapError(make, sine, field, s, Encoding::Unorm16);
  report((who + " smooth central4 16-bit").c_str(), e16);
  EXPECT_LE(e16.mean, 0.02);
  EXPECT_LE(e16.p99, 0.045);
  AngleStats e32 = mapError(make, sine, field, s, Encoding::Float32);
  report((who + " smooth central4 float").c_str(), e32);
  EXPECT_LE(e32.mean, 0.006);
  AngleStats e8 = mapError(make, sine, field, s, Encoding::Unorm8);
  report((who + " smooth central4 8-bit").c_str(), e8);
  EXPECT_LE(e8.mean, 0.2);
  EXPECT_LE(e8.p99, 0.35);
}

// On 16-texel detail the five-point difference is within the spec's limits and at least ten
// times better than the 3×3 kernels, which blur it; every filter's error is printed.
inline void expectFineFieldRanking(const std::string& who, const MapMaker& make) {
  SineField sine = fineSineField();
  HeightField field = sine.sample();
  double mean[4];
  for (GradientFilter f : kFilters) {
    NormalMapSettings s;
    s.filter = f;
    AngleStats a = mapError(make, sine, field, s, Encoding::Unorm16);
    report((who + " fine (16 texels) 16-bit " + toString(f)).c_str(), a);
    mean[int(f)] = a.mean;
    if (f == GradientFilter::Central4) {
      EXPECT_LE(a.mean, 0.02);
      EXPECT_LE(a.p99, 0.05);
    }
  }
  EXPECT_LE(10.0 * mean[int(GradientFilter::Central4)], mean[int(GradientFilter::Sobel)]);
  EXPECT_LE(10.0 * mean[int(GradientFilter::Central4)], mean[int(GradientFilter::Scharr)]);
}

} // namespace vkdemo::test
