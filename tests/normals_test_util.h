// Helpers shared by the normal-map tests (test_normals_cpu.cpp, _gpu.cpp, _cli.cpp).
#pragma once
#include "core/heightfield.h"
#include "test_util.h"

#include <cstdio>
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

} // namespace vkdemo::test
