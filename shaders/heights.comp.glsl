#version 460
// Multigrid Poisson solver of `vkdemo heights`: the three steps of src/core/heights.cpp's
// reference (which the tests compare against), one per pipeline (KERNEL), one invocation per
// texel. Every level of u, scratch and f lives in one r32f texel buffer each, at its offset.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "heights.h"

layout(local_size_x = HEIGHTS_GROUP_X, local_size_y = 1, local_size_z = 1) in;

layout(constant_id = 0) const int KERNEL = HEIGHTS_SMOOTH;
layout(constant_id = 1) const int WRAP = WRAP_REPEAT; // WRAP_REPEAT or WRAP_CLAMP

layout(push_constant) uniform PushBlock { HeightsParams p; };

// Texel buffers: llvmpipe gathers a texel-buffer access per vector, where a storage-buffer access
// with per-lane addresses becomes a loop over the lanes (see normalmap.comp.glsl).
layout(binding = HEIGHTS_BINDING_U, r32f) uniform imageBuffer U;
layout(binding = HEIGHTS_BINDING_SCRATCH, r32f) uniform imageBuffer S;
layout(binding = HEIGHTS_BINDING_F, r32f) uniform imageBuffer F;

// One axis of a level: cell i covers image texels [i·2^shift, min((i+1)·2^shift, n0)).
struct Axis {
  int n0, shift, cells;
};
float axisBegin(Axis a, int i) { return float(i << a.shift); }
float axisEnd(Axis a, int i) { return float(min((i + 1) << a.shift, a.n0)); }
float axisWidth(Axis a, int i) { return axisEnd(a, i) - axisBegin(a, i); }
float axisCentre(Axis a, int i) { return 0.5 * (axisBegin(a, i) + axisEnd(a, i)); }

// Per-area coupling of cell i to neighbour j (across the seam when the step wraps). Between two
// whole cells (all but an odd size's last) it is 1/4^shift, exactly what the general formula
// gives: the fast path skips the divisions llvmpipe does lane by lane.
float axisCoupling(Axis a, int i, int j, bool towardsHigher) {
  if (max(i, j) < (a.n0 >> a.shift) && (towardsHigher ? j == i + 1 : j == i - 1))
    return 1.0 / float(1 << a.shift) / float(1 << a.shift);
  float distance = towardsHigher ? axisCentre(a, j) - axisCentre(a, i) : axisCentre(a, i) - axisCentre(a, j);
  if (distance <= 0.0) distance += float(a.n0);
  return 1.0 / (axisWidth(a, i) * distance);
}

// Left, right, up, down neighbour indices along their axes; −1 where there is no pair.
ivec4 neighbours(int x, int y, int w, int h) {
  if (WRAP == WRAP_REPEAT)
    return ivec4(w > 1 ? (x == 0 ? w - 1 : x - 1) : -1, w > 1 ? (x == w - 1 ? 0 : x + 1) : -1,
                 h > 1 ? (y == 0 ? h - 1 : y - 1) : -1, h > 1 ? (y == h - 1 ? 0 : y + 1) : -1);
  return ivec4(x > 0 ? x - 1 : -1, x < w - 1 ? x + 1 : -1, y > 0 ? y - 1 : -1, y < h - 1 ? y + 1 : -1);
}

float load(bool scratch, int i) { return scratch ? imageLoad(S, i).x : imageLoad(U, i).x; }

// (Σ_b c_ab u_b, Σ_b c_ab), in the reference's order.
vec2 coupling(bool scratch, int offset, int w, int h, Axis ax, Axis ay, int x, int y) {
  ivec4 n = neighbours(x, y, w, h);
  float sum = 0.0, degree = 0.0;
  if (n.x >= 0) {
    float c = axisCoupling(ax, x, n.x, false);
    sum += c * load(scratch, offset + y * w + n.x);
    degree += c;
  }
  if (n.y >= 0) {
    float c = axisCoupling(ax, x, n.y, true);
    sum += c * load(scratch, offset + y * w + n.y);
    degree += c;
  }
  if (n.z >= 0) {
    float c = axisCoupling(ay, y, n.z, false);
    sum += c * load(scratch, offset + n.z * w + x);
    degree += c;
  }
  if (n.w >= 0) {
    float c = axisCoupling(ay, y, n.w, true);
    sum += c * load(scratch, offset + n.w * w + x);
    degree += c;
  }
  return vec2(sum, degree);
}

// Interpolation on one axis between the coarse centres around fine cell i's centre: (i0, i1, t).
void coarseTap(Axis fine, Axis coarse, int i, out int i0, out int i1, out float t) {
  t = 0.0;
  if (coarse.cells == fine.cells) {
    i0 = i1 = i;
    return;
  }
  int parent = i >> 1;
  float q = axisCentre(fine, i);
  if (q < axisCentre(coarse, parent)) {
    i0 = parent - 1;
    i1 = parent;
  } else {
    i0 = parent;
    i1 = parent + 1;
  }
  if (coarse.cells == 1) {
    i0 = i1 = 0;
    return;
  }
  float c0, c1;
  if (WRAP == WRAP_CLAMP) {
    if (i0 < 0) i0 = i1;
    if (i1 >= coarse.cells) i1 = i0;
    if (i0 == i1) return;
    c0 = axisCentre(coarse, i0);
    c1 = axisCentre(coarse, i1);
  } else {
    c0 = i0 < 0 ? axisCentre(coarse, coarse.cells - 1) - float(coarse.n0) : axisCentre(coarse, i0);
    c1 = i1 >= coarse.cells ? axisCentre(coarse, 0) + float(coarse.n0) : axisCentre(coarse, i1);
    if (i0 < 0) i0 = coarse.cells - 1;
    if (i1 >= coarse.cells) i1 = 0;
  }
  t = (q - c0) / (c1 - c0);
}

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  const int fw = int(p.fineWidth), fh = int(p.fineHeight), fo = int(p.fineOffset);
  const int cw = int(p.coarseWidth), ch = int(p.coarseHeight), co = int(p.coarseOffset);
  const Axis fax = Axis(int(p.imageWidth), int(p.fineShiftX), fw), fay = Axis(int(p.imageHeight), int(p.fineShiftY), fh);
  const Axis cax = Axis(int(p.imageWidth), int(p.coarseShiftX), cw), cay = Axis(int(p.imageHeight), int(p.coarseShiftY), ch);

  if (KERNEL == HEIGHTS_SMOOTH) {
    if (x >= fw || y >= fh) return;
    const bool fromScratch = p.flag == 1u;
    int i = fo + y * fw + x;
    float v = load(fromScratch, i);
    if (uint((x + y) & 1) == p.colour) {
      vec2 c = coupling(fromScratch, fo, fw, fh, fax, fay, x, y);
      if (c.y > 0.0) v = (c.x + imageLoad(F, i).x) / c.y;
    }
    if (fromScratch) imageStore(U, i, vec4(v));
    else imageStore(S, i, vec4(v));
  } else if (KERNEL == HEIGHTS_RESTRICT) {
    // (x, y): a coarse texel
    if (x >= cw || y >= ch) return;
    const int sx = p.coarseShiftX > p.fineShiftX ? 2 : 1, sy = p.coarseShiftY > p.fineShiftY ? 2 : 1;
    float sum = 0.0, area = 0.0;
    for (int fy = y * sy; fy < min(y * sy + sy, fh); ++fy)
      for (int fx = x * sx; fx < min(x * sx + sx, fw); ++fx) {
        int i = fo + fy * fw + fx;
        float r = imageLoad(F, i).x;
        if (p.flag == 1u) {
          vec2 c = coupling(false, fo, fw, fh, fax, fay, fx, fy);
          r -= c.y * imageLoad(U, i).x - c.x;
        }
        float a = axisWidth(fax, fx) * axisWidth(fay, fy);
        sum += a * r;
        area += a;
      }
    imageStore(F, co + y * cw + x, vec4(sum / area));
    imageStore(U, co + y * cw + x, vec4(0.0));
  } else {
    if (x >= fw || y >= fh) return;
    int x0, x1, y0, y1;
    float tx, ty;
    coarseTap(fay, cay, y, y0, y1, ty);
    coarseTap(fax, cax, x, x0, x1, tx);
    float a = imageLoad(U, co + y0 * cw + x0).x, b = imageLoad(U, co + y0 * cw + x1).x;
    float c = imageLoad(U, co + y1 * cw + x0).x, d = imageLoad(U, co + y1 * cw + x1).x;
    float top = a + tx * (b - a), bottom = c + tx * (d - c);
    float v = top + ty * (bottom - top);
    int i = fo + y * fw + x;
    imageStore(U, i, vec4(p.flag == 1u ? imageLoad(U, i).x + v : v));
  }
}
