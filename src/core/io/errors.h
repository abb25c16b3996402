// The errors a user sees: one line, naming the file (or the option) and what is wrong.
#pragma once
#include <stdexcept>
#include <string>

namespace vkdemo {

// "FILE: what is wrong": an input that cannot be used (exit status 1).
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "--OPTION VALUE: what is wrong": a mistake on the command line found after parsing, given the
// one line and exit status (2) of the parser's own errors.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// `text` cut to at most `max` characters ("..." marks the cut): a value from a file or a command
// line quoted in a message (a data URI can be megabytes long).
inline std::string clipped(const std::string& text, size_t max) {
  return text.size() <= max ? text : text.substr(0, max > 3 ? max - 3 : 0) + "...";
}

} // namespace vkdemo
