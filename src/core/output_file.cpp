#include "core/output_file.h"

#include "core/image_io.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace vkdemo {
namespace {

// Temporary files in flight, readable from a signal handler: fixed storage, a slot is published
// by storing `used` after its path and withdrawn by clearing `used` before the path changes.
struct Slot {
  std::atomic<bool> used{false};
  char path[PATH_MAX];
};
constexpr int kSlots = 16;
Slot slots[kSlots];
std::atomic<bool> slotTaken[kSlots];

int claimSlot(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (!slotTaken[i].compare_exchange_strong(expected, true)) continue;
    std::memcpy(slots[i].path, path.c_str(), path.size() + 1);
    slots[i].used.store(true, std::memory_order_release);
    return i;
  }
  return -1; // more than kSlots outputs at once: cleaned up by destructors only
}

void releaseSlot(int i) {
  if (i < 0) return;
  slots[i].used.store(false, std::memory_order_release);
  slotTaken[i].store(false);
}

// Async-signal-safe: unlink only.
void removeTemporaryFiles() {
  for (Slot& s : slots)
    if (s.used.load(std::memory_order_acquire)) ::unlink(s.path);
}

void onSignal(int sig) {
  removeTemporaryFiles();
  // SA_RESETHAND restored the default action and SA_NODEFER leaves the signal unblocked, so
  // raising it again ends the process the way the sender meant: its parent sees the signal.
  ::raise(sig);
}

std::string osError(int error) { return std::strerror(error); }

// FNV-1a: a short stable tag for a long name.
uint64_t hashName(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

} // namespace

void installTemporaryFileCleanup() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sa.sa_flags = SA_RESETHAND | SA_NODEFER;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    // A signal ignored by whoever started us (nohup, a shell's background job) stays ignored.
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &sa, nullptr);
  }
  // libjpeg and others call exit() on errors of their own; no temporary file may outlive that.
  std::atexit(removeTemporaryFiles);
}

std::string temporaryNameFor(const std::string& path) {
  fs::path p(path);
  fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string tag = ".tmp" + std::to_string(::getpid());
  const std::string ext = p.extension().string();
  std::string name = "." + p.stem().string() + tag + ext;
  long nameMax = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  if (nameMax <= 0) nameMax = NAME_MAX;
  if (long(name.size()) > nameMax) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hashName(p.filename().string())));
    name = "." + std::string(hex) + tag + ext;
  }
  return (p.parent_path() / name).string();
}

OutputFile::OutputFile(const std::string& path) : path_(path), tempPath_(temporaryNameFor(path)) {
  // Registered before it exists, so a signal between open() and registering cannot leave it.
  slot_ = claimSlot(tempPath_);
  for (int attempt = 0; attempt < 2 && fd_ < 0; ++attempt) {
    fd_ = ::open(tempPath_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    // A leftover of a killed run with our pid: ours to replace.
    if (fd_ < 0 && errno == EEXIST && attempt == 0) ::unlink(tempPath_.c_str());
  }
  if (fd_ < 0) {
    int error = errno;
    releaseSlot(slot_);
    throw InputError(path_ + ": cannot create " + tempPath_ + " (" + osError(error) + ")");
  }
}

OutputFile::~OutputFile() {
  if (committed_) return;
  if (fd_ >= 0) ::close(fd_);
  ::unlink(tempPath_.c_str());
  releaseSlot(slot_);
}

void OutputFile::fail(const char* what, int error) {
  if (error_) return;
  error_ = error ? error : EIO;
  failedStep_ = what;
}

size_t OutputFile::pwrite(const void* data, size_t size, int64_t offset) {
  auto* bytes = static_cast<const char*>(data);
  size_t done = 0;
  while (!error_ && done < size) {
    ssize_t n = ::pwrite(fd_, bytes + done, size - done, offset + int64_t(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("cannot write", n < 0 ? errno : ENOSPC);
    else done += size_t(n);
  }
  if (!error_) size_ = std::max(size_, offset + int64_t(size));
  return size;
}

size_t OutputFile::pread(void* data, size_t size, int64_t offset) {
  if (error_) return 0;
  size_t done = 0;
  while (done < size) {
    ssize_t n = ::pread(fd_, static_cast<char*>(data) + done, size - done, offset + int64_t(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += size_t(n);
  }
  return done;
}

std::string OutputFile::errorMessage() const {
  return error_ ? path_ + ": " + failedStep_ + " (" + osError(error_) + ")" : std::string();
}

void OutputFile::commit() {
  // Durable before visible: the data reaches the disk before the name points at it, and the
  // folder's new entry reaches it after.
  if (!error_ && ::fsync(fd_) != 0) fail("cannot flush it to disk", errno);
  int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("cannot close it", errno);
  if (!error_ && ::rename(tempPath_.c_str(), path_.c_str()) != 0)
    fail("cannot rename the finished file into place", errno);
  if (error_) throw InputError(errorMessage());
  committed_ = true;
  releaseSlot(slot_);
  fs::path dir = fs::path(path_).has_parent_path() ? fs::path(path_).parent_path() : fs::path(".");
  int dirFd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  // Some file systems cannot fsync a folder (EINVAL): the rename is then as durable as they allow.
  if (dirFd >= 0) {
    bool synced = ::fsync(dirFd) == 0 || errno == EINVAL;
    int error = errno;
    ::close(dirFd);
    if (!synced) throw InputError(path_ + ": written, but its folder could not be synced (" + osError(error) + ")");
  }
}

} // namespace vkdemo
