// `vkdemo bench bake`: the whole `vkdemo bake` command on a high-poly of about a million
// triangles over a 512-triangle plane, and Blender's Cycles bake of the same files in the same
// run (bench/blender_bake.py) when `blender` is installed; each map's error against the analytic
// normals. Its timings are never part of the tests; how it runs Blender is (tests/test_bake.cpp,
// with a stand-in `blender` on the PATH).
#include "cli/bench/bench_commands.h"
#include "cli/option_checks.h"
#include "core/bake/baked_gltf.h"
#include "core/io/image_io.h"
#include "core/io/scope_exit.h"

#include <OpenImageIO/imagebuf.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <memory>
#include <numbers>
#include <spawn.h>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace vkdemo {
namespace {

struct BenchBakeOptions {
  int size = 2048;
  int grid = 708; // 708² quads: 1,002,528 triangles
  int reps = 1;
  bool blender = true;
  bool keep = false;
  std::string blenderScript = VKDEMO_BENCH_DIR "/blender_bake.py";
};

// The relief: z = A sin(2πx/λ) sin(2πy/λ) over [0, 1]² (4 × 4 periods, 512 texels each at
// 2048²), and its analytic normal.
constexpr double kAmplitude = 0.01, kWavelength = 0.25, kCageOffset = 0.05;
double height(double x, double y) {
  const double k = 2 * std::numbers::pi / kWavelength;
  return kAmplitude * std::sin(k * x) * std::sin(k * y);
}
glm::dvec3 normal(double x, double y) {
  const double k = 2 * std::numbers::pi / kWavelength;
  return glm::normalize(glm::dvec3(-kAmplitude * k * std::cos(k * x) * std::sin(k * y),
                                   -kAmplitude * k * std::sin(k * x) * std::cos(k * y), 1.0));
}

// n × n quads over [0, 1]², uv s = x, t = 1 − y, tangent +X; displaced by `height` or flat.
Mesh grid(int n, bool displaced) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = double(i) / n, y = double(j) / n;
      Vertex v{};
      v.position = glm::vec3(float(x), float(y), displaced ? float(height(x, y)) : 0.0f);
      v.normal = displaced ? glm::vec3(normal(x, y)) : glm::vec3(0, 0, 1);
      v.uv = glm::vec2(float(x), float(1 - y));
      v.tangent = glm::vec4(1, 0, 0, 1);
      m.vertices.push_back(v);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  return m;
}

// How a child process went: `startError` where it never ran (ENOENT: no such program on the
// PATH), else its wait status and wall time.
struct ChildRun {
  int startError = 0;
  int status = 0;
  double seconds = 0;
};

// Runs `args` (args[0] looked up on the PATH) by posix_spawnp, no shell: each element reaches
// the child as one argument, quotes and semicolons included. Output to /dev/null when `quiet`.
ChildRun runChild(const std::vector<std::string>& args, bool quiet) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (quiet) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  std::fflush(stdout); // the child's lines after ours
  ChildRun run;
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  run.startError = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (run.startError) return run;
  while (waitpid(pid, &run.status, 0) < 0 && errno == EINTR) {
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

bool succeeded(const ChildRun& run) { return !run.startError && WIFEXITED(run.status) && WEXITSTATUS(run.status) == 0; }

// "exit status 3", "killed by signal 9 (Killed)", "cannot be started (...)".
std::string howItEnded(const ChildRun& run) {
  if (run.startError) return "cannot be started (" + std::string(std::strerror(run.startError)) + ")";
  if (WIFSIGNALED(run.status))
    return "killed by signal " + std::to_string(WTERMSIG(run.status)) + " (" + strsignal(WTERMSIG(run.status)) + ")";
  return "exit status " + std::to_string(WEXITSTATUS(run.status));
}

// Mean and 99th percentile of the angle to the analytic normals, 2 texels from the border.
struct MapError {
  double mean = -1, p99 = -1;
};
MapError mapError(const std::string& path) {
  OIIO::ImageBuf image(path);
  if (!image.read(0, 0, true, OIIO::TypeDesc::FLOAT)) return {};
  const int w = image.spec().width, h = image.spec().height;
  std::vector<float> px(size_t(w) * h * 3);
  image.get_pixels(OIIO::ROI(0, w, 0, h, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, px.data());
  std::vector<double> errors;
  for (int j = 2; j < h - 2; ++j)
    for (int i = 2; i < w - 2; ++i) {
      const float* c = &px[3 * (size_t(j) * w + i)];
      const glm::dvec3 n = glm::normalize(2.0 * glm::dvec3(c[0], c[1], c[2]) - 1.0);
      const glm::dvec3 e = normal((i + 0.5) / w, 1.0 - (j + 0.5) / h);
      errors.push_back(std::atan2(glm::length(glm::cross(n, e)), glm::dot(n, e)) * 180.0 / std::numbers::pi);
    }
  MapError out;
  double sum = 0;
  for (double e : errors) sum += e;
  out.mean = sum / double(errors.size());
  std::nth_element(errors.begin(), errors.begin() + errors.size() * 99 / 100, errors.end());
  out.p99 = errors[errors.size() * 99 / 100];
  return out;
}

void benchBake(const BenchBakeOptions& o) {
  const auto dir = std::filesystem::temp_directory_path() / ("vkdemo-bench-bake-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ScopeExit removeDir([&] {
    if (o.keep) std::printf("  files kept in %s\n", dir.c_str());
    else std::filesystem::remove_all(dir);
  });
  const std::string high = (dir / "high.glb").string(), low = (dir / "low.glb").string();
  const Mesh highMesh = grid(o.grid, true);
  writeMeshGlb(high, highMesh);
  writeMeshGlb(low, grid(16, false));
  std::printf("bake bench: %zu-triangle high-poly onto a 512-triangle plane, %dx%d, 1 sample a texel, cage offset %g\n",
              highMesh.indices.size() / 3, o.size, o.size, kCageOffset);

  const std::string ours = (dir / "vkdemo.png").string();
  const std::vector<std::string> command = {std::filesystem::read_symlink("/proc/self/exe").string(), "bake", "--high", high,
                                            "--low", low, "-o", ours, "--size", std::to_string(o.size), "--cage-offset",
                                            std::to_string(kCageOffset)};
  std::vector<double> times;
  for (int r = 0; r < o.reps; ++r) {
    const ChildRun run = runChild(command, false);
    if (!succeeded(run)) throw std::runtime_error("bench bake: vkdemo bake failed (" + howItEnded(run) + ")");
    times.push_back(run.seconds);
  }
  const MapError e = mapError(ours);
  for (double t : times)
    std::printf("  vkdemo bake (whole command, 16-bit PNG): %.2f s, mean error %.4f deg, p99 %.4f deg\n", t, e.mean, e.p99);

  if (o.blender) {
    const std::string theirs = (dir / "blender.exr").string();
    const ChildRun run = runChild({"blender", "-b", "--factory-startup", "--python", o.blenderScript, "--", high, low, theirs,
                                   std::to_string(o.size), std::to_string(kCageOffset), std::to_string(2 * kCageOffset)},
                                  true);
    if (run.startError == ENOENT) {
      std::printf("  Blender comparison skipped: no `blender` on the PATH (apt-get install blender python3-numpy)\n");
      return;
    }
    // A Blender that failed has no time to compare with: the bench fails, with no ratio.
    if (!succeeded(run))
      throw std::runtime_error("bench bake: Blender failed (" + howItEnded(run) + ") running " + o.blenderScript +
                               " (it needs python3-numpy; its output went to /dev/null)");
    const MapError b = mapError(theirs);
    if (b.mean < 0)
      throw std::runtime_error("bench bake: Blender exited 0 but wrote no readable " + theirs + " (running " + o.blenderScript +
                               ")");
    std::printf("  Blender 3.4 Cycles bake (whole process: start, import, bake, save EXR): %.2f s, mean error %.4f deg, "
                "p99 %.4f deg\n", run.seconds, b.mean, b.p99);
    for (double ourTime : times) std::printf("  vkdemo / Blender: %.3f of its time\n", ourTime / run.seconds);
  }
}

} // namespace

Runner addBenchBakeCommand(CLI::App& bench) {
  auto o = std::make_shared<BenchBakeOptions>();
  CLI::App* cmd = bench.add_subcommand("bake", "The whole `vkdemo bake` on a ~1M-triangle relief over a 512-triangle "
                                               "plane; Blender's Cycles bake beside it if installed");
  cmd->add_option("--size", o->size, "Texels a side")->check(numberIn({16, 16384, false, false, true}));
  cmd->add_option("--grid", o->grid, "Quads a side of the high-poly (2 triangles each)")->check(numberIn({2, 4000, false, false, true}));
  cmd->add_option("--reps", o->reps, "Runs of `vkdemo bake`")->check(numberIn({1, 100, false, false, true}));
  cmd->add_flag("!--no-blender", o->blender, "Skip the Blender comparison");
  cmd->add_flag("--keep", o->keep, "Keep the meshes and both maps (the folder is printed)");
  cmd->add_option("--blender-script", o->blenderScript, "The Blender side (default: the source tree's bench/blender_bake.py)");
  return [o, cmd] {
    if (cmd->parsed()) benchBake(*o);
  };
}

} // namespace vkdemo
