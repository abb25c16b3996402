#include "core/io/input_file.h"

#include "core/io/errors.h"

#include <cerrno>
#include <cstring>
#include <sys/stat.h>

namespace vkdemo {

uint64_t requireRegularFile(const std::string& path, const std::string& name) {
  const std::string& shown = name.empty() ? path : name;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(shown + (errno == ENOENT ? std::string(": no such file") : ": cannot open (" + std::string(std::strerror(errno)) + ")"));
  if (S_ISDIR(st.st_mode)) throw InputError(shown + ": is a folder, not a file");
  if (!S_ISREG(st.st_mode)) throw InputError(shown + ": is not a regular file (a device, pipe or socket cannot be read as one)");
  return uint64_t(st.st_size);
}

} // namespace vkdemo
