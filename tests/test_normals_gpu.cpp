// The compute pass (normalmap.comp.glsl) against analytic normals and against the CPU reference.
#include "core/maps/heightfield.h"
#include "core/maps/test_fields.h"
#include "gpu/passes/normalmap_pass.h"
#include "shared.h"
#include "normals_test_util.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>

using namespace vkdemo;
using namespace vkdemo::test;

namespace {

class NormalsGpu : public GpuTest {
protected:
  NormalMapPass pass;
  void SetUp() override {
    GpuTest::SetUp();
    createNormalMapPass(ctx, pass);
  }
  void TearDown() override {
    destroyNormalMapPass(ctx, pass);
    GpuTest::TearDown();
  }
  // The whole map, assembled from the bands; `bands` receives how many there were.
  std::vector<uint8_t> gpuMap(const HeightField& field, const NormalMapSettings& s, Encoding e,
                              size_t maxBandBytes = 0, int* bands = nullptr) {
    const size_t rowBytes = size_t(field.width) * bytesPerTexel(e);
    std::vector<uint8_t> out(rowBytes * field.height, 0xcd);
    int expectedRow = 0;
    auto stats = computeNormalMapGpu(ctx, pass, field, s, e, [&](int row0, int row1, const void* texels) {
      EXPECT_EQ(row0, expectedRow); // bands arrive in order and cover every row once
      expectedRow = row1;
      std::memcpy(out.data() + row0 * rowBytes, texels, (row1 - row0) * rowBytes);
    }, maxBandBytes);
    EXPECT_EQ(expectedRow, field.height);
    if (bands) *bands = stats.bands;
    return out;
  }
  std::vector<uint8_t> cpuMap(const HeightField& field, const NormalMapSettings& s, Encoding e) {
    std::vector<uint8_t> out(size_t(field.width) * field.height * bytesPerTexel(e));
    normalMapCpu(field, s, e, out.data());
    return out;
  }
};

// Not a sine field: no symmetry that could hide a swapped axis or an off-by-one in the halo.
HeightField noiseField(int w, int h, unsigned seed) {
  HeightField f{w, h, 32, std::vector<float>(size_t(w) * h)};
  unsigned state = seed;
  for (auto& v : f.h) {
    state = state * 1664525u + 1013904223u;
    v = float(state >> 8) / float(1u << 24);
  }
  return f;
}

} // namespace

TEST_F(NormalsGpu, SmoothFieldMatchesAnalyticNormals) {
  expectSmoothFieldAccuracy("gpu", [&](const HeightField& f, const NormalMapSettings& s, Encoding e) {
    return gpuMap(f, s, e);
  });
}

TEST_F(NormalsGpu, FineFieldCentral4IsTenTimesBetterThan3x3) {
  expectFineFieldRanking("gpu", [&](const HeightField& f, const NormalMapSettings& s, Encoding e) {
    return gpuMap(f, s, e);
  });
}

// Sizes that are not multiples of the workgroup width or of NORMALMAP_ROWS, and the tiny ones
// where every tap wraps onto the same few texels.
TEST_F(NormalsGpu, AgreesWithCpuWithinOneLsb) {
  // Widths that are multiples of 4 take the shader's vec4 path, the others its scalar path.
  const int sizes[][2] = {{37, 23}, {1, 1}, {2, 2}, {3, 5}, {5, 70}, {4, 1}, {8, 3},
                          {NORMALMAP_GROUP_X * NORMALMAP_COLUMNS + 3, NORMALMAP_ROWS * 2 + 1},
                          {NORMALMAP_GROUP_X * NORMALMAP_COLUMNS * 2 + 4, NORMALMAP_ROWS + 5}};
  double worst[3] = {0, 0, 0}; // by Encoding
  for (auto [w, h] : sizes) {
    HeightField field = noiseField(w, h, unsigned(w * 131 + h));
    for (GradientFilter f : kFilters)
      for (Wrap wrap : kWraps)
        for (Convention c : {Convention::OpenGL, Convention::DirectX})
          for (Encoding e : {Encoding::Unorm8, Encoding::Unorm16, Encoding::Float32}) {
            NormalMapSettings s;
            s.filter = f;
            s.wrap = wrap;
            s.convention = c;
            s.strength = 3.0f; // noise at strength 3: normals at every angle
            auto gpu = gpuMap(field, s, e), cpu = cpuMap(field, s, e);
            double d = maxChannelDifference(e, gpu.data(), cpu.data(), size_t(w) * h);
            worst[int(e)] = std::max(worst[int(e)], d);
            // Integer outputs: rounding to nearest can land a hair's difference on either side of
            // a tie, so 1 LSB. Float output has no rounding step to absorb the few-ulp differences
            // of the GPU's normalize (inversesqrt, fused multiply-adds) from the CPU's: 1e-6 of the
            // full scale [0, 1], about 8 ulps at 1, where a wrong tap or sign is off by far more.
            const double tolerance = e == Encoding::Float32 ? 1e-6 : 1.0;
            ASSERT_LE(d, tolerance) << w << "x" << h << " " << toString(f) << " " << toString(wrap) << " "
                                    << (e == Encoding::Unorm8 ? "8-bit" : e == Encoding::Unorm16 ? "16-bit" : "float");
          }
  }
  std::printf("largest GPU - CPU difference: %.0f LSB at 8 bits, %.0f LSB at 16 bits, %.2g in float\n", worst[0],
              worst[1], worst[2]);
}

TEST_F(NormalsGpu, FlatInputEncodesTo128_128_255) {
  HeightField field{67, 19, 8, std::vector<float>(67 * 19, 0.61f)};
  for (GradientFilter f : kFilters)
    for (Wrap w : kWraps) {
      NormalMapSettings s;
      s.filter = f;
      s.wrap = w;
      auto m = gpuMap(field, s, Encoding::Unorm8);
      for (size_t k = 0; k < m.size() / 4; ++k) {
        ASSERT_EQ(m[4 * k], 128);
        ASSERT_EQ(m[4 * k + 1], 128);
        ASSERT_EQ(m[4 * k + 2], 255);
        ASSERT_EQ(m[4 * k + 3], 255);
      }
    }
}

TEST_F(NormalsGpu, DirectXIsOpenGLWithGreenFlippedExactly) {
  HeightField field = noiseField(70, 33, 7);
  for (GradientFilter f : kFilters) {
    NormalMapSettings gl, dx;
    gl.filter = dx.filter = f;
    gl.strength = dx.strength = 3.0f;
    dx.convention = Convention::DirectX;
    auto a = gpuMap(field, gl, Encoding::Unorm8), b = gpuMap(field, dx, Encoding::Unorm8);
    for (size_t k = 0; k < a.size(); ++k) ASSERT_EQ(b[k], k % 4 == 1 ? 255 - a[k] : a[k]) << toString(f) << " " << k;
  }
}

// Ramp: the interior texels are the analytic normal, with every filter.
TEST_F(NormalsGpu, RampGivesExactSlope) {
  const int W = 70, H = 37;
  const float a = 1.0f / 1024.0f, b = 3.0f / 1024.0f;
  HeightField field{W, H, 32, std::vector<float>(W * H)};
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) field.h[j * W + i] = 0.125f + a * i + b * j;
  for (GradientFilter f : kFilters) {
    NormalMapSettings s;
    s.filter = f;
    s.wrap = Wrap::Clamp;
    s.strength = 100.0f; // a steep ramp: any slope error shows
    auto m = gpuMap(field, s, Encoding::Float32);
    glm::dvec3 expected = glm::normalize(glm::dvec3(-s.strength * a, s.strength * b, 1.0));
    double worst = 0;
    for (int j = 2; j < H - 2; ++j)
      for (int i = 2; i < W - 2; ++i)
        worst = std::max(worst, angleDeg(decodeTexel(Encoding::Float32, m.data(), size_t(j) * W + i), expected));
    std::printf("ramp %-8s worst interior error %.6f deg\n", toString(f), worst);
    EXPECT_LT(worst, 1e-4) << toString(f);
  }
}

// Many bands, of a row count that is not a multiple of NORMALMAP_ROWS, against one band and the CPU.
TEST_F(NormalsGpu, BandsEqualSingleBand) {
  const int W = 100, H = 61;
  HeightField field = noiseField(W, H, 3);
  for (GradientFilter f : kFilters)
    for (Wrap w : kWraps) {
      NormalMapSettings s;
      s.filter = f;
      s.wrap = w;
      s.strength = 3.0f;
      int bands = 0, oneBand = 0;
      // 11 rows of output fit, but the input band needs 4 halo rows: 7 rows a band.
      auto many = gpuMap(field, s, Encoding::Unorm8, 11 * W * 4, &bands);
      auto single = gpuMap(field, s, Encoding::Unorm8, 0, &oneBand);
      ASSERT_EQ(bands, (H + 6) / 7);
      ASSERT_EQ(oneBand, 1);
      ASSERT_EQ(many, single) << toString(f) << " " << toString(w);
      ASSERT_LE(maxChannelDifference(Encoding::Unorm8, many.data(), cpuMap(field, s, Encoding::Unorm8).data(), W * H),
                1.0);
    }
}

// 16384² in 128 MiB bands: eight times the CLI's 16 MiB default (66 bands here) and a quarter of
// lavapipe's own limit (maxTexelBufferElements = 2^27 four-byte words, 512 MiB: 3 bands). Heights
// are 64 KiB a row, so a band holds 2044 rows plus its halo and the image takes 9 bands whose
// boundaries are not multiples of NORMALMAP_ROWS. The default itself is exercised on many bands by
// NormalsCli.WidestImageInDefaultBands.
// Only sampled rows (every band boundary ±3, the first and last rows) are kept and checked.
TEST_F(NormalsGpu, Image16384MatchesCpuAcrossBands) {
  const int N = 16384;
  auto t0 = std::chrono::steady_clock::now();
  // A separable sum of sines: one add per texel, so 2^28 texels take about a second to make.
  std::vector<float> cx(N), cy(N);
  for (int i = 0; i < N; ++i) {
    cx[i] = 0.2f * std::sin(6.2831853f * 37.0f * i / N) + 0.05f * std::sin(6.2831853f * 1021.0f * i / N);
    cy[i] = 0.2f * std::cos(6.2831853f * 23.0f * i / N) + 0.05f * std::sin(6.2831853f * 977.0f * i / N);
  }
  HeightField field{N, N, 16, std::vector<float>(size_t(N) * N)};
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) field.h[size_t(j) * N + i] = 0.5f + cx[i] + cy[j];

  NormalMapSettings s;
  s.filter = GradientFilter::Scharr;
  s.wrap = Wrap::Mirror;
  std::map<int, std::vector<uint8_t>> sampled; // row -> RGBA8 texels
  std::vector<int> boundaries;
  auto wanted = [&](int row) {
    if (row < 3 || row >= N - 3) return true;
    for (int b : boundaries)
      if (std::abs(row - b) <= 3) return true;
    return false;
  };
  int lastRow1 = 0;
  auto stats = computeNormalMapGpu(ctx, pass, field, s, Encoding::Unorm8, [&](int row0, int row1, const void* texels) {
    boundaries.push_back(row0);
    boundaries.push_back(row1);
    lastRow1 = row1;
    for (int r = row0; r < row1; ++r)
      if (wanted(r))
        sampled[r].assign(static_cast<const uint8_t*>(texels) + size_t(r - row0) * N * 4,
                          static_cast<const uint8_t*>(texels) + size_t(r - row0 + 1) * N * 4);
  }, size_t(128) << 20);
  double gpuSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(lastRow1, N);
  EXPECT_EQ(stats.bands, 9);
  std::printf("16384^2: %d bands, kernel %.0f ms, field + GPU %.1f s; checking %zu rows\n", stats.bands,
              stats.kernelMs, gpuSeconds, sampled.size());
  std::vector<uint8_t> cpu(size_t(N) * 4);
  for (auto& [row, texels] : sampled) {
    normalMapCpu(field, s, Encoding::Unorm8, cpu.data(), row, row + 1);
    ASSERT_LE(maxChannelDifference(Encoding::Unorm8, texels.data(), cpu.data(), N), 1.0) << "row " << row;
  }
  // The bands the pass delivered, from its callback alone: contiguous from row 0, each 2044 rows
  // (128 MiB of 64 KiB height rows, less the 4 halo rows) but the last, which ends at row N.
  ASSERT_EQ(boundaries.size(), 2u * 9u);
  for (size_t k = 0; k < boundaries.size(); k += 2) {
    EXPECT_EQ(boundaries[k], int(k / 2) * 2044) << "band " << k / 2;
    EXPECT_EQ(boundaries[k + 1], std::min(N, boundaries[k] + 2044)) << "band " << k / 2;
  }
}
