#include "core/maps/heights.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace vkdemo {
namespace {

// The neighbours of a texel that are pairs of the least-squares problem: across the edges with
// repeat (except onto itself, in a dimension of size 1), never with clamp.
struct Neighbours {
  int left, right, up, down; // indices along the axis, −1 where there is no pair
};

Neighbours neighbours(int x, int y, int w, int h, Wrap wrap) {
  Neighbours n;
  if (wrap == Wrap::Repeat) {
    n.left = w > 1 ? (x == 0 ? w - 1 : x - 1) : -1;
    n.right = w > 1 ? (x == w - 1 ? 0 : x + 1) : -1;
    n.up = h > 1 ? (y == 0 ? h - 1 : y - 1) : -1;
    n.down = h > 1 ? (y == h - 1 ? 0 : y + 1) : -1;
  } else {
    n.left = x > 0 ? x - 1 : -1;
    n.right = x < w - 1 ? x + 1 : -1;
    n.up = y > 0 ? y - 1 : -1;
    n.down = y < h - 1 ? y + 1 : -1;
  }
  return n;
}

// One axis of a level: cell i covers image texels [i·2^shift, min((i+1)·2^shift, n0)), so an odd
// size's last cell is narrower. The coarse operators are finite volumes on these true cells
// (coupling 1/(width · centre distance)), which keeps multigrid's convergence on odd sizes.
struct Axis {
  int n0, shift, cells;
  float begin(int i) const { return float(i << shift); }
  float end(int i) const { return float(std::min((i + 1) << shift, n0)); }
  float width(int i) const { return end(i) - begin(i); }
  float centre(int i) const { return 0.5f * (begin(i) + end(i)); }
};

Axis axisX(const MultigridLevel& l, int imageWidth) { return {imageWidth, l.shiftX, l.width}; }
Axis axisY(const MultigridLevel& l, int imageHeight) { return {imageHeight, l.shiftY, l.height}; }

// Σ_b c_ab u_b and Σ_b c_ab over the texel's pairs, c_ab the per-area coupling.
struct Coupling {
  float sum = 0, degree = 0;
};

// Per-area coupling of cell i to its neighbour j on one axis (j on the far side of a repeat seam
// when the step wraps).
float axisCoupling(const Axis& a, int i, int j, bool towardsHigher) {
  // Between two whole cells: 1/4^shift, what the formula below gives exactly (powers of two).
  if (std::max(i, j) < (a.n0 >> a.shift) && (towardsHigher ? j == i + 1 : j == i - 1))
    return 1.0f / float(1 << a.shift) / float(1 << a.shift);
  float distance = towardsHigher ? a.centre(j) - a.centre(i) : a.centre(i) - a.centre(j);
  if (distance <= 0) distance += float(a.n0); // across the seam
  return 1.0f / (a.width(i) * distance);
}

struct LevelView {
  MultigridLevel level;
  Axis ax, ay;
};

Coupling coupling(const float* u, const LevelView& v, int x, int y, Wrap wrap) {
  const int w = v.level.width;
  Neighbours n = neighbours(x, y, w, v.level.height, wrap);
  Coupling c;
  auto add = [&](float weight, float value) {
    c.sum += weight * value;
    c.degree += weight;
  };
  if (n.left >= 0) add(axisCoupling(v.ax, x, n.left, false), u[size_t(y) * w + n.left]);
  if (n.right >= 0) add(axisCoupling(v.ax, x, n.right, true), u[size_t(y) * w + n.right]);
  if (n.up >= 0) add(axisCoupling(v.ay, y, n.up, false), u[size_t(n.up) * w + x]);
  if (n.down >= 0) add(axisCoupling(v.ay, y, n.down, true), u[size_t(n.down) * w + x]);
  return c;
}

// (L u)_a = Σ_b c_ab (u_a − u_b), the differences taken first: u is smooth, so u_a − u_b is exact
// in float and far smaller than u. The form Σ c u_a − Σ c u_b cancels two sums the size of u,
// and that rounding, restricted and solved on the coarse levels, is noise that more V-cycles
// only chase (measured: docs/heights.md, "The solver").
float laplacian(const float* u, const LevelView& v, int x, int y, Wrap wrap) {
  const int w = v.level.width;
  Neighbours n = neighbours(x, y, w, v.level.height, wrap);
  const float here = u[size_t(y) * w + x];
  float sum = 0;
  if (n.left >= 0) sum += axisCoupling(v.ax, x, n.left, false) * (here - u[size_t(y) * w + n.left]);
  if (n.right >= 0) sum += axisCoupling(v.ax, x, n.right, true) * (here - u[size_t(y) * w + n.right]);
  if (n.up >= 0) sum += axisCoupling(v.ay, y, n.up, false) * (here - u[size_t(n.up) * w + x]);
  if (n.down >= 0) sum += axisCoupling(v.ay, y, n.down, true) * (here - u[size_t(n.down) * w + x]);
  return sum;
}

template <class F> void forRows(int height, F body) {
  tbb::parallel_for(0, height, [&](int y) { body(y); });
}

// One colour of red-black Gauss–Seidel, from `src` into `dst` (the other colour copied), so that
// texels of one colour never read each other's new values: with repeat on an odd size the two
// edge texels of a row share a colour and are neighbours, and read each other's old values.
void halfSweep(const LevelView& l, const float* src, float* dst, const float* f, int colour, Wrap wrap) {
  forRows(l.level.height, [&](int y) {
    for (int x = 0; x < l.level.width; ++x) {
      size_t i = size_t(y) * l.level.width + x;
      Coupling c = coupling(src, l, x, y, wrap);
      dst[i] = ((x + y) & 1) == colour && c.degree > 0 ? (c.sum + f[i]) / c.degree : src[i];
    }
  });
}

// Coarse f = the area-weighted mean over each coarse cell's children of the fine residual
// f − L u (or of f alone, for the full-multigrid descent); coarse u = 0.
void restrictDown(const LevelView& fine, const LevelView& coarse, const float* u, const float* f, float* cu, float* cf,
                  bool residual, Wrap wrap) {
  const int fw = fine.level.width, fh = fine.level.height, cw = coarse.level.width;
  const int sx = coarse.level.shiftX > fine.level.shiftX ? 2 : 1;
  const int sy = coarse.level.shiftY > fine.level.shiftY ? 2 : 1;
  forRows(coarse.level.height, [&](int J) {
    for (int I = 0; I < cw; ++I) {
      float sum = 0, area = 0;
      for (int y = J * sy; y < std::min(J * sy + sy, fh); ++y)
        for (int x = I * sx; x < std::min(I * sx + sx, fw); ++x) {
          size_t i = size_t(y) * fw + x;
          float r = residual ? f[i] - laplacian(u, fine, x, y, wrap) : f[i];
          float a = fine.ax.width(x) * fine.ay.width(y);
          sum += a * r;
          area += a;
        }
      cf[size_t(J) * cw + I] = sum / area;
      cu[size_t(J) * cw + I] = 0.0f;
    }
  });
}

// Linear interpolation on one axis between the two coarse centres around fine cell i's centre:
// indices i0, i1 and the weight t of i1. Beyond the outer centres: the edge value (clamp), or the
// far side of the seam (repeat).
void coarseTap(const Axis& fine, const Axis& coarse, int i, Wrap wrap, int& i0, int& i1, float& t) {
  t = 0;
  if (coarse.cells == fine.cells) { // this axis was not halved
    i0 = i1 = i;
    return;
  }
  const int parent = i >> 1;
  const float p = fine.centre(i);
  float c0, c1;
  if (p < coarse.centre(parent)) i0 = parent - 1, i1 = parent;
  else i0 = parent, i1 = parent + 1;
  if (coarse.cells == 1) {
    i0 = i1 = 0;
    return;
  }
  if (wrap == Wrap::Clamp) {
    if (i0 < 0) i0 = i1;
    if (i1 >= coarse.cells) i1 = i0;
    if (i0 == i1) return;
    c0 = coarse.centre(i0);
    c1 = coarse.centre(i1);
  } else {
    c0 = i0 < 0 ? coarse.centre(coarse.cells - 1) - float(coarse.n0) : coarse.centre(i0);
    c1 = i1 >= coarse.cells ? coarse.centre(0) + float(coarse.n0) : coarse.centre(i1);
    if (i0 < 0) i0 = coarse.cells - 1;
    if (i1 >= coarse.cells) i1 = 0;
  }
  t = (p - c0) / (c1 - c0);
}

// Fine u += the coarse u interpolated bilinearly between coarse cell centres (the correction).
void prolongUp(const LevelView& coarse, const LevelView& fine, const float* cu, float* u, Wrap wrap) {
  const int cw = coarse.level.width, fw = fine.level.width;
  forRows(fine.level.height, [&](int y) {
    int y0, y1;
    float ty;
    coarseTap(fine.ay, coarse.ay, y, wrap, y0, y1, ty);
    const float* r0 = cu + size_t(y0) * cw;
    const float* r1 = cu + size_t(y1) * cw;
    for (int x = 0; x < fw; ++x) {
      int x0, x1;
      float tx;
      coarseTap(fine.ax, coarse.ax, x, wrap, x0, x1, tx);
      float top = r0[x0] + tx * (r0[x1] - r0[x0]);
      float bottom = r1[x0] + tx * (r1[x1] - r1[x0]);
      size_t i = size_t(y) * fw + x;
      u[i] += top + ty * (bottom - top);
    }
  });
}

// The full-multigrid interpolation of a coarse solution on one axis: the cubic through four
// consecutive coarse centres around fine cell i's centre (Lagrange weights at the true centres,
// so an odd size's narrower last cell is exact too): centred, across the seam with repeat, moved
// inwards at a clamp edge. Levels under 4 cells: the linear taps of coarseTap. With bilinear
// interpolation here, full multigrid left ten 16-bit steps of algebraic error on fine detail and
// needed one V-cycle more; with cubic, level 0 starts within the discretisation's own error.
struct Taps4 {
  int index[4] = {0, 0, 0, 0};
  float weight[4] = {0, 0, 0, 0};
  int count = 0;
};

Taps4 interpolationTaps(const Axis& fine, const Axis& coarse, int i, Wrap wrap) {
  Taps4 taps;
  if (coarse.cells == fine.cells) { // this axis was not halved
    taps.index[0] = i, taps.weight[0] = 1, taps.count = 1;
    return taps;
  }
  if (coarse.cells < 4) {
    int i0, i1;
    float t;
    coarseTap(fine, coarse, i, wrap, i0, i1, t);
    taps.index[0] = i0, taps.weight[0] = 1 - t;
    taps.index[1] = i1, taps.weight[1] = t;
    taps.count = 2;
    return taps;
  }
  const int n = coarse.cells, parent = i >> 1;
  const float p = fine.centre(i);
  int first = parent - (p < coarse.centre(parent) ? 2 : 1);
  // Whole cells all round (the interior of every image; across the seam when every cell is
  // whole): the weights at a quarter of a cell, exactly (the product below rounds them).
  const int whole = coarse.n0 >> coarse.shift;
  if (i < (fine.n0 >> fine.shift) && ((first >= 0 && first + 3 < whole) || (wrap == Wrap::Repeat && whole == n))) {
    static constexpr float kQuarter[4] = {-0.0546875f, 0.8203125f, 0.2734375f, -0.0390625f}; // nodes −1 … 2, at 1/4
    for (int k = 0; k < 4; ++k) {
      const int j = first + k;
      taps.index[k] = j < 0 ? j + n : j >= n ? j - n : j;
      taps.weight[k] = (i & 1) ? kQuarter[k] : kQuarter[3 - k]; // odd i: a quarter above its parent's centre
    }
    taps.count = 4;
    return taps;
  }
  if (wrap == Wrap::Clamp) first = std::clamp(first, 0, n - 4);
  float c[4];
  for (int k = 0; k < 4; ++k) {
    const int j = first + k, index = j < 0 ? j + n : j >= n ? j - n : j;
    taps.index[k] = index;
    c[k] = coarse.centre(index) + (j < 0 ? -float(coarse.n0) : j >= n ? float(coarse.n0) : 0.0f);
  }
  for (int k = 0; k < 4; ++k) {
    float w = 1;
    for (int m = 0; m < 4; ++m)
      if (m != k) w *= (p - c[m]) / (c[k] - c[m]);
    taps.weight[k] = w;
  }
  taps.count = 4;
  return taps;
}

// Fine u = the coarse u interpolated by interpolationTaps on both axes: Σ_j w_j Σ_i w_i u_ji.
void interpolateUp(const LevelView& coarse, const LevelView& fine, const float* cu, float* u, Wrap wrap) {
  const int cw = coarse.level.width, fw = fine.level.width;
  forRows(fine.level.height, [&](int y) {
    const Taps4 ty = interpolationTaps(fine.ay, coarse.ay, y, wrap);
    for (int x = 0; x < fw; ++x) {
      const Taps4 tx = interpolationTaps(fine.ax, coarse.ax, x, wrap);
      float v = 0;
      for (int j = 0; j < ty.count; ++j) {
        const float* row = cu + size_t(ty.index[j]) * cw;
        float r = 0;
        for (int k = 0; k < tx.count; ++k) r += tx.weight[k] * row[tx.index[k]];
        v += ty.weight[j] * r;
      }
      u[size_t(y) * fw + x] = v;
    }
  });
}

struct Solver {
  std::vector<LevelView> levels;
  Wrap wrap;
  MultigridSchedule schedule;
  std::vector<float> u, scratch, f; // all levels, at their offsets

  float* at(std::vector<float>& v, int level) { return v.data() + levels[level].level.offset; }

  void smooth(int l, int sweeps) {
    for (int s = 0; s < sweeps; ++s) {
      halfSweep(levels[l], at(u, l), at(scratch, l), at(f, l), 0, wrap);
      halfSweep(levels[l], at(scratch, l), at(u, l), at(f, l), 1, wrap);
    }
  }
  void vCycle(int l) {
    if (l + 1 == int(levels.size())) return; // 1×1: no pairs, nothing to solve
    smooth(l, schedule.pre(l));
    restrictDown(levels[l], levels[l + 1], at(u, l), at(f, l), at(u, l + 1), at(f, l + 1), true, wrap);
    vCycle(l + 1);
    prolongUp(levels[l + 1], levels[l], at(u, l + 1), at(u, l), wrap);
    smooth(l, schedule.post(l));
  }
  void fullMultigrid(int vCycles) {
    const int last = int(levels.size()) - 1;
    for (int l = 0; l < last; ++l)
      restrictDown(levels[l], levels[l + 1], at(u, l), at(f, l), at(u, l + 1), at(f, l + 1), false, wrap);
    for (int l = last - 1; l >= 0; --l) {
      interpolateUp(levels[l + 1], levels[l], at(u, l + 1), at(u, l), wrap);
      vCycle(l);
    }
    for (int k = 0; k < vCycles; ++k) vCycle(0);
  }
};

} // namespace

bool heightsWrapSupported(Wrap wrap) { return wrap == Wrap::Repeat || wrap == Wrap::Clamp; }

int multigridVCycles(const MultigridSchedule& schedule, int width, int height, Wrap wrap) {
  if (schedule.vCycles >= 0) return schedule.vCycles;
  auto powerOfTwo = [](int n) { return n > 0 && (n & (n - 1)) == 0; };
  return wrap == Wrap::Repeat && powerOfTwo(width) && powerOfTwo(height) ? 0 : 1;
}

std::vector<float> poissonRhs(const GradientField& g, Wrap wrap) {
  std::vector<float> f(size_t(g.width) * g.height);
  poissonRhs(g, wrap, f.data());
  return f;
}

void removeMean(std::vector<float>& u) {
  double sum = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, u.size()), 0.0,
      [&](const tbb::blocked_range<size_t>& r, double acc) {
        for (size_t i = r.begin(); i < r.end(); ++i) acc += u[i];
        return acc;
      },
      std::plus<double>());
  const double mean = u.empty() ? 0.0 : sum / double(u.size());
  tbb::parallel_for(size_t(0), u.size(), [&](size_t i) { u[i] = float(u[i] - mean); });
}

void poissonRhsRow(int w, Wrap wrap, const float* gx, const float* gyUp, const float* gy, const float* gyDown,
                   float* f) {
  // f = −Σ_b ĝ_ab, the mean gradient along each step a → b (y is up: the row above is +y), summed
  // right, left, up, down. Only the two end texels need the wrap's neighbours; the rest is plain
  // loops the compiler vectorises.
  auto alongRow = [&](int x) {
    Neighbours n = neighbours(x, 0, w, 1, wrap); // left and right only: the rows come as arguments
    float flux = 0;
    if (n.right >= 0) flux += 0.5f * (gx[x] + gx[n.right]);
    if (n.left >= 0) flux -= 0.5f * (gx[x] + gx[n.left]);
    return flux;
  };
  f[0] = alongRow(0);
  for (int x = 1; x < w - 1; ++x) f[x] = 0.5f * (gx[x] + gx[x + 1]) - 0.5f * (gx[x] + gx[x - 1]);
  if (w > 1) f[w - 1] = alongRow(w - 1);
  if (gyUp)
    for (int x = 0; x < w; ++x) f[x] += 0.5f * (gy[x] + gyUp[x]);
  if (gyDown)
    for (int x = 0; x < w; ++x) f[x] -= 0.5f * (gy[x] + gyDown[x]);
  for (int x = 0; x < w; ++x) f[x] = -f[x];
}

void poissonRhs(const GradientField& g, Wrap wrap, float* f) {
  const int w = g.width, h = g.height;
  forRows(h, [&](int y) {
    Neighbours n = neighbours(0, y, w, h, wrap);
    auto row = [&](int r) { return r >= 0 ? g.gy.data() + size_t(r) * w : nullptr; };
    poissonRhsRow(w, wrap, g.gx.data() + size_t(y) * w, row(n.up), row(y), row(n.down), f + size_t(y) * w);
  });
}

std::vector<MultigridLevel> multigridLevels(int width, int height) {
  std::vector<MultigridLevel> levels;
  MultigridLevel l{width, height, 0, 0, 0};
  for (;;) {
    levels.push_back(l);
    // Offsets in whole groups of 4 texels: the shader reads and writes 4-texel vectors.
    l.offset += (size_t(l.width) * l.height + 3) / 4 * 4;
    if (l.width == 1 && l.height == 1) break;
    if (l.width > 1) l.width = (l.width + 1) / 2, l.shiftX++;
    if (l.height > 1) l.height = (l.height + 1) / 2, l.shiftY++;
  }
  return levels;
}

size_t multigridTexels(const std::vector<MultigridLevel>& levels) {
  const MultigridLevel& last = levels.back();
  return last.offset + size_t(last.width) * last.height;
}

std::vector<float> solvePoissonCpu(const std::vector<float>& f, int width, int height, Wrap wrap,
                                   const MultigridSchedule& schedule) {
  if (!heightsWrapSupported(wrap)) throw std::runtime_error("heights: wrap must be repeat or clamp");
  std::vector<MultigridLevel> levels = multigridLevels(width, height);
  Solver s{{}, wrap, schedule, {}, {}, {}};
  for (const MultigridLevel& l : levels) s.levels.push_back({l, axisX(l, width), axisY(l, height)});
  const size_t total = multigridTexels(levels);
  s.u.assign(total, 0.0f);
  s.scratch.assign(total, 0.0f);
  s.f.assign(total, 0.0f);
  std::copy(f.begin(), f.end(), s.f.begin());
  s.fullMultigrid(multigridVCycles(schedule, width, height, wrap));
  s.u.resize(size_t(width) * height);
  return std::move(s.u);
}

double relativeResidual(const std::vector<float>& u, const std::vector<float>& f, int width, int height, Wrap wrap) {
  MultigridLevel level{width, height, 0, 0, 0};
  LevelView l{level, axisX(level, width), axisY(level, height)};
  double rr = 0, ff = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      size_t i = size_t(y) * width + x;
      Coupling c = coupling(u.data(), l, x, y, wrap);
      double r = double(f[i]) - (double(c.degree) * u[i] - c.sum);
      rr += r * r;
      ff += double(f[i]) * f[i];
    }
  return ff > 0 ? std::sqrt(rr / ff) : 0.0;
}

std::vector<float> integrateHeightsCpu(const GradientField& g, Wrap wrap, const MultigridSchedule& schedule) {
  std::vector<float> u = solvePoissonCpu(poissonRhs(g, wrap), g.width, g.height, wrap, schedule);
  removeMean(u);
  return u;
}

HeightSpan heightSpan(const float* u, size_t n) {
  using Bounds = std::pair<float, float>;
  Bounds b = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, n), Bounds{INFINITY, -INFINITY},
      [&](const tbb::blocked_range<size_t>& r, Bounds acc) {
        for (size_t i = r.begin(); i < r.end(); ++i) acc = {std::min(acc.first, u[i]), std::max(acc.second, u[i])};
        return acc;
      },
      [](Bounds a, Bounds c) { return Bounds{std::min(a.first, c.first), std::max(a.second, c.second)}; });
  if (n == 0) return {};
  const double range = double(b.second) - double(b.first);
  return {double(b.first), range, range > 0 ? 1.0 / range : 0.0};
}

// 1024 texels at a time in two loops that GCC vectorises (it does not the two in one). The scaled
// value is never negative, so truncating v + 0.5 rounds it.
template <class Sample> void quantiseHeights(const float* u, Sample* out, size_t count, const HeightSpan& span) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 1 << 16), [=](const tbb::blocked_range<size_t>& r) {
    float scaled[1024];
    for (size_t begin = r.begin(); begin < r.end(); begin += 1024) {
      const size_t n = std::min<size_t>(1024, r.end() - begin);
      const float* __restrict from = u + begin;
      Sample* __restrict to = out + begin;
      for (size_t i = 0; i < n; ++i) scaled[i] = normalisedHeight(from[i], span);
      if constexpr (std::is_same_v<Sample, float>) {
        std::copy(scaled, scaled + n, to);
      } else {
        constexpr float steps = float(std::numeric_limits<Sample>::max());
        for (size_t i = 0; i < n; ++i) to[i] = Sample(scaled[i] * steps + 0.5f);
      }
    }
  });
}
template void quantiseHeights(const float*, float*, size_t, const HeightSpan&);
template void quantiseHeights(const float*, uint16_t*, size_t, const HeightSpan&);
template void quantiseHeights(const float*, uint8_t*, size_t, const HeightSpan&);

} // namespace vkdemo
