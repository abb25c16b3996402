// Shared by C++ and GLSL: the multigrid Poisson solver of `vkdemo heights` (heights.comp.glsl,
// src/gpu/heights_pass.h; the CPU reference is src/core/heights.cpp).
#ifndef VKDEMO_HEIGHTS_H
#define VKDEMO_HEIGHTS_H

#ifndef VKDEMO_GLSL
#include <cstdint>
namespace vkdemo::shader {
using uint = std::uint32_t;
#endif

// One invocation per texel; 64 lanes along a row.
#define HEIGHTS_GROUP_X 64

// The KERNEL specialisation constant.
#define HEIGHTS_SMOOTH 0   // one colour of red-black Gauss-Seidel, from one buffer into the other
#define HEIGHTS_RESTRICT 1 // coarse f = area-weighted mean of the fine residual (or of f); coarse u = 0
#define HEIGHTS_PROLONG 2  // fine u = (or +=) coarse u interpolated bilinearly

// Every level of each of u, scratch and f lives in one r32f texel buffer, at its offset.
#define HEIGHTS_BINDING_U 0
#define HEIGHTS_BINDING_SCRATCH 1
#define HEIGHTS_BINDING_F 2

struct HeightsParams {
  uint fineOffset, fineWidth, fineHeight, fineShiftX;
  uint fineShiftY, coarseOffset, coarseWidth, coarseHeight;
  uint coarseShiftX, coarseShiftY, imageWidth, imageHeight;
  uint colour; // smooth: the colour updated, (x + y) & 1
  uint flag;   // smooth: 0 reads u and writes scratch, 1 the reverse; restrict: residual; prolong: add
};

#ifndef VKDEMO_GLSL
} // namespace vkdemo::shader
#endif
#endif
