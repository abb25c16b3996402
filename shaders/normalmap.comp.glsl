#version 460
// Tangent-space normal map from a height field (SPEC.md §1–§2).
// Same arithmetic as vkdemo::normalMapCpu (src/core/heightfield.cpp), which the tests compare against.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "shared.h"

layout(local_size_x = NORMALMAP_GROUP_X, local_size_y = 1, local_size_z = 1) in;

// Specialisation constants rather than push constants: each combination gets a pipeline in
// which the untaken filters, edge modes and encodings are compiled away.
layout(constant_id = 0) const int FILTER = FILTER_CENTRAL4;
layout(constant_id = 1) const int WRAP = WRAP_REPEAT;
layout(constant_id = 2) const int OUTPUT = OUTPUT_RGBA8;

layout(push_constant) uniform PushBlock { NormalMapParams params; };

// A band of rows, with NORMALMAP_HALO rows above and below already edge-resolved by the host.
layout(std430, binding = NORMALMAP_BINDING_HEIGHTS) readonly buffer Heights { float heights[]; };
layout(std430, binding = NORMALMAP_BINDING_NORMALS) writeonly buffer Normals { uint normals[]; };

const int RADIUS = FILTER == FILTER_CENTRAL4 ? 2 : 1;
const bool SMOOTHED = FILTER == FILTER_SOBEL || FILTER == FILTER_SCHARR;

int wrapColumn(int x, int n) {
  if (WRAP == WRAP_REPEAT) return ((x % n) + n) % n;
  if (WRAP == WRAP_CLAMP) return clamp(x, 0, n - 1);
  int period = 2 * n; // mirror, repeating the edge texel like MIRRORED_REPEAT
  int m = ((x % period) + period) % period;
  return m < n ? m : period - 1 - m;
}

uint quantize(float c, float maxValue) { return uint(floor(clamp(c, 0.0, 1.0) * maxValue + 0.5)); }

// Window of the five rows around the current one (slot 2 = current row), five columns each
// (slot 2 = this invocation's column). Only the taps the filter uses are ever loaded.
float win[5][5];

void loadRow(int slot, uint inputRow, int cols[5]) {
  uint base = inputRow * params.width;
  for (int k = 2 - RADIUS; k <= 2 + RADIUS; ++k) win[slot][k] = heights[base + uint(cols[k])];
}

void main() {
  uint x = gl_GlobalInvocationID.x;
  if (x >= params.width) return;
  uint row0 = gl_GlobalInvocationID.y * NORMALMAP_ROWS;
  if (row0 >= params.rows) return;
  uint rowEnd = min(row0 + NORMALMAP_ROWS, params.rows);

  // One column per invocation: edge addressing is resolved once, not once per row.
  int cols[5];
  for (int k = 0; k < 5; ++k) cols[k] = wrapColumn(int(x) + k - 2, int(params.width));

  // Input row of output row r at offset d is r + d + HALO.
  for (int d = -RADIUS; d < RADIUS; ++d) loadRow(d + 2, row0 + uint(d + NORMALMAP_HALO), cols);

  [[unroll]] for (uint i = 0; i < NORMALMAP_ROWS; ++i) {
    uint r = row0 + i;
    if (r >= rowEnd) break;
    loadRow(2 + RADIUS, r + uint(RADIUS + NORMALMAP_HALO), cols);

    float gx, gRow; // gRow: derivative down the rows
    if (FILTER == FILTER_CENTRAL) {
      gx = (win[2][3] - win[2][1]) * 0.5;
      gRow = (win[3][2] - win[1][2]) * 0.5;
    } else if (FILTER == FILTER_CENTRAL4) {
      gx = (win[2][0] - 8.0 * win[2][1] + 8.0 * win[2][3] - win[2][4]) * (1.0 / 12.0);
      gRow = (win[0][2] - 8.0 * win[1][2] + 8.0 * win[3][2] - win[4][2]) * (1.0 / 12.0);
    } else {
      float side = FILTER == FILTER_SOBEL ? 1.0 : 3.0;
      float mid = FILTER == FILTER_SOBEL ? 2.0 : 10.0;
      float norm = 1.0 / (2.0 * (2.0 * side + mid));
      gx = (side * (win[1][3] - win[1][1]) + mid * (win[2][3] - win[2][1]) + side * (win[3][3] - win[3][1])) * norm;
      gRow = (side * (win[3][1] - win[1][1]) + mid * (win[3][2] - win[1][2]) + side * (win[3][3] - win[1][3])) * norm;
    }
    // dh/dy up the image is -gRow, so n = normalize(-S gx, +S gRow, 1).
    vec3 n = normalize(vec3(-params.strength * gx, params.strength * gRow, 1.0));
    n.y *= params.greenSign;
    vec3 c = 0.5 * n + 0.5;

    uint texel = r * params.width + x;
    if (OUTPUT == OUTPUT_RGBA8) {
      normals[texel] = quantize(c.x, 255.0) | (quantize(c.y, 255.0) << 8) | (quantize(c.z, 255.0) << 16) | (255u << 24);
    } else if (OUTPUT == OUTPUT_RGBA16) {
      normals[2 * texel] = quantize(c.x, 65535.0) | (quantize(c.y, 65535.0) << 16);
      normals[2 * texel + 1] = quantize(c.z, 65535.0) | (65535u << 16);
    } else {
      normals[4 * texel] = floatBitsToUint(c.x);
      normals[4 * texel + 1] = floatBitsToUint(c.y);
      normals[4 * texel + 2] = floatBitsToUint(c.z);
      normals[4 * texel + 3] = floatBitsToUint(1.0);
    }

    for (int s = 2 - RADIUS; s < 2 + RADIUS; ++s) win[s] = win[s + 1];
  }
}
