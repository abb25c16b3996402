#include "open_guard.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace vkdemo::fuzz {
namespace {

std::string allowed; // canonical, ending in '/'; written only while no guard lives
std::atomic<bool> armed{false};

// `path` as the kernel would find it: symbolic links and ".." resolved (lexically past the part
// that exists), relative to `dirfd` or the working folder.
std::string resolve(int dirfd, const char* path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p(path);
  if (p.is_relative() && dirfd != AT_FDCWD) p = fs::read_symlink("/proc/self/fd/" + std::to_string(dirfd), ec) / p;
  const fs::path absolute = fs::absolute(p, ec);
  const fs::path resolved = fs::weakly_canonical(absolute, ec);
  return (ec ? absolute.lexically_normal() : resolved).string();
}

bool startsWith(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

// Reads only: the loader never writes, the outputs go where the harness says, and libFuzzer
// writes a crash's input from inside the guarded call. The kernel's /proc and /sys are read
// by the libraries, lazily (tbbmalloc: /proc/meminfo); a URI that reaches them reaches the
// secret as well.
void check(int dirfd, const char* path, bool reading) {
  if (!armed || !path || !reading) return;
  const std::string resolved = resolve(dirfd, path);
  if (startsWith(resolved, allowed) || startsWith(resolved, "/proc/") || startsWith(resolved, "/sys/")) return;
  std::fprintf(stderr, "\n==%d==ERROR: fuzz_gltf_struct: read \"%s\" (%s), outside the model's folder %s\n", int(getpid()),
               path, resolved.c_str(), allowed.c_str());
  std::abort();
}

bool readOnly(const char* mode) { return mode && !std::strpbrk(mode, "wa+"); }
bool readOnly(int flags) { return (flags & O_ACCMODE) == O_RDONLY; }

template <class F> F next(const char* name) { return reinterpret_cast<F>(dlsym(RTLD_NEXT, name)); }

// open's third argument is there only with O_CREAT or O_TMPFILE.
mode_t modeArgument(int flags, va_list args) {
  return (flags & O_CREAT) || (flags & O_TMPFILE) == O_TMPFILE ? mode_t(va_arg(args, int)) : 0;
}

} // namespace

OpenGuard::OpenGuard(const std::string& folder) {
  allowed = std::filesystem::canonical(folder).string() + "/";
  armed = true;
}

OpenGuard::~OpenGuard() { armed = false; }

} // namespace vkdemo::fuzz

using vkdemo::fuzz::check;
using vkdemo::fuzz::next;
using vkdemo::fuzz::readOnly;

extern "C" {

FILE* fopen(const char* path, const char* mode) {
  check(AT_FDCWD, path, readOnly(mode));
  static const auto real = next<FILE* (*)(const char*, const char*)>("fopen");
  return real(path, mode);
}

FILE* fopen64(const char* path, const char* mode) {
  check(AT_FDCWD, path, readOnly(mode));
  static const auto real = next<FILE* (*)(const char*, const char*)>("fopen64");
  return real(path, mode);
}

int open(const char* path, int flags, ...) {
  va_list args;
  va_start(args, flags);
  const mode_t mode = vkdemo::fuzz::modeArgument(flags, args);
  va_end(args);
  check(AT_FDCWD, path, readOnly(flags));
  static const auto real = next<int (*)(const char*, int, ...)>("open");
  return real(path, flags, mode);
}

int open64(const char* path, int flags, ...) {
  va_list args;
  va_start(args, flags);
  const mode_t mode = vkdemo::fuzz::modeArgument(flags, args);
  va_end(args);
  check(AT_FDCWD, path, readOnly(flags));
  static const auto real = next<int (*)(const char*, int, ...)>("open64");
  return real(path, flags, mode);
}

int openat(int dirfd, const char* path, int flags, ...) {
  va_list args;
  va_start(args, flags);
  const mode_t mode = vkdemo::fuzz::modeArgument(flags, args);
  va_end(args);
  check(dirfd, path, readOnly(flags));
  static const auto real = next<int (*)(int, const char*, int, ...)>("openat");
  return real(dirfd, path, flags, mode);
}

int openat64(int dirfd, const char* path, int flags, ...) {
  va_list args;
  va_start(args, flags);
  const mode_t mode = vkdemo::fuzz::modeArgument(flags, args);
  va_end(args);
  check(dirfd, path, readOnly(flags));
  static const auto real = next<int (*)(int, const char*, int, ...)>("openat64");
  return real(dirfd, path, flags, mode);
}

} // extern "C"
