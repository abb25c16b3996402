#version 460
// Displacement: each generated vertex moves along the interpolated normal to the relief,
// p + D·(h − 1)·N (SPEC.md §1), the surface the other modes approximate.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "include/scene_interface.glsl"

// equal_spacing: integer levels, the same on both sides of every shared edge.
// cw: with p = u·p0 + v·p1 + w·p2 the generated triangles keep the input's winding.
layout(triangles, equal_spacing, cw) in;

layout(location = 0) in vec3 inWorldPos[];
layout(location = 1) in vec3 inNormal[];
layout(location = 2) in vec4 inTangent[];
layout(location = 3) in vec2 inUv[];
layout(location = 4) in vec2 inUv1[];

layout(location = 0) out vec3 outWorldPos;
layout(location = 1) out vec3 outNormal;
layout(location = 2) out vec4 outTangent;
layout(location = 3) out vec2 outUv;
layout(location = 4) out vec2 outUv1;

// The mip level of the height read: level 0 for a fixed tessellation level (the reference);
// for adaptive tessellation the level whose texels are as far apart as the generated vertices
// (edge-px pixels), so distant relief does not alias into noise. It depends on the vertex's
// position only, never on its patch, so both patches along an edge move its vertices alike.
float heightLod(vec3 p) {
  if (frame.tess.x > 0.0) return 0.0;
  float worldPerPixel = distance(frame.cameraPos.xyz, p) * frame.tess.w;
  float texelsPerVertex = worldPerPixel * frame.tess.y * float(textureSize(heightMap, 0).x) / draw.params.x;
  return max(log2(texelsPerVertex), 0.0);
}

void main() {
  vec3 w = gl_TessCoord;
  // precise: a vertex on an edge shared by two patches must come out bit-identical from both,
  // which fused multiply-adds chosen differently per patch would break (cracks).
  precise vec3 p = w.x * inWorldPos[0] + w.y * inWorldPos[1] + w.z * inWorldPos[2];
  precise vec3 n = normalize(w.x * inNormal[0] + w.y * inNormal[1] + w.z * inNormal[2]);
  precise vec2 uv = w.x * inUv[0] + w.y * inUv[1] + w.z * inUv[2];
  precise vec2 uv1 = w.x * inUv1[0] + w.y * inUv1[1] + w.z * inUv1[2];
  // Heights live in the normal texture's texture coordinate set.
  precise float h = textureLod(heightMap, material.texCoords1.y > 0.5 ? uv1 : uv, heightLod(p)).r;
  p += n * (frame.relief.x * (h - 1.0));
  outWorldPos = p;
  outNormal = n;
  outTangent = vec4(w.x * inTangent[0].xyz + w.y * inTangent[1].xyz + w.z * inTangent[2].xyz, inTangent[0].w);
  outUv = uv;
  outUv1 = uv1;
  gl_Position = frame.viewProj * vec4(p, 1.0);
}
