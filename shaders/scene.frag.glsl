#version 460
// Every shading mode of SPEC.md §5, one pipeline per mode (MODE is a specialisation constant,
// so each pipeline contains only its own technique).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "include/scene_interface.glsl"
#include "include/relief.glsl"
#include "include/bump.glsl"
#include "include/parallax.glsl"
#include "include/pom.glsl"
#include "include/lighting.glsl"

layout(constant_id = 0) const int MODE = MODE_NORMAL;

layout(location = 0) in vec3 inWorldPos;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inTangent;
layout(location = 3) in vec2 inUv;

layout(location = 0) out vec4 outColor;

void main() {
  // Interpolation shortens and skews the frame: renormalise, re-orthogonalise, rebuild B' = m N×T'.
  vec3 n = normalize(inNormal);
  vec3 t = normalize(inTangent.xyz - dot(inTangent.xyz, n) * n);
  vec3 b = inTangent.w * cross(n, t);
  mat3 tbn = mat3(t, b, n); // tangent → world
  vec3 v = normalize(frame.cameraPos.xyz - inWorldPos);
  vec3 l = frame.lightDir.xyz;
  vec3 viewTs = transpose(tbn) * v; // orthonormal, so the transpose is the inverse

  // Derivatives of the unshifted uv, before any branch: see pom.glsl.
  vec2 uv = inUv;
  vec2 dx = dFdx(uv), dy = dFdy(uv);
  float shadow = 1.0;

  if (MODE == MODE_PARALLAX) {
    uv = parallaxUv(uv, viewTs, dx, dy);
  } else if (MODE == MODE_STEEP || MODE == MODE_POM) {
    ReliefHit hit = marchRelief(uv, viewTs, dx, dy, MODE == MODE_POM);
    uv = hit.uv;
    if (MODE == MODE_POM && frame.layers.z > 0.5) shadow = reliefShadow(hit, transpose(tbn) * l, dx, dy);
  }

  vec3 normalTs;
  if (MODE == MODE_DIFFUSE) normalTs = vec3(0.0, 0.0, 1.0);
  else if (MODE == MODE_BUMP) normalTs = bumpNormal(uv, dx, dy);
  else normalTs = normalize(2.0 * textureGrad(normalMap, uv, dx, dy).xyz - 1.0); // SPEC.md §1 decode

  vec3 albedo = textureGrad(albedoMap, uv, dx, dy).rgb; // sRGB texture: already linear here
  vec3 lit = shade(albedo, normalize(tbn * normalTs), n, l, v, shadow);
  outColor = vec4(lit, 1.0);
}
