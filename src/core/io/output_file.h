// Output files that are either complete or absent. A file is written under a temporary name
// beside its target, every byte checked, flushed to disk and renamed into place only when all
// of it is there; the target's earlier contents stay untouched on any failure, on exit() from
// inside a library, and on SIGINT, SIGTERM or SIGHUP, which remove the temporary file. Several
// files that belong together (a bake's maps, a .gltf and its .bin) go through an OutputSet:
// all of them appear, or none.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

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

  // fsync and close: complete and on disk under the temporary name. Throws InputError naming
  // the target and the OS error on the first failure (a write error kept earlier included).
  // Everything that can fail for the data's sake fails here, before any rename. Idempotent.
  void finish();
  // finish(), rename over the target, fsync of the folder: an OutputSet of this file alone.
  void commit();

  const std::string& path() const { return path_; }
  const std::string& temporaryPath() const { return tempPath_; }

private:
  friend class OutputSet;
  void fail(const char* what, int error);
  std::string path_, tempPath_;
  int fd_ = -1;
  int slot_ = -1;          // its entry in the signal handler's list
  int64_t size_ = 0;
  int error_ = 0;          // errno of the first failure
  const char* failedStep_ = "";
  bool finished_ = false;
  bool published_ = false; // renamed into place: no longer ours to remove
};

// Files published together. Each is finished as it is added, so every one is complete on disk
// before the first rename. publish() then renames them in the order added with SIGINT, SIGTERM
// and SIGHUP held back until the last rename (or its undoing) is done, and keeps every target
// that existed under a hidden hard link (".NAME.oldPID.EXT") meanwhile: should a rename fail, the
// ones before it are undone. Whatever fails, and whichever of those signals comes, the targets
// end with all their old contents or all their new. (A reader looking during the renames may see
// a mix: add the files in an order that makes it harmless, as a .gltf's fresh .bin before it.)
class OutputSet {
public:
  // Throws what OutputFile::finish throws.
  void add(std::unique_ptr<OutputFile> file);
  // Removed once every output is in place, never before (the .bin that a replaced .gltf used).
  void removeAfterPublishing(const std::string& path);
  // Throws InputError naming the target whose rename failed, after undoing the earlier ones.
  void publish();

private:
  friend class OutputFile;
  static void publish(const std::vector<OutputFile*>& files, const std::vector<std::string>& stale);
  std::vector<std::unique_ptr<OutputFile>> files_;
  std::vector<std::string> stale_;
};

// Refuses, before any work, two outputs of one command that are one file (compared as
// std::filesystem::weakly_canonical paths, so "./x.png" is "x.png"): a UsageError naming both
// options. `outputs`: option and path, e.g. {"-o", "n.png"}; empty paths are not given and skipped.
void checkDistinctOutputs(const std::vector<std::pair<std::string, std::string>>& outputs);

} // namespace vkdemo
