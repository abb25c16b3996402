// The CPU reference of `vkdemo heights` (core/maps/heights.h): least-squares integration against
// analytic height fields.
#include "core/maps/filter_choice.h"
#include "core/maps/heights.h"
#include "core/io/image_io.h"
#include "core/maps/normalmap_io.h"
#include "heights_test_util.h"
#include "normals_test_util.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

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

// The schedule's cycles are enough, on odd and degenerate sizes too: the least-squares residual is
// small, and twenty more V-cycles move the heights of an image by less than two 16-bit steps of
// the range RMS (3·10⁻⁵; 10⁻⁴ at most), a tenth of the discretisation's own error on 12-texel
// detail: with full multigrid alone (powers of two, repeat) as with one V-cycle after it (clamp,
// odd sizes: there under 10⁻⁵). One-texel strips, whose coarse levels resolve 12-texel waves
// worst, are held to 2.5·10⁻⁴ RMS (level 0's single sweep each way leaves a 64-texel strip's
// residual at 3.1·10⁻³, against 2.4·10⁻³ with two, and its heights within 2.3·10⁻⁴).
TEST(HeightsCpu, ConvergesToTheLeastSquaresSolution) {
  const int sizes[][2] = {{256, 256}, {512, 128}, {301, 157}, {64, 1}, {1, 40}, {2, 3}};
  for (auto [w, h] : sizes)
    for (Wrap wrap : {Wrap::Repeat, Wrap::Clamp}) {
      SineField sine = makeSineField(w, h, 12.0, 8.0, 30.0, 5);
      GradientField g = analyticGradients(sine);
      auto f = poissonRhs(g, wrap);
      auto u = solvePoissonCpu(f, w, h, wrap);
      MultigridSchedule longer;
      longer.vCycles = multigridVCycles(longer, w, h, wrap) + 20;
      auto v = solvePoissonCpu(f, w, h, wrap, longer);
      HeightError e = heightError(u, v, w, h);
      double residual = relativeResidual(u, f, w, h, wrap);
      const double range = std::max(e.range, 1e-30);
      std::printf("%dx%d %s: residual %.2g, change with 20 more cycles %.2g of range RMS, %.2g at most\n", w, h,
                  toString(wrap), residual, e.rms / range, e.max / range);
      const bool strip = w == 1 || h == 1;
      EXPECT_LE(residual, strip ? 4e-3 : 6e-4) << w << "x" << h << " " << toString(wrap);
      EXPECT_LE(e.rms, (strip ? 2.5e-4 : 3e-5) * e.range + 1e-7) << w << "x" << h << " " << toString(wrap);
      EXPECT_LE(e.max, (strip ? 6e-4 : 1e-4) * e.range + 1e-7) << w << "x" << h << " " << toString(wrap);
    }
}

// A height file's samples are the heights scaled by the span to [0, 1], rounded to the nearest
// step (not truncated: that would lower the relief by half a step on average), and clamped.
TEST(HeightsCpu, HeightFileSamplesRoundToTheNearestStep) {
  const double low = -3.0, range = 2.0;
  const HeightSpan span{low, range, 1.0 / range};
  auto check = [&](auto zero, int steps) {
    using Sample = decltype(zero);
    std::vector<float> u;
    std::vector<int> expected;
    for (int k : {0, 1, 2, steps / 3, steps / 2 + 1, steps - 2, steps - 1, steps})
      for (double d : {-0.45, -0.2, 0.0, 0.2, 0.45}) {
        if (k + d < 0 || k + d > steps) continue;
        u.push_back(float(low + range * (k + d) / steps));
        expected.push_back(k);
      }
    u.push_back(float(low - 0.5)), expected.push_back(0);               // below the span
    u.push_back(float(low + range + 0.5)), expected.push_back(steps); // above it
    std::vector<Sample> out(u.size());
    quantiseHeights(u.data(), out.data(), u.size(), span);
    for (size_t i = 0; i < u.size(); ++i) EXPECT_EQ(int(out[i]), expected[i]) << "u = " << u[i] << ", " << steps << " steps";
  };
  check(uint16_t(0), 65535);
  check(uint8_t(0), 255);
  std::vector<float> u = {-3.0f, -2.5f, -1.0f, 5.0f}, out(4);
  quantiseHeights(u.data(), out.data(), u.size(), span);
  EXPECT_EQ(out, (std::vector<float>{0.0f, 0.25f, 1.0f, 1.0f}));
}

// Waves as long as the image: the heights are hundreds of times their Laplacian, so a residual
// taken as Σ c·u_a − Σ c·u_b loses its digits to cancellation, and the coarse levels solve for
// that noise (5–6·10⁻⁶ of the range here, 10⁻⁴ at 4096²). Differences first (laplacian() in
// core/maps/heights.cpp) keep it at 10⁻⁶.
TEST(HeightsCpu, LongWavesKeepFloatPrecision) {
  SineField sine = makeSineField(1024, 1024, 1024.0, 8.0, 25.0);
  auto u = integrateHeightsCpu(analyticGradients(sine), Wrap::Repeat);
  HeightError e = heightError(u, heightsOf(sine), 1024, 1024);
  report("cpu waves of 1024 texels, analytic gradients", e);
  EXPECT_LE(e.rmsOfRange(), 2.5e-6);
}

namespace {

// A field that does not tile: waves of fractional cycle counts across the image.
SineField nonTileableField(int w, int h) {
  SineField s;
  s.width = w;
  s.height = h;
  s.offset = 0.5;
  s.waves = {{0.2, 1.37, 0.61, 0.3}, {0.08, 3.71, -2.29, 1.1}, {0.03, -7.43, 5.17, 2.0}};
  return s;
}

} // namespace

// Non-tileable heights, the normal map made with --wrap clamp (one-sided at the edges) and
// integrated with --wrap clamp: away from the two edge texels the heights are as accurate as in
// the middle. With --wrap repeat the seam's false step leaves an artefact deeper in (the check
// that the edge measurement can see one).
TEST(HeightsCpu, ClampHasNoEdgeArtefactsBeyondTwoTexels) {
  const int W = 384, H = 256;
  SineField sine = nonTileableField(W, H);
  auto want = heightsOf(sine);
  auto u = integrateHeightsCpu(viaNormalMap(sine, 8.0f, Wrap::Clamp), Wrap::Clamp);
  HeightError deep = heightError(u, want, W, H, 32);
  report("cpu clamp, 32+ texels from the edges", deep);
  for (int inset : {0, 1, 2, 3}) {
    HeightError e = heightError(u, want, W, H, inset);
    char what[64];
    std::snprintf(what, sizeof what, "cpu clamp, %d+ texels from the edges", inset);
    report(what, e);
    if (inset == 3) {
      EXPECT_LE(e.rmsOfRange(), 1e-3);
      EXPECT_LE(e.max, 3.0 * deep.max + 1e-4 * e.range) << "edge artefact beyond 2 texels";
    }
  }
  auto seam = integrateHeightsCpu(viaNormalMap(sine, 8.0f, Wrap::Repeat), Wrap::Repeat);
  HeightError wrong = heightError(seam, want, W, H, 3);
  report("cpu repeat on the same non-tileable map, 3+ texels in", wrong);
  EXPECT_GE(wrong.max, 2.0 * heightError(u, want, W, H, 3).max);
}

// Not a gradient field: the smooth field's gradients plus a swirl (a curl, which no height field
// has) and white noise of 2° on every normal. Least squares keeps the gradient part: the heights
// come back smooth and close, where integrating along rows and columns wanders off with the noise.
TEST(HeightsCpu, NoisyNonIntegrableMapGivesTheClosestField) {
  const int N = 512;
  SineField sine = makeSineField(N, N, 100.0, 8.0, 25.0);
  GradientField g = analyticGradients(sine);
  std::mt19937 random(7);
  const float sigma = std::tan(2.0f * 3.14159265f / 180.0f) / 8.0f; // 2° of normal at strength 8
  std::normal_distribution<float> noise(0.0f, sigma);
  const double k = 6.283185307179586 * 3 / N; // swirl: ψ = A sin(kx) sin(ky), g += (∂ψ/∂y, −∂ψ/∂x)
  const double A = 0.02 / k;
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) {
      size_t t = size_t(j) * N + i;
      double x = i + 0.5, y = N - j - 0.5;
      g.gx[t] += float(A * k * std::sin(k * x) * std::cos(k * y)) + noise(random);
      g.gy[t] += float(-A * k * std::cos(k * x) * std::sin(k * y)) + noise(random);
    }
  auto want = heightsOf(sine);
  auto u = integrateHeightsCpu(g, Wrap::Repeat);
  HeightError e = heightError(u, want, N, N);
  report("cpu noisy + swirl, least squares", e);
  // Path integration: along row 0 from the left, then down each column.
  std::vector<float> path(size_t(N) * N, 0.0f);
  for (int i = 1; i < N; ++i) path[i] = path[i - 1] + 0.5f * (g.gx[i - 1] + g.gx[i]);
  for (int j = 1; j < N; ++j)
    for (int i = 0; i < N; ++i)
      path[size_t(j) * N + i] =
          path[size_t(j - 1) * N + i] - 0.5f * (g.gy[size_t(j - 1) * N + i] + g.gy[size_t(j) * N + i]);
  HeightError p = heightError(path, want, N, N);
  report("cpu noisy + swirl, path integration", p);
  EXPECT_LE(e.rmsOfRange(), 0.01);
  EXPECT_LE(10.0 * e.rms, p.rms);
  // Smooth: texel-to-texel steps of the error are of the noise's size, not of the swirl's.
  double step = 0;
  for (int j = 0; j < N; ++j)
    for (int i = 1; i < N; ++i) {
      size_t t = size_t(j) * N + i;
      step = std::max(step, double(std::abs((u[t] - want[t]) - (u[t - 1] - want[t - 1]))));
    }
  std::printf("largest texel-to-texel step of the error: %.3g (noise sigma %.3g)\n", step, sigma);
  EXPECT_LE(step, 6.0 * sigma);
}

// What the decoder gives (readNormalMapRhs: gradients with one division a texel, |n| on |n|², and
// f made band by band from a window of gradient rows) against the definition: decode
// c = v / 65535, n = normalize(2c − 1), ∂h/∂x = −n_x / (S max(n_z, 0.01)), y likewise with green's
// sign, then poissonRhs of the whole field. Normals of lengths 0.85 to 1.15 (inside the
// tolerance), some at and past the horizon; both conventions and both wraps; a 16-bit PNG of two
// decoding bands (the second decodes beside the first's gradients), and images of one to three
// rows, where rows 0 and h − 1 pair with each other or with nothing.
TEST(HeightsCpu, NormalMapRhsMatchesTheDefinition) {
  struct Size {
    int w, h;
  };
  for (Size size : {Size{1024, 2100}, Size{7, 1}, Size{5, 2}, Size{6, 3}}) { // 1024 wide: bands of 1365 rows
    const int w = size.w, h = size.h;
    const size_t n = size_t(w) * h;
    std::vector<uint16_t> texels(n * 3);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> angle(0.0, 6.283185307179586), tilt(0.0, 1.2), scale(0.85, 1.15);
    for (size_t i = 0; i < n; ++i) {
      // One texel in 64 lies at or past the horizon (tilts up to 1.75 rad).
      const double t = i % 64 == 0 ? 1.5 + 0.25 * tilt(rng) / 1.2 : tilt(rng), a = angle(rng), l = scale(rng);
      const double v[3] = {l * std::sin(t) * std::cos(a), l * std::sin(t) * std::sin(a), l * std::cos(t)};
      for (int k = 0; k < 3; ++k)
        texels[3 * i + k] = uint16_t(std::lround(std::clamp(0.5 * v[k] + 0.5, 0.0, 1.0) * 65535.0));
    }
    TempDir dir;
    const std::string path = dir.path("normals.png");
    {
      ImageFileWriter writer(path, w, h, 3, OIIO::TypeDesc::UINT16);
      writer.writeRows(0, h, texels.data(), 3 * sizeof(uint16_t));
      writer.commit();
    }
    for (Convention convention : {Convention::OpenGL, Convention::DirectX})
      for (Wrap wrap : {Wrap::Repeat, Wrap::Clamp}) {
        const float strength = 4.0f, sign = convention == Convention::DirectX ? -1.0f : 1.0f;
        GradientField g{w, h, std::vector<float>(n), std::vector<float>(n)};
        for (size_t i = 0; i < n; ++i) {
          double c[3];
          for (int k = 0; k < 3; ++k) c[k] = 2.0 * (double(texels[3 * i + k]) / 65535.0) - 1.0;
          const double l = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
          const double z = std::max(c[2] / l, double(kMinNormalZ));
          g.gx[i] = float(-(c[0] / l) / (strength * z));
          g.gy[i] = float(-(sign * c[1] / l) / (strength * z));
        }
        const std::vector<float> want = poissonRhs(g, wrap);
        const PoissonProblem got = readNormalMapRhs(path, strength, convention, wrap);
        ASSERT_EQ(got.width, w);
        ASSERT_EQ(got.height, h);
        ASSERT_EQ(got.f.size(), n);
        double worst = 0;
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) {
            // The gradients f is made of (the texel's and its four neighbours', across the edges
            // too): decoding each in float rounds 2c − 1 to ~10⁻⁷, a few 10⁻⁶ of a gradient at
            // the horizon; a wrong term (the length, the horizon's floor, a sign, a row paired
            // with the wrong one) is off by percents of them.
            double magnitude = 1;
            for (auto [dx, dy] : {std::pair{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
              const size_t j = size_t((y + dy + h) % h) * w + size_t((x + dx + w) % w);
              magnitude += std::abs(g.gx[j]) + std::abs(g.gy[j]);
            }
            const size_t i = size_t(y) * w + x;
            worst = std::max(worst, std::abs(double(got.f[i]) - want[i]) / magnitude);
          }
        std::printf("%dx%d, %s, %s: worst difference of f %.2g (of the gradients' magnitude)\n", w, h,
                    convention == Convention::DirectX ? "directx" : "opengl", toString(wrap), worst);
        EXPECT_LE(worst, 2e-5);
      }
  }
}
