// Height field from a normal map: least-squares integration of the gradient the normals imply
// (SPEC.md §1: n = normalize(−S ∂h/∂x, −S ∂h/∂y, 1), so ∂h/∂x = −n_x/(S n_z), likewise y, y up).
//
// The heights u minimise Σ over neighbour pairs (a, b) of (u_b − u_a − ĝ_ab)², where ĝ_ab is the
// mean of the two texels' gradients along the step from a to b: with --wrap repeat the pairs
// include those across the edges (a tileable map), with clamp they stop at the edges. The normal
// equations are a Poisson problem L u = f (L: the graph Laplacian of the pairs, f = −Σ_b ĝ_ab),
// solved by cell-centred multigrid: full multigrid, then V-cycles, each with red-black Gauss–Seidel
// smoothing, residuals averaged over 2×2 children and corrections interpolated bilinearly (the full-multigrid solutions cubically). The
// compute shader (shaders/heights.comp.glsl, gpu/passes/heights_pass.h) runs exactly these steps; this is
// its reference. A map made from a height field gives that field back up to a constant, to second
// order in the texel spacing; a map that is not a gradient (noise, painting) gives the closest one.
#pragma once
#include "core/maps/heightfield.h"

#include <algorithm>
#include <vector>

namespace vkdemo {

// ∂h/∂x (to the right) and ∂h/∂y (up the image) per texel, row-major, row 0 = top.
struct GradientField {
  int width = 0, height = 0;
  std::vector<float> gx, gy;
};

// ∂h/∂x, ∂h/∂y of a decoded unit normal at strength S (green already in the OpenGL sense).
// n_z is floored at kMinNormalZ: a normal at or past the horizon has no finite slope.
constexpr float kMinNormalZ = 0.01f;
inline void normalToGradient(float nx, float ny, float nz, float strength, float& gx, float& gy) {
  float z = nz > kMinNormalZ ? nz : kMinNormalZ;
  gx = -nx / (strength * z);
  gy = -ny / (strength * z);
}

// Only repeat and clamp: mirror's edge pairs are the clamp problem's (a mirrored copy adds nothing).
bool heightsWrapSupported(Wrap wrap);

// f = −Σ_b ĝ_ab, the right-hand side of L u = f, into `f` (width × height floats).
void poissonRhs(const GradientField& g, Wrap wrap, float* f);
std::vector<float> poissonRhs(const GradientField& g, Wrap wrap);
// One row of it, from the row's gx and the gy of the row, of the row above and of the row below
// it pairs with (nullptr where there is no such pair): what poissonRhs does for each row, so that
// a reader can make f band by band without keeping the whole gradient field.
void poissonRhsRow(int width, Wrap wrap, const float* gx, const float* gyUp, const float* gy, const float* gyDown,
                   float* f);

// u − mean(u), in place.
void removeMean(std::vector<float>& u);

// One level of the multigrid hierarchy: level 0 is the image; each next level halves every
// dimension larger than 1 (rounding up). Levels share one buffer each for u, scratch and f.
// Coarse operators are finite volumes on the true cells, so odd sizes converge like even ones.
struct MultigridLevel {
  int width = 0, height = 0;
  size_t offset = 0; // first texel of this level in the shared buffers
  // Cell i covers image columns [i·2^shiftX, (i+1)·2^shiftX) (the last one cut at the image's
  // edge), likewise rows: the times each axis has been halved.
  int shiftX = 0, shiftY = 0;
};
std::vector<MultigridLevel> multigridLevels(int width, int height);
size_t multigridTexels(const std::vector<MultigridLevel>& levels); // total over all levels

// Smoothing sweeps before / after the coarse correction (on level 0 and on the coarser levels),
// and V-cycles after full multigrid: enough that the algebraic error of an image is within two
// 16-bit output steps RMS, well below the discretisation's own error on fine detail
// (HeightsCpu.ConvergesToTheLeastSquaresSolution measures it). Level 0 takes one sweep each way:
// it costs three quarters of the whole solve, and a second pair there changes the answer by less
// than the coarse levels' own error, where a pair fewer on every level does not (measured:
// docs/heights.md, "The solver").
// vCycles < 0: as the problem needs (multigridVCycles).
struct MultigridSchedule {
  int preSmooth = 2, postSmooth = 2;
  int finestPreSmooth = 1, finestPostSmooth = 1;
  int vCycles = -1;
  int pre(int level) const { return level == 0 ? finestPreSmooth : preSmooth; }
  int post(int level) const { return level == 0 ? finestPostSmooth : postSmooth; }
};

// The V-cycles after full multigrid that `schedule` asks for on a width × height problem. As the
// problem needs: none where both sizes are powers of two and the map tiles (every level is whole
// cells, so the cubic interpolation of full multigrid starts each level within the
// discretisation's own error); one more otherwise (clamp's edges and an odd size's narrower cells
// are discretised less well on the coarse levels, and full multigrid alone leaves several 16-bit
// steps). Measured: docs/heights.md, "The solver".
int multigridVCycles(const MultigridSchedule& schedule, int width, int height, Wrap wrap);

// u (level 0, w×h) solving L u = f, by the schedule. Mean not removed.
std::vector<float> solvePoissonCpu(const std::vector<float>& f, int width, int height, Wrap wrap,
                                   const MultigridSchedule& schedule = {});

// ‖L u − f‖ / ‖f‖ (root mean squares), the least-squares optimality of u; 0 for f = 0.
double relativeResidual(const std::vector<float>& u, const std::vector<float>& f, int width, int height, Wrap wrap);

// The whole CPU path: gradients → f → u, with u's mean removed.
std::vector<float> integrateHeightsCpu(const GradientField& g, Wrap wrap, const MultigridSchedule& schedule = {});

// The span of u (n values): its minimum and max − min (0 for a flat map). Heights are written
// scaled to [0, 1] by it; with relief depth S·range texels the normals come back.
struct HeightSpan {
  double low = 0, range = 0;
  double inverse = 0; // 1 / range, or 0 for a flat map
};
HeightSpan heightSpan(const float* u, size_t n);
// u scaled to [0, 1] by `span`; 0 everywhere for a flat map.
inline float normalisedHeight(float u, const HeightSpan& span) {
  // In float, clamped by min and max, so that the callers' loops vectorise (GCC does not for the
  // double version); float's rounding here is 10⁻⁷ of the range, a 16-bit step is 1.5·10⁻⁵.
  const float t = (u - float(span.low)) * float(span.inverse);
  return std::min(1.0f, std::max(0.0f, t));
}
// u (count values) as samples of a height file: scaled to [0, 1] by `span`, then for uint8_t and
// uint16_t rounded to the nearest of their steps (float: as scaled). On every core.
template <class Sample> void quantiseHeights(const float* u, Sample* out, size_t count, const HeightSpan& span);

} // namespace vkdemo
