// How GPU objects are owned: each is a plain struct with a createX/destroyX pair (destroyX takes
// one never or partly made), and the scope that makes one releases it with a ScopeExit declared
// before it is made, so that an error part-way releases exactly what the normal path does. Where
// a release must come before something else (the device's end: GpuSession::finish), the objects
// live in a block that closes first. Only the session itself has a destructor.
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
