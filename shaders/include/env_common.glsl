// Shared by the environment prefiltering passes: GGX importance sampling on the Hammersley sequence.
#include "include/equirect.glsl"

layout(local_size_x = ENV_GROUP, local_size_y = ENV_GROUP) in;
layout(push_constant) uniform EnvBlock { EnvParams env; };

vec2 hammersley(uint i, uint n) {
  uint bits = bitfieldReverse(i);
  return vec2(float(i) / float(n), float(bits) * 2.3283064365386963e-10);
}

// A half vector drawn with density D(h)(n·h) around n, for GGX roughness α.
vec3 sampleGgx(vec2 xi, float alpha, vec3 n) {
  float a2 = alpha * alpha;
  float cosTheta = sqrt((1.0 - xi.y) / (1.0 + (a2 - 1.0) * xi.y));
  float sinTheta = sqrt(max(1.0 - cosTheta * cosTheta, 0.0));
  float phi = 2.0 * PI * xi.x;
  vec3 up = abs(n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 tx = normalize(cross(up, n));
  vec3 ty = cross(n, tx);
  return normalize(tx * (sinTheta * cos(phi)) + ty * (sinTheta * sin(phi)) + n * cosTheta);
}

float ggxD(float nDotH, float alpha) {
  float a2 = alpha * alpha;
  float d = nDotH * nDotH * (a2 - 1.0) + 1.0;
  return a2 / (PI * d * d);
}
