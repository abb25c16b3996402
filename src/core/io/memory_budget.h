// What one input may make vkdemo allocate in all. Every allocation sized by numbers in the file
// (a count, a declared image size, an external file) is charged before it is made, and the one
// that would pass the limit is refused: a 400-byte glTF can declare gigabytes.
#pragma once
#include "core/io/checked_size.h"
#include "core/io/errors.h"

#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>
#include <utility>

namespace vkdemo {

class MemoryBudget {
public:
  // `limit` 0: no limit (callers pass decodeByteLimit()'s value).
  MemoryBudget(std::string file, uint64_t limit) : file_(std::move(file)), limit_(limit) {}

  // Thread-safe (images are decoded in parallel).
  void charge(CheckedSize bytes, const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    const CheckedSize total = bytes + used_;
    if (!total.ok() || (limit_ && total.value() > limit_)) {
      char text[160];
      std::snprintf(text, sizeof text, " needs %s, which with the %.1f MiB before it passes the limit of %.1f MiB (--max-memory)",
                    bytes.ok() ? mib(bytes.value()).c_str() : "more than 2^64 bytes", double(used_) / 1048576.0,
                    double(limit_) / 1048576.0);
      throw InputError(file_ + ": " + what + text);
    }
    used_ = total.value();
  }
  uint64_t used() const { return used_; }

private:
  static std::string mib(uint64_t bytes) {
    char text[40];
    std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / 1048576.0);
    return text;
  }
  std::string file_;
  uint64_t limit_;
  uint64_t used_ = 0;
  std::mutex mutex_;
};

} // namespace vkdemo
