// The one cleanup idiom for what has no owner of its own (Vulkan handles, create/destroy pairs):
// a guard declared before the first thing is made, which releases it when the scope ends, by
// return or by exception, so that an error part-way releases exactly what the normal path does.
#pragma once
#include <utility>

namespace vkdemo {

template <class F> class ScopeExit {
public:
  explicit ScopeExit(F release) : release_(std::move(release)) {}
  ~ScopeExit() {
    if (armed_) release_();
  }
  ScopeExit(const ScopeExit&) = delete;
  ScopeExit& operator=(const ScopeExit&) = delete;
  // For what is released only on failure: a create function calls it once what it made belongs to
  // its caller.
  void dismiss() { armed_ = false; }

private:
  F release_;
  bool armed_ = true;
};

} // namespace vkdemo
