// Preloaded into vkdemo by the fault tests (LD_PRELOAD) to make failures that no file system
// gives on demand. Each fault is off unless its variable is set, so the shim is inert otherwise.
//   VKDEMO_SHIM_FSYNC_EIO=1        fsync() fails with EIO (a disk that loses the data).
//   VKDEMO_SHIM_ABORT_IN_DECODE=1  libpng's png_read_info() and ISA-L's isal_inflate() (vkdemo's
//                                  own PNG decoder) print a line to stderr and abort, as a
//                                  crashing decoder or a sanitizer report would.
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <unistd.h>

extern "C" {

int fsync(int fd) {
  if (std::getenv("VKDEMO_SHIM_FSYNC_EIO")) {
    errno = EIO;
    return -1;
  }
  using Fn = int (*)(int);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "fsync"));
  return real(fd);
}

static void abortIfAsked() {
  if (std::getenv("VKDEMO_SHIM_ABORT_IN_DECODE")) {
    const char message[] = "fault shim: the decoder crashed here\n";
    (void)!write(2, message, sizeof message - 1);
    std::abort();
  }
}

int isal_inflate(void* state) {
  abortIfAsked();
  using Fn = int (*)(void*);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "isal_inflate"));
  return real(state);
}

void png_read_info(void* png, void* info) {
  abortIfAsked();
  using Fn = void (*)(void*, void*);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "png_read_info"));
  real(png, info);
}

} // extern "C"
