#include "core/io/huge_pages.h"

#include <cstdint>
#include <sys/mman.h>

namespace vkdemo {

void adviseHugePages(const void* p, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (p == nullptr || end <= begin) return;
  // Refusals (EINVAL where THP is compiled out, a mapping that is not anonymous) leave the
  // memory as it was: there is nothing to report.
  (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

} // namespace vkdemo
