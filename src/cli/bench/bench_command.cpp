// `vkdemo bench normals|render`: GPU times from timestamp queries. Never part of the tests.
#include "cli/bench/bench_util.h"
#include "cli/bench/bench_commands.h"
#include "cli/normals_command.h"
#include "cli/option_checks.h"
#include "cli/session.h"
#include "core/mesh/tangents.h"
#include "core/maps/test_fields.h"
#include "gpu/passes/normalmap_pass.h"
#include "shared.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <sys/resource.h>
#include <unistd.h>

#include <tbb/task_arena.h>

namespace vkdemo {
namespace {

struct BenchNormalsOptions {
  int size = 4096;
  int reps = 7;
  bool endToEnd = true;
  bool cpu = true;
  DeviceOptions device;
};

// Device copy bandwidth (bytes read + written per second) from vkCmdCopyBuffer, the floor any
// streaming kernel is measured against.
double measureCopyBandwidth(const Context& ctx, size_t bytes, int reps) {
  Buffer a, b;
  createBuffer(ctx, a, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::DeviceOnly);
  createBuffer(ctx, b, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::DeviceOnly);
  GpuTimer timer;
  createGpuTimer(ctx, timer, reps);
  VkCommandBuffer cmd = beginOneShot(ctx);
  vkCmdFillBuffer(cmd, a.buffer, 0, VK_WHOLE_SIZE, 0x3f000000u);
  resetGpuTimer(cmd, timer);
  for (int i = 0; i < reps; ++i) {
    memoryBarrier(cmd, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                  VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
    uint32_t t = timePassBegin(cmd, timer);
    VkBufferCopy region{0, 0, bytes};
    vkCmdCopyBuffer(cmd, i % 2 ? b.buffer : a.buffer, i % 2 ? a.buffer : b.buffer, 1, &region);
    timePassEnd(cmd, timer, t);
  }
  submitAndWait(ctx, cmd);
  double ms = median(readGpuTimes(ctx, timer));
  destroyGpuTimer(ctx, timer);
  destroyBuffer(ctx, b);
  destroyBuffer(ctx, a);
  return 2.0 * double(bytes) / (ms * 1e-3);
}

// Median GPU time of `reps` dispatches over the whole field (one band).
double timeKernel(const Context& ctx, NormalMapPass& pass, const HeightField& field, const NormalMapSettings& settings,
                  Encoding encoding, int reps) {
  Buffer heights, normals;
  createBuffer(ctx, heights, size_t(field.width) * (field.height + 2 * NORMALMAP_HALO) * 4,
               kNormalMapHeightsUsage, MemoryUse::Upload);
  createBuffer(ctx, normals, size_t(field.width) * field.height * bytesPerTexel(encoding),
               kNormalMapNormalsUsage, MemoryUse::Readback);
  fillHeightBand(field, 0, field.height, settings.wrap, static_cast<float*>(heights.mapped));
  flushBuffer(ctx, heights);
  VkDescriptorSet set = allocateNormalMapSet(ctx, pass, heights, normals);
  GpuTimer timer;
  createGpuTimer(ctx, timer, reps);
  VkCommandBuffer cmd = beginOneShot(ctx);
  resetGpuTimer(cmd, timer);
  for (int i = 0; i < reps; ++i) {
    // Write-after-write on the output between repetitions.
    memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                  VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
    uint32_t t = timePassBegin(cmd, timer);
    recordNormalMap(cmd, ctx, pass, set, field.width, field.height, settings, encoding);
    timePassEnd(cmd, timer, t);
  }
  submitAndWait(ctx, cmd);
  double ms = median(readGpuTimes(ctx, timer));
  destroyGpuTimer(ctx, timer);
  freeNormalMapSet(ctx, pass, set);
  destroyBuffer(ctx, normals);
  destroyBuffer(ctx, heights);
  return ms;
}

double timeCpu(const HeightField& field, const NormalMapSettings& settings, Encoding encoding, int reps) {
  std::vector<uint8_t> out(size_t(field.width) * field.height * bytesPerTexel(encoding));
  std::vector<double> ms;
  for (int i = 0; i < std::max(1, reps / 2); ++i) {
    auto t0 = std::chrono::steady_clock::now();
    normalMapCpu(field, settings, encoding, out.data());
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return median(ms);
}

// timeKernel's one band must fit the 4-byte texel-buffer views: the heights with their halo, and
// the normals at the widest encoding timed (16-bit, 8 bytes a texel).
bool oneBandHolds(const Context& ctx, int size) {
  const size_t words = ctx.properties.limits.maxTexelBufferElements;
  return size_t(size) * (size + 2 * NORMALMAP_HALO) <= words &&
         size_t(size) * size * bytesPerTexel(Encoding::Unorm16) / 4 <= words;
}

void benchNormals(const BenchNormalsOptions& o) {
  GpuSession session(o.device, false);
  Context& ctx = session.ctx();
  if (!oneBandHolds(ctx, o.size)) {
    int largest = o.size;
    while (largest > 16 && !oneBandHolds(ctx, largest)) --largest;
    throw std::runtime_error("bench normals: --size " + std::to_string(o.size) +
                             " does not fit one band, and the kernel is timed on one: " + ctx.deviceName +
                             " holds at most " + std::to_string(largest) + "x" + std::to_string(largest) +
                             " (maxTexelBufferElements " +
                             std::to_string(ctx.properties.limits.maxTexelBufferElements) + ")");
  }
  HeightField field = smoothTestField(o.size, o.size);
  NormalMapPass pass;
  createNormalMapPass(ctx, pass);

  const size_t texels = size_t(o.size) * o.size;
  double bandwidth = measureCopyBandwidth(ctx, std::min<size_t>(texels * 8, size_t(128) << 20), o.reps);
  std::printf("device: %s\ncopy bandwidth (vkCmdCopyBuffer, read+write): %.1f GB/s\n\n", ctx.deviceName.c_str(),
              bandwidth * 1e-9);
  std::printf("normal map %dx%d, median of %d dispatches (GPU timestamps) and the --cpu reference:\n", o.size, o.size,
              o.reps);
  std::printf("%-9s %-6s %10s %10s %10s %10s %10s\n", "filter", "output", "gpu ms", "Mtexel/s", "floor ms", "x floor",
              "cpu ms");
  for (GradientFilter f : {GradientFilter::Central, GradientFilter::Central4, GradientFilter::Sobel, GradientFilter::Scharr}) {
    for (Encoding e : {Encoding::Unorm8, Encoding::Unorm16}) {
      NormalMapSettings s;
      s.filter = f;
      double gpu = timeKernel(ctx, pass, field, s, e, o.reps);
      double floorMs = double(texels * (4 + bytesPerTexel(e))) / bandwidth * 1e3;
      double cpu = o.cpu ? timeCpu(field, s, e, o.reps) : 0.0;
      std::printf("%-9s %-6s %10.2f %10.0f %10.2f %10.1f %10.1f\n", toString(f), e == Encoding::Unorm8 ? "8-bit" : "16-bit",
                  gpu, double(texels) / (gpu * 1e3), floorMs, gpu / floorMs, cpu);
    }
  }
  destroyNormalMapPass(ctx, pass);
  session.finish();

  if (!o.endToEnd) return;
  // The whole command on a 16-bit PNG, next to the same job in OpenCV (read, Scharr, normalise,
  // write a 16-bit PNG) on the same machine in the same run.
  auto dir = std::filesystem::temp_directory_path() / ("vkdemo-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string input = (dir / "height16.png").string(), output = (dir / "normal16.png").string();
  {
    std::vector<uint16_t> pixels(texels);
    for (size_t i = 0; i < texels; ++i) pixels[i] = uint16_t(std::clamp(field.h[i], 0.0f, 1.0f) * 65535.0f + 0.5f);
    ImageFileWriter w(input, o.size, o.size, 1, OIIO::TypeDesc::UINT16);
    w.writeRows(0, o.size, pixels.data(), 2);
    w.commit();
  }
  std::printf("\nend to end, %dx%d 16-bit PNG in and out:\n", o.size, o.size);
  double gpuMs = 0;
  for (bool cpu : {false, true}) {
    NormalsOptions n;
    n.input = input;
    n.output = output;
    n.filter = GradientFilter::Scharr;
    n.cpu = cpu;
    n.device = o.device;
    auto t = runNormals(n, true);
    // Download as runNormals prints it: none on the CPU, in place on host-coherent memory.
    std::string download = cpu ? "none" : t.downloadMs ? std::to_string(int(*t.downloadMs + 0.5)) : "in place";
    std::printf("  vkdemo normals%s --filter scharr: %.0f ms (decode %.0f, upload %.0f, kernel %.1f, compute wall %.0f, "
                "download %s, encode %.0f), %.1f MB\n",
                cpu ? " --cpu" : "", t.totalMs, t.decodeMs, t.uploadMs, t.kernelMs, t.computeWallMs, download.c_str(),
                t.encodeMs, double(std::filesystem::file_size(output)) / 1e6);
    if (!cpu) gpuMs = t.totalMs;
  }
  std::string script = (dir / "opencv_normals.py").string();
  {
    FILE* f = std::fopen(script.c_str(), "w");
    std::fprintf(f, "import sys, time, cv2, numpy as np\n"
                    "t0 = time.perf_counter()\n"
                    "h = cv2.imread(sys.argv[1], cv2.IMREAD_UNCHANGED).astype(np.float32) / 65535.0\n"
                    "gx = cv2.Scharr(h, cv2.CV_32F, 1, 0) / 32.0\n"
                    "gy = cv2.Scharr(h, cv2.CV_32F, 0, 1) / 32.0\n"
                    "s = 8.0\n"
                    "n = np.dstack((np.ones_like(h), s * gy, -s * gx))\n"
                    "n /= np.linalg.norm(n, axis=2, keepdims=True)\n"
                    "cv2.imwrite(sys.argv[2], np.round((0.5 * n + 0.5) * 65535.0).astype(np.uint16))\n"
                    "print('%%.0f' %% ((time.perf_counter() - t0) * 1e3))\n");
    std::fclose(f);
  }
  // Debian's interpreter, where python3-opencv installs cv2 (a PATH python3 may be another).
  std::string command = "/usr/bin/python3 " + script + " " + input + " " + (dir / "opencv.png").string() + " 2>/dev/null";
  FILE* p = popen(command.c_str(), "r");
  char line[64] = {0};
  bool ok = p && std::fgets(line, sizeof line, p);
  int rc = p ? pclose(p) : -1;
  if (ok && rc == 0) {
    const double cvMs = std::atof(line), cvBytes = double(std::filesystem::file_size(dir / "opencv.png"));
    std::printf("  OpenCV (python3-opencv: imread, Scharr, normalise, imwrite 16-bit): %.0f ms, %.1f MB\n", cvMs, cvBytes / 1e6);
    std::printf("  vkdemo normals (GPU) / OpenCV: time %.2f, file size %.2f\n", gpuMs / cvMs,
                double(std::filesystem::file_size(output)) / cvBytes);
  }
  else
    std::printf("  OpenCV comparison skipped: python3-opencv is not installed (apt-get install python3-opencv)\n");
  std::filesystem::remove_all(dir);
}

struct BenchTangentsOptions {
  int segments = 1000, rings = 500;
  int reps = 5;
  bool blender = true;
};

// A UV sphere laid out as Blender's primitive_uv_sphere_add() makes it, triangulated: quads
// between rings split in two, a triangle fan at each pole whose pole corners each have their
// own u. segments × rings = 1000 × 500 gives 998,000 triangles.
Mesh makeUvSphere(int segments, int rings) {
  Mesh m;
  const auto add = [&](double theta, double phi, glm::vec2 uv) {
    const glm::vec3 p(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)), float(std::sin(theta) * std::sin(phi)));
    m.vertices.push_back({p, p, uv, glm::vec4(0)});
  };
  for (int j = 1; j < rings; ++j)
    for (int i = 0; i <= segments; ++i)
      add(std::numbers::pi * j / rings, 2 * std::numbers::pi * i / segments, {float(i) / segments, float(j) / rings});
  const uint32_t poles = uint32_t(m.vertices.size());
  for (int i = 0; i < segments; ++i) {
    add(0, 0, {(i + 0.5f) / segments, 0.0f});
    add(std::numbers::pi, 0, {(i + 0.5f) / segments, 1.0f});
  }
  const auto at = [&](int i, int j) { return uint32_t((j - 1) * (segments + 1) + i); };
  for (int i = 0; i < segments; ++i) {
    // Counter-clockwise seen from outside: t grows southward, u eastward (toward +phi).
    m.indices.insert(m.indices.end(), {poles + 2 * uint32_t(i), at(i + 1, 1), at(i, 1)});
    m.indices.insert(m.indices.end(), {poles + 2 * uint32_t(i) + 1, at(i, rings - 1), at(i + 1, rings - 1)});
    for (int j = 1; j + 1 < rings; ++j)
      m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1)});
  }
  return m;
}

// Blender's own MikkTSpace (Mesh.calc_tangents(), in-process) on the same sphere, built from
// arrays so that making it takes seconds, not minutes: the median of 3, in ms, or a negative
// number without a `blender` on the PATH or when its script fails.
double blenderTangentsMs(int segments, int rings, const std::filesystem::path& dir) {
  static const char* const kScript = R"py(import time, bpy, numpy as np
theta = np.pi * np.arange(1, R) / R
phi = 2 * np.pi * np.arange(S) / S
ring = np.stack([np.outer(np.sin(theta), np.cos(phi)), np.outer(np.cos(theta), np.ones(S)),
                 np.outer(np.sin(theta), np.sin(phi))], -1).reshape(-1, 3)
co = np.vstack([ring, [[0, 1, 0], [0, -1, 0]]]).astype(np.float32)
north, south = len(ring), len(ring) + 1
def at(i, j): return (j - 1) * S + i % S
tri, uv = [], []
for i in range(S):
    tri.append((north, at(i + 1, 1), at(i, 1))); uv.append(((i + .5) / S, 0, (i + 1) / S, 1 / R, i / S, 1 / R))
    tri.append((south, at(i, R - 1), at(i + 1, R - 1))); uv.append(((i + .5) / S, 1, i / S, (R - 1) / R, (i + 1) / S, (R - 1) / R))
i = np.arange(S)[:, None]; j = np.arange(1, R - 1)[None, :]
I = np.broadcast_to(i, (S, R - 2)).ravel(); J = np.broadcast_to(j, (S, R - 2)).ravel()
a, b, c, d = (J - 1) * S + I, (J - 1) * S + (I + 1) % S, J * S + (I + 1) % S, J * S + I
quads = np.stack([a, b, c, a, c, d], -1).reshape(-1, 3)
u0, u1, t0, t1 = I / S, (I + 1) / S, J / R, (J + 1) / R
quv = np.stack([u0, t0, u1, t0, u1, t1, u0, t0, u1, t1, u0, t1], -1).reshape(-1, 6)
tris = np.vstack([np.array(tri), quads]).astype(np.int32)
uvs = np.vstack([np.array(uv), quv]).reshape(-1, 2)
uvs[:, 1] = 1 - uvs[:, 1]  # Blender's v grows up the image
me = bpy.data.meshes.new("sphere")
me.vertices.add(len(co)); me.vertices.foreach_set("co", co.ravel())
me.loops.add(tris.size); me.loops.foreach_set("vertex_index", tris.ravel())
me.polygons.add(len(tris)); me.polygons.foreach_set("loop_start", np.arange(0, tris.size, 3, dtype=np.int32))
me.polygons.foreach_set("loop_total", np.full(len(tris), 3, dtype=np.int32))
me.polygons.foreach_set("use_smooth", np.ones(len(tris), dtype=bool))
me.update(calc_edges=True)
layer = me.uv_layers.new(name="UVMap"); layer.data.foreach_set("uv", uvs.astype(np.float32).ravel())
times = []
for k in range(3):
    t = time.perf_counter(); me.calc_tangents(); times.append(time.perf_counter() - t); me.free_tangents()
print("BLENDER_TANGENTS_MS %.1f %d" % (sorted(times)[1] * 1e3, len(me.polygons)), [round(x * 1e3) for x in times])
)py";
  const std::string script = (dir / "blender_tangents.py").string();
  FILE* f = std::fopen(script.c_str(), "w");
  if (!f) return -1;
  std::fprintf(f, "S, R = %d, %d\n", segments, rings);
  std::fputs(kScript, f);
  std::fclose(f);
  const std::string command = "blender -b --factory-startup --python " + script + " 2>/dev/null";
  FILE* p = popen(command.c_str(), "r");
  if (!p) return -1;
  double ms = -1;
  char line[256];
  while (std::fgets(line, sizeof line, p)) {
    double value;
    if (std::sscanf(line, "BLENDER_TANGENTS_MS %lf", &value) == 1) ms = value;
  }
  pclose(p);
  return ms;
}

// User + system time of the whole process (all threads): on a shared machine it moves less
// with the neighbours' load than wall time does.
double processCpuMs() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

void benchTangents(const BenchTangentsOptions& o) {
  const Mesh sphere = makeUvSphere(o.segments, o.rings);
  std::printf("tangents on a %dx%d UV sphere: %zu triangles, %zu vertices, median of %d, %d threads (TBB)\n",
              o.segments, o.rings, sphere.indices.size() / 3, sphere.vertices.size(), o.reps,
              tbb::this_task_arena::max_concurrency());
  for (TangentMethod method : {TangentMethod::MikkTSpace, TangentMethod::Average}) {
    std::vector<double> ms, cpuMs;
    TangentReport report;
    for (int i = 0; i < o.reps; ++i) {
      Mesh m = sphere;
      const double cpu0 = processCpuMs();
      const auto t0 = std::chrono::steady_clock::now();
      report = computeTangents(m, method);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      cpuMs.push_back(processCpuMs() - cpu0);
    }
    std::printf("  %-10s %8.1f ms wall (best %.1f), %.1f ms CPU  (%zu vertices split, %zu degenerate, %zu without uv "
                "area)\n",
                toString(method), median(ms), *std::min_element(ms.begin(), ms.end()), median(cpuMs),
                report.verticesAdded, report.degenerateTriangles, report.zeroUvAreaTriangles);
  }
  auto dir = std::filesystem::temp_directory_path() / ("vkdemo-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // The whole `vkdemo tangents` on the same sphere as a .glb: parse, tangents, splits, write.
  const std::string glb = (dir / "sphere.glb").string(), out = (dir / "sphere-tangents.glb").string();
  writeSphere(glb, o.segments, o.rings);
  std::vector<double> command;
  for (int i = 0; i < std::min(o.reps, 5); ++i) command.push_back(timeCommand({"vkdemo", "tangents", glb, "-o", out}));
  std::printf("  vkdemo tangents on it as a %.0f MB .glb: %.0f ms, the whole command (best %.0f; %.0f MB written)\n",
              double(std::filesystem::file_size(glb)) / 1e6, median(command),
              *std::min_element(command.begin(), command.end()), double(std::filesystem::file_size(out)) / 1e6);
  const double blender = o.blender ? blenderTangentsMs(o.segments, o.rings, dir) : 0.0;
  std::filesystem::remove_all(dir);
  if (!o.blender) return;
  if (blender >= 0)
    std::printf("  Blender 3.4 Mesh.calc_tangents() on the same sphere: %.1f ms\n", blender);
  else
    std::printf("  Blender comparison skipped: no `blender` on the PATH, or its script failed (it needs "
                "apt-get install blender python3-numpy)\n");
}

} // namespace

Runner addBenchCommand(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks: GPU times per pass from timestamp queries");
  bench->require_subcommand(1);
  auto n = std::make_shared<BenchNormalsOptions>();
  CLI::App* normals = bench->add_subcommand("normals", "Normal-map compute pass vs. memory-bandwidth floor and --cpu; "
                                                       "the whole command vs. OpenCV");
  normals->add_option("--size", n->size,
                      "Square image size, at most what one band of the device's texel buffers holds (8192 on lavapipe)")
      ->check(numberIn({16, 16384, false, false, true}));
  normals->add_option("--reps", n->reps, "Repetitions (median reported)")->check(numberIn({1, 100, false, false, true}));
  normals->add_flag("!--no-end-to-end", n->endToEnd, "Skip the PNG-to-PNG comparison with OpenCV");
  normals->add_flag("!--no-cpu", n->cpu, "Skip the --cpu reference column (prints 0)");
  addDeviceOptions(*normals, n->device);
  auto t = std::make_shared<BenchTangentsOptions>();
  CLI::App* tangents = bench->add_subcommand("tangents", "Both tangent methods on a UV sphere of about a million "
                                                         "triangles; Blender's MikkTSpace beside them if installed");
  tangents->add_option("--segments", t->segments, "Segments around the sphere")->check(CLI::Range(3, 4000));
  tangents->add_option("--rings", t->rings, "Rings from pole to pole")->check(CLI::Range(3, 4000));
  tangents->add_option("--reps", t->reps, "Repetitions (median reported)")->check(CLI::Range(1, 100));
  tangents->add_flag("!--no-blender", t->blender, "Skip the Blender comparison");
  Runner render = addBenchRenderCommand(*bench);
  Runner load = addBenchLoadCommand(*bench);
  Runner heights = addBenchHeightsCommand(*bench);
  Runner bake = addBenchBakeCommand(*bench);
  return [n, normals, t, tangents, render, load, heights, bake] {
    if (normals->parsed()) benchNormals(*n);
    if (tangents->parsed()) benchTangents(*t);
    render();
    load();
    heights();
    bake();
  };
}

} // namespace vkdemo
