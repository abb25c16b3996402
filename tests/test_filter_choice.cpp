// `--filter auto` (core/maps/filter_choice.h): the matrix of fields × strengths × input depths,
// every filter measured against the analytic normals; the automatic choice must be within 10% of
// the best fixed filter in every cell.
#include "core/maps/filter_choice.h"
#include "core/maps/heightfield.h"
#include "core/maps/test_fields.h"
#include "normals_test_util.h"

#include <glm/gtc/packing.hpp>

#include <cstdio>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

// Heights as a `bits`-deep file stores them (and readHeightField returns them): codes / (2^bits − 1).
HeightField quantised(const HeightField& field, int bits) {
  HeightField q = field;
  q.sourceBits = bits;
  const float maxCode = float((1u << bits) - 1);
  for (float& v : q.h) v = std::round(v * maxCode) / maxCode;
  return q;
}

std::vector<uint8_t> cpuMap(const HeightField& field, const NormalMapSettings& s, Encoding e) {
  std::vector<uint8_t> texels(size_t(field.width) * field.height * bytesPerTexel(e));
  normalMapCpu(field, s, e, texels.data());
  return texels;
}

} // namespace

// The measurement, generalised: smooth (λ ≥ 100 texels) and fine (λ ≥ 16) fields at 1024²,
// slopes up to 25° at each strength, stored at 8 or 16 bits, mapped to 16-bit normals (so the
// filter's error, not the output's rounding, is what is compared).
TEST(FilterChoice, AutoIsWithinTenPercentOfTheBestFilterInEveryCell) {
  std::printf("%-6s %8s %4s | %9s %9s %9s %9s | %-8s %9s %6s\n", "field", "strength", "bits", "central", "central4",
              "sobel", "scharr", "auto", "auto mean", "/best");
  int cells = 0;
  for (double wavelength : {100.0, 16.0})
    for (float strength : {8.0f, 32.0f, 128.0f}) {
      SineField sine = makeSineField(1024, 1024, wavelength, strength, 25.0);
      HeightField exact = sine.sample();
      for (int bits : {8, 16}) {
        HeightField field = quantised(exact, bits);
        double mean[4];
        for (GradientFilter f : kFilters) {
          NormalMapSettings s;
          s.filter = f;
          s.strength = strength;
          mean[int(f)] = mapError(cpuMap, sine, field, s, Encoding::Unorm16).mean;
        }
        FilterChoice choice = chooseFilter(field, strength, Wrap::Repeat);
        EXPECT_TRUE(choice.estimated);
        double best = *std::min_element(mean, mean + 4);
        double automatic = mean[int(choice.filter)];
        std::printf("%-6s %8g %4d | %9.5f %9.5f %9.5f %9.5f | %-8s %9.5f %6.3f\n", wavelength > 50 ? "smooth" : "fine",
                    strength, bits, mean[0], mean[1], mean[2], mean[3], toString(choice.filter), automatic,
                    automatic / best);
        EXPECT_LE(automatic, 1.1 * best) << (wavelength > 50 ? "smooth" : "fine") << " strength " << strength << " "
                                         << bits << "-bit: auto chose " << toString(choice.filter);
        cells++;
      }
    }
  EXPECT_EQ(cells, 12);
  std::printf("(mean angular error in degrees against the analytic normals; 16-bit output)\n");
}

// The step is read from the codes themselves, whatever the file's depth says.
TEST(FilterChoice, QuantisationStepComesFromTheData) {
  HeightField smooth = makeSineField(64, 64, 16.0, 8.0, 25.0).sample();
  EXPECT_DOUBLE_EQ(quantisationStep(quantised(smooth, 8)), 1.0 / 255.0);
  EXPECT_DOUBLE_EQ(quantisationStep(quantised(smooth, 16)), 1.0 / 65535.0);
  // 8-bit data in a 16-bit file: every code is a multiple of 257.
  HeightField widened = quantised(smooth, 8);
  widened.sourceBits = 16;
  for (float& v : widened.h) v = std::round(v * 255.0f) * 257.0f / 65535.0f; // as a 16-bit file reads back
  EXPECT_NEAR(quantisationStep(widened), 1.0 / 255.0, 1e-12);
  // Codes that are all multiples of 4 (a 14-bit source in a 16-bit file).
  HeightField coarse = quantised(smooth, 16);
  for (float& v : coarse.h) v = std::round(v * 65535.0f / 4.0f) * 4.0f / 65535.0f;
  EXPECT_NEAR(quantisationStep(coarse), 4.0 / 65535.0, 1e-12);
  // Off the grid of codes (the luma of a colour image mixes three channels): one code's step.
  HeightField mixed = quantised(smooth, 16);
  for (size_t k = 0; k < mixed.h.size(); ++k) mixed.h[k] += float(k % 3) * 0.3f / 65535.0f;
  EXPECT_DOUBLE_EQ(quantisationStep(mixed), 1.0 / 65535.0);
  HeightField mixed8 = quantised(smooth, 8);
  for (size_t k = 0; k < mixed8.h.size(); ++k) mixed8.h[k] += float(k % 3) * 0.3f / 255.0f;
  EXPECT_DOUBLE_EQ(quantisationStep(mixed8), 1.0 / 255.0);
  // Single floats: no step. Half floats in [0.25, 0.5): steps of 2^-12.
  EXPECT_EQ(quantisationStep(smooth), 0.0);
  HeightField half = smooth;
  for (float& v : half.h) v = glm::unpackHalf1x16(glm::packHalf1x16(0.25f + 0.2f * v));
  EXPECT_NEAR(quantisationStep(half), std::ldexp(1.0, -12), 1e-9);
}

// Noise-free float heights: nothing to smooth, so the most accurate derivative wins on fine
// detail; 8-bit steps at a high strength: the smoothing filters.
TEST(FilterChoice, PrefersAccuracyWithoutNoiseAndSmoothingWithIt) {
  HeightField fine = makeSineField(256, 256, 16.0, 8.0, 25.0).sample();
  EXPECT_EQ(chooseFilter(fine, 8.0f, Wrap::Repeat).filter, GradientFilter::Central4);
  HeightField smooth8 = quantised(makeSineField(256, 256, 100.0, 128.0, 25.0).sample(), 8);
  GradientFilter f = chooseFilter(smooth8, 128.0f, Wrap::Repeat).filter;
  EXPECT_TRUE(f == GradientFilter::Sobel || f == GradientFilter::Scharr) << toString(f);
  // Too small to sample: the rule by file type.
  HeightField tiny{8, 8, 8, std::vector<float>(64, 0.5f)};
  FilterChoice c = chooseFilter(tiny, 8.0f, Wrap::Clamp);
  EXPECT_FALSE(c.estimated);
  EXPECT_EQ(c.filter, GradientFilter::Scharr);
}
