// The compute pass of `vkdemo heights`: the multigrid Poisson solve of core/maps/heights.h on the GPU
// (heights.comp.glsl). The renderer can call it too: create the pass once, a solve per size,
// write the right-hand side into solve.f's mapped memory, record, submit; level 0 of solve.u then
// holds the heights (mean not removed).
#pragma once
#include "core/maps/heights.h"
#include "gpu/descriptors.h"
#include "gpu/resources.h"
#include "heights.h"

#include <array>
#include <functional>
#include <map>
#include <tuple>

namespace vkdemo {

struct HeightsPass {
  std::array<VkShaderModule, HEIGHTS_KERNELS> modules{}; // heights.comp.K, loaded on first use
  DescriptorSetLayout setLayout;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  std::map<std::tuple<int, Wrap, int>, VkPipeline> pipelines; // (kernel, wrap, source), created on first use
};

void createHeightsPass(const Context& ctx, HeightsPass& pass);
// Runs a small solve with `wrap` (64×64: every kernel, 4-wide and per-texel), so that each
// pipeline is compiled before the real one: llvmpipe compiles a compute shader's machine code at
// its first dispatch, seconds for these on lavapipe (docs/heights.md, "The solver"), which the
// command hides behind the image's decoding.
void warmHeightsPipelines(const Context& ctx, HeightsPass& pass, Wrap wrap);
void destroyHeightsPass(const Context& ctx, HeightsPass& pass);

// The buffers of one solve: every multigrid level of u (host-readable), scratch (device) and f
// (host-writable), each one r32f texel buffer.
struct HeightsSolve {
  int width = 0, height = 0;
  Wrap wrap = Wrap::Repeat;
  std::vector<MultigridLevel> levels;
  Buffer u, scratch, f;
  std::array<VkBufferView, HEIGHTS_BINDINGS> views{}; // one per binding (heights.h)
  VkDescriptorSet set = VK_NULL_HANDLE;
};

// Throws when the levels do not fit the device's texel buffers (maxTexelBufferElements floats).
void createHeightsSolve(const Context& ctx, HeightsPass& pass, HeightsSolve& solve, int width, int height, Wrap wrap);
void destroyHeightsSolve(const Context& ctx, HeightsPass& pass, HeightsSolve& solve);

// Records full multigrid and the schedule's V-cycles; f (level 0) must have been written and
// flushed. Ends with the shader writes to u made visible to the host. Returns the dispatch count.
int recordHeightsSolve(VkCommandBuffer cmd, const Context& ctx, HeightsPass& pass, const HeightsSolve& solve,
                        const MultigridSchedule& schedule = {});

// One whole sweep of smoothing (a width that is a multiple of 4: one pass), one residual
// restriction from `level` to the next, one prolongation of a correction onto `level`, or full
// multigrid's interpolation of a solution onto it: the benchmark times each alone
// (recordHeightsSolve is made of them).
enum class HeightsStep { Sweep, Restrict, Prolong, Interpolate };
void recordHeightsStep(VkCommandBuffer cmd, const Context& ctx, HeightsPass& pass, const HeightsSolve& solve,
                       HeightsStep step, int level);

struct HeightsStats {
  double solveMs = 0;  // GPU time of the solve (timestamp queries)
  double uploadMs = 0; // host: right-hand side into mapped memory
  double downloadMs = 0; // host: what `use` does with the mapped heights (the copy, for the vector form)
  int dispatches = 0;
};

// Flushes f (level 0, written by the caller into solve.f's mapped memory), records and runs the
// solve, and hands level 0 of u (mean not removed) to `use` where it lies in mapped memory, so
// that a caller that only scales and writes it needs no copy.
void solveHeightsGpu(const Context& ctx, HeightsPass& pass, const HeightsSolve& solve,
                     const std::function<void(const float* u)>& use, HeightsStats* stats = nullptr,
                     const MultigridSchedule& schedule = {});

// The whole GPU path: gradients → f (on the host, as the reference) → u, mean removed.
std::vector<float> integrateHeightsGpu(const Context& ctx, HeightsPass& pass, const GradientField& g, Wrap wrap,
                                       HeightsStats* stats = nullptr, const MultigridSchedule& schedule = {});
// The same, handing u to `use` as solveHeightsGpu does.
void integrateHeightsGpu(const Context& ctx, HeightsPass& pass, const GradientField& g, Wrap wrap,
                         const std::function<void(const float* u)>& use, HeightsStats* stats = nullptr,
                         const MultigridSchedule& schedule = {});

} // namespace vkdemo
