#version 460
// Tangent-space normal map from a height field (SPEC.md §1–§2).
// Same arithmetic as vkdemo::normalMapCpu (src/core/heightfield.cpp), which the tests compare against.
//
// Each invocation does NORMALMAP_COLUMNS = 4 adjacent columns of NORMALMAP_ROWS rows, as vec4s:
// on lavapipe every per-invocation load is a gather across the SIMD lanes, so one vec4 load in
// place of four scalar ones is the main saving. The rows read stay in registers as the
// invocation walks down, so each row costs three vec4 loads (left, middle, right) per 4 texels.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "shared.h"

layout(local_size_x = NORMALMAP_GROUP_X, local_size_y = 1, local_size_z = 1) in;

// Specialisation constants rather than push constants: each combination gets a pipeline in
// which the untaken filters, edge modes and encodings are compiled away.
layout(constant_id = 0) const int FILTER = FILTER_CENTRAL4;
layout(constant_id = 1) const int WRAP = WRAP_REPEAT;
layout(constant_id = 2) const int OUTPUT = OUTPUT_RGBA8;
// Width a multiple of 4: rows start on vec4 boundaries, so loads and stores are whole vec4s.
// Other widths take the scalar path (per-column loads with edge addressing, per-texel stores).
layout(constant_id = 3) const bool ALIGNED = true;

layout(push_constant) uniform PushBlock { NormalMapParams params; };

// A band of rows, with NORMALMAP_HALO rows above and below already edge-resolved by the host.
// Two views of each buffer: vec4s for the aligned path, scalars for the other.
layout(std430, binding = NORMALMAP_BINDING_HEIGHTS) readonly buffer Heights4 { vec4 heights4[]; };
layout(std430, binding = NORMALMAP_BINDING_HEIGHTS) readonly buffer Heights { float heights[]; };
layout(std430, binding = NORMALMAP_BINDING_NORMALS) writeonly buffer Normals4 { uvec4 normals4[]; };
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

uvec4 quantize(vec4 c, float maxValue) { return uvec4(floor(clamp(c, 0.0, 1.0) * maxValue + 0.5)); }

uint x0; // first of this invocation's columns

// Columns x0 … x0+3 of input row `row`.
vec4 loadMid(uint row) {
  if (ALIGNED) return heights4[(row * params.width + x0) >> 2];
  vec4 v;
  for (int k = 0; k < 4; ++k) v[k] = heights[row * params.width + uint(wrapColumn(int(x0) + k, int(params.width)))];
  return v;
}

// Columns x0−4 … x0−1 (left) and x0+4 … x0+7 (right) of input row `row`, whose middle is `mid`.
void loadSides(uint row, vec4 mid, out vec4 left, out vec4 right) {
  uint width = params.width;
  if (ALIGNED) {
    uint q = (row * width + x0) >> 2, rowStart = (row * width) >> 2, rowEnd = rowStart + (width >> 2);
    bool first = x0 == 0, last = x0 + 4 == width;
    // At the row's ends the neighbour vec4 is the other end (repeat) or comes from `mid` (clamp, mirror).
    left = heights4[first ? (WRAP == WRAP_REPEAT ? rowEnd - 1 : q) : q - 1];
    right = heights4[last ? (WRAP == WRAP_REPEAT ? rowStart : q) : q + 1];
    if (WRAP == WRAP_CLAMP) {
      left = first ? vec4(mid.x) : left;
      right = last ? vec4(mid.w) : right;
    } else if (WRAP == WRAP_MIRROR) {
      left = first ? mid.wzyx : left;
      right = last ? mid.wzyx : right;
    }
  } else {
    uint base = row * width;
    for (int k = 0; k < 4; ++k) {
      left[k] = heights[base + uint(wrapColumn(int(x0) + k - 4, int(width)))];
      right[k] = heights[base + uint(wrapColumn(int(x0) + k + 4, int(width)))];
    }
  }
}

// Heights at columns x+1 and x−1 (x = x0 … x0+3) of a row given as left, mid, right.
vec4 plus1(vec4 l, vec4 m, vec4 r) { return vec4(m.yzw, r.x); }
vec4 minus1(vec4 l, vec4 m, vec4 r) { return vec4(l.w, m.xyz); }

void store(uint r, uvec4 a, uvec4 b, uvec4 c, uvec4 d) {
  // a … d: the uints of texels x0 … x0+3 in OUTPUT's layout (1, 2 or 4 uints a texel; the unused tail ignored).
  const uint words = OUTPUT == OUTPUT_RGBA8 ? 1 : (OUTPUT == OUTPUT_RGBA16 ? 2 : 4);
  uint texel = r * params.width + x0;
  if (ALIGNED) {
    uint q = texel * words / 4;
    if (OUTPUT == OUTPUT_RGBA8) {
      normals4[q] = uvec4(a.x, b.x, c.x, d.x);
    } else if (OUTPUT == OUTPUT_RGBA16) {
      normals4[q] = uvec4(a.xy, b.xy);
      normals4[q + 1] = uvec4(c.xy, d.xy);
    } else {
      normals4[q] = a;
      normals4[q + 1] = b;
      normals4[q + 2] = c;
      normals4[q + 3] = d;
    }
  } else {
    uvec4 t[4] = uvec4[4](a, b, c, d);
    for (uint k = 0; k < 4; ++k) {
      if (x0 + k >= params.width) break;
      for (uint w = 0; w < words; ++w) normals[(texel + k) * words + w] = t[k][w];
    }
  }
}

void main() {
  x0 = gl_GlobalInvocationID.x * NORMALMAP_COLUMNS;
  if (x0 >= params.width) return;
  uint row0 = gl_GlobalInvocationID.y * NORMALMAP_ROWS;
  if (row0 >= params.rows) return;
  uint rowEnd = min(row0 + NORMALMAP_ROWS, params.rows);

  // Window of the rows around the current one (slot 2 = current row). Middles always;
  // the 3×3 kernels also keep each row's x−1 and x+1 (lo, hi).
  vec4 mid[5], lo[5], hi[5];
  vec4 l, r;
  // Input row of output row `row` at offset d is row + d + HALO.
  for (int d = -RADIUS; d < RADIUS; ++d) {
    uint row = row0 + uint(d + NORMALMAP_HALO);
    mid[d + 2] = loadMid(row);
    if (SMOOTHED) {
      loadSides(row, mid[d + 2], l, r);
      lo[d + 2] = minus1(l, mid[d + 2], r);
      hi[d + 2] = plus1(l, mid[d + 2], r);
    }
  }

  [[unroll]] for (uint i = 0; i < NORMALMAP_ROWS; ++i) {
    uint row = row0 + i;
    if (row >= rowEnd) break;
    const int s = 2 + RADIUS; // slot of the row entering the window
    uint entering = row + uint(RADIUS + NORMALMAP_HALO);
    mid[s] = loadMid(entering);
    if (SMOOTHED) {
      loadSides(entering, mid[s], l, r);
      lo[s] = minus1(l, mid[s], r);
      hi[s] = plus1(l, mid[s], r);
    } else {
      loadSides(row + uint(NORMALMAP_HALO), mid[2], l, r); // only the current row's taps go across
    }

    vec4 gx, gRow; // gRow: derivative down the rows
    if (FILTER == FILTER_CENTRAL) {
      gx = (plus1(l, mid[2], r) - minus1(l, mid[2], r)) * 0.5;
      gRow = (mid[3] - mid[1]) * 0.5;
    } else if (FILTER == FILTER_CENTRAL4) {
      vec4 plus2 = vec4(mid[2].zw, r.xy), minus2 = vec4(l.zw, mid[2].xy);
      // Differences first, as the CPU reference does: a flat field gives exactly 0.
      gx = (8.0 * (plus1(l, mid[2], r) - minus1(l, mid[2], r)) - (plus2 - minus2)) * (1.0 / 12.0);
      gRow = (8.0 * (mid[3] - mid[1]) - (mid[4] - mid[0])) * (1.0 / 12.0);
    } else {
      float side = FILTER == FILTER_SOBEL ? 1.0 : 3.0;
      float centre = FILTER == FILTER_SOBEL ? 2.0 : 10.0;
      float norm = 1.0 / (2.0 * (2.0 * side + centre));
      gx = (side * (hi[1] - lo[1]) + centre * (hi[2] - lo[2]) + side * (hi[3] - lo[3])) * norm;
      gRow = (side * (lo[3] - lo[1]) + centre * (mid[3] - mid[1]) + side * (hi[3] - hi[1])) * norm;
    }
    // n = normalize(-S gx, +S gRow, 1) (dh/dy up the image is -gRow), four texels at a time;
    // v · inversesqrt(dot(v, v)) with dot's order, as glm::normalize does.
    vec4 nx = -params.strength * gx, ny = params.strength * gRow;
    vec4 inv = inversesqrt(nx * nx + ny * ny + 1.0);
    vec4 cx = 0.5 * (nx * inv) + 0.5, cy = 0.5 * (ny * inv) + 0.5, cz = 0.5 * inv + 0.5;

    if (OUTPUT == OUTPUT_RGBA8) {
      uvec4 qy = quantize(cy, 255.0);
      // DirectX flips green after quantising, so it is exactly 255 − G (ties included).
      if (params.greenSign < 0.0) qy = 255u - qy;
      uvec4 p = quantize(cx, 255.0) | (qy << 8) | (quantize(cz, 255.0) << 16) | 0xff000000u;
      store(row, uvec4(p.x), uvec4(p.y), uvec4(p.z), uvec4(p.w));
    } else if (OUTPUT == OUTPUT_RGBA16) {
      uvec4 qy = quantize(cy, 65535.0);
      if (params.greenSign < 0.0) qy = 65535u - qy;
      uvec4 rg = quantize(cx, 65535.0) | (qy << 16), ba = quantize(cz, 65535.0) | 0xffff0000u;
      store(row, uvec4(rg.x, ba.x, 0, 0), uvec4(rg.y, ba.y, 0, 0), uvec4(rg.z, ba.z, 0, 0), uvec4(rg.w, ba.w, 0, 0));
    } else {
      if (params.greenSign < 0.0) cy = 1.0 - cy;
      uvec4 one = uvec4(floatBitsToUint(1.0));
      uvec4 ux = floatBitsToUint(cx), uy = floatBitsToUint(cy), uz = floatBitsToUint(cz);
      store(row, uvec4(ux.x, uy.x, uz.x, one.x), uvec4(ux.y, uy.y, uz.y, one.y), uvec4(ux.z, uy.z, uz.z, one.z),
            uvec4(ux.w, uy.w, uz.w, one.w));
    }

    for (int k = 2 - RADIUS; k < 2 + RADIUS; ++k) {
      mid[k] = mid[k + 1];
      if (SMOOTHED) {
        lo[k] = lo[k + 1];
        hi[k] = hi[k + 1];
      }
    }
  }
}
