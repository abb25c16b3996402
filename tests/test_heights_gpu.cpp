// The multigrid compute pass (heights.comp.glsl) against the CPU reference and analytic fields.
#include "core/maps/heights.h"
#include "gpu/passes/heights_pass.h"
#include "heights_test_util.h"

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

class HeightsGpu : public GpuTest {
protected:
  HeightsPass pass;
  void SetUp() override {
    GpuTest::SetUp();
    createHeightsPass(ctx, pass);
  }
  void TearDown() override {
    destroyHeightsPass(ctx, pass);
    GpuTest::TearDown();
  }
};

} // namespace

// Same steps as the reference, so the same heights up to float rounding: within a tenth of a
// 16-bit output step of the range. Odd, non-square and degenerate sizes, both edge modes, and a
// field with no symmetry (its gradients are not even integrable: a random field).
TEST_F(HeightsGpu, AgreesWithCpu) {
  // Widths that are multiples of 4 take the 4-wide kernels (their edges the per-texel ones) and
  // the one-pass sweeps: 4 and 8 wide, their taps wrap onto their own columns; 2 rows high, a
  // row's neighbours above and below are the same row.
  const int sizes[][2] = {{64, 64}, {301, 157}, {1, 1}, {1, 37}, {52, 1}, {2, 3},  {129, 65},
                          {96, 5},  {200, 120}, {4, 9}, {8, 2},  {16, 3}, {12, 17}};
  for (auto [w, h] : sizes)
    for (Wrap wrap : {Wrap::Repeat, Wrap::Clamp}) {
      GradientField g{w, h, std::vector<float>(size_t(w) * h), std::vector<float>(size_t(w) * h)};
      unsigned state = unsigned(w * 7919 + h);
      for (size_t k = 0; k < g.gx.size(); ++k) {
        state = state * 1664525u + 1013904223u;
        g.gx[k] = float(state >> 8) / float(1u << 24) - 0.5f;
        state = state * 1664525u + 1013904223u;
        g.gy[k] = float(state >> 8) / float(1u << 24) - 0.5f + 0.1f * float(k % w) / float(w);
      }
      auto cpu = integrateHeightsCpu(g, wrap);
      HeightsStats stats;
      auto gpu = integrateHeightsGpu(ctx, pass, g, wrap, &stats);
      HeightError e = heightError(gpu, cpu, w, h);
      double range = std::max(e.range, 1e-6);
      std::printf("%dx%d %s: GPU - CPU max %.2g of range (%d dispatches, %.2f ms)\n", w, h, toString(wrap),
                  e.max / range, stats.dispatches, stats.solveMs);
      EXPECT_LE(e.max, 1.5e-6 * range) << w << "x" << h << " " << toString(wrap);
    }
}

// Exact gradients of the analytic fields come back as the fields, as on the CPU.
TEST_F(HeightsGpu, AnalyticGradientsGiveTheFieldBack) {
  for (double wavelength : {100.0, 16.0}) {
    SineField sine = makeSineField(512, 512, wavelength, 8.0, 25.0);
    auto u = integrateHeightsGpu(ctx, pass, analyticGradients(sine), Wrap::Repeat);
    HeightError e = heightError(u, sine.sample().h, 512, 512);
    report(wavelength > 50 ? "gpu smooth, analytic gradients" : "gpu fine, analytic gradients", e);
    EXPECT_LE(e.rmsOfRange(), 1e-3);
  }
}

// As HeightsCpu.LongWavesKeepFloatPrecision: the shader's residuals take differences first too.
TEST_F(HeightsGpu, LongWavesKeepFloatPrecision) {
  SineField sine = makeSineField(1024, 1024, 1024.0, 8.0, 25.0);
  auto u = integrateHeightsGpu(ctx, pass, analyticGradients(sine), Wrap::Repeat);
  HeightError e = heightError(u, sine.sample().h, 1024, 1024);
  report("gpu waves of 1024 texels, analytic gradients", e);
  EXPECT_LE(e.rmsOfRange(), 2.5e-6);
}
