// The procedural cobble material: range, tiling, determinism and the look it promises.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/maps/material.h"

using namespace vkdemo;

namespace {

uint64_t fnv1a(const void* data, size_t bytes, uint64_t h = 14695981039346656037ull) {
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

uint64_t digest(const Material& m) {
  return fnv1a(m.albedo.data(), m.albedo.size(), fnv1a(m.height.data(), m.height.size() * sizeof(float)));
}

float heightAt(const Material& m, int x, int y) { return m.height[size_t(y) * size_t(m.size) + size_t(x)]; }

} // namespace

TEST(Material, SizesAndRange) {
  const Material m = makeCobbles(256);
  ASSERT_EQ(m.size, 256);
  ASSERT_EQ(m.height.size(), 256u * 256u);
  ASSERT_EQ(m.albedo.size(), 256u * 256u * 4u);
  float lo = 1, hi = 0;
  for (float h : m.height) {
    ASSERT_TRUE(std::isfinite(h));
    ASSERT_GE(h, 0.0f);
    ASSERT_LE(h, 1.0f);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  // Most of [0,1] is used, so the relief depth parameter means what it says.
  EXPECT_LT(lo, 0.08f);
  EXPECT_GT(hi, 0.9f);
  for (size_t i = 3; i < m.albedo.size(); i += 4) ASSERT_EQ(m.albedo[i], 255);
  std::printf("[ info ] height range [%.3f, %.3f]\n", lo, hi);
}

// Wrapping around an edge must look like any other step between neighbours. Stones sit on an
// 8×8 grid whose lines include the tile's edges, and mortar is denser along grid lines, so
// the wrap is compared with the steps across the 7 interior grid lines (same statistics).
// At 1024 the fine noise is smooth over a texel, so a noise lattice that failed to wrap would
// show here too, not only the Voronoi.
TEST(Material, TilesAtEveryEdge) {
  const Material m = makeCobbles(1024, 7);
  const int n = m.size, cell = n / 8;
  // Mean and max |Δh| across the line between column (or row) c and c + 1, wrapping.
  const auto across = [&](int c, bool rows, float& mx) {
    double sum = 0;
    for (int a = 0; a < n; ++a) {
      const float d = rows ? heightAt(m, a, (c + 1) % n) - heightAt(m, a, c) : heightAt(m, (c + 1) % n, a) - heightAt(m, c, a);
      sum += std::abs(d);
      mx = std::max(mx, std::abs(d));
    }
    return sum / n;
  };
  for (bool rows : {false, true}) {
    float wrapMax = 0, innerMax = 0;
    const double wrapMean = across(n - 1, rows, wrapMax);
    double innerMean = 0;
    for (int k = 1; k < 8; ++k) innerMean += across(k * cell - 1, rows, innerMax) / 7;
    EXPECT_LE(wrapMax, innerMax) << (rows ? "rows" : "columns");
    EXPECT_LT(wrapMean, 1.5 * innerMean) << (rows ? "rows" : "columns");
    std::printf("[ info ] %s: |dh| across the wrap mean %.4f max %.4f, across interior grid lines mean %.4f max %.4f\n",
                rows ? "rows" : "columns", wrapMean, wrapMax, innerMean, innerMax);
  }
}

TEST(Material, DeterministicAndSeeded) {
  const Material a = makeCobbles(128), b = makeCobbles(128), c = makeCobbles(128, 2);
  EXPECT_EQ(digest(a), digest(b));
  EXPECT_NE(digest(a), digest(c));
  // Fixed values: a change to the generator (or to the platform's arithmetic) shows here.
  struct Probe { int x, y; float h; uint8_t r, g, b; };
  const Probe probes[] = {{0, 0, 0.0599604f, 97, 91, 82},      {17, 93, 0.7282441f, 141, 115, 91},
                          {64, 64, 0.0687166f, 104, 97, 87},   {127, 5, 0.2376063f, 118, 112, 102},
                          {100, 120, 0.8405138f, 183, 174, 159}, {45, 30, 0.1510782f, 94, 93, 94}};
  for (const Probe& p : probes) {
    SCOPED_TRACE("pixel " + std::to_string(p.x) + "," + std::to_string(p.y));
    EXPECT_NEAR(heightAt(a, p.x, p.y), p.h, 1e-5f);
    const uint8_t* rgb = &a.albedo[(size_t(p.y) * 128 + size_t(p.x)) * 4];
    EXPECT_NEAR(rgb[0], p.r, 1);
    EXPECT_NEAR(rgb[1], p.g, 1);
    EXPECT_NEAR(rgb[2], p.b, 1);
  }
}

// Mortar: a modest share of the area, low and darker than the stones.
TEST(Material, MortarIsLowAndDarker) {
  const Material m = makeCobbles(256);
  size_t mortar = 0, stone = 0;
  double mortarLuma = 0, stoneLuma = 0;
  for (size_t i = 0; i < m.height.size(); ++i) {
    const double luma = 0.2126 * m.albedo[i * 4] + 0.7152 * m.albedo[i * 4 + 1] + 0.0722 * m.albedo[i * 4 + 2];
    if (m.height[i] < 0.15f) ++mortar, mortarLuma += luma;
    if (m.height[i] > 0.6f) ++stone, stoneLuma += luma;
  }
  const double mortarShare = double(mortar) / double(m.height.size());
  EXPECT_GT(mortarShare, 0.05);
  EXPECT_LT(mortarShare, 0.35);
  EXPECT_GT(double(stone) / double(m.height.size()), 0.4);
  EXPECT_LT(mortarLuma / double(mortar), 0.85 * stoneLuma / double(stone));
  std::printf("[ info ] mortar %.1f%% of texels, mean luma mortar %.1f stone %.1f\n", 100 * mortarShare,
              mortarLuma / double(mortar), stoneLuma / double(stone));
}

// 1024²: no cliffs (the normal map needs a finite gradient everywhere). How long generating it
// takes is `vkdemo bench render`'s business ("scene prepared in"), never a test's.
TEST(Material, Generates1024WithFiniteSlopes) {
  const Material m = makeCobbles(1024);
  float steepest = 0;
  for (int y = 0; y < m.size; ++y)
    for (int x = 0; x < m.size; ++x) {
      const float h = heightAt(m, x, y);
      steepest = std::max({steepest, std::abs(heightAt(m, (x + 1) % m.size, y) - h),
                           std::abs(heightAt(m, x, (y + 1) % m.size) - h)});
    }
  // A stone rises ≤ 0.9 over a shoulder of ≥ 0.2 cells (25 texels) with slope 2 at the foot:
  // ≈ 0.07 per texel at most.
  EXPECT_LT(steepest, 0.1f);
  std::printf("[ info ] steepest neighbour step at 1024: %.4f\n", steepest);
}
