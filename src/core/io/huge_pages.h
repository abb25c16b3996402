// Large host arrays on transparent huge pages. Linux (Debian's default THP mode "madvise") backs
// memory with 4 KiB pages unless asked, and the first touch of each costs a page fault: on a
// virtual machine like the CI's, a real share of a large heights solve's CPU time
// (docs/benchmarks.md, "`vkdemo normals` and `vkdemo heights`"). Asked, the kernel faults in
// 2 MiB at a time. Only a hint: where it is refused, or THP is off, nothing changes.
#pragma once
#include <cstddef>
#include <vector>

namespace vkdemo {

// Advises the 2 MiB-aligned part of [p, p + bytes) for huge pages; call before its first touch.
void adviseHugePages(const void* p, size_t bytes);

// A vector of n copies of `value`, its buffer advised before it is filled.
template <class T> std::vector<T> largeVector(size_t n, const T& value = T()) {
  std::vector<T> v;
  v.reserve(n);
  adviseHugePages(v.data(), n * sizeof(T));
  v.resize(n, value);
  return v;
}

} // namespace vkdemo
