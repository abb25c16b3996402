#include "cli/heights_command.h"

#include "cli/commands.h"
#include "cli/normals_command.h"
#include "cli/option_checks.h"
#include "core/maps/heights.h"
#include "core/io/image_io.h"
#include "core/maps/normalmap_io.h"
#include "core/io/scope_exit.h"
#include "gpu/passes/heights_pass.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <map>
#include <memory>

namespace vkdemo {
namespace {

using Clock = std::chrono::steady_clock;
double msBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// u scaled to [0, 1] by `span`, in the file's sample type, a band of rows at a time: the bands
// are scaled on every core while the writer compresses the one before.
void writeHeights(const std::string& path, int width, int height, const float* u, const HeightSpan& span,
                  OIIO::TypeDesc type) {
  ImageFileWriter writer(path, width, height, 1, type);
  const int band = std::max(1, (1 << 22) / width);
  std::vector<float> scaled;
  std::vector<uint16_t> wide;
  std::vector<uint8_t> narrow;
  for (int y0 = 0; y0 < height; y0 += band) {
    const int y1 = std::min(height, y0 + band);
    const float* src = u + size_t(y0) * width;
    const size_t count = size_t(y1 - y0) * width;
    if (type == OIIO::TypeDesc::FLOAT) {
      scaled.resize(count);
      quantiseHeights(src, scaled.data(), count, span);
      writer.writeRows(y0, y1, scaled.data(), sizeof(float));
    } else if (type == OIIO::TypeDesc::UINT16) {
      wide.resize(count);
      quantiseHeights(src, wide.data(), count, span);
      writer.writeRows(y0, y1, wide.data(), sizeof(uint16_t));
    } else {
      narrow.resize(count);
      quantiseHeights(src, narrow.data(), count, span);
      writer.writeRows(y0, y1, narrow.data(), sizeof(uint8_t));
    }
  }
  writer.commit();
}

// The GPU side, made on another thread while the image decodes: the device and the pass, then,
// once the decoder knows the size, the solve (whose mapped f the decoder writes into), then the
// compiled pipelines.
struct GpuReady {
  explicit GpuReady(const DeviceOptions& device) : session(device, false) {}
  GpuSession session;
  HeightsPass pass;
  HeightsSolve solve;
};

// The pass and the solve (the session ends with its owner).
void destroyGpuReady(GpuReady& ready) {
  destroyHeightsSolve(ready.session.ctx(), ready.pass, ready.solve);
  destroyHeightsPass(ready.session.ctx(), ready.pass);
}

// The device's limit, said of the input that meets it.
InputError withCpuHint(const std::string& input, const DeviceLimitError& e) {
  return InputError(input + ": " + e.what() + "; use --cpu");
}

} // namespace

HeightsTimes runHeights(const HeightsOptions& o, bool quiet) {
  HeightsTimes times;
  auto start = Clock::now();
  checkOutputPath(o.output); // fail before any work

  // The decoder hands the GPU thread the size and waits for the mapped f to write into. Should
  // the decoding fail first, the size promise goes (see `unblock`) and the GPU thread stops.
  auto size = std::make_unique<std::promise<std::pair<int, int>>>();
  std::promise<float*> mappedF;
  std::future<float*> mappedFReady = mappedF.get_future();
  std::future<std::unique_ptr<GpuReady>> gpu;
  if (!o.cpu)
    gpu = std::async(std::launch::async, [&, sized = size->get_future()]() mutable {
      std::unique_ptr<GpuReady> ready;
      ScopeExit releaseOnFailure([&] {
        if (ready) destroyGpuReady(*ready);
      });
      try {
        ready = std::make_unique<GpuReady>(o.device);
        createHeightsPass(ready->session.ctx(), ready->pass);
        const auto [w, h] = sized.get();
        createHeightsSolve(ready->session.ctx(), ready->pass, ready->solve, w, h, o.wrap);
        mappedF.set_value(static_cast<float*>(ready->solve.f.mapped));
      } catch (...) {
        mappedF.set_exception(std::current_exception());
        throw;
      }
      warmHeightsPipelines(ready->session.ctx(), ready->pass, o.wrap);
      releaseOnFailure.dismiss();
      return ready;
    });
  // What the thread made, where this thread fails after handing it the size (a band of the image
  // damaged): released before its session ends.
  ScopeExit releaseUnclaimed([&] {
    if (!gpu.valid()) return;
    try {
      destroyGpuReady(*gpu.get());
    } catch (...) {
      // the thread failed too, and released what it made
    }
  });
  ScopeExit unblock([&] { size.reset(); }); // before `gpu` waits for its thread
  std::function<float*(int, int)> destination;
  if (!o.cpu)
    destination = [&](int w, int h) {
      size->set_value({w, h});
      try {
        return mappedFReady.get();
      } catch (const DeviceLimitError& e) {
        throw withCpuHint(o.input, e);
      }
    };
  const PoissonProblem problem = foldingLibraryStderr(
      [&] { return readNormalMapRhs(o.input, o.strength, o.convention, o.wrap, o.limits, destination); });
  const int width = problem.width, height = problem.height;
  auto decoded = Clock::now();
  times.decodeMs = msBetween(start, decoded);

  const OIIO::TypeDesc type = isFloatImageFormat(o.output) ? OIIO::TypeDesc::FLOAT
                              : o.bits == 16                ? OIIO::TypeDesc::UINT16
                                                            : OIIO::TypeDesc::UINT8;
  // Scales u and writes it: on the GPU path straight from the mapped solution.
  auto write = [&](const float* u) {
    auto solved = Clock::now();
    times.solveWallMs = msBetween(decoded, solved);
    const HeightSpan span = heightSpan(u, size_t(width) * size_t(height));
    times.range = span.range;
    auto spanned = Clock::now();
    times.normaliseMs = msBetween(solved, spanned);
    writeHeights(o.output, width, height, u, span, type);
    times.encodeMs = msBetween(spanned, Clock::now());
  };
  if (o.cpu) {
    std::vector<float> u = solvePoissonCpu(problem.f, width, height, o.wrap);
    write(u.data());
    times.solveMs = times.solveWallMs;
  } else {
    std::unique_ptr<GpuReady> ready = gpu.get();
    {
      ScopeExit releaseGpu([&] { destroyGpuReady(*ready); });
      HeightsStats stats;
      solveHeightsGpu(ready->session.ctx(), ready->pass, ready->solve, write, &stats);
      times.solveMs = stats.solveMs;
      times.uploadMs = stats.uploadMs;
    }
    ready->session.finish();
  }
  times.totalMs = msBetween(start, Clock::now());

  if (!quiet) {
    const char* bitsText = type == OIIO::TypeDesc::FLOAT ? "float" : type == OIIO::TypeDesc::UINT16 ? "16-bit" : "8-bit";
    std::printf("wrote %s (%dx%d, %s, wrap %s, strength %g%s) on %s\n", o.output.c_str(), width, height, bitsText,
                toString(o.wrap), o.strength, o.convention == Convention::DirectX ? ", DirectX green" : "",
                o.cpu ? "the CPU" : "the GPU");
    // The file holds h' in [0, 1]; the relief is h' times the range, so its depth in texels is S × range.
    const double depth = o.strength * times.range;
    std::printf("relief depth %.6g texels (heights span %.6g of h at strength %g): 'vkdemo normals %s --strength %.6g' "
                "gives these normals back; rendering a texture W texels wide over T world units: --height-scale "
                "%.6g*T/W\n",
                depth, times.range, o.strength, o.output.c_str(), depth, depth);
    std::printf("time %.1f ms: decode %.1f, upload %.1f, %s %.1f, range %.1f, scale and encode %.1f (from mapped "
                "memory)\n",
                times.totalMs, times.decodeMs, times.uploadMs, o.cpu ? "cpu solve" : "gpu solve", times.solveMs,
                times.normaliseMs, times.encodeMs);
  }
  return times;
}

Runner addHeightsCommand(CLI::App& app) {
  auto o = std::make_shared<HeightsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "heights", "Make a height map from a tangent-space normal map: least-squares integration (multigrid, compute shader)");
  cmd->footer("Gradients: dh/dx = -n_x/(S n_z), dh/dy = -n_y/(S n_z), y up the image (SPEC.md section 1); the heights\n"
              "are the least-squares closest field to them (exact for a map made from heights, up to a constant).\n"
              "Output: heights scaled to [0, 1]; the relief depth printed (S x the range) reproduces the map.\n"
              "Example: vkdemo heights normal.png -o height.png --strength 8");
  cmd->add_option("INPUT", o->input, "Normal map (RGB, c = 0.5 n + 0.5; PNG, EXR, TIFF ... anything OpenImageIO reads)")
      ->required();
  cmd->add_option("-o,--output", o->output, "Height map to write (.png, .tif, .exr ...; written atomically)")->required();
  cmd->add_option("--strength", o->strength,
                  "S the map was made with, texels per unit of height: sets the scale of the gradients (default 8)")
      ->check(numberIn({1e-3, 1e4}));
  std::map<std::string, Wrap> wraps{{"repeat", Wrap::Repeat}, {"clamp", Wrap::Clamp}};
  cmd->add_option("--wrap", o->wrap, "repeat (a tileable map: pairs across the edges) or clamp (none)")
      ->transform(CLI::CheckedTransformer(wraps, CLI::ignore_case))
      ->default_str("repeat");
  std::map<std::string, Convention> conventions{{"opengl", Convention::OpenGL}, {"directx", Convention::DirectX}};
  cmd->add_option("--convention", o->convention, "opengl (+Y up the image; glTF, Blender) or directx (green flipped)")
      ->transform(CLI::CheckedTransformer(conventions, CLI::ignore_case))
      ->default_str("opengl");
  cmd->add_option("--bits", o->bits, "8 or 16 bits for PNG/TIFF output (default 16); .exr is 32-bit float")
      ->check(CLI::IsMember({8, 16}));
  cmd->add_flag("--cpu", o->cpu, "Run the C++ reference of the same multigrid solver instead of the GPU");
  addDecodeLimitOptions(*cmd, o->limits);
  addDeviceOptions(*cmd, o->device);
  return [o, cmd] {
    if (cmd->parsed()) runHeights(*o);
  };
}

} // namespace vkdemo
