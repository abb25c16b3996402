#version 460
// Tessellation factors for displacement. Each edge's factor depends only on that edge's two
// end points (its projected length in pixels), so the two patches sharing an edge pick the same
// factor and the displaced surface has no cracks.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "include/scene_interface.glsl"

layout(vertices = 3) out;

layout(location = 0) in vec3 inWorldPos[];
layout(location = 1) in vec3 inNormal[];
layout(location = 2) in vec4 inTangent[];
layout(location = 3) in vec2 inUv[];

layout(location = 0) out vec3 outWorldPos[];
layout(location = 1) out vec3 outNormal[];
layout(location = 2) out vec4 outTangent[];
layout(location = 3) out vec2 outUv[];

vec2 toPixels(vec3 world) {
  vec4 clip = frame.viewProj * vec4(world, 1.0);
  // Points behind the eye: keep w positive so the edge gets the maximum level, not garbage.
  vec2 ndc = clip.xy / max(clip.w, 1e-3);
  return (ndc * 0.5 + 0.5) * frame.viewport.xy;
}

float edgeLevel(vec3 a, vec3 b) {
  if (frame.tess.x > 0.0) return frame.tess.x;
  float pixels = distance(toPixels(a), toPixels(b));
  return clamp(pixels / frame.tess.y, 1.0, frame.tess.z);
}

void main() {
  outWorldPos[gl_InvocationID] = inWorldPos[gl_InvocationID];
  outNormal[gl_InvocationID] = inNormal[gl_InvocationID];
  outTangent[gl_InvocationID] = inTangent[gl_InvocationID];
  outUv[gl_InvocationID] = inUv[gl_InvocationID];
  if (gl_InvocationID == 0) {
    // Outer level i belongs to the edge opposite vertex i.
    float e0 = edgeLevel(inWorldPos[1], inWorldPos[2]);
    float e1 = edgeLevel(inWorldPos[2], inWorldPos[0]);
    float e2 = edgeLevel(inWorldPos[0], inWorldPos[1]);
    gl_TessLevelOuter[0] = e0;
    gl_TessLevelOuter[1] = e1;
    gl_TessLevelOuter[2] = e2;
    gl_TessLevelInner[0] = max(e0, max(e1, e2));
  }
}
