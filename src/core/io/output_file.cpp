#include "core/io/output_file.h"

#include "core/io/errors.h"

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
#include <pthread.h>
#include <map>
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

// While OutputSets rename, a signal waits for the end (`deferredSignal`, raised by the last of
// them to finish). The renaming thread blocks these signals (which holds them whatever their
// action, the default one of a process without our handler included); the handler defers one
// that another thread receives, as a process-directed signal goes to any thread not blocking it.
std::atomic<int> publishing{0};
std::atomic<int> deferredSignal{0};
struct sigaction cleanupAction {};

void onSignal(int sig) {
  if (publishing.load() > 0) {
    deferredSignal.store(sig);
    ::sigaction(sig, &cleanupAction, nullptr); // SA_RESETHAND disarmed it: armed again for the raise to come
    // Unless the renames ended meanwhile without seeing it: then it is this call's to act on.
    if (publishing.load() > 0 || deferredSignal.exchange(0) != sig) return;
  }
  removeTemporaryFiles();
  // The default action (SA_RESETHAND restored it, or the line below where the signal was
  // deferred), and SA_NODEFER leaves the signal unblocked, so raising it again ends the process
  // the way the sender meant: its parent sees the signal.
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// SIGINT, SIGTERM and SIGHUP held back from construction to destruction, which raises one that
// came meanwhile (so the process ends by it, with every rename done or undone).
class SignalsHeld {
public:
  SignalsHeld() {
    sigset_t held;
    sigemptyset(&held);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&held, sig);
    ::pthread_sigmask(SIG_BLOCK, &held, &before_);
    publishing.fetch_add(1);
  }
  ~SignalsHeld() {
    const int sig = publishing.fetch_sub(1) == 1 ? deferredSignal.exchange(0) : 0;
    ::pthread_sigmask(SIG_SETMASK, &before_, nullptr); // one sent to this thread arrives here
    if (sig) ::raise(sig);
  }
  SignalsHeld(const SignalsHeld&) = delete;
  SignalsHeld& operator=(const SignalsHeld&) = delete;

private:
  sigset_t before_;
};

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
  cleanupAction.sa_handler = onSignal;
  cleanupAction.sa_flags = SA_RESETHAND | SA_NODEFER;
  sigemptyset(&cleanupAction.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    // A signal ignored by whoever started us (nohup, a shell's background job) stays ignored.
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &cleanupAction, nullptr);
  }
  // libjpeg and others call exit() on errors of their own; no temporary file may outlive that.
  std::atexit(removeTemporaryFiles);
}

namespace {

fs::path folderOf(const std::string& path) {
  fs::path p(path);
  return p.has_parent_path() ? p.parent_path() : fs::path(".");
}

// ".STEM.KINDpid.EXT" beside `path` (temporaryNameFor says why each part).
std::string hiddenNameFor(const std::string& path, const char* kind) {
  const fs::path p(path), dir = folderOf(path);
  const std::string tag = std::string(kind) + std::to_string(::getpid());
  const std::string ext = p.extension().string();
  std::string name = std::string(".") + p.stem().string() + tag + ext;
  long nameMax = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  if (nameMax <= 0) nameMax = NAME_MAX;
  if (long(name.size()) > nameMax) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hashName(p.filename().string())));
    name = std::string(".") + hex + tag + ext;
  }
  return (p.parent_path() / name).string();
}

} // namespace

std::string temporaryNameFor(const std::string& path) { return hiddenNameFor(path, ".tmp"); }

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
  if (published_) return;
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

void OutputFile::finish() {
  if (finished_) return;
  // Durable before visible: the data reaches the disk before the name points at it.
  if (!error_ && ::fsync(fd_) != 0) fail("cannot flush it to disk", errno);
  int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("cannot close it", errno);
  if (error_) throw InputError(errorMessage());
  finished_ = true;
}

void OutputFile::commit() {
  finish();
  OutputSet::publish({this}, {});
}

void OutputSet::add(std::unique_ptr<OutputFile> file) {
  file->finish();
  files_.push_back(std::move(file));
}

void OutputSet::removeAfterPublishing(const std::string& path) { stale_.push_back(path); }

void OutputSet::publish() {
  std::vector<OutputFile*> files;
  for (const auto& f : files_) files.push_back(f.get());
  publish(files, stale_);
}

void OutputSet::publish(const std::vector<OutputFile*>& files, const std::vector<std::string>& stale) {
  SignalsHeld held;
  // The earlier targets, kept by a second name while the new ones go in: one rename is atomic by
  // itself, so only a set of several needs them. A folder in the way is no file to keep (its
  // rename fails and leaves it as it was).
  std::vector<std::string> backups(files.size());
  auto removeBackups = [&] {
    for (const std::string& b : backups)
      if (!b.empty()) ::unlink(b.c_str());
  };
  for (size_t i = 0; i < files.size() && files.size() > 1; ++i) {
    const std::string& target = files[i]->path_;
    struct stat st {};
    if (::lstat(target.c_str(), &st) != 0 || S_ISDIR(st.st_mode)) continue;
    const std::string backup = hiddenNameFor(target, ".old");
    int linked = ::link(target.c_str(), backup.c_str());
    // A leftover of a killed run with our pid: ours to replace.
    if (linked != 0 && errno == EEXIST && ::unlink(backup.c_str()) == 0) linked = ::link(target.c_str(), backup.c_str());
    if (linked != 0) {
      const int error = errno;
      removeBackups();
      throw InputError(target + ": cannot keep the earlier file as " + backup + " while the outputs are replaced (" +
                       osError(error) + ")");
    }
    backups[i] = backup;
  }
  for (size_t i = 0; i < files.size(); ++i) {
    OutputFile& f = *files[i];
    if (::rename(f.tempPath_.c_str(), f.path_.c_str()) == 0) {
      f.published_ = true;
      releaseSlot(f.slot_);
      continue;
    }
    std::string message = f.path_ + ": cannot rename the finished file into place (" + osError(errno) + ")";
    // Undone in reverse: each earlier target back to what it was, or gone where it was not there.
    for (size_t j = i; j-- > 0;) {
      const std::string& target = files[j]->path_;
      const bool undone = backups[j].empty() ? ::unlink(target.c_str()) == 0 : ::rename(backups[j].c_str(), target.c_str()) == 0;
      if (undone) backups[j].clear();
      else message += "; " + target + " could not be put back (" + osError(errno) + ")" +
                      (backups[j].empty() ? "" : ": its earlier contents are in " + backups[j]);
    }
    removeBackups();
    throw InputError(message);
  }
  // The folders' new entries reach the disk too. Some file systems cannot fsync a folder
  // (EINVAL): the renames are then as durable as they allow.
  std::map<std::string, std::string> folders; // folder -> the first output in it, for the message
  for (const OutputFile* f : files) folders.emplace(folderOf(f->path_).string(), f->path_);
  for (const auto& [dir, path] : folders) {
    int dirFd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dirFd < 0) continue;
    bool synced = ::fsync(dirFd) == 0 || errno == EINVAL;
    int error = errno;
    ::close(dirFd);
    if (!synced) {
      removeBackups();
      throw InputError(path + ": written, but its folder could not be synced (" + osError(error) + ")");
    }
  }
  removeBackups();
  for (const std::string& path : stale) ::unlink(path.c_str());
}

void checkDistinctOutputs(const std::vector<std::pair<std::string, std::string>>& outputs) {
  std::vector<std::pair<fs::path, size_t>> seen;
  for (size_t i = 0; i < outputs.size(); ++i) {
    const auto& [option, path] = outputs[i];
    if (path.empty()) continue;
    std::error_code ec;
    fs::path canonical = fs::weakly_canonical(fs::absolute(path), ec);
    if (ec) canonical = fs::absolute(path).lexically_normal();
    for (const auto& [other, j] : seen)
      if (other == canonical)
        throw UsageError(option + " " + path + ": the same file as " + outputs[j].first + " " + outputs[j].second +
                         " (each output needs a name of its own)");
    seen.emplace_back(canonical, i);
  }
}

} // namespace vkdemo
