// Helpers shared by the tests: a validated GPU context, running the vkdemo binary, temporary
// folders and angular-error statistics.
#pragma once
#include "core/maps/heightfield.h"
#include "gpu/context.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace vkdemo::test {

// Golden tests rewrite their goldens when VKDEMO_UPDATE_GOLDENS is exactly "1"; "0", empty or
// unset compares against them.
inline bool updateGoldens() {
  const char* v = std::getenv("VKDEMO_UPDATE_GOLDENS");
  return v && std::string(v) == "1";
}

// A Context with validation on for each test; any validation error fails the test at teardown.
class GpuTest : public ::testing::Test {
protected:
  Context ctx;
  void SetUp() override {
    ContextOptions options;
    options.validate = true;
    createContext(ctx, options);
  }
  // The count is read after the device and instance are gone: objects a test leaked and errors
  // at destruction are reported then.
  void TearDown() override {
    destroyContext(ctx);
    EXPECT_EQ(ctx.validationErrors.load(), 0) << "validation layer reported errors";
  }
};

// A fresh folder under the system temp folder, removed with everything in it on destruction.
class TempDir {
public:
  TempDir() {
    static int counter = 0;
    const char* test = ::testing::UnitTest::GetInstance()->current_test_info()
                           ? ::testing::UnitTest::GetInstance()->current_test_info()->name()
                           : "none";
    dir_ = std::filesystem::temp_directory_path() /
           ("vkdemo-test-" + std::string(test) + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  const std::filesystem::path& dir() const { return dir_; }
  // Names of the entries in the folder, hidden ones (temporary files) included, sorted.
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

private:
  std::filesystem::path dir_;
};

struct RunResult {
  int exitCode = -1;
  std::string out, err;
  // stderr split into lines (a trailing newline does not make an empty last line).
  std::vector<std::string> errLines() const {
    std::vector<std::string> lines;
    std::istringstream s(err);
    for (std::string line; std::getline(s, line);) lines.push_back(line);
    return lines;
  }
};

inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs the built vkdemo with `args`; stdout through the pipe, stderr through a file so the two
// cannot be confused.
// `cwd`: the folder to run in (default: the test's own). `launcher`: a shell prefix, e.g.
// "env DISPLAY=:3" (not quoted: it is shell words).
inline RunResult runVkdemo(const std::vector<std::string>& args, const std::string& cwd = "",
                           const std::string& launcher = "") {
  static int counter = 0;
  auto errPath = std::filesystem::temp_directory_path() /
                 ("vkdemo-stderr-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".txt");
  std::string command = (cwd.empty() ? "" : "cd " + shellQuote(cwd) + " && ") + (launcher.empty() ? "" : launcher + " ") +
                        shellQuote(VKDEMO_BINARY);
  for (const auto& a : args) command += " " + shellQuote(a);
  command += " 2>" + shellQuote(errPath.string());
  RunResult r;
  FILE* p = popen(command.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  int status = pclose(p);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream e(errPath);
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  std::filesystem::remove(errPath);
  return r;
}

// Angle between two directions in degrees; atan2 keeps precision at hundredths of a degree,
// where acos of a dot product near 1 has none.
inline double angleDeg(glm::dvec3 a, glm::dvec3 b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) * (180.0 / 3.14159265358979323846);
}

struct AngleStats {
  double mean = 0, p99 = 0, max = 0;
};

inline AngleStats angleStats(std::vector<double> degrees) {
  AngleStats s;
  if (degrees.empty()) return s;
  double sum = 0;
  for (double d : degrees) sum += d;
  s.mean = sum / double(degrees.size());
  size_t k = std::min(degrees.size() - 1, size_t(0.99 * double(degrees.size())));
  std::nth_element(degrees.begin(), degrees.begin() + k, degrees.end());
  s.p99 = degrees[k];
  s.max = *std::max_element(degrees.begin(), degrees.end());
  return s;
}

// Texel `index` of an encoded normal map (RGBA8 / RGBA16 / RGBA32F layouts), decoded to a unit normal.
inline glm::dvec3 decodeTexel(Encoding encoding, const void* texels, size_t index) {
  glm::dvec3 c;
  if (encoding == Encoding::Unorm8) {
    auto* p = static_cast<const uint8_t*>(texels) + 4 * index;
    c = glm::dvec3(p[0], p[1], p[2]) / 255.0;
  } else if (encoding == Encoding::Unorm16) {
    auto* p = static_cast<const uint16_t*>(texels) + 4 * index;
    c = glm::dvec3(p[0], p[1], p[2]) / 65535.0;
  } else {
    auto* p = static_cast<const float*>(texels) + 4 * index;
    c = glm::dvec3(p[0], p[1], p[2]);
  }
  return glm::normalize(2.0 * c - 1.0);
}

// Angular error of every texel of a width×height map against `expected(i, j)`.
template <class Expected>
AngleStats normalMapError(int width, int height, Encoding encoding, const void* texels, Expected expected) {
  std::vector<double> errors(size_t(width) * height);
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      size_t k = size_t(j) * width + i;
      errors[k] = angleDeg(decodeTexel(encoding, texels, k), expected(i, j));
    }
  return angleStats(std::move(errors));
}

// Largest difference of any RGBA channel between two maps, in LSB (or in value for float maps).
inline double maxChannelDifference(Encoding encoding, const void* a, const void* b, size_t texels) {
  double worst = 0;
  for (size_t k = 0; k < 4 * texels; ++k) {
    double x, y;
    if (encoding == Encoding::Unorm8) {
      x = static_cast<const uint8_t*>(a)[k];
      y = static_cast<const uint8_t*>(b)[k];
    } else if (encoding == Encoding::Unorm16) {
      x = static_cast<const uint16_t*>(a)[k];
      y = static_cast<const uint16_t*>(b)[k];
    } else {
      x = static_cast<const float*>(a)[k];
      y = static_cast<const float*>(b)[k];
    }
    worst = std::max(worst, std::abs(x - y));
  }
  return worst;
}

} // namespace vkdemo::test
