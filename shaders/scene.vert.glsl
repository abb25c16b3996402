#version 460
// World-space surface attributes for the fragment shader (or the tessellation stages).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "include/scene_interface.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;
layout(location = 3) in vec4 inTangent; // xyz = T', w = m (SPEC.md §4)

layout(location = 0) out vec3 outWorldPos;
layout(location = 1) out vec3 outNormal;
layout(location = 2) out vec4 outTangent;
layout(location = 3) out vec2 outUv;

void main() {
  vec4 world = draw.model * vec4(inPosition, 1.0);
  mat3 m = mat3(draw.model);
  outWorldPos = world.xyz;
  outNormal = m * inNormal;
  outTangent = vec4(m * inTangent.xyz, inTangent.w);
  outUv = inUv;
  gl_Position = frame.viewProj * world;
}
