#version 460
// One mip level from the level above: the mean of each 2×2 block (a box filter, exact for even
// sizes; an odd size's last row or column is left out, as a 2:1 reduction must). Colour
// textures are read through their sRGB view, so the mean is of linear light, and written back
// sRGB-encoded through a UNORM view (sRGB formats cannot be storage images).
//
// Normal maps (NORMAL_MAP) store a unit direction in RGB (c = 0.5n + 0.5) and in A the length
// |n̄| of the mean of the level-0 unit normals the texel covers (1 at level 0). Toksvig's
// specular anti-aliasing needs |n̄| over the whole footprint, not over the 2×2 block alone: the
// mean of four children's unnormalised means A·n is the unnormalised mean of their union, so
// each level gets it exactly from the level above; its direction is renormalised, so every
// level decodes to a unit normal as level 0 does, and the shader reads the spread from A alone.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = MIPS_GROUP, local_size_y = MIPS_GROUP) in;
layout(constant_id = 0) const int ENCODE_SRGB = 0;
layout(constant_id = 1) const bool NORMAL_MAP = false;
// Views of one level each (the level above, the level written): a view of the whole chain would
// read, as far as synchronisation goes, the very level being written.
layout(set = 0, binding = MIPS_BINDING_SOURCE) uniform sampler2D source;
layout(set = 0, binding = MIPS_BINDING_TARGET) uniform writeonly image2D target;

vec3 toSrgb(vec3 c) {
  vec3 lo = c * 12.92, hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
  return mix(hi, lo, lessThanEqual(c, vec3(0.0031308)));
}

// The unnormalised mean normal a texel stands for: its direction (decoded, renormalised against
// quantisation) times its footprint's mean length.
vec3 meanNormal(vec4 c) {
  vec3 n = 2.0 * c.rgb - 1.0;
  float len = length(n);
  return len > 0.0 ? n * (c.a / len) : vec3(0.0);
}

void main() {
  ivec2 size = imageSize(target);
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= size.x || p.y >= size.y) return;
  ivec2 src = textureSize(source, 0) - 1;
  ivec2 q = 2 * p;
  vec4 c00 = texelFetch(source, min(q, src), 0), c10 = texelFetch(source, min(q + ivec2(1, 0), src), 0);
  vec4 c01 = texelFetch(source, min(q + ivec2(0, 1), src), 0), c11 = texelFetch(source, min(q + ivec2(1, 1), src), 0);
  vec4 mean;
  if (NORMAL_MAP) {
    vec3 m = 0.25 * (meanNormal(c00) + meanNormal(c10) + meanNormal(c01) + meanNormal(c11));
    float len = length(m);
    // Normals that cancel out entirely have no direction: the flat one, with no length.
    mean = len > 0.0 ? vec4(0.5 * m / len + 0.5, len) : vec4(0.5, 0.5, 1.0, 0.0);
  } else {
    mean = 0.25 * (c00 + c10 + c01 + c11);
    if (ENCODE_SRGB != 0) mean.rgb = toSrgb(mean.rgb);
  }
  imageStore(target, p, mean);
}
