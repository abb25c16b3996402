#version 460
// Diffuse environment: E(n)/π = (1/π)∫ L(ω) max(n·ω, 0) dω, the outgoing radiance of a white
// Lambertian surface. Integrated over every texel of a small mip level of the source (its
// solid angle sin θ Δθ Δφ), exact for that resolution and free of sampling noise.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "include/env_common.glsl"

layout(set = 0, binding = ENV_BINDING_SOURCE) uniform sampler2D source;
layout(set = 0, binding = ENV_BINDING_TARGET, rgba16f) uniform writeonly image2D target;

void main() {
  ivec2 size = imageSize(target);
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= size.x || p.y >= size.y) return;
  vec3 n = equirectDirection((vec2(p) + 0.5) / vec2(size));
  // params.x: the source level integrated over, params.y/w: its width and height in texels.
  int level = int(env.params.x);
  ivec2 src = textureSize(source, level);
  vec3 sum = vec3(0.0);
  float dTheta = PI / float(src.y), dPhi = 2.0 * PI / float(src.x);
  for (int y = 0; y < src.y; ++y) {
    float theta = (float(y) + 0.5) * dTheta;
    float solidAngle = sin(theta) * dTheta * dPhi;
    for (int x = 0; x < src.x; ++x) {
      vec2 uv = (vec2(x, y) + 0.5) / vec2(src);
      float c = dot(n, equirectDirection(uv));
      if (c > 0.0) sum += texelFetch(source, ivec2(x, y), level).rgb * (c * solidAngle);
    }
  }
  imageStore(target, p, vec4(sum / PI, 1.0));
}
