// The CPU reference of the normal-map arithmetic (SPEC.md §1–§2) against analytic normals.
#include "core/maps/heightfield.h"
#include "core/maps/test_fields.h"
#include "normals_test_util.h"

#include <cstdio>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

std::vector<uint8_t> cpuMap(const HeightField& field, const NormalMapSettings& s, Encoding e) {
  std::vector<uint8_t> texels(size_t(field.width) * field.height * bytesPerTexel(e));
  normalMapCpu(field, s, e, texels.data());
  return texels;
}

} // namespace

TEST(NormalsCpu, SmoothFieldDefaultFilterMatchesAnalyticNormals) { expectSmoothFieldAccuracy("cpu", cpuMap); }

TEST(NormalsCpu, FineFieldCentral4IsTenTimesBetterThan3x3) { expectFineFieldRanking("cpu", cpuMap); }

TEST(NormalsCpu, FlatInputEncodesTo128_128_255) {
  HeightField field{9, 7, 8, std::vector<float>(63, 0.37f)};
  for (GradientFilter f : kFilters)
    for (Wrap w : kWraps) {
      NormalMapSettings s;
      s.filter = f;
      s.wrap = w;
      std::vector<uint8_t> texels(63 * 4);
      normalMapCpu(field, s, Encoding::Unorm8, texels.data());
      for (size_t k = 0; k < 63; ++k) {
        ASSERT_EQ(texels[4 * k], 128);
        ASSERT_EQ(texels[4 * k + 1], 128);
        ASSERT_EQ(texels[4 * k + 2], 255);
        ASSERT_EQ(texels[4 * k + 3], 255);
      }
    }
}

TEST(NormalsCpu, DirectXIsOpenGLWithGreenFlippedExactly) {
  SineField sine = makeSineField(96, 80, 8.0, 8.0, 60.0);
  HeightField field = sine.sample();
  for (GradientFilter f : kFilters)
    for (Encoding e : {Encoding::Unorm8, Encoding::Unorm16}) {
      NormalMapSettings gl, dx;
      gl.filter = dx.filter = f;
      dx.convention = Convention::DirectX;
      size_t n = size_t(field.width) * field.height;
      std::vector<uint8_t> a(n * bytesPerTexel(e)), b(a.size());
      normalMapCpu(field, gl, e, a.data());
      normalMapCpu(field, dx, e, b.data());
      for (size_t k = 0; k < n; ++k)
        for (int c = 0; c < 4; ++c) {
          int va = e == Encoding::Unorm8 ? a[4 * k + c] : reinterpret_cast<uint16_t*>(a.data())[4 * k + c];
          int vb = e == Encoding::Unorm8 ? b[4 * k + c] : reinterpret_cast<uint16_t*>(b.data())[4 * k + c];
          int max = e == Encoding::Unorm8 ? 255 : 65535;
          ASSERT_EQ(vb, c == 1 ? max - va : va) << toString(f) << " texel " << k << " channel " << c;
        }
    }
}

// A ramp h = a·i + b·j (heights multiples of 2^-10, so every sum is exact in float).
// Interior texels: every filter gives the slope exactly (up to 1/12's rounding for central4).
// At the left and right edges, along x with a = slope:
//   clamp:  central, sobel, scharr: a/2 at the edge texel (one-sided); central4: a/2, then 13a/12.
//   mirror (edge texel repeated): the same, except central4's edge texel gets 7a/12.
//   repeat: the ramp's jump back to its start wraps in, as a tileable map should.
TEST(NormalsCpu, RampGivesExactSlope) {
  const int W = 40, H = 24;
  const float a = 1.0f / 1024.0f, b = 3.0f / 1024.0f;
  HeightField field{W, H, 32, std::vector<float>(W * H)};
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) field.h[j * W + i] = 0.125f + a * i + b * j;
  for (GradientFilter f : kFilters)
    for (Wrap w : kWraps) {
      for (int j = 2; j < H - 2; ++j)
        for (int i = 2; i < W - 2; ++i) {
          glm::vec2 g = gradientAt(field, i, j, f, w);
          ASSERT_NEAR(g.x, a, 1e-7 * a) << toString(f) << " " << toString(w);
          ASSERT_NEAR(g.y, -b, 1e-7 * b) << toString(f) << " " << toString(w); // rows go down, y goes up
        }
      if (w == Wrap::Repeat) continue;
      const int y = H / 2;
      float edge = f == GradientFilter::Central4 ? (w == Wrap::Clamp ? a / 2 : 7 * a / 12) : a / 2;
      float next = f == GradientFilter::Central4 ? 13 * a / 12 : a;
      EXPECT_NEAR(gradientAt(field, 0, y, f, w).x, edge, 1e-6 * a) << toString(f) << " " << toString(w);
      EXPECT_NEAR(gradientAt(field, W - 1, y, f, w).x, edge, 1e-6 * a) << toString(f) << " " << toString(w);
      EXPECT_NEAR(gradientAt(field, 1, y, f, w).x, next, 1e-6 * a) << toString(f) << " " << toString(w);
      EXPECT_NEAR(gradientAt(field, W - 2, y, f, w).x, next, 1e-6 * a) << toString(f) << " " << toString(w);
    }
  // h grows down the rows, so dh/dy (up the image) = −b and n = normalize(−S a, +S b, 1).
  NormalMapSettings s;
  glm::vec3 n = normalAt(field, W / 2, H / 2, s);
  glm::dvec3 expected = glm::normalize(glm::dvec3(-s.strength * a, s.strength * b, 1.0));
  EXPECT_LT(angleDeg(glm::dvec3(n), expected), 1e-4);
}

TEST(NormalsCpu, WrapIndex) {
  EXPECT_EQ(wrapIndex(-1, 5, Wrap::Repeat), 4);
  EXPECT_EQ(wrapIndex(6, 5, Wrap::Repeat), 1);
  EXPECT_EQ(wrapIndex(-2, 5, Wrap::Clamp), 0);
  EXPECT_EQ(wrapIndex(7, 5, Wrap::Clamp), 4);
  EXPECT_EQ(wrapIndex(-1, 5, Wrap::Mirror), 0);
  EXPECT_EQ(wrapIndex(-2, 5, Wrap::Mirror), 1);
  EXPECT_EQ(wrapIndex(5, 5, Wrap::Mirror), 4);
  EXPECT_EQ(wrapIndex(6, 5, Wrap::Mirror), 3);
  EXPECT_EQ(wrapIndex(-2, 1, Wrap::Mirror), 0);
  EXPECT_EQ(wrapIndex(2, 1, Wrap::Repeat), 0);
}
