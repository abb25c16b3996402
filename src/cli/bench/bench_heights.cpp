// `vkdemo bench heights`: the multigrid solve on the GPU (whole and by step) and on the CPU, and
// the whole command against `vkdemo normals` on the same size. Never part of the tests.
#include "cli/bench/bench_util.h"
#include "cli/bench/bench_commands.h"
#include "cli/heights_command.h"
#include "cli/normals_command.h"
#include "cli/session.h"
#include "core/maps/heights.h"
#include "core/io/image_io.h"
#include "core/maps/test_fields.h"
#include "gpu/passes/heights_pass.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <unistd.h>

namespace vkdemo {
namespace {

struct BenchHeightsOptions {
  int size = 4096;
  int reps = 3;
  bool endToEnd = true;
  bool cpu = true;
  DeviceOptions device;
};

// The gradients of the benchmark's smooth field (as `vkdemo normals` would imply them, exactly).
GradientField benchGradients(int size) {
  SineField sine = makeSineField(size, size, 100.0, 8.0, 25.0);
  GradientField g{size, size, std::vector<float>(size_t(size) * size), std::vector<float>(size_t(size) * size)};
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      glm::dvec2 d = sine.gradientAt(i + 0.5, size - j - 0.5);
      g.gx[size_t(j) * size + i] = float(d.x);
      g.gy[size_t(j) * size + i] = float(d.y);
    }
  return g;
}

// Median GPU time of `reps` recordings of `record` (timestamps around each).
template <class Record> double timeGpu(const Context& ctx, int reps, Record record) {
  GpuTimer timer;
  createGpuTimer(ctx, timer, reps);
  VkCommandBuffer cmd = beginOneShot(ctx);
  resetGpuTimer(cmd, timer);
  for (int i = 0; i < reps; ++i) {
    uint32_t t = timePassBegin(cmd, timer);
    record(cmd);
    timePassEnd(cmd, timer, t);
  }
  submitAndWait(ctx, cmd);
  double ms = median(readGpuTimes(ctx, timer));
  destroyGpuTimer(ctx, timer);
  return ms;
}

void benchHeights(const BenchHeightsOptions& o) {
  GradientField g = benchGradients(o.size);
  std::vector<float> f = poissonRhs(g, Wrap::Repeat);
  {
    GpuSession session(o.device, false);
    Context& ctx = session.ctx();
    HeightsPass pass;
    HeightsSolve solve;
    createHeightsPass(ctx, pass);
    createHeightsSolve(ctx, pass, solve, o.size, o.size, Wrap::Repeat);
    std::memcpy(solve.f.mapped, f.data(), f.size() * sizeof(float));
    flushBuffer(ctx, solve.f);
    MultigridSchedule schedule;
    int dispatches = 0;
    double whole = timeGpu(ctx, o.reps, [&](VkCommandBuffer cmd) {
      dispatches = recordHeightsSolve(cmd, ctx, pass, solve, schedule);
    });
    auto step = [&](HeightsStep s) {
      return timeGpu(ctx, o.reps, [&](VkCommandBuffer cmd) { recordHeightsStep(cmd, ctx, pass, solve, s, 0); });
    };
    // (A whole sweep in one pass needs a width that is a multiple of 4: elsewhere, two half-sweeps.)
    double sweep = o.size % 4 == 0 ? step(HeightsStep::Sweep) : NAN;
    double restrict = step(HeightsStep::Restrict), prolong = step(HeightsStep::Prolong);
    double interpolate = step(HeightsStep::Interpolate);
    std::printf("device: %s\nheights %dx%d, repeat: full multigrid + %d V-cycles, V(%d,%d) on level 0 and "
                "V(%d,%d) below, %zu levels, %d dispatches\n",
                ctx.deviceName.c_str(), o.size, o.size, multigridVCycles(schedule, o.size, o.size, Wrap::Repeat),
                schedule.finestPreSmooth, schedule.finestPostSmooth, schedule.preSmooth, schedule.postSmooth,
                solve.levels.size(), dispatches);
    std::printf("  gpu solve %.1f ms (median of %d); at level 0: sweep %.2f ms, residual + restriction %.2f ms, "
                "prolongation %.2f ms, cubic interpolation %.2f ms\n",
                whole, o.reps, sweep, restrict, prolong, interpolate);
    destroyHeightsSolve(ctx, pass, solve);
    destroyHeightsPass(ctx, pass);
    session.finish();
  }
  if (o.cpu) {
    auto t0 = std::chrono::steady_clock::now();
    solvePoissonCpu(f, o.size, o.size, Wrap::Repeat);
    std::printf("  cpu solve (--cpu, TBB) %.0f ms\n",
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  if (!o.endToEnd) return;

  // The whole commands on PNGs: heights → `vkdemo normals` → normal map → `vkdemo heights`.
  auto dir = std::filesystem::temp_directory_path() / ("vkdemo-bench-heights-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string height = (dir / "height16.png").string(), normal = (dir / "normal16.png").string(),
              back = (dir / "back16.png").string();
  {
    HeightField field = smoothTestField(o.size, o.size);
    std::vector<uint16_t> pixels(field.h.size());
    for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = uint16_t(std::clamp(field.h[i], 0.0f, 1.0f) * 65535.0f + 0.5f);
    ImageFileWriter w(height, o.size, o.size, 1, OIIO::TypeDesc::UINT16);
    w.writeRows(0, o.size, pixels.data(), 2);
    w.commit();
  }
  // Each command --reps times, alternating, so that both see the same machine; the run with the
  // median total is the one shown.
  std::printf("\nend to end, %dx%d 16-bit PNGs (the run with the median total of %d each):\n", o.size, o.size, o.reps);
  NormalsOptions n;
  n.input = height;
  n.output = normal;
  n.device = o.device;
  HeightsOptions h;
  h.input = normal;
  h.output = back;
  h.device = o.device;
  std::vector<NormalsTimes> normalsRuns;
  std::vector<HeightsTimes> heightsRuns;
  for (int r = 0; r < o.reps; ++r) {
    normalsRuns.push_back(runNormals(n, true));
    heightsRuns.push_back(runHeights(h, true));
  }
  auto medianRun = [](auto runs) {
    std::sort(runs.begin(), runs.end(), [](const auto& a, const auto& b) { return a.totalMs < b.totalMs; });
    return runs[runs.size() / 2];
  };
  const NormalsTimes nt = medianRun(normalsRuns);
  std::printf("  vkdemo normals: %.0f ms (decode %.0f, kernel %.1f, compute wall %.0f, encode %.0f)\n", nt.totalMs,
              nt.decodeMs, nt.kernelMs, nt.computeWallMs, nt.encodeMs);
  auto print = [&](const char* what, const HeightsTimes& ht) {
    std::printf("  vkdemo heights%s: %.0f ms = %.2f x normals (decode %.0f, upload %.0f, solve %.0f, solve wall %.0f, "
                "range %.0f, scale and encode %.0f)\n",
                what, ht.totalMs, ht.totalMs / nt.totalMs, ht.decodeMs, ht.uploadMs, ht.solveMs, ht.solveWallMs,
                ht.normaliseMs, ht.encodeMs);
  };
  print("", medianRun(heightsRuns));
  if (o.cpu) {
    h.cpu = true;
    print(" --cpu", runHeights(h, true));
  }
  // As a user types them: whole processes, start to exit (the times above start once the process
  // runs; these add its start, the Vulkan driver's loading and its exit, about the same for both).
  std::vector<std::string> deviceArgs;
  if (o.device.device >= 0) deviceArgs = {"--device", std::to_string(o.device.device)};
  if (o.device.validate) deviceArgs.push_back("--validate");
  auto command = [&](std::vector<std::string> args) {
    args.insert(args.end(), deviceArgs.begin(), deviceArgs.end());
    return timeCommand(args);
  };
  std::vector<double> normalsWall, heightsWall;
  for (int r = 0; r < o.reps; ++r) {
    normalsWall.push_back(command({"vkdemo", "normals", height, "-o", normal}));
    heightsWall.push_back(command({"vkdemo", "heights", normal, "-o", back}));
  }
  const double nw = median(normalsWall), hw = median(heightsWall);
  std::printf("  as typed (whole processes, start to exit, median of %d each): vkdemo normals %.0f ms, vkdemo heights "
              "%.0f ms = %.2f x normals\n",
              o.reps, nw, hw, hw / nw);
  std::filesystem::remove_all(dir);
}

} // namespace

Runner addBenchHeightsCommand(CLI::App& bench) {
  auto o = std::make_shared<BenchHeightsOptions>();
  CLI::App* cmd = bench.add_subcommand("heights", "Multigrid height integration on the GPU (whole and by step) and "
                                                  "--cpu; the whole command vs. vkdemo normals");
  cmd->add_option("--size", o->size, "Square image size")->capture_default_str()->check(CLI::Range(16, 16384));
  cmd->add_option("--reps", o->reps, "Repetitions (median reported)")->capture_default_str()->check(CLI::Range(1, 100));
  cmd->add_flag("!--no-end-to-end", o->endToEnd, "Skip the PNG-to-PNG comparison with vkdemo normals");
  cmd->add_flag("!--no-cpu", o->cpu, "Skip the --cpu solves");
  addDeviceOptions(*cmd, o->device);
  return [o, cmd] {
    if (cmd->parsed()) benchHeights(*o);
  };
}

} // namespace vkdemo
