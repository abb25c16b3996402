// Output files that are either complete or absent. A file is written under a temporary name
// beside its target, every byte checked, flushed to disk and renamed into place only when all
// of it is there; the target's earlier contents stay untouched on any failure, on exit() from
// inside a library, and on SIGINT, SIGTERM or SIGHUP, which remove the temporary file.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace vkdemo {

// Installs the handlers that remove temporary files in flight: on SIGINT, SIGTERM and SIGHUP
// (then the process dies of that signal, so a shell sees 128 + its number) and at exit().
// Called once at start-up by main(); idempotent.
void installTemporaryFileCleanup();

// The temporary name for `path`: hidden, same folder (rename stays atomic), same extension (so a
// writer picks the same format), tagged with the pid; shortened to a hash of the name where the
// plain form would exceed the folder's NAME_MAX, so every legal output name works.
std::string temporaryNameFor(const std::string& path);

class OutputFile {
public:
  // Creates the temporary file (throws InputError naming `path` if it cannot).
  explicit OutputFile(const std::string& path);
  // Removes the temporary file unless committed.
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Writes at `offset`. Never fails: the first OS error is kept and later writes are dropped,
  // so a library writing through this cannot take a failure as a reason to exit() or to
  // carry on silently; commit() reports it. Returns `size`.
  size_t pwrite(const void* data, size_t size, int64_t offset);
  // Reads back what was written (TIFF's writer does); 0 bytes after an error.
  size_t pread(void* data, size_t size, int64_t offset);
  int64_t size() const { return size_; }
  bool failed() const { return error_ != 0; }
  // "PATH: cannot write (OS error)" for the first failure; empty when none.
  std::string errorMessage() const;

  // fsync, close, rename over the target, fsync of the folder. Throws InputError naming the
  // target and the OS error on the first failure (a write error kept earlier included).
  void commit();

  const std::string& path() const { return path_; }
  const std::string& temporaryPath() const { return tempPath_; }

private:
  void fail(const char* what, int error);
  std::string path_, tempPath_;
  int fd_ = -1;
  int slot_ = -1;          // its entry in the signal handler's list
  int64_t size_ = 0;
  int error_ = 0;          // errno of the first failure
  const char* failedStep_ = "";
  bool committed_ = false;
};

} // namespace vkdemo
