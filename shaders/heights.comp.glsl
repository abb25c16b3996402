#version 460
// Multigrid Poisson solver of `vkdemo heights`: the three steps of src/core/maps/heights.cpp's
// reference (which the tests compare against), one kernel per module (HEIGHTS_KERNEL, heights.h).
// Every level of u, scratch and f lives in one r32f texel buffer each, at its offset.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "shared.h"
#include "heights.h"

layout(local_size_x = HEIGHTS_GROUP_X, local_size_y = 1, local_size_z = 1) in;

#ifndef HEIGHTS_KERNEL
#error "compiled once per kernel with -DHEIGHTS_KERNEL=K (CMakeLists.txt)"
#endif
layout(constant_id = 0) const int WRAP = WRAP_REPEAT; // WRAP_REPEAT or WRAP_CLAMP
// HEIGHTS_SWEEP4: 1 reads scratch and writes u, 0 the reverse (p.flag for the half-sweeps), so
// that each pipeline touches one buffer each way with no selection per access. HEIGHTS_RESTRICT4
// and HEIGHTS_PROLONG4: 1 finds the fine level's u in scratch (where an odd whole sweep left it)
// and adds the correction there.
layout(constant_id = 1) const int FROM_SCRATCH = 0;

layout(push_constant) uniform PushBlock { HeightsParams p; };

// Texel buffers: llvmpipe gathers a texel-buffer access per vector, where a storage-buffer access
// with per-lane addresses becomes a loop over the lanes (see normalmap.comp.glsl).
layout(binding = HEIGHTS_BINDING_U, r32f) uniform writeonly imageBuffer U;
layout(binding = HEIGHTS_BINDING_SCRATCH, r32f) uniform writeonly imageBuffer S;
layout(binding = HEIGHTS_BINDING_F, r32f) uniform writeonly imageBuffer F;
layout(binding = HEIGHTS_BINDING_U_READ) uniform samplerBuffer uRead;
layout(binding = HEIGHTS_BINDING_U_READ4) uniform samplerBuffer uRead4;
layout(binding = HEIGHTS_BINDING_SCRATCH_READ) uniform samplerBuffer sRead;
layout(binding = HEIGHTS_BINDING_SCRATCH_READ4) uniform samplerBuffer sRead4;
layout(binding = HEIGHTS_BINDING_F_READ4) uniform samplerBuffer fRead4;
layout(binding = HEIGHTS_BINDING_F_READ) uniform samplerBuffer fRead;
layout(binding = HEIGHTS_BINDING_U_WRITE4, rgba32f) uniform writeonly imageBuffer uWrite4;
layout(binding = HEIGHTS_BINDING_SCRATCH_WRITE4, rgba32f) uniform writeonly imageBuffer sWrite4;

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

float load(bool scratch, int i) { return scratch ? texelFetch(sRead, i).x : texelFetch(uRead, i).x; }

// The fine level's u as the pipeline reads it (FROM_SCRATCH), as vec4s (i a multiple of 4) and
// single texels, and the 4-wide write of HEIGHTS_PROLONG4 into the same buffer.
vec4 source4(int i) { return FROM_SCRATCH == 1 ? texelFetch(sRead4, i >> 2) : texelFetch(uRead4, i >> 2); }
float source1(int i) { return FROM_SCRATCH == 1 ? texelFetch(sRead, i).x : texelFetch(uRead, i).x; }
void storeSource4(int i4, vec4 v) {
  if (FROM_SCRATCH == 1) imageStore(sWrite4, i4, v);
  else imageStore(uWrite4, i4, v);
}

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

// (L u)_a = Σ_b c_ab (u_a − u_b) from u, differences first, in the reference's order (laplacian()
// in core/maps/heights.cpp says why: the other form's rounding feeds the coarse levels noise).
float laplacian(int offset, int w, int h, Axis ax, Axis ay, int x, int y) {
  ivec4 n = neighbours(x, y, w, h);
  const float here = source1(offset + y * w + x);
  float sum = 0.0;
  if (n.x >= 0) sum += axisCoupling(ax, x, n.x, false) * (here - source1(offset + y * w + n.x));
  if (n.y >= 0) sum += axisCoupling(ax, x, n.y, true) * (here - source1(offset + y * w + n.y));
  if (n.z >= 0) sum += axisCoupling(ay, y, n.z, false) * (here - source1(offset + n.z * w + x));
  if (n.w >= 0) sum += axisCoupling(ay, y, n.w, true) * (here - source1(offset + n.w * w + x));
  return sum;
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


// HEIGHTS_SWEEP4: both colours of a sweep in one pass, src → dst, with the same sums in the same
// order as coupling() (a pair that is missing adds exactly 0), so the same bits as two
// half-sweeps. The black update reads the red values of its row and
// the rows above and below, so each invocation recomputes those (one row ahead as it walks down,
// and at the taps left and right of its four columns) instead of reading them from a pass
// before: llvmpipe's half-sweeps are bound by memory, and this reads u and f once a sweep, not
// twice, and writes once.
struct Taps {
  vec4 c;     // columns x0 … x0+3
  float l, r; // the taps left of x0 and right of x0+3 (0 where there is none)
  vec4 f;     // f of the four columns: read once a row, for the red update and the black one
};

struct SweepBlock {
  int x0, fo, fw, fh;
  int xl, xr, xll, xrr; // left of x0, right of x0+3, left of xl, right of xr (−1: none)
  vec4 cl, cr;          // horizontal couplings of the four columns to their left and right
  float cll, clr, crl, crr; // of column xl to xll and to x0; of column xr to x0+3 and to xrr
  Axis fay;
};

Taps srcTaps(SweepBlock b, int y) {
  const int row = b.fo + y * b.fw;
  Taps t;
  t.c = source4(row + b.x0);
  t.l = b.xl >= 0 ? source1(row + b.xl) : 0.0;
  t.r = b.xr >= 0 ? source1(row + b.xr) : 0.0;
  t.f = texelFetch(fRead4, (row + b.x0) >> 2);
  return t;
}

const Taps kNoTaps = Taps(vec4(0.0), 0.0, 0.0, vec4(0.0));

// One texel's Gauss–Seidel value from its four neighbours, in coupling()'s order; `keep` where
// it has no pairs.
float relax1(float cLeft, float left, float cRight, float right, float cUp, float up, float cDown, float down, float f,
             float keep) {
  float sum = 0.0, degree = 0.0;
  sum += cLeft * left;
  degree += cLeft;
  sum += cRight * right;
  degree += cRight;
  sum += cUp * up;
  degree += cUp;
  sum += cDown * down;
  degree += cDown;
  return degree > 0.0 ? (sum + f) / degree : keep;
}

// Columns x0 … x0+3 of row y after the colour-`colour` half-sweep, from that half-sweep's input:
// the row (its taps the left and right neighbours) and the rows above and below (their indices
// up, down; −1 for none).
vec4 relaxColumns(SweepBlock b, int y, int up, int down, Taps above, Taps here, Taps below, uint colour) {
  const float cu = up >= 0 ? axisCoupling(b.fay, y, up, false) : 0.0;
  const float cd = down >= 0 ? axisCoupling(b.fay, y, down, true) : 0.0;
  vec4 sum = vec4(0.0), degree = vec4(0.0);
  sum += b.cl * vec4(here.l, here.c.xyz);
  degree += b.cl;
  sum += b.cr * vec4(here.c.yzw, here.r);
  degree += b.cr;
  sum += cu * above.c;
  degree += cu;
  sum += cd * below.c;
  degree += cd;
  vec4 updated = (sum + here.f) / degree;
  bvec4 mine = equal((uvec4(0u, 1u, 2u, 3u) + uint(y)) & 1u, uvec4(colour));
  return mix(here.c, updated, bvec4(mine.x && degree.x > 0.0, mine.y && degree.y > 0.0, mine.z && degree.z > 0.0,
                                    mine.w && degree.w > 0.0));
}

// Row y after the red (colour 0) half-sweep, taps included, from the source rows.
Taps redRow(SweepBlock b, int y, int up, int down, Taps above, Taps here, Taps below) {
  Taps t;
  t.c = relaxColumns(b, y, up, down, above, here, below, 0u);
  t.f = here.f;
  const int row = b.fo + y * b.fw;
  const float cu = up >= 0 ? axisCoupling(b.fay, y, up, false) : 0.0;
  const float cd = down >= 0 ? axisCoupling(b.fay, y, down, true) : 0.0;
  t.l = here.l;
  if (b.xl >= 0 && ((b.xl + y) & 1) == 0) {
    const float farL = b.xll >= 0 ? source1(row + b.xll) : 0.0;
    t.l = relax1(b.cll, farL, b.clr, here.c.x, cu, above.l, cd, below.l, texelFetch(fRead, row + b.xl).x, here.l);
  }
  t.r = here.r;
  if (b.xr >= 0 && ((b.xr + y) & 1) == 0) {
    const float farR = b.xrr >= 0 ? source1(row + b.xrr) : 0.0;
    t.r = relax1(b.crl, here.c.w, b.crr, farR, cu, above.r, cd, below.r, texelFetch(fRead, row + b.xr).x, here.r);
  }
  return t;
}

void sweep4(int x0, int row0, int fo, int fw, int fh, Axis fax, Axis fay) {
  SweepBlock b;
  b.x0 = x0;
  b.fo = fo;
  b.fw = fw;
  b.fh = fh;
  b.fay = fay;
  b.cl = vec4(0.0);
  b.cr = vec4(0.0);
  for (int k = 0; k < 4; ++k) {
    ivec4 n = neighbours(x0 + k, 0, fw, fh);
    if (n.x >= 0) b.cl[k] = axisCoupling(fax, x0 + k, n.x, false);
    if (n.y >= 0) b.cr[k] = axisCoupling(fax, x0 + k, n.y, true);
  }
  b.xl = neighbours(x0, 0, fw, fh).x;
  b.xr = neighbours(x0 + 3, 0, fw, fh).y;
  b.xll = -1;
  b.xrr = -1;
  b.cll = 0.0;
  b.clr = 0.0;
  b.crl = 0.0;
  b.crr = 0.0;
  if (b.xl >= 0) { // its right neighbour is x0
    ivec4 n = neighbours(b.xl, 0, fw, fh);
    b.xll = n.x;
    if (n.x >= 0) b.cll = axisCoupling(fax, b.xl, n.x, false);
    b.clr = axisCoupling(fax, b.xl, n.y, true);
  }
  if (b.xr >= 0) { // its left neighbour is x0 + 3
    ivec4 n = neighbours(b.xr, 0, fw, fh);
    b.xrr = n.y;
    b.crl = axisCoupling(fax, b.xr, n.x, false);
    if (n.y >= 0) b.crr = axisCoupling(fax, b.xr, n.y, true);
  }
  const int rowEnd = min(row0 + HEIGHTS_ROWS, fh);

  // The red rows above row0 and at row0. On both edge modes down(up(r)) = r and up(down(r)) = r,
  // so from there the source rows slide down one row ahead of the red ones.
  ivec4 n0 = neighbours(0, row0, fw, fh);
  Taps srcHere = srcTaps(b, row0);
  Taps srcBelow = n0.w >= 0 ? srcTaps(b, n0.w) : kNoTaps;
  Taps srcAbove = n0.z >= 0 ? srcTaps(b, n0.z) : kNoTaps;
  Taps redAbove = kNoTaps;
  if (n0.z >= 0) {
    ivec4 nu = neighbours(0, n0.z, fw, fh);
    redAbove = redRow(b, n0.z, nu.z, nu.w, nu.z >= 0 ? srcTaps(b, nu.z) : kNoTaps, srcAbove, srcHere);
  }
  Taps redHere = redRow(b, row0, n0.z, n0.w, srcAbove, srcHere, srcBelow);
  [[unroll]] for (int i = 0; i < HEIGHTS_ROWS; ++i) {
    const int y = row0 + i;
    if (y >= rowEnd) break;
    // Here srcHere is row y and srcBelow row down(y).
    ivec4 n = neighbours(0, y, fw, fh);
    Taps redBelow = kNoTaps;
    if (n.w >= 0) {
      ivec4 nd = neighbours(0, n.w, fw, fh);
      Taps srcBelowBelow = nd.w >= 0 ? srcTaps(b, nd.w) : kNoTaps;
      redBelow = redRow(b, n.w, nd.z, nd.w, srcHere, srcBelow, srcBelowBelow);
      srcHere = srcBelow;
      srcBelow = srcBelowBelow;
    }
    vec4 v = relaxColumns(b, y, n.z, n.w, redAbove, redHere, redBelow, 1u);
    const int i4 = (fo + y * fw + x0) >> 2;
    if (FROM_SCRATCH == 1) imageStore(uWrite4, i4, v);
    else imageStore(sWrite4, i4, v);
    redAbove = redHere;
    redHere = redBelow;
  }
}

// Whole cells lo … hi on an axis (all but an odd size's last): between them couplings are
// 1/4^shift, centres 2^shift apart, and nothing wraps.
bool whole(Axis a, int lo, int hi) { return lo >= 0 && hi < (a.n0 >> a.shift); }

// HEIGHTS_RESTRICT for coarse texel (x, y).
void restrictOne(int x, int y, int fo, int fw, int fh, int co, int cw, Axis fax, Axis fay) {
  const int sx = p.coarseShiftX > p.fineShiftX ? 2 : 1, sy = p.coarseShiftY > p.fineShiftY ? 2 : 1;
  float sum = 0.0, area = 0.0;
  for (int fy = y * sy; fy < min(y * sy + sy, fh); ++fy)
    for (int fx = x * sx; fx < min(x * sx + sx, fw); ++fx) {
      int i = fo + fy * fw + fx;
      float r = texelFetch(fRead, i).x;
      if (p.flag == 1u) r -= laplacian(fo, fw, fh, fax, fay, fx, fy);
      float a = axisWidth(fax, fx) * axisWidth(fay, fy);
      sum += a * r;
      area += a;
    }
  imageStore(F, co + y * cw + x, vec4(sum / area));
  imageStore(U, co + y * cw + x, vec4(0.0));
}

// HEIGHTS_PROLONG for fine texel (x, y).
void prolongOne(int x, int y, int fo, int fw, int co, int cw, Axis fax, Axis fay, Axis cax, Axis cay) {
  int x0, x1, y0, y1;
  float tx, ty;
  coarseTap(fay, cay, y, y0, y1, ty);
  coarseTap(fax, cax, x, x0, x1, tx);
  float a = texelFetch(uRead, co + y0 * cw + x0).x, b = texelFetch(uRead, co + y0 * cw + x1).x;
  float c = texelFetch(uRead, co + y1 * cw + x0).x, d = texelFetch(uRead, co + y1 * cw + x1).x;
  float top = a + tx * (b - a), bottom = c + tx * (d - c);
  float v = top + ty * (bottom - top);
  int i = fo + y * fw + x;
  if (FROM_SCRATCH == 1) imageStore(S, i, vec4(source1(i) + v));
  else imageStore(U, i, vec4(source1(i) + v));
}

// Coarse texels (2k, y) and (2k + 1, y) from fine columns 4k … 4k+3 of rows 2y, 2y+1. Inside the
// level's whole cells every coupling, area and neighbour is the same, and the sums are the
// reference's in its order; elsewhere, restrictOne.
void restrict4(int k, int y, int fo, int fw, int fh, int co, int cw, Axis fax, Axis fay) {
  const int x0 = 4 * k, fy = 2 * y;
  const bool halved = p.coarseShiftX > p.fineShiftX && p.coarseShiftY > p.fineShiftY;
  if (!(halved && whole(fax, x0 - 1, x0 + 4) && whole(fay, fy - 1, fy + 2))) {
    for (int j = 0; j < 2; ++j)
      if (2 * k + j < cw) restrictOne(2 * k + j, y, fo, fw, fh, co, cw, fax, fay);
    return;
  }
  const float cx = 1.0 / float(1 << fax.shift) / float(1 << fax.shift);
  const float cy = 1.0 / float(1 << fay.shift) / float(1 << fay.shift);
  const float a = axisWidth(fax, x0) * axisWidth(fay, fy);
  vec4 rows[4]; // fine rows fy − 1 … fy + 2
  for (int r = 0; r < 4; ++r) rows[r] = source4(fo + (fy - 1 + r) * fw + x0);
  vec4 res[2];
  for (int r = 0; r < 2; ++r) {
    const int row = fo + (fy + r) * fw;
    vec4 f = texelFetch(fRead4, (row + x0) >> 2);
    if (p.flag == 1u) {
      vec4 here = rows[r + 1];
      vec4 left = vec4(source1(row + x0 - 1), here.xyz);
      vec4 right = vec4(here.yzw, source1(row + x0 + 4));
      vec4 lu = cx * (here - left);
      lu += cx * (here - right);
      lu += cy * (here - rows[r]);
      lu += cy * (here - rows[r + 2]);
      f -= lu;
    }
    res[r] = f;
  }
  for (int j = 0; j < 2; ++j) {
    if (2 * k + j >= cw) break;
    float sum = 0.0, area = 0.0;
    sum += a * res[0][2 * j];
    area += a;
    sum += a * res[0][2 * j + 1];
    area += a;
    sum += a * res[1][2 * j];
    area += a;
    sum += a * res[1][2 * j + 1];
    area += a;
    imageStore(F, co + y * cw + 2 * k + j, vec4(sum / area));
    imageStore(U, co + y * cw + 2 * k + j, vec4(0.0));
  }
}

// Fine texels 4k … 4k+3 of rows row0 … row0+HEIGHTS_ROWS−1 (walking down, as smooth4 does, so
// the set-up is paid once for 32 texels). Inside whole cells children 2I, 2I+1 take 3/4 of coarse
// I and 1/4 of I − 1, I + 1 (exactly the reference's weights there); elsewhere, prolongOne.
void prolong4(int k, int row0, int fo, int fw, int fh, int co, int cw, Axis fax, Axis fay, Axis cax, Axis cay) {
  const int x0 = 4 * k, c0 = 2 * k;
  const int rowEnd = min(row0 + HEIGHTS_ROWS, fh);
  if (!(p.coarseShiftX > p.fineShiftX && whole(fax, x0, x0 + 3) && whole(cax, c0 - 1, c0 + 2))) {
    for (int y = row0; y < rowEnd; ++y)
      for (int j = 0; j < 4; ++j) prolongOne(x0 + j, y, fo, fw, co, cw, fax, fay, cax, cay);
    return;
  }
  // Lanes' (first, second) coarse texels: (c0−1, c0), (c0, c0+1), (c0, c0+1), (c0+1, c0+2).
  const vec4 t = vec4(0.75, 0.25, 0.75, 0.25);
  [[unroll]] for (int i = 0; i < HEIGHTS_ROWS; ++i) {
    const int y = row0 + i;
    if (y >= rowEnd) break;
    int y0, y1;
    float ty;
    const int parent = y >> 1;
    if (p.coarseShiftY > p.fineShiftY && whole(fay, y, y) && whole(cay, parent - 1, parent + 1)) {
      // As on x: row 2J between J − 1 and J at 3/4, row 2J + 1 between J and J + 1 at 1/4.
      y0 = (y & 1) == 0 ? parent - 1 : parent;
      y1 = y0 + 1;
      ty = (y & 1) == 0 ? 0.75 : 0.25;
    } else {
      coarseTap(fay, cay, y, y0, y1, ty);
    }
    const int r0 = co + y0 * cw + c0 - 1, r1 = co + y1 * cw + c0 - 1;
    vec4 a = vec4(texelFetch(uRead, r0).x, texelFetch(uRead, r0 + 1).x, texelFetch(uRead, r0 + 2).x,
                  texelFetch(uRead, r0 + 3).x);
    vec4 b = vec4(texelFetch(uRead, r1).x, texelFetch(uRead, r1 + 1).x, texelFetch(uRead, r1 + 2).x,
                  texelFetch(uRead, r1 + 3).x);
    vec4 a0 = a.xyyz, a1 = a.yzzw, b0 = b.xyyz, b1 = b.yzzw;
    vec4 top = a0 + t * (a1 - a0), bottom = b0 + t * (b1 - b0);
    vec4 v = top + ty * (bottom - top);
    const int i4 = (fo + y * fw + x0) >> 2;
    storeSource4(i4, source4(4 * i4) + v);
  }
}

// Lagrange weights of nodes −1, 0, 1, 2 at 1/4: the cubic between equal cells.
const vec4 kQuarter = vec4(-0.0546875, 0.8203125, 0.2734375, -0.0390625);

// interpolationTaps of core/maps/heights.cpp (which says why cubic): the taps of fine cell i on one
// axis, their count returned.
int interpolationTaps(Axis fine, Axis coarse, int i, out ivec4 index, out vec4 weight) {
  index = ivec4(0);
  weight = vec4(0.0);
  if (coarse.cells == fine.cells) {
    index.x = i;
    weight.x = 1.0;
    return 1;
  }
  if (coarse.cells < 4) {
    int i0, i1;
    float t;
    coarseTap(fine, coarse, i, i0, i1, t);
    index.xy = ivec2(i0, i1);
    weight.xy = vec2(1.0 - t, t);
    return 2;
  }
  const int n = coarse.cells, parent = i >> 1;
  const float q = axisCentre(fine, i);
  int first = parent - (q < axisCentre(coarse, parent) ? 2 : 1);
  const int wholeCells = coarse.n0 >> coarse.shift;
  if (i < (fine.n0 >> fine.shift) && ((first >= 0 && first + 3 < wholeCells) || (WRAP == WRAP_REPEAT && wholeCells == n))) {
    for (int k = 0; k < 4; ++k) {
      const int j = first + k;
      index[k] = j < 0 ? j + n : j >= n ? j - n : j;
    }
    weight = (i & 1) == 1 ? kQuarter : kQuarter.wzyx;
    return 4;
  }
  if (WRAP == WRAP_CLAMP) first = clamp(first, 0, n - 4);
  vec4 c;
  for (int k = 0; k < 4; ++k) {
    const int j = first + k, at = j < 0 ? j + n : j >= n ? j - n : j;
    index[k] = at;
    c[k] = axisCentre(coarse, at) + (j < 0 ? -float(coarse.n0) : j >= n ? float(coarse.n0) : 0.0);
  }
  for (int k = 0; k < 4; ++k) {
    float w = 1.0;
    for (int m = 0; m < 4; ++m)
      if (m != k) w *= (q - c[m]) / (c[k] - c[m]);
    weight[k] = w;
  }
  return 4;
}

// HEIGHTS_INTERPOLATE for fine texel (x, y): Σ_j w_j Σ_i w_i u_ji, in the reference's order.
void interpolateOne(int x, int y, int fo, int fw, int co, int cw, Axis fax, Axis fay, Axis cax, Axis cay) {
  ivec4 iy, ix;
  vec4 wy, wx;
  const int ny = interpolationTaps(fay, cay, y, iy, wy), nx = interpolationTaps(fax, cax, x, ix, wx);
  float v = 0.0;
  for (int j = 0; j < ny; ++j) {
    const int row = co + iy[j] * cw;
    float r = 0.0;
    for (int k = 0; k < nx; ++k) r += wx[k] * texelFetch(uRead, row + ix[k]).x;
    v += wy[j] * r;
  }
  imageStore(U, fo + y * fw + x, vec4(v));
}

// HEIGHTS_INTERPOLATE for fine texels 4k … 4k+3 of rows row0 … row0+HEIGHTS_ROWS−1 (any width).
// Inside whole cells of a level whose rows are whole vec4s (all but a band along the edges and
// seams) the taps are fixed: columns 4k, 4k+2 take
// coarse 2k−2 … 2k+1 and 2k−1 … 2k+2 at kQuarter reversed, columns 4k+1, 4k+3 take 2k−1 … 2k+2
// and 2k … 2k+3 at kQuarter; so each of the 8 coarse rows is combined across once, and each fine
// row from four of those. Elsewhere, interpolateOne.
void interpolate4(int k, int row0, int fo, int fw, int fh, int co, int cw, Axis fax, Axis fay, Axis cax, Axis cay) {
  const int x0 = 4 * k, c0 = 2 * k, j0 = row0 >> 1;
  const bool halved = p.coarseShiftX > p.fineShiftX && p.coarseShiftY > p.fineShiftY;
  if (!(halved && fw % 4 == 0 && row0 + HEIGHTS_ROWS <= fh && whole(fax, x0, x0 + 3) && whole(cax, c0 - 2, c0 + 3) &&
        whole(fay, row0, row0 + HEIGHTS_ROWS - 1) && whole(cay, j0 - 2, j0 + HEIGHTS_ROWS / 2 + 1))) {
    for (int y = row0; y < min(row0 + HEIGHTS_ROWS, fh); ++y)
      for (int j = 0; j < 4; ++j)
        if (x0 + j < fw) interpolateOne(x0 + j, y, fo, fw, co, cw, fax, fay, cax, cay);
    return;
  }
  const vec4 even = kQuarter.wzyx, odd = kQuarter;
  const vec4 w0 = vec4(even.x, odd.x, even.x, odd.x), w1 = vec4(even.y, odd.y, even.y, odd.y);
  const vec4 w2 = vec4(even.z, odd.z, even.z, odd.z), w3 = vec4(even.w, odd.w, even.w, odd.w);
  vec4 across[HEIGHTS_ROWS / 2 + 4]; // coarse rows j0 − 2 … j0 + HEIGHTS_ROWS/2 + 1, combined across
  [[unroll]] for (int r = 0; r < HEIGHTS_ROWS / 2 + 4; ++r) {
    const int at = co + (j0 - 2 + r) * cw + c0 - 2;
    float v[6];
    for (int i = 0; i < 6; ++i) v[i] = texelFetch(uRead, at + i).x;
    vec4 sum = vec4(0.0);
    sum += w0 * vec4(v[0], v[1], v[1], v[2]);
    sum += w1 * vec4(v[1], v[2], v[2], v[3]);
    sum += w2 * vec4(v[2], v[3], v[3], v[4]);
    sum += w3 * vec4(v[3], v[4], v[4], v[5]);
    across[r] = sum;
  }
  [[unroll]] for (int i = 0; i < HEIGHTS_ROWS; ++i) {
    // Row row0 + i: coarse rows from (i >> 1) + (i & 1) in `across`, weights by its parity.
    const int b = (i >> 1) + (i & 1);
    const vec4 w = (i & 1) == 1 ? odd : even;
    vec4 v = vec4(0.0);
    v += w.x * across[b];
    v += w.y * across[b + 1];
    v += w.z * across[b + 2];
    v += w.w * across[b + 3];
    imageStore(uWrite4, (fo + (row0 + i) * fw + x0) >> 2, v);
  }
}

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  const int fw = int(p.fineWidth), fh = int(p.fineHeight), fo = int(p.fineOffset);
  const int cw = int(p.coarseWidth), ch = int(p.coarseHeight), co = int(p.coarseOffset);
  const Axis fax = Axis(int(p.imageWidth), int(p.fineShiftX), fw), fay = Axis(int(p.imageHeight), int(p.fineShiftY), fh);
  const Axis cax = Axis(int(p.imageWidth), int(p.coarseShiftX), cw), cay = Axis(int(p.imageHeight), int(p.coarseShiftY), ch);

#if HEIGHTS_KERNEL == HEIGHTS_SWEEP4
  const int x0 = x * 4, row0 = y * HEIGHTS_ROWS;
  if (x0 < fw && row0 < fh) sweep4(x0, row0, fo, fw, fh, fax, fay);
#elif HEIGHTS_KERNEL == HEIGHTS_SMOOTH
  if (x >= fw || y >= fh) return;
  const bool fromScratch = p.flag == 1u;
  int i = fo + y * fw + x;
  float v = load(fromScratch, i);
  if (uint((x + y) & 1) == p.colour) {
    vec2 c = coupling(fromScratch, fo, fw, fh, fax, fay, x, y);
    if (c.y > 0.0) v = (c.x + texelFetch(fRead, i).x) / c.y;
  }
  if (fromScratch) imageStore(U, i, vec4(v));
  else imageStore(S, i, vec4(v));
#elif HEIGHTS_KERNEL == HEIGHTS_RESTRICT
  if (x < cw && y < ch) restrictOne(x, y, fo, fw, fh, co, cw, fax, fay); // (x, y): a coarse texel
#elif HEIGHTS_KERNEL == HEIGHTS_RESTRICT4
  if (2 * x < cw && y < ch) restrict4(x, y, fo, fw, fh, co, cw, fax, fay);
#elif HEIGHTS_KERNEL == HEIGHTS_PROLONG4
  if (4 * x < fw && y * HEIGHTS_ROWS < fh) prolong4(x, y * HEIGHTS_ROWS, fo, fw, fh, co, cw, fax, fay, cax, cay);
#elif HEIGHTS_KERNEL == HEIGHTS_INTERPOLATE
  if (4 * x < fw && y * HEIGHTS_ROWS < fh) interpolate4(x, y * HEIGHTS_ROWS, fo, fw, fh, co, cw, fax, fay, cax, cay);
#elif HEIGHTS_KERNEL == HEIGHTS_PROLONG
  if (x < fw && y < fh) prolongOne(x, y, fo, fw, co, cw, fax, fay, cax, cay);
#else
#error "unknown HEIGHTS_KERNEL"
#endif
}
