#version 460
// One mip level from the level above: the mean of each 2×2 block (a box filter, exact for even
// sizes; an odd size's last row or column is left out, as a 2:1 reduction must). Colour
// textures are read through their sRGB view, so the mean is of linear light, and written back
// sRGB-encoded through a UNORM view (sRGB formats cannot be storage images).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = MIPS_GROUP, local_size_y = MIPS_GROUP) in;
layout(constant_id = 0) const int ENCODE_SRGB = 0;
// Views of one level each (the level above, the level written): a view of the whole chain would
// read, as far as synchronisation goes, the very level being written.
layout(set = 0, binding = MIPS_BINDING_SOURCE) uniform sampler2D source;
layout(set = 0, binding = MIPS_BINDING_TARGET) uniform writeonly image2D target;

vec3 toSrgb(vec3 c) {
  vec3 lo = c * 12.92, hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
  return mix(hi, lo, lessThanEqual(c, vec3(0.0031308)));
}

void main() {
  ivec2 size = imageSize(target);
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= size.x || p.y >= size.y) return;
  ivec2 src = textureSize(source, 0) - 1;
  ivec2 q = 2 * p;
  vec4 sum = texelFetch(source, min(q, src), 0) + texelFetch(source, min(q + ivec2(1, 0), src), 0) +
             texelFetch(source, min(q + ivec2(0, 1), src), 0) + texelFetch(source, min(q + ivec2(1, 1), src), 0);
  vec4 mean = 0.25 * sum;
  if (ENCODE_SRGB != 0) mean.rgb = toSrgb(mean.rgb);
  imageStore(target, p, mean);
}
