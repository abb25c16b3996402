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
layout(location = 4) in vec2 inUv1[];

layout(location = 0) out vec3 outWorldPos[];
layout(location = 1) out vec3 outNormal[];
layout(location = 2) out vec4 outTangent[];
layout(location = 3) out vec2 outUv[];
layout(location = 4) out vec2 outUv1[];

vec2 toPixels(vec3 world) {
  vec4 clip = frame.viewProj * vec4(world, 1.0);
  // Points behind the eye: keep w positive so the edge gets the maximum level, not garbage.
  vec2 ndc = clip.xy / max(clip.w, 1e-3);
  return (ndc * 0.5 + 0.5) * frame.viewport;
}

float edgeLevel(vec3 a, vec3 b) {
  if (frame.tessLevel > 0.0) return frame.tessLevel;
  float pixels = distance(toPixels(a), toPixels(b));
  return clamp(pixels / frame.edgePx, 1.0, frame.maxTessLevel);
}

// Whether the patch, including everything its displacement can reach (down to D below each
// corner), lies entirely outside one plane of the view frustum. Culled patches generate nothing,
// which matters close up, where most of the slab is off screen. Neighbours keep their own edge
// levels, so culling opens no crack in anything visible.
bool outsideFrustum() {
  vec4 c[6];
  for (int i = 0; i < 3; ++i) {
    c[i] = frame.viewProj * vec4(inWorldPos[i], 1.0);
    c[i + 3] = frame.viewProj * vec4(inWorldPos[i] - normalize(inNormal[i]) * frame.reliefDepth, 1.0);
  }
  // Count, per plane, the points outside it: left, right, bottom, top, near, far.
  int outside[6] = int[6](0, 0, 0, 0, 0, 0);
  for (int i = 0; i < 6; ++i) {
    outside[0] += int(c[i].x < -c[i].w);
    outside[1] += int(c[i].x > c[i].w);
    outside[2] += int(c[i].y < -c[i].w);
    outside[3] += int(c[i].y > c[i].w);
    outside[4] += int(c[i].z < 0.0);
    outside[5] += int(c[i].z > c[i].w);
  }
  for (int p = 0; p < 6; ++p)
    if (outside[p] == 6) return true;
  return false;
}

void main() {
  outWorldPos[gl_InvocationID] = inWorldPos[gl_InvocationID];
  outNormal[gl_InvocationID] = inNormal[gl_InvocationID];
  outTangent[gl_InvocationID] = inTangent[gl_InvocationID];
  outUv[gl_InvocationID] = inUv[gl_InvocationID];
  outUv1[gl_InvocationID] = inUv1[gl_InvocationID];
  if (gl_InvocationID == 0) {
    if (outsideFrustum()) {
      gl_TessLevelOuter[0] = gl_TessLevelOuter[1] = gl_TessLevelOuter[2] = 0.0;
      gl_TessLevelInner[0] = 0.0;
      return;
    }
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
