#include "gpu/passes/heights_pass.h"

#include "core/io/huge_pages.h"
#include "core/io/scope_exit.h"

#include "heights.h"
#include "shared.h"

#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

namespace vkdemo {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

VkPipeline pipelineFor(const Context& ctx, HeightsPass& pass, int kernel, Wrap wrap, int fromScratch) {
  auto key = std::make_tuple(kernel, wrap, fromScratch);
  if (auto it = pass.pipelines.find(key); it != pass.pipelines.end()) return it->second;
  VkShaderModule& module = pass.modules[size_t(kernel)];
  if (module == VK_NULL_HANDLE) module = loadShader(ctx, ("heights.comp." + std::to_string(kernel)).c_str());
  int32_t constants[2] = {wrap == Wrap::Repeat ? WRAP_REPEAT : WRAP_CLAMP, fromScratch};
  VkSpecializationMapEntry entries[2] = {{0, 0, 4}, {1, 4, 4}};
  VkSpecializationInfo spec{2, entries, sizeof(constants), constants};
  VkPipeline pipeline = createComputePipeline(ctx, module, pass.layout, &spec);
  pass.pipelines[key] = pipeline;
  return pipeline;
}

// Records the same steps as the reference's Solver (core/maps/heights.cpp), each a dispatch followed
// by a barrier: every step reads what the one before wrote.
struct Recorder {
  VkCommandBuffer cmd;
  const Context& ctx;
  HeightsPass& pass;
  const HeightsSolve& solve;
  MultigridSchedule schedule;
  int dispatches = 0;

  shader::HeightsParams params(int fine, int coarse) const {
    const MultigridLevel& f = solve.levels[fine];
    const MultigridLevel& c = solve.levels[coarse];
    shader::HeightsParams p{};
    p.fineOffset = uint32_t(f.offset);
    p.fineWidth = uint32_t(f.width);
    p.fineHeight = uint32_t(f.height);
    p.fineShiftX = uint32_t(f.shiftX);
    p.fineShiftY = uint32_t(f.shiftY);
    p.coarseOffset = uint32_t(c.offset);
    p.coarseWidth = uint32_t(c.width);
    p.coarseHeight = uint32_t(c.height);
    p.coarseShiftX = uint32_t(c.shiftX);
    p.coarseShiftY = uint32_t(c.shiftY);
    p.imageWidth = uint32_t(solve.width);
    p.imageHeight = uint32_t(solve.height);
    return p;
  }
  void dispatch(int kernel, const shader::HeightsParams& p, int width, int height, int fromScratch = 0) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelineFor(ctx, pass, kernel, solve.wrap, fromScratch));
    vkCmdPushConstants(cmd, pass.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(p), &p);
    vkCmdDispatch(cmd, uint32_t((width + HEIGHTS_GROUP_X - 1) / HEIGHTS_GROUP_X), uint32_t(height), 1);
    memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                  VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                  VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_SAMPLED_READ_BIT |
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
    dispatches++;
  }
  void halfSweep(int l, uint32_t colour) {
    const MultigridLevel& level = solve.levels[l];
    shader::HeightsParams p = params(l, l + 1 < int(solve.levels.size()) ? l + 1 : l);
    p.colour = colour;
    p.flag = colour; // colour 0: u → scratch; colour 1: scratch → u
    dispatch(HEIGHTS_SMOOTH, p, level.width, level.height);
  }
  // Both colours in one pass (HEIGHTS_SWEEP4): u → scratch, or scratch → u.
  void wholeSweep(int l, uint32_t fromScratch) {
    const MultigridLevel& level = solve.levels[l];
    shader::HeightsParams p = params(l, l + 1 < int(solve.levels.size()) ? l + 1 : l);
    dispatch(HEIGHTS_SWEEP4, p, level.width / 4, (level.height + HEIGHTS_ROWS - 1) / HEIGHTS_ROWS, int(fromScratch));
  }
  void smooth(int l, int sweeps) {
    int s = 0;
    // Where the rows are whole vec4s, sweeps in pairs of whole-sweep passes (the pair leaves u in
    // u); else, and for an odd one left, two half-sweeps each. The results are the same.
    if (solve.levels[l].width % 4 == 0)
      for (; s + 2 <= sweeps; s += 2) {
        wholeSweep(l, 0);
        wholeSweep(l, 1);
      }
    for (; s < sweeps; ++s) {
      halfSweep(l, 0);
      halfSweep(l, 1);
    }
  }
  // The 4-wide kernels where the fine rows are whole vec4s (only those can find u in scratch).
  void restrictDown(int l, bool residual, bool inScratch = false) {
    shader::HeightsParams p = params(l, l + 1);
    p.flag = residual ? 1 : 0;
    const MultigridLevel& coarse = solve.levels[l + 1];
    if (solve.levels[l].width % 4 == 0)
      dispatch(HEIGHTS_RESTRICT4, p, (coarse.width + 1) / 2, coarse.height, int(inScratch));
    else dispatch(HEIGHTS_RESTRICT, p, coarse.width, coarse.height);
  }
  void prolongUp(int l, bool inScratch = false) {
    shader::HeightsParams p = params(l, l + 1);
    const MultigridLevel& fine = solve.levels[l];
    if (fine.width % 4 == 0)
      dispatch(HEIGHTS_PROLONG4, p, fine.width / 4, (fine.height + HEIGHTS_ROWS - 1) / HEIGHTS_ROWS, int(inScratch));
    else dispatch(HEIGHTS_PROLONG, p, fine.width, fine.height);
  }
  void interpolateUp(int l) {
    const MultigridLevel& fine = solve.levels[l];
    dispatch(HEIGHTS_INTERPOLATE, params(l, l + 1), (fine.width + 3) / 4, (fine.height + HEIGHTS_ROWS - 1) / HEIGHTS_ROWS);
  }
  void vCycle(int l) {
    if (l + 1 == int(solve.levels.size())) return;
    const int pre = schedule.pre(l), post = schedule.post(l);
    // An odd sweep before the correction, on a level of whole vec4s, is one pass that leaves u in
    // scratch: the residual is taken and the correction added there, and the first sweep after
    // brings u back (level 0's one sweep each way: two passes, not four half-sweeps).
    const bool viaScratch = solve.levels[l].width % 4 == 0 && pre % 2 == 1 && post >= 1;
    smooth(l, viaScratch ? pre - 1 : pre);
    if (viaScratch) wholeSweep(l, 0);
    restrictDown(l, true, viaScratch);
    vCycle(l + 1);
    prolongUp(l, viaScratch);
    if (viaScratch) wholeSweep(l, 1);
    smooth(l, viaScratch ? post - 1 : post);
  }
  void fullMultigrid() {
    const int last = int(solve.levels.size()) - 1;
    for (int l = 0; l < last; ++l) restrictDown(l, false);
    for (int l = last - 1; l >= 0; --l) {
      interpolateUp(l);
      vCycle(l);
    }
    for (int k = multigridVCycles(schedule, solve.width, solve.height, solve.wrap); k > 0; --k) vCycle(0);
  }
};

// Every binding of the set: which buffer, through which kind of view (heights.h).
enum class Which { U, Scratch, F };
struct ViewSpec {
  VkDescriptorType type;
  Which buffer;
  VkFormat format;
};
constexpr VkDescriptorType kStorage = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
constexpr VkDescriptorType kUniform = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
constexpr ViewSpec kViews[HEIGHTS_BINDINGS] = {
    {kStorage, Which::U, VK_FORMAT_R32_SFLOAT},             {kStorage, Which::Scratch, VK_FORMAT_R32_SFLOAT},
    {kStorage, Which::F, VK_FORMAT_R32_SFLOAT},             {kUniform, Which::U, VK_FORMAT_R32_SFLOAT},
    {kUniform, Which::U, VK_FORMAT_R32G32B32A32_SFLOAT},    {kUniform, Which::Scratch, VK_FORMAT_R32_SFLOAT},
    {kUniform, Which::Scratch, VK_FORMAT_R32G32B32A32_SFLOAT}, {kUniform, Which::F, VK_FORMAT_R32G32B32A32_SFLOAT},
    {kStorage, Which::U, VK_FORMAT_R32G32B32A32_SFLOAT},    {kStorage, Which::Scratch, VK_FORMAT_R32G32B32A32_SFLOAT},
    {kUniform, Which::F, VK_FORMAT_R32_SFLOAT},
};

} // namespace

// Solves (one descriptor set each) that may be alive at once on one pass.
constexpr uint32_t kHeightsSolvesAtOnce = 4;

void createHeightsPass(const Context& ctx, HeightsPass& pass) {
  std::vector<VkDescriptorSetLayoutBinding> bindings;
  for (uint32_t b = 0; b < HEIGHTS_BINDINGS; ++b) bindings.push_back({b, kViews[b].type, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
  createDescriptorSetLayout(ctx, pass.setLayout, bindings);
  pass.layout = createPipelineLayout(ctx, &pass.setLayout.layout, 1,
                                     {VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(shader::HeightsParams)});
  pass.pool = createDescriptorPool(ctx, pass.setLayout, kHeightsSolvesAtOnce, true);
}

void destroyHeightsPass(const Context& ctx, HeightsPass& pass) {
  for (auto& [key, pipeline] : pass.pipelines) vkDestroyPipeline(ctx.device, pipeline, nullptr);
  vkDestroyDescriptorPool(ctx.device, pass.pool, nullptr);
  vkDestroyPipelineLayout(ctx.device, pass.layout, nullptr);
  destroyDescriptorSetLayout(ctx, pass.setLayout);
  for (VkShaderModule module : pass.modules) vkDestroyShaderModule(ctx.device, module, nullptr);
  pass = {};
}

void createHeightsSolve(const Context& ctx, HeightsPass& pass, HeightsSolve& solve, int width, int height, Wrap wrap) {
  if (!heightsWrapSupported(wrap)) throw std::runtime_error("heights: wrap must be repeat or clamp");
  std::vector<MultigridLevel> levels = multigridLevels(width, height);
  const size_t texels = multigridTexels(levels);
  if (texels > ctx.properties.limits.maxTexelBufferElements)
    throw DeviceLimitError("image of " + std::to_string(width) + "x" + std::to_string(height) +
                           " texels: its multigrid levels exceed the device's texel buffers (" +
                           std::to_string(ctx.properties.limits.maxTexelBufferElements) + " floats)");
  solve.width = width;
  solve.height = height;
  solve.wrap = wrap;
  solve.levels = std::move(levels);
  // Whole 16-byte elements, so that every level's vec4s lie inside the RGBA32F views.
  const VkDeviceSize bytes = (VkDeviceSize(texels) * sizeof(float) + 15) / 16 * 16;
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
  // On failure part-way, destroyHeightsSolve releases what was made (null handles are skipped).
  ScopeExit onFailure([&] { destroyHeightsSolve(ctx, pass, solve); });
  createBuffer(ctx, solve.u, bytes, usage, MemoryUse::Readback);
  createBuffer(ctx, solve.scratch, bytes, usage, MemoryUse::DeviceOnly);
  createBuffer(ctx, solve.f, bytes, usage, MemoryUse::Upload);
  solve.set = allocateDescriptorSet(ctx, pass.pool, pass.setLayout);
  std::vector<DescriptorInfo> infos;
  for (uint32_t i = 0; i < HEIGHTS_BINDINGS; ++i) {
    const ViewSpec& spec = kViews[i];
    const Buffer& buffer = spec.buffer == Which::U ? solve.u : spec.buffer == Which::Scratch ? solve.scratch : solve.f;
    VkBufferViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    viewInfo.buffer = buffer.buffer;
    viewInfo.format = spec.format;
    viewInfo.range = bytes;
    VK_CHECK(vkCreateBufferView(ctx.device, &viewInfo, nullptr, &solve.views[i]));
    infos.emplace_back(solve.views[i]);
  }
  writeDescriptorSet(ctx, pass.setLayout, solve.set, infos);
  onFailure.dismiss();
}

void destroyHeightsSolve(const Context& ctx, HeightsPass& pass, HeightsSolve& solve) {
  if (solve.set != VK_NULL_HANDLE) VK_CHECK(vkFreeDescriptorSets(ctx.device, pass.pool, 1, &solve.set));
  for (VkBufferView view : solve.views) vkDestroyBufferView(ctx.device, view, nullptr);
  destroyBuffer(ctx, solve.f);
  destroyBuffer(ctx, solve.scratch);
  destroyBuffer(ctx, solve.u);
  solve = {};
}

int recordHeightsSolve(VkCommandBuffer cmd, const Context& ctx, HeightsPass& pass, const HeightsSolve& solve,
                       const MultigridSchedule& schedule) {
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pass.layout, 0, 1, &solve.set, 0, nullptr);
  Recorder r{cmd, ctx, pass, solve, schedule};
  r.fullMultigrid();
  memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
  return r.dispatches;
}

void recordHeightsStep(VkCommandBuffer cmd, const Context& ctx, HeightsPass& pass, const HeightsSolve& solve,
                       HeightsStep step, int level) {
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pass.layout, 0, 1, &solve.set, 0, nullptr);
  Recorder r{cmd, ctx, pass, solve, {}};
  if (step == HeightsStep::Sweep) r.wholeSweep(level, 0);
  else if (step == HeightsStep::Restrict) r.restrictDown(level, true);
  else if (step == HeightsStep::Prolong) r.prolongUp(level);
  else r.interpolateUp(level);
}

void warmHeightsPipelines(const Context& ctx, HeightsPass& pass, Wrap wrap) {
  const int n = 64;
  GradientField flat{n, n, std::vector<float>(size_t(n) * n, 0.0f), std::vector<float>(size_t(n) * n, 0.0f)};
  integrateHeightsGpu(ctx, pass, flat, wrap);
}

void solveHeightsGpu(const Context& ctx, HeightsPass& pass, const HeightsSolve& solve,
                     const std::function<void(const float* u)>& use, HeightsStats* stats,
                     const MultigridSchedule& schedule) {
  GpuTimer timer;
  ScopeExit release([&] { destroyGpuTimer(ctx, timer); });
  createGpuTimer(ctx, timer, 1);
  HeightsStats local;
  auto t0 = std::chrono::steady_clock::now();
  flushBuffer(ctx, solve.f);
  local.uploadMs = msSince(t0);

  VkCommandBuffer cmd = beginOneShot(ctx);
  resetGpuTimer(cmd, timer);
  uint32_t t = timePassBegin(cmd, timer);
  local.dispatches = recordHeightsSolve(cmd, ctx, pass, solve, schedule);
  timePassEnd(cmd, timer, t);
  submitAndWait(ctx, cmd);
  local.solveMs = readGpuTimes(ctx, timer)[0];

  t0 = std::chrono::steady_clock::now();
  invalidateBuffer(ctx, solve.u);
  use(static_cast<const float*>(solve.u.mapped));
  local.downloadMs = msSince(t0);
  if (stats) *stats = local;
}

void integrateHeightsGpu(const Context& ctx, HeightsPass& pass, const GradientField& g, Wrap wrap,
                         const std::function<void(const float* u)>& use, HeightsStats* stats,
                         const MultigridSchedule& schedule) {
  HeightsSolve solve;
  ScopeExit release([&] { destroyHeightsSolve(ctx, pass, solve); });
  createHeightsSolve(ctx, pass, solve, g.width, g.height, wrap);
  auto t0 = std::chrono::steady_clock::now();
  poissonRhs(g, wrap, static_cast<float*>(solve.f.mapped));
  const double rhsMs = msSince(t0);
  solveHeightsGpu(ctx, pass, solve, use, stats, schedule);
  if (stats) stats->uploadMs += rhsMs;
}

std::vector<float> integrateHeightsGpu(const Context& ctx, HeightsPass& pass, const GradientField& g, Wrap wrap,
                                       HeightsStats* stats, const MultigridSchedule& schedule) {
  std::vector<float> u;
  integrateHeightsGpu(
      ctx, pass, g, wrap,
      [&](const float* level0) {
        u = largeVector<float>(size_t(g.width) * g.height);
        std::copy(level0, level0 + u.size(), u.begin());
        removeMean(u);
      },
      stats, schedule);
  return u;
}

} // namespace vkdemo
