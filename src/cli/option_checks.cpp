#include "cli/option_checks.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>

namespace vkdemo {
namespace {

std::string number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", x);
  return text;
}

std::string describe(const NumberRange& r) {
  std::string kind = r.integer ? "an integer" : "a finite number";
  bool lo = std::isfinite(r.lo), hi = std::isfinite(r.hi);
  if (!lo && !hi) return kind;
  if (!r.loOpen && !r.hiOpen && lo && hi) return kind + " from " + number(r.lo) + " to " + number(r.hi);
  if (lo && hi)
    return kind + " in " + (r.loOpen ? "(" : "[") + number(r.lo) + ", " + number(r.hi) + (r.hiOpen ? ")" : "]");
  if (lo) return kind + (r.loOpen ? " greater than " : " of at least ") + number(r.lo);
  return kind + (r.hiOpen ? " less than " : " of at most ") + number(r.hi);
}

} // namespace

std::string checkNumber(const std::string& text, const NumberRange& r) {
  errno = 0;
  char* end = nullptr;
  double x = std::strtod(text.c_str(), &end);
  bool parsed = !text.empty() && end && *end == '\0' && errno != ERANGE;
  bool ok = parsed && std::isfinite(x) && (r.loOpen ? x > r.lo : x >= r.lo) && (r.hiOpen ? x < r.hi : x <= r.hi) &&
            (!r.integer || x == std::floor(x));
  if (ok) return {};
  return (r.what.empty() ? "must be " : r.what + " must be ") + describe(r) + ", not " + text;
}

CLI::Validator numberIn(const NumberRange& range, int index) {
  CLI::Validator v([range](std::string& input) { return checkNumber(input, range); },
                   (range.integer ? "INT" : "FLOAT") + std::string(range.what.empty() ? "" : " " + range.what));
  v.application_index(index);
  return v;
}

RenderMode parseRenderMode(const std::string& name) {
  if (std::optional<RenderMode> mode = renderModeNamed(name)) return *mode;
  throw UsageError("--mode " + name + ": unknown mode (" + renderModeNames() + ", compare)");
}

void addDecodeLimitOptions(CLI::App& app, DecodeLimits& limits) {
  app.add_option_function<double>(
         "--max-texels", [&limits](double n) { limits.maxTexels = uint64_t(n); },
         "Refuse input images that declare more texels than this (default " + std::to_string(DecodeLimits{}.maxTexels) +
             ", 32768x32768)")
      ->check(numberIn({1, 1e15, false, false, true}));
  app.add_option_function<double>(
         "--max-memory", [&limits](double gib) { limits.maxBytes = uint64_t(gib * double(1u << 30)); },
         "Refuse input images whose decoding needs more than this many GiB (default: half of this machine's memory)")
      ->check(numberIn({1e-6, 1e6}));
}

void addMaxMemoryOption(CLI::App& app, uint64_t& maxBytes, const std::string& what, const std::string& detail) {
  app.add_option_function<double>(
         "--max-memory", [&maxBytes](double gib) { maxBytes = uint64_t(gib * double(1u << 30)); },
         "Refuse " + what + " needs more than this many GiB" + detail + " (default: half of this machine's memory)")
      ->check(numberIn({1e-6, 1e6}));
}

} // namespace vkdemo
