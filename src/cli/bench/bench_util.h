// Helpers shared by the benchmarks (bench_command.cpp, bench_render.cpp).
#pragma once
#include <algorithm>
#include <string>
#include <vector>

namespace vkdemo {

// The upper median: robust to the odd slow repetition (a page fault, a context switch), and
// always one of the measured times. 0 for no times.
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// A UV sphere of segments × rings (2·segments·(rings − 1) triangles) with NORMAL and TEXCOORD_0
// and no TANGENT, written as .glb by writeGltfModel (bench_load.cpp).
void writeSphere(const std::string& path, int segments, int rings);

// Runs this binary with `args` (args[0] is its name) as a user would, stdout to /dev/null;
// returns the wall time from fork to exit in ms. Throws if the command fails.
double timeCommand(const std::vector<std::string>& args);

} // namespace vkdemo
