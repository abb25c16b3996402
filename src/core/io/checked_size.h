// Sizes computed from numbers a file declares (offsets, lengths, strides, counts). Every sum and
// product is checked: one that would wrap 64 bits stays "overflowed" through what follows and
// fits no limit, so `offset + length <= size` cannot pass by wrapping (a byteOffset near 2^64).
// Negative declarations arrive here as huge unsigned values and fail the same way.
#pragma once
#include <cstdint>
#include <type_traits>

namespace vkdemo {

class CheckedSize {
public:
  template <class T, class = std::enable_if_t<std::is_integral_v<T>>>
  constexpr CheckedSize(T v) : value_(uint64_t(v)), ok_(!(std::is_signed_v<T> && v < 0)) {}

  friend CheckedSize operator+(CheckedSize a, CheckedSize b) {
    CheckedSize r(0);
    r.ok_ = a.ok_ && b.ok_ && !__builtin_add_overflow(a.value_, b.value_, &r.value_);
    return r;
  }
  friend CheckedSize operator*(CheckedSize a, CheckedSize b) {
    CheckedSize r(0);
    r.ok_ = a.ok_ && b.ok_ && !__builtin_mul_overflow(a.value_, b.value_, &r.value_);
    return r;
  }

  bool ok() const { return ok_; }
  // True when the size is representable and at most `limit`.
  bool fitsIn(uint64_t limit) const { return ok_ && value_ <= limit; }
  // The value; only meaningful where ok() (callers check fitsIn first).
  uint64_t value() const { return value_; }

private:
  uint64_t value_;
  bool ok_;
};

} // namespace vkdemo
