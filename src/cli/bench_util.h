// Helpers shared by the benchmarks (bench_command.cpp, bench_render.cpp).
#pragma once
#include <algorithm>
#include <vector>

namespace vkdemo {

// The upper median: robust to the odd slow repetition (a page fault, a context switch), and
// always one of the measured times. 0 for no times.
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

} // namespace vkdemo
