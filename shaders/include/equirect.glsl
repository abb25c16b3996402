// The environment image's mapping (core/scene/environment.h), for the renderer's lookups and the
// prefiltering passes alike: +Y up, u = 0.5 toward −Z, growing toward +X (seen from inside).
#ifndef EQUIRECT_GLSL
#define EQUIRECT_GLSL

const float PI = 3.14159265358979;

vec2 equirectUv(vec3 d) { return vec2(0.5 + atan(d.x, -d.z) / (2.0 * PI), acos(clamp(d.y, -1.0, 1.0)) / PI); }

vec3 equirectDirection(vec2 uv) {
  float phi = (uv.x - 0.5) * 2.0 * PI, theta = uv.y * PI;
  return vec3(sin(theta) * sin(phi), cos(theta), -sin(theta) * cos(phi));
}

#endif
