// `vkdemo bench normals|render`: GPU times from timestamp queries. Never part of the tests.
#include "cli/bench_util.h"
#include "cli/commands.h"
#include "cli/normals_command.h"
#include "cli/session.h"
#include "core/test_fields.h"
#include "gpu/normalmap_pass.h"
#include "shared.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <unistd.h>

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
  VkMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
  barrier.srcStageMask = barrier.dstStageMask = VK_PIPELINE_STAGE_2_TRANSFER_BIT;
  barrier.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT;
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.memoryBarrierCount = 1;
  dep.pMemoryBarriers = &barrier;
  for (int i = 0; i < reps; ++i) {
    vkCmdPipelineBarrier2(cmd, &dep);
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
  VkMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
  barrier.srcStageMask = barrier.dstStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
  barrier.srcAccessMask = barrier.dstAccessMask = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.memoryBarrierCount = 1;
  dep.pMemoryBarriers = &barrier;
  for (int i = 0; i < reps; ++i) {
    vkCmdPipelineBarrier2(cmd, &dep); // write-after-write on the output between repetitions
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
                "download %s, encode %.0f)\n",
                cpu ? " --cpu" : "", t.totalMs, t.decodeMs, t.uploadMs, t.kernelMs, t.computeWallMs, download.c_str(),
                t.encodeMs);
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
  if (ok && rc == 0)
    std::printf("  OpenCV (python3-opencv: imread, Scharr, normalise, imwrite 16-bit): %s ms\n", strtok(line, "\n"));
  else
    std::printf("  OpenCV comparison skipped: python3-opencv is not installed (apt-get install python3-opencv)\n");
  std::filesystem::remove_all(dir);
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
      ->check(CLI::Range(16, 16384));
  normals->add_option("--reps", n->reps, "Repetitions (median reported)")->check(CLI::Range(1, 100));
  normals->add_flag("!--no-end-to-end", n->endToEnd, "Skip the PNG-to-PNG comparison with OpenCV");
  normals->add_flag("!--no-cpu", n->cpu, "Skip the --cpu reference column (prints 0)");
  addDeviceOptions(*normals, n->device);
  Runner render = addBenchRenderCommand(*bench);
  Runner heights = addBenchHeightsCommand(*bench);
  return [n, normals, render, heights] {
    if (normals->parsed()) benchNormals(*n);
    render();
    heights();
  };
}

} // namespace vkdemo
