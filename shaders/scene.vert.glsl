#version 460
// World-space surface attributes for the fragment shader (or the tessellation stages).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "include/scene_interface.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;
layout(location = 3) in vec4 inTangent; // xyz = T', w = m (SPEC.md §4)
layout(location = 4) in vec2 inUv1;

layout(location = 0) out vec3 outWorldPos;
layout(location = 1) out vec3 outNormal;
layout(location = 2) out vec4 outTangent;
layout(location = 3) out vec2 outUv;
layout(location = 4) out vec2 outUv1;

void main() {
  vec4 world = draw.model * vec4(inPosition, 1.0);
  outWorldPos = world.xyz;
  // Normals by the inverse transpose (non-uniform scale keeps them perpendicular); tangents lie in
  // the surface, so they move with the model matrix itself. A mirroring transform reverses
  // N×T, so the handedness takes det's sign to keep B' = w·N×T' the transformed bitangent.
  outNormal = mat3(draw.normalMatrix[0].xyz, draw.normalMatrix[1].xyz, draw.normalMatrix[2].xyz) * inNormal;
  outTangent = vec4(mat3(draw.model) * inTangent.xyz, inTangent.w * draw.bitangentSign);
  outUv = inUv;
  outUv1 = inUv1;
  gl_Position = frame.viewProj * world;
}
