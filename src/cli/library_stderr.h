// libpng (inside OpenImageIO) prints its own "libpng error: ..." to stderr before a read fails;
// a bad file must give one line, so stderr is caught while decoding and the library's words are
// folded into the error (or passed on unchanged when the read succeeds).
#pragma once
#include "core/image_io.h"

#include <cstdio>
#include <string>
#include <unistd.h>

namespace vkdemo {

template <class Read> auto withLibraryStderrFolded(Read read) -> decltype(read()) {
  std::fflush(stderr);
  FILE* capture = std::tmpfile();
  int saved = capture ? ::dup(STDERR_FILENO) : -1;
  if (saved < 0) {
    if (capture) std::fclose(capture);
    return read();
  }
  ::dup2(::fileno(capture), STDERR_FILENO);
  auto restore = [&] {
    std::fflush(stderr);
    ::dup2(saved, STDERR_FILENO);
    ::close(saved);
    std::string text;
    std::rewind(capture);
    for (int c; (c = std::fgetc(capture)) != EOF;) text += c == '\n' ? ' ' : char(c);
    std::fclose(capture);
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return text;
  };
  try {
    auto result = read();
    if (std::string text = restore(); !text.empty()) std::fprintf(stderr, "%s\n", text.c_str());
    return result;
  } catch (const InputError& e) {
    std::string text = restore();
    throw InputError(text.empty() ? std::string(e.what()) : std::string(e.what()) + ": " + text);
  } catch (...) {
    restore();
    throw;
  }
}

} // namespace vkdemo
