// `vkdemo bench load`: a model from process start to written image, step by step: load (parse,
// images, tangents), GPU setup (uploads, environment prefiltering, pipelines), first frame, and
// the whole command as a user runs it. For Avocado and a ~1M-triangle sphere the benchmark writes.
#include "cli/bench/bench_util.h"
#include "cli/bench/bench_commands.h"
#include "cli/session.h"
#include "core/io/scope_exit.h"
#include "core/gltf/gltf_loader.h"
#include "gpu/render/frame.h"

#include <tiny_gltf.h>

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
// and no TANGENT, so loading it computes tangents, written as .glb with tinygltf.
void writeSphere(const std::string& path, int segments, int rings) {
  std::vector<float> pos, nrm, uv;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      const double theta = M_PI * r / rings, phi = 2.0 * M_PI * s / segments;
      const float x = float(std::sin(theta) * std::cos(phi)), y = float(std::cos(theta)), z = float(-std::sin(theta) * std::sin(phi));
      pos.insert(pos.end(), {x, y, z});
      nrm.insert(nrm.end(), {x, y, z});
      uv.insert(uv.end(), {float(s) / float(segments), float(r) / float(rings)});
    }
  std::vector<uint32_t> idx;
  const uint32_t row = uint32_t(segments + 1);
  for (uint32_t r = 0; r < uint32_t(rings); ++r)
    for (uint32_t s = 0; s < uint32_t(segments); ++s) {
      const uint32_t a = r * row + s, b = a + row;
      if (r != 0) idx.insert(idx.end(), {a, b, a + 1});                     // not at the north pole
      if (r + 1 != uint32_t(rings)) idx.insert(idx.end(), {a + 1, b, b + 1}); // nor at the south pole
    }
  tinygltf::Model m;
  tinygltf::Buffer buffer;
  auto add = [&](const void* data, size_t bytes, int target) {
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buffer.data.size();
    v.byteLength = bytes;
    v.target = target;
    buffer.data.insert(buffer.data.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
    m.bufferViews.push_back(v);
    return int(m.bufferViews.size() - 1);
  };
  auto accessor = [&](int view, int componentType, size_t count, int type) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = componentType;
    a.count = count;
    a.type = type;
    m.accessors.push_back(a);
    return int(m.accessors.size() - 1);
  };
  const size_t n = pos.size() / 3;
  int p = accessor(add(pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3);
  m.accessors[size_t(p)].minValues = {-1, -1, -1};
  m.accessors[size_t(p)].maxValues = {1, 1, 1};
  int q = accessor(add(nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3);
  int t = accessor(add(uv.data(), uv.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC2);
  int i = accessor(add(idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                   idx.size(), TINYGLTF_TYPE_SCALAR);
  m.buffers.push_back(std::move(buffer));
  tinygltf::Primitive prim;
  prim.attributes = {{"POSITION", p}, {"NORMAL", q}, {"TEXCOORD_0", t}};
  prim.indices = i;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.material = 0;
  tinygltf::Material mat;
  mat.pbrMetallicRoughness.baseColorFactor = {0.8, 0.5, 0.3, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.5;
  m.materials.push_back(mat);
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  m.asset.version = "2.0";
  m.asset.generator = "vkdemo bench load";
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&m, path, false, true, false, true))
    throw std::runtime_error(path + ": cannot write the benchmark model");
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
