// Shared by C++ and GLSL: the multigrid Poisson solver of `vkdemo heights` (heights.comp.glsl,
// src/gpu/passes/heights_pass.h; the CPU reference is src/core/maps/heights.cpp).
#ifndef VKDEMO_HEIGHTS_H
#define VKDEMO_HEIGHTS_H

#ifndef VKDEMO_GLSL
#include <cstdint>
namespace vkdemo::shader {
using uint = std::uint32_t;
#endif

// One invocation per texel; 64 lanes along a row.
#define HEIGHTS_GROUP_X 64
// Sweeps on levels whose width is a multiple of 4 (HEIGHTS_SWEEP4): each invocation does 4
// columns down HEIGHTS_ROWS rows, the rows above and below kept in registers as it walks (as the
// normal-map kernel does), reading through uniform texel buffers as vec4s.
#define HEIGHTS_ROWS 8

// The kernels: each is its own SPIR-V module, heights.comp.K, compiled with HEIGHTS_KERNEL = K.
#define HEIGHTS_SMOOTH 0    // one colour of red-black Gauss-Seidel, from one buffer into the other
#define HEIGHTS_RESTRICT 1  // coarse f = area-weighted mean of the fine residual (or of f); coarse u = 0
#define HEIGHTS_PROLONG 2   // fine u += coarse u interpolated bilinearly (the coarse correction)
#define HEIGHTS_RESTRICT4 3 // HEIGHTS_RESTRICT, two coarse texels (4 × 2 fine) an invocation
#define HEIGHTS_PROLONG4 4  // HEIGHTS_PROLONG, four fine texels an invocation
#define HEIGHTS_SWEEP4 5    // a whole red-black sweep (both colours) in one pass, four columns an invocation
#define HEIGHTS_INTERPOLATE 6 // fine u = coarse u interpolated cubically (full multigrid's step up)
#define HEIGHTS_KERNELS 7

// Every level of each of u, scratch and f lives in one r32f texel buffer, at its offset.
#define HEIGHTS_BINDING_U 0
#define HEIGHTS_BINDING_SCRATCH 1
#define HEIGHTS_BINDING_F 2
// Views of the same buffers: every read goes through R32F / RGBA32F uniform texel buffers (a
// vector gather on llvmpipe, where a storage image load runs lane by lane); the 4-wide kernels
// write through RGBA32F storage texel buffers. Level offsets are multiples of 4 texels.
#define HEIGHTS_BINDING_U_READ 3
#define HEIGHTS_BINDING_U_READ4 4
#define HEIGHTS_BINDING_SCRATCH_READ 5
#define HEIGHTS_BINDING_SCRATCH_READ4 6
#define HEIGHTS_BINDING_F_READ4 7
#define HEIGHTS_BINDING_U_WRITE4 8
#define HEIGHTS_BINDING_SCRATCH_WRITE4 9
#define HEIGHTS_BINDING_F_READ 10
#define HEIGHTS_BINDINGS 11

struct HeightsParams {
  uint fineOffset, fineWidth, fineHeight, fineShiftX;
  uint fineShiftY, coarseOffset, coarseWidth, coarseHeight;
  uint coarseShiftX, coarseShiftY, imageWidth, imageHeight;
  uint colour; // smooth: the colour updated, (x + y) & 1
  uint flag;   // smooth, sweep: 0 reads u and writes scratch, 1 the reverse; restrict: residual
};

#ifndef VKDEMO_GLSL
} // namespace vkdemo::shader
#endif
#endif
