#version 460
// One level of the specular environment: the radiance convolved with GGX of the level's
// roughness, with the split-sum assumption N = V = R. Filtered importance sampling (Křivánek &
// Colbert 2008): each sample reads the source at the mip level whose texels cover the sample's
// share of the lobe, so few samples give a smooth result.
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
  float roughness = env.params.x;
  if (roughness <= 0.0) {
    imageStore(target, p, vec4(textureLod(source, equirectUv(n), 0.0).rgb, 1.0));
    return;
  }
  float alpha = roughness * roughness;
  uint samples = uint(env.params.z);
  // Solid angle of one source texel at level 0 (equirectangular, averaged over latitude).
  float texelSolidAngle = 4.0 * PI / (env.params.y * env.params.y * 0.5);
  vec3 sum = vec3(0.0);
  float weight = 0.0;
  for (uint i = 0u; i < samples; ++i) {
    vec3 h = sampleGgx(hammersley(i, samples), alpha, n);
    vec3 l = reflect(-n, h);
    float nDotL = dot(n, l);
    if (nDotL <= 0.0) continue;
    float nDotH = max(dot(n, h), 0.0);
    // pdf of l = D(h)(n·h) / (4 v·h), and v = n.
    float pdf = ggxD(nDotH, alpha) * 0.25 + 1e-6;
    float sampleSolidAngle = 1.0 / (float(samples) * pdf);
    float lod = max(0.5 * log2(sampleSolidAngle / texelSolidAngle) + 1.0, 0.0);
    sum += textureLod(source, equirectUv(l), lod).rgb * nDotL;
    weight += nDotL;
  }
  imageStore(target, p, vec4(sum / max(weight, 1e-6), 1.0));
}
