#version 460
// The split-sum BRDF table (Karis 2013): for N·V (x) and roughness (y), the scale A and bias B
// with ∫ f_spec(l, v) (n·l) dl = F0·A + B for Schlick's Fresnel, GGX and Smith height-correlated
// visibility (the same terms as pbr.glsl's direct light).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "include/env_common.glsl"

layout(set = 0, binding = ENV_BINDING_TARGET, rgba16f) uniform writeonly image2D target;

float visibility(float nDotL, float nDotV, float alpha) {
  float a2 = alpha * alpha;
  float ggxV = nDotL * sqrt(nDotV * nDotV * (1.0 - a2) + a2);
  float ggxL = nDotV * sqrt(nDotL * nDotL * (1.0 - a2) + a2);
  return 0.5 / (ggxV + ggxL);
}

void main() {
  ivec2 size = imageSize(target);
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= size.x || p.y >= size.y) return;
  float nDotV = (float(p.x) + 0.5) / float(size.x);
  float roughness = (float(p.y) + 0.5) / float(size.y);
  float alpha = roughness * roughness;
  vec3 n = vec3(0.0, 0.0, 1.0);
  vec3 v = vec3(sqrt(1.0 - nDotV * nDotV), 0.0, nDotV);
  uint samples = uint(env.params.z);
  float a = 0.0, b = 0.0;
  for (uint i = 0u; i < samples; ++i) {
    vec3 h = sampleGgx(hammersley(i, samples), alpha, n);
    vec3 l = reflect(-v, h);
    float nDotL = l.z, nDotH = max(h.z, 0.0), vDotH = max(dot(v, h), 0.0);
    if (nDotL <= 0.0) continue;
    // f·(n·l)/pdf with pdf = D (n·h) / (4 v·h): D cancels.
    float g = visibility(nDotL, nDotV, alpha) * 4.0 * vDotH * nDotL / max(nDotH, 1e-6);
    float fc = pow(1.0 - vDotH, 5.0);
    a += (1.0 - fc) * g;
    b += fc * g;
  }
  imageStore(target, p, vec4(a / float(samples), b / float(samples), 0.0, 1.0));
}
