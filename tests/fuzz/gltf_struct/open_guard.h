// While an OpenGuard lives, any file this process opens for reading outside one folder aborts
// it (a fuzz finding, with libFuzzer's stack trace). The loader reads external buffers and images through
// tinygltf file callbacks private to gltf_loader.cpp, so the guard sits below them: this
// executable defines fopen, fopen64, open, open64, openat and openat64, which every library's
// calls (libstdc++'s ifstream among them) reach before libc's.
#pragma once
#include <string>

namespace vkdemo::fuzz {

class OpenGuard {
public:
  explicit OpenGuard(const std::string& folder); // an existing folder
  ~OpenGuard();
  OpenGuard(const OpenGuard&) = delete;
  OpenGuard& operator=(const OpenGuard&) = delete;
};

} // namespace vkdemo::fuzz
