#version 460
// Tangent-space normal map from a height field (SPEC.md §1–§2).
// Same arithmetic as vkdemo::normalMapCpu (src/core/maps/heightfield.cpp), which the tests compare against.
//
// Each invocation does NORMALMAP_COLUMNS = 4 adjacent columns of NORMALMAP_ROWS rows, as vec4s:
// on lavapipe (llvmpipe) time goes almost entirely to memory operations, so the kernel does as
// few as it can. The rows read stay in registers as the invocation walks down, so each row costs
// one vec4 fetch (middle) and the one or two side taps per side the filter needs, per 4 texels;
// each output row is one 16-byte store (8-bit) or two (16-bit) per 4 texels.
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
// Texel buffers, not SSBOs: llvmpipe turns an SSBO access with a per-lane address into a loop
// over the SIMD lanes with a bounds-check branch per lane and component, while a texel fetch is
// one vector gather per component and an image store one branch per lane for a whole texel.
// Two views of each buffer: 4 × 32 bits for the aligned path (four heights, or four packed
// RGBA8 texels, per element), 32 bits for the other.
layout(binding = NORMALMAP_BINDING_HEIGHTS4) uniform samplerBuffer heights4;
layout(binding = NORMALMAP_BINDING_HEIGHTS) uniform samplerBuffer heights;
layout(binding = NORMALMAP_BINDING_NORMALS4, rgba32ui) uniform writeonly uimageBuffer normals4;
layout(binding = NORMALMAP_BINDING_NORMALS, r32ui) uniform writeonly uimageBuffer normals;

const int RADIUS = FILTER == FILTER_CENTRAL4 ? 2 : 1;
const bool SMOOTHED = FILTER == FILTER_SOBEL || FILTER == FILTER_SCHARR;

int wrapColumn(int x, int n) {
  if (WRAP == WRAP_REPEAT) return ((x % n) + n) % n;
  if (WRAP == WRAP_CLAMP) return clamp(x, 0, n - 1);
  int period = 2 * n; // mirror, repeating the edge texel like MIRRORED_REPEAT
  int m = ((x % period) + period) % period;
  return m < n ? m : period - 1 - m;
}

// wrapColumn for x in [−2, n + 2) when n ≥ 4 (the aligned path): selects instead of the
// divisions, which llvmpipe does lane by lane.
int wrapNear(int x, int n) {
  if (WRAP == WRAP_REPEAT) return x < 0 ? x + n : (x >= n ? x - n : x);
  if (WRAP == WRAP_CLAMP) return clamp(x, 0, n - 1);
  return x < 0 ? -1 - x : (x >= n ? 2 * n - 1 - x : x);
}

uvec4 quantize(vec4 c, float maxValue) { return uvec4(floor(clamp(c, 0.0, 1.0) * maxValue + 0.5)); }

uint x0; // first of this invocation's columns

// Height at column x (any integer, edge-addressed) of input row `row`.
float heightAt(uint row, int x) {
  int n = int(params.width);
  return texelFetch(heights, int(row * params.width) + (ALIGNED ? wrapNear(x, n) : wrapColumn(x, n))).x;
}

// Columns x0 … x0+3 of input row `row`.
vec4 loadMid(uint row) {
  if (ALIGNED) return texelFetch(heights4, int((row * params.width + x0) >> 2));
  int x = int(x0);
  return vec4(heightAt(row, x), heightAt(row, x + 1), heightAt(row, x + 2), heightAt(row, x + 3));
}

// The taps outside x0 … x0+3 of input row `row`: left = columns (x0−2, x0−1), right = (x0+4, x0+5).
// Only the ones the filter uses are fetched (a 3×3 kernel or central difference reaches one column out).
void loadSides(uint row, out vec2 left, out vec2 right) {
  int x = int(x0);
  left = vec2(0.0, heightAt(row, x - 1));
  right = vec2(heightAt(row, x + 4), 0.0);
  if (RADIUS == 2) {
    left.x = heightAt(row, x - 2);
    right.y = heightAt(row, x + 5);
  }
}

// Heights at columns x+1 and x−1 (x = x0 … x0+3) of a row given as left, mid, right.
vec4 plus1(vec2 l, vec4 m, vec2 r) { return vec4(m.yzw, r.x); }
vec4 minus1(vec2 l, vec4 m, vec2 r) { return vec4(l.y, m.xyz); }

void store(uint r, uvec4 a, uvec4 b, uvec4 c, uvec4 d) {
  // a … d: the uints of texels x0 … x0+3 in OUTPUT's layout (1, 2 or 4 uints a texel; the unused tail ignored).
  const uint words = OUTPUT == OUTPUT_RGBA8 ? 1 : (OUTPUT == OUTPUT_RGBA16 ? 2 : 4);
  uint texel = r * params.width + x0;
  if (ALIGNED) {
    uint q = texel * words / 4;
    if (OUTPUT == OUTPUT_RGBA8) {
      imageStore(normals4, int(q), uvec4(a.x, b.x, c.x, d.x));
    } else if (OUTPUT == OUTPUT_RGBA16) {
      imageStore(normals4, int(q), uvec4(a.xy, b.xy));
      imageStore(normals4, int(q + 1), uvec4(c.xy, d.xy));
    } else {
      imageStore(normals4, int(q), a);
      imageStore(normals4, int(q + 1), b);
      imageStore(normals4, int(q + 2), c);
      imageStore(normals4, int(q + 3), d);
    }
  } else {
    uvec4 t[4] = uvec4[4](a, b, c, d);
    for (uint k = 0; k < 4; ++k) {
      if (x0 + k >= params.width) break;
      for (uint w = 0; w < words; ++w) imageStore(normals, int((texel + k) * words + w), uvec4(t[k][w]));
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
  vec2 l, r;
  // Input row of output row `row` at offset d is row + d + HALO.
  for (int d = -RADIUS; d < RADIUS; ++d) {
    uint row = row0 + uint(d + NORMALMAP_HALO);
    mid[d + 2] = loadMid(row);
    if (SMOOTHED) {
      loadSides(row, l, r);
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
      loadSides(entering, l, r);
      lo[s] = minus1(l, mid[s], r);
      hi[s] = plus1(l, mid[s], r);
    } else {
      loadSides(row + uint(NORMALMAP_HALO), l, r); // only the current row's taps go across
    }

    vec4 gx, gRow; // gRow: derivative down the rows
    if (FILTER == FILTER_CENTRAL) {
      gx = (plus1(l, mid[2], r) - minus1(l, mid[2], r)) * 0.5;
      gRow = (mid[3] - mid[1]) * 0.5;
    } else if (FILTER == FILTER_CENTRAL4) {
      vec4 plus2 = vec4(mid[2].zw, r), minus2 = vec4(l, mid[2].xy);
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
