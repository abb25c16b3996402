// `vkdemo bench load`: a model from process start to written image, step by step: load (parse,
// images, tangents), GPU setup (uploads, environment prefiltering, pipelines), first frame, and
// the whole command as a user runs it. For Avocado and a ~1M-triangle sphere the benchmark writes.
#include "cli/bench/bench_util.h"
#include "cli/bench/bench_commands.h"
#include "cli/session.h"
#include "core/io/scope_exit.h"
#include "core/gltf/gltf_loader.h"
#include "core/gltf/gltf_writer.h"
#include "gpu/render/frame.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sys/wait.h>
#include <unistd.h>

namespace vkdemo {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

struct BenchLoadOptions {
  std::string model; // empty: Avocado and the generated sphere
  int segments = 1000, rings = 500;
  int runs = 3;
  DeviceOptions device;
};

void benchModel(const std::string& path, const BenchLoadOptions& o, Context& ctx, const std::string& outDir) {
  std::vector<double> load, upload, env, frame, whole;
  size_t triangles = 0;
  GltfLoadReport last;
  for (int run = 0; run < o.runs; ++run) {
    auto t0 = Clock::now();
    GltfLoadReport report;
    Scene scene = loadGltf(path, &report);
    load.push_back(msSince(t0));
    triangles = report.triangles;
    last = report;
    RenderSettings settings;
    const Bounds b = sceneBounds(scene);
    settings.view.camera = {30.0f, 20.0f, 0.0f};
    frameBounds(settings.view, b.center(), b.radius(), 0.0f);
    EnvironmentImage sky = makeSkyEnvironment();
    {
      FrameSetup setup;
      ScopeExit releaseSetup([&] { destroyFrameSetup(ctx, setup); });
      auto t1 = Clock::now();
      createFrameSetup(ctx, setup, scene, sky, 0.01f, 1280, 720);
      upload.push_back(msSince(t1));
      env.push_back(setup.scene.environment.uploadMs + setup.scene.environment.prefilterMs);
      auto t2 = Clock::now();
      renderFrame(ctx, setup, {View{RenderMode::Normal, {{0, 0}, {1280, 720}}}}, settings);
      frame.push_back(msSince(t2));
    }
    whole.push_back(timeCommand({"vkdemo", "--model", path, "--mode", "normal", "-o", outDir + "/bench-load.png"}));
  }
  std::printf("%-34s %9zu %8.0f %8.0f %8.0f %8.0f %9.0f %9.0f %10.0f\n", std::filesystem::path(path).filename().c_str(),
              triangles, median(load), last.imagesMs, last.tangentsMs, median(upload), median(env), median(frame),
              median(whole));
}

void benchLoad(const BenchLoadOptions& o) {
  GpuSession session(o.device);
  Context& ctx = session.ctx();
  const std::string dir = (std::filesystem::temp_directory_path() / ("vkdemo-bench-load-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  ScopeExit removeDir([&] { std::filesystem::remove_all(dir); });
  std::vector<std::string> models;
  if (!o.model.empty()) {
    models.push_back(o.model);
  } else {
    const char* root = std::getenv("VKDEMO_ASSETS");
    std::string avocado = std::string(root ? root : "assets") + "/gltf/Avocado/Avocado.gltf";
    if (std::filesystem::exists(avocado)) models.push_back(avocado);
    else std::printf("(Avocado not found at %s: run from the source folder or set VKDEMO_ASSETS)\n", avocado.c_str());
    const std::string sphere = dir + "/sphere.glb";
    auto t0 = Clock::now();
    writeSphere(sphere, o.segments, o.rings);
    std::printf("wrote %s (%.0f MB) in %.0f ms\n", sphere.c_str(), double(std::filesystem::file_size(sphere)) / 1e6, msSince(t0));
    models.push_back(sphere);
  }
  std::printf("device: %s; median of %d runs; 1280x720, mode normal\n\n", ctx.deviceName.c_str(), o.runs);
  std::printf("%-34s %9s %8s %8s %8s %8s %9s %9s %10s\n", "model", "triangles", "load ms", "images", "tangents", "setup",
              "env GPU", "frame ms", "command ms");
  for (const std::string& m : models) benchModel(m, o, ctx, dir);
  std::printf("\nload: parse + images + meshes + tangents; setup: GPU uploads, mips, environment, pipelines (wall); "
              "command: the whole `vkdemo --model M --mode normal` from fork to exit (goal for 1M triangles: <= 2000 ms)\n");
  session.finish();
}

} // namespace

// A UV sphere of segments × rings (2·segments·(rings − 1) triangles) with NORMAL and TEXCOORD_0
// and no TANGENT, so loading it computes tangents, written as .glb.
void writeSphere(const std::string& path, int segments, int rings) {
  Mesh sphere;
  sphere.vertices.reserve(size_t(rings + 1) * size_t(segments + 1));
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      const double theta = M_PI * r / rings, phi = 2.0 * M_PI * s / segments;
      Vertex v{};
      v.position = glm::vec3(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
      v.normal = v.position;
      v.uv = glm::vec2(float(s) / float(segments), float(r) / float(rings));
      sphere.vertices.push_back(v);
    }
  const uint32_t row = uint32_t(segments + 1);
  for (uint32_t r = 0; r < uint32_t(rings); ++r)
    for (uint32_t s = 0; s < uint32_t(segments); ++s) {
      const uint32_t a = r * row + s, b = a + row;
      if (r != 0) sphere.indices.insert(sphere.indices.end(), {a, b, a + 1});                     // not at the north pole
      if (r + 1 != uint32_t(rings)) sphere.indices.insert(sphere.indices.end(), {a + 1, b, b + 1}); // nor at the south pole
    }
  GltfBuilder builder("vkdemo bench load");
  tinygltf::Material material;
  material.pbrMetallicRoughness.baseColorFactor = {0.8, 0.5, 0.3, 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.5;
  builder.addNode(builder.addMesh(sphere, builder.addMaterial(material), {.texcoord0 = true, .tangent = false}));
  tinygltf::Model model = builder.finish();
  writeGltfModel(model, path);
}

// Runs this binary as a user would, returning the wall time from fork to exit.
double timeCommand(const std::vector<std::string>& args) {
  std::fflush(stdout);  // the child would otherwise print this process's buffered lines again
  auto t0 = Clock::now();
  pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (!freopen("/dev/null", "w", stdout)) _exit(127);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  const double ms = msSince(t0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error("the timed command failed: " + args[1]);
  return ms;
}

Runner addBenchLoadCommand(CLI::App& bench) {
  auto o = std::make_shared<BenchLoadOptions>();
  CLI::App* cmd = bench.add_subcommand("load", "A glTF model from start to image: load, tangents, upload, environment, first "
                                               "frame, whole command (Avocado and a generated ~1M-triangle sphere)");
  cmd->add_option("--model", o->model, "Benchmark this model instead");
  cmd->add_option("--runs", o->runs, "Runs per model (median reported)")->capture_default_str()->check(CLI::Range(1, 100));
  addDeviceOptions(*cmd, o->device);
  return [o, cmd] {
    if (cmd->parsed()) benchLoad(*o);
  };
}

} // namespace vkdemo
