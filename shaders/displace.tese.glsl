#version 460
// Displacement: each generated vertex moves along the interpolated normal to the relief,
// p + D·(h − 1)·N (SPEC.md §1), the surface the other modes approximate.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "include/scene_interface.glsl"

// fractional_odd_spacing: the vertices slide continuously as an edge's level changes, where
// equal_spacing rounds levels up to whole numbers, so that a small change of view or of
// --edge-px re-tessellated whole patches at once (popping). Still crack-free: an edge's level
// depends only on its two end points, and both patches sharing it split it alike.
// cw: with p = u·p0 + v·p1 + w·p2 the generated triangles keep the input's winding.
layout(triangles, fractional_odd_spacing, cw) in;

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

// The mip level of the height read: level 0 for a fixed tessellation level (the reference).
// For adaptive tessellation, from the sampling theorem: vertices Δ texels apart represent the
// heights' frequencies below 1/(2Δ), and nothing above. A mip level 2^L texels wide is a box
// filter, which passes frequency f by sinc(π f 2^L); at the vertices' limit 1/(2Δ) that stays
// above 0.9 only while 2^L ≤ Δ/2. So L = log2(Δ) − 1: the coarsest level that keeps all the
// vertices can represent. One texel per vertex (L = log2 Δ) halves the amplitude of detail at
// that limit and flattens the stones' shoulders; finer levels add only what the vertices alias.
// It depends on the vertex's position only, never on its patch, so both patches along an edge
// move its vertices alike.
float heightLod(vec3 p) {
  if (frame.tessLevel > 0.0) return 0.0;
  float worldPerPixel = distance(frame.cameraPos, p) * frame.pixelSize;
  float texelsPerVertex = worldPerPixel * frame.edgePx * float(textureSize(heightMap, 0).x) / draw.worldPerUv;
  return max(log2(texelsPerVertex) - 1.0, 0.0);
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
  precise float h = textureLod(heightMap, material.heightTexCoord != 0u ? uv1 : uv, heightLod(p)).r;
  p += n * (frame.reliefDepth * (h - 1.0));
  outWorldPos = p;
  outNormal = n;
  outTangent = vec4(w.x * inTangent[0].xyz + w.y * inTangent[1].xyz + w.z * inTangent[2].xyz, inTangent[0].w);
  outUv = uv;
  outUv1 = uv1;
  gl_Position = frame.viewProj * vec4(p, 1.0);
}
