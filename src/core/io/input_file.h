// Inputs are read only from regular files: a device (/dev/zero), a pipe or a folder has no end
// a reader can trust, so each is refused before it is opened, in the same words everywhere.
#pragma once
#include <cstdint>
#include <string>

namespace vkdemo {

// The size of the regular file `path`; throws InputError "NAME: ..." (`name` defaults to the
// path: a glTF names its external files by their URI) when it is missing or not a regular file.
uint64_t requireRegularFile(const std::string& path, const std::string& name = "");

} // namespace vkdemo
