#include "gpu/heights_pass.h"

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

VkPipeline pipelineFor(const Context& ctx, HeightsPass& pass, int kernel, Wrap wrap) {
  auto key = std::make_pair(kernel, wrap);
  if (auto it = pass.pipelines.find(key); it != pass.pipelines.end()) return it->second;
  int32_t constants[2] = {kernel, wrap == Wrap::Repeat ? WRAP_REPEAT : WRAP_CLAMP};
  VkSpecializationMapEntry entries[2] = {{0, 0, 4}, {1, 4, 4}};
  VkSpecializationInfo spec{2, entries, sizeof(constants), constants};
  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = pass.module;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = &spec;
  info.layout = pass.layout;
  VkPipeline pipeline;
  VK_CHECK(vkCreateComputePipelines(ctx.device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline));
  pass.pipelines[key] = pipeline;
  return pipeline;
}

// Records the same steps as the reference's Solver (core/heights.cpp), each a dispatch followed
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
  void dispatch(int kernel, const shader::HeightsParams& p, int width, int height) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelineFor(ctx, pass, kernel, solve.wrap));
    vkCmdPushConstants(cmd, pass.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(p), &p);
    vkCmdDispatch(cmd, uint32_t((width + HEIGHTS_GROUP_X - 1) / HEIGHTS_GROUP_X), uint32_t(height), 1);
    VkMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    barrier.srcStageMask = barrier.dstStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    barrier.srcAccessMask = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &barrier;
    vkCmdPipelineBarrier2(cmd, &dep);
    dispatches++;
  }
  void smooth(int l, int sweeps) {
    const int next = l + 1 < int(solve.levels.size()) ? l + 1 : l;
    shader::HeightsParams p = params(l, next);
    for (int s = 0; s < sweeps; ++s)
      for (uint32_t colour : {0u, 1u}) {
        p.colour = colour;
        p.flag = colour; // colour 0: u → scratch; colour 1: scratch → u
        dispatch(HEIGHTS_SMOOTH, p, solve.levels[l].width, solve.levels[l].height);
      }
  }
  void restrictDown(int l, bool residual) {
    shader::HeightsParams p = params(l, l + 1);
    p.flag = residual ? 1 : 0;
    dispatch(HEIGHTS_RESTRICT, p, solve.levels[l + 1].width, solve.levels[l + 1].height);
  }
  void prolongUp(int l, bool add) {
    shader::HeightsParams p = params(l, l + 1);
    p.flag = add ? 1 : 0;
    dispatch(HEIGHTS_PROLONG, p, solve.levels[l].width, solve.levels[l].height);
  }
  void vCycle(int l) {
    if (l + 1 == int(solve.levels.size())) return;
    smooth(l, schedule.preSmooth);
    restrictDown(l, true);
    vCycle(l + 1);
    prolongUp(l, true);
    smooth(l, schedule.postSmooth);
  }
  void fullMultigrid() {
    const int last = int(solve.levels.size()) - 1;
    for (int l = 0; l < last; ++l) restrictDown(l, false);
    for (int l = last - 1; l >= 0; --l) {
      prolongUp(l, false);
      vCycle(l);
    }
    for (int k = 0; k < schedule.vCycles; ++k) vCycle(0);
  }
};

} // namespace

void createHeightsPass(const Context& ctx, HeightsPass& pass) {
  pass.module = loadShader(ctx, "heights.comp");
  VkDescriptorSetLayoutBinding bindings[3];
  for (uint32_t b = 0; b < 3; ++b)
    bindings[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  createPipelineLayout(ctx, bindings, 3, {VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(shader::HeightsParams)},
                       pass.setLayout, pass.layout);
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, 12};
  VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  poolInfo.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  poolInfo.maxSets = 4;
  poolInfo.poolSizeCount = 1;
  poolInfo.pPoolSizes = &size;
  VK_CHECK(vkCreateDescriptorPool(ctx.device, &poolInfo, nullptr, &pass.pool));
}

void destroyHeightsPass(const Context& ctx, HeightsPass& pass) {
  for (auto& [key, pipeline] : pass.pipelines) vkDestroyPipeline(ctx.device, pipeline, nullptr);
  vkDestroyDescriptorPool(ctx.device, pass.pool, nullptr);
  vkDestroyPipelineLayout(ctx.device, pass.layout, nullptr);
  vkDestroyDescriptorSetLayout(ctx.device, pass.setLayout, nullptr);
  vkDestroyShaderModule(ctx.device, pass.module, nullptr);
  pass = {};
}

size_t heightsMaxTexels(const Context& ctx) {
  // The levels add up to at most 4/3 of the image (a third more, plus rounding up on odd sizes).
  return size_t(ctx.properties.limits.maxTexelBufferElements) * 3 / 4 - 64;
}

void createHeightsSolve(const Context& ctx, HeightsPass& pass, HeightsSolve& solve, int width, int height, Wrap wrap) {
  if (!heightsWrapSupported(wrap)) throw std::runtime_error("heights: wrap must be repeat or clamp");
  std::vector<MultigridLevel> levels = multigridLevels(width, height);
  const size_t texels = multigridTexels(levels);
  if (texels > ctx.properties.limits.maxTexelBufferElements)
    throw std::runtime_error("image of " + std::to_string(width) + "x" + std::to_string(height) +
                             " texels: its multigrid levels exceed the device's texel buffers (" +
                             std::to_string(ctx.properties.limits.maxTexelBufferElements) + " floats); use --cpu");
  solve.width = width;
  solve.height = height;
  solve.wrap = wrap;
  solve.levels = std::move(levels);
  const VkDeviceSize bytes = VkDeviceSize(texels) * sizeof(float);
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT;
  // On failure part-way, destroyHeightsSolve releases what was made (null handles are skipped).
  try {
    createBuffer(ctx, solve.u, bytes, usage, MemoryUse::Readback);
    createBuffer(ctx, solve.scratch, bytes, usage, MemoryUse::DeviceOnly);
    createBuffer(ctx, solve.f, bytes, usage, MemoryUse::Upload);
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = pass.pool;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &pass.setLayout;
    VK_CHECK(vkAllocateDescriptorSets(ctx.device, &alloc, &solve.set));
    const Buffer* buffers[3] = {&solve.u, &solve.scratch, &solve.f};
    const uint32_t bindings[3] = {HEIGHTS_BINDING_U, HEIGHTS_BINDING_SCRATCH, HEIGHTS_BINDING_F};
    VkWriteDescriptorSet writes[3]{};
    for (int i = 0; i < 3; ++i) {
      VkBufferViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
      viewInfo.buffer = buffers[i]->buffer;
      viewInfo.format = VK_FORMAT_R32_SFLOAT;
      viewInfo.range = bytes;
      VK_CHECK(vkCreateBufferView(ctx.device, &viewInfo, nullptr, &solve.views[i]));
      writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      writes[i].dstSet = solve.set;
      writes[i].dstBinding = bindings[i];
      writes[i].descriptorCount = 1;
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
      writes[i].pTexelBufferView = &solve.views[i];
    }
    vkUpdateDescriptorSets(ctx.device, 3, writes, 0, nullptr);
  } catch (...) {
    destroyHeightsSolve(ctx, pass, solve);
    throw;
  }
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
  hostReadBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
  return r.dispatches;
}

std::vector<float> integrateHeightsGpu(const Context& ctx, HeightsPass& pass, const GradientField& g, Wrap wrap,
                                       HeightsStats* stats, const MultigridSchedule& schedule) {
  HeightsSolve solve;
  GpuTimer timer;
  createHeightsSolve(ctx, pass, solve, g.width, g.height, wrap);
  std::vector<float> u;
  try {
    createGpuTimer(ctx, timer, 1);
    HeightsStats local;
    auto t0 = std::chrono::steady_clock::now();
    std::vector<float> f = poissonRhs(g, wrap);
    std::memcpy(solve.f.mapped, f.data(), f.size() * sizeof(float));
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
    const float* level0 = static_cast<const float*>(solve.u.mapped);
    u.assign(level0, level0 + size_t(g.width) * g.height);
    double mean = 0;
    for (float v : u) mean += v;
    mean /= double(u.size());
    for (float& v : u) v = float(v - mean);
    local.downloadMs = msSince(t0);
    if (stats) *stats = local;
  } catch (...) {
    destroyGpuTimer(ctx, timer);
    destroyHeightsSolve(ctx, pass, solve);
    throw;
  }
  destroyGpuTimer(ctx, timer);
  destroyHeightsSolve(ctx, pass, solve);
  return u;
}

} // namespace vkdemo
