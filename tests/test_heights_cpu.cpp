// The CPU reference of `vkdemo heights` (core/heights.h): least-squares integration against
// analytic height fields.
#include "core/filter_choice.h"
#include "core/heights.h"
#include "heights_test_util.h"
#include "normals_test_util.h"

#include <random>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

std::vector<float> heightsOf(const SineField& sine) { return sine.sample().h; }

// The whole forward path as `vkdemo normals` runs it on a 16-bit file: heights stored at 16 bits,
// the default (auto) filter, a 16-bit normal map; then its gradients.
GradientField viaNormalMap(const SineField& sine, float strength, Wrap wrap) {
  HeightField field = sine.sample();
  field.sourceBits = 16;
  for (float& v : field.h) v = std::round(v * 65535.0f) / 65535.0f;
  NormalMapSettings s;
  s.strength = strength;
  s.wrap = wrap;
  s.filter = chooseFilter(field, strength, wrap).filter;
  std::vector<uint16_t> texels(size_t(field.width) * field.height * 4);
  normalMapCpu(field, s, Encoding::Unorm16, texels.data());
  return mapGradients(field.width, field.height, Encoding::Unorm16, texels.data(), strength);
}

} // namespace

// Exact gradients of the tileable sums of sines: the heights come back to the discretisation's
// second-order error (λ²-relative: ~10⁻⁴ of the relief at 100 texels, ~10⁻³ at 16).
TEST(HeightsCpu, AnalyticGradientsGiveTheFieldBack) {
  for (double wavelength : {100.0, 16.0}) {
    SineField sine = makeSineField(512, 512, wavelength, 8.0, 25.0);
    auto u = integrateHeightsCpu(analyticGradients(sine), Wrap::Repeat);
    HeightError e = heightError(u, heightsOf(sine), 512, 512);
    report(wavelength > 50 ? "cpu smooth, analytic gradients" : "cpu fine, analytic gradients", e);
    EXPECT_LE(e.rmsOfRange(), 1e-3);
  }
}

// The round trip: height → 16-bit normal map (vkdemo normals' defaults) → heights, on the
// analytic fields at 1024²: RMS ≤ 0.1% of the relief range after removing the means.
TEST(HeightsCpu, RoundTripThroughA16BitNormalMap) {
  for (double wavelength : {100.0, 16.0}) {
    SineField sine = makeSineField(1024, 1024, wavelength, 8.0, 25.0);
    auto u = integrateHeightsCpu(viaNormalMap(sine, 8.0f, Wrap::Repeat), Wrap::Repeat);
    HeightError e = heightError(u, heightsOf(sine), 1024, 1024);
    report(wavelength > 50 ? "cpu round trip smooth 16-bit" : "cpu round trip fine 16-bit", e);
    EXPECT_LE(e.rmsOfRange(), 1e-3);
  }
}

// The schedule's fixed cycle count is enough, on odd and degenerate sizes too: the least-squares
// residual is tiny, and twenty more V-cycles move no height by a 16-bit step of the range (what
// they still change is float rounding).
TEST(HeightsCpu, ConvergesToTheLeastSquaresSolution) {
  const int sizes[][2] = {{256, 256}, {301, 157}, {64, 1}, {1, 40}, {2, 3}};
  for (auto [w, h] : sizes)
    for (Wrap wrap : {Wrap::Repeat, Wrap::Clamp}) {
      SineField sine = makeSineField(w, h, 12.0, 8.0, 30.0, 5);
      GradientField g = analyticGradients(sine);
      auto f = poissonRhs(g, wrap);
      auto u = solvePoissonCpu(f, w, h, wrap);
      MultigridSchedule longer;
      longer.vCycles += 20;
      auto v = solvePoissonCpu(f, w, h, wrap, longer);
      HeightError e = heightError(u, v, w, h);
      double residual = relativeResidual(u, f, w, h, wrap);
      std::printf("%dx%d %s: residual %.2g, change with 20 more cycles %.2g of range\n", w, h, toString(wrap), residual,
                  e.max / std::max(e.range, 1e-30));
      EXPECT_LE(residual, 1e-4) << w << "x" << h << " " << toString(wrap);
      EXPECT_LE(e.max, 1.5e-5 * std::max(e.range, 1e-6)) << w << "x" << h << " " << toString(wrap);
    }
}
