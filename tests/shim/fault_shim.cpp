// Preloaded into vkdemo by the fault tests (LD_PRELOAD) to make failures that no file system
// gives on demand. Each fault is off unless its variable is set, so the shim is inert otherwise.
//   VKDEMO_SHIM_FSYNC_EIO=1        fsync() fails with EIO (a disk that loses the data).
//   VKDEMO_SHIM_ABORT_IN_DECODE=1  libpng's png_read_info() and ISA-L's isal_inflate() (vkdemo's
//                                  own PNG decoder) print a line to stderr and abort, as a
//                                  crashing decoder or a sanitizer report would.
//   VKDEMO_SHIM_SIGTERM_AT_RENAME=N  the N-th rename() first raises SIGTERM in the calling thread
//                                  (the worst moment for a set of outputs: some renamed, some
//                                  not), then renames, should the process still be there.
//   VKDEMO_SHIM_SIGTERM_THREAD=1   ... from a new thread with nothing blocked instead, joined
//                                  before the rename: a signal that another thread of the
//                                  process receives while this one renames.
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <pthread.h>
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

static void* raiseSigtermUnblocked(void*) {
  sigset_t none;
  sigemptyset(&none);
  pthread_sigmask(SIG_SETMASK, &none, nullptr);
  raise(SIGTERM);
  return nullptr;
}

int rename(const char* from, const char* to) {
  static std::atomic<int> renames{0};
  const char* at = std::getenv("VKDEMO_SHIM_SIGTERM_AT_RENAME");
  if (at && ++renames == std::atoi(at)) {
    pthread_t thread;
    if (std::getenv("VKDEMO_SHIM_SIGTERM_THREAD") && pthread_create(&thread, nullptr, raiseSigtermUnblocked, nullptr) == 0)
      pthread_join(thread, nullptr);
    else
      raise(SIGTERM);
  }
  using Fn = int (*)(const char*, const char*);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "rename"));
  return real(from, to);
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
