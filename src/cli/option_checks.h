// One rule for every numeric option: a finite number (NaN and infinity fail every comparison,
// so a plain `x < lo || x > hi` lets them through) within the option's range, and messages that
// say the option's name and range in a line, not a C++ limit's 300 digits or a parser's map.
#pragma once
#include "core/io/image_io.h"
#include "core/scene/render_mode.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <map>
#include <sstream>
#include <string>

namespace vkdemo {

struct NumberRange {
  double lo = -HUGE_VAL, hi = HUGE_VAL; // infinite bounds: any finite number (an azimuth wraps)
  bool loOpen = false, hiOpen = false;  // the bound itself is excluded
  bool integer = false;
  std::string what;                     // the element of a list option ("elevation"); empty for one value
};

// "" when `text` is a number in `range`, else what is wrong ("elevation must be ..., not nan").
std::string checkNumber(const std::string& text, const NumberRange& range);

// The CLI11 form of checkNumber; `index` picks one element of a list option (-1: every one).
CLI::Validator numberIn(const NumberRange& range, int index = -1);

// A choice among names (case ignored); a wrong one is answered with the names.
template <class T>
CLI::Validator oneOf(const std::map<std::string, T>& choices) {
  std::map<std::string, T> lower;
  std::string names;
  for (const auto& [name, value] : choices) {
    lower.emplace(CLI::detail::to_lower(name), value);
    names += (names.empty() ? "" : ", ") + name;
  }
  return CLI::Validator(
      [lower, names](std::string& input) {
        auto it = lower.find(CLI::detail::to_lower(input));
        if (it == lower.end()) return "'" + input + "' is not one of " + names;
        std::stringstream s;
        s << static_cast<long long>(it->second);
        input = s.str();
        return std::string();
      },
      "one of " + names);
}

// --mode NAME: one of kRenderModes (core/scene/render_mode.h). Throws UsageError, naming the option and the modes.
RenderMode parseRenderMode(const std::string& name);

// --max-texels and --max-memory: how large an input image may declare itself (DecodeLimits).
void addDecodeLimitOptions(CLI::App& app, DecodeLimits& limits);
// --max-memory GIB into `maxBytes`: "Refuse `what` needs more than this many GiB`detail` (default: half
// of this machine's memory)".
void addMaxMemoryOption(CLI::App& app, uint64_t& maxBytes, const std::string& what, const std::string& detail = "");

} // namespace vkdemo
