// Height fields and the normal-map arithmetic of SPEC.md §1–§2, in plain C++.
// The compute shader (shaders/normalmap.comp.glsl) does the same arithmetic; this is its reference.
#pragma once
#include <glm/glm.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vkdemo {

enum class GradientFilter { Central, Central4, Sobel, Scharr };
enum class Wrap { Repeat, Clamp, Mirror };
enum class Convention { OpenGL, DirectX };
enum class Encoding { Unorm8, Unorm16, Float32 }; // texel layouts: RGBA8, RGBA16, RGBA32F

const char* toString(GradientFilter f);
const char* toString(Wrap w);
size_t bytesPerTexel(Encoding e);

struct HeightField {
  int width = 0, height = 0;
  int sourceBits = 8;        // precision of the file it came from: 8, 16 or 32 (float)
  std::vector<float> h;      // row-major, row 0 = top, h in [0, 1]
  float at(int x, int y) const { return h[size_t(y) * width + x]; }
};

struct NormalMapSettings {
  float strength = 8.0f;     // S: texels per unit of height
  GradientFilter filter = GradientFilter::Central4;
  Wrap wrap = Wrap::Repeat;
  Convention convention = Convention::OpenGL;
};

// Edge addressing of index i into [0, n). Mirror repeats the edge texel, as Vulkan's
// MIRRORED_REPEAT sampler does (…, 1, 0 | 0, 1, …), so a map made here tiles the way it is sampled.
int wrapIndex(int i, int n, Wrap wrap);

// Unit-gain gradient (dh/dx to the right, dh/dy up the image) at texel (x, y).
glm::vec2 gradientAt(const HeightField& field, int x, int y, GradientFilter filter, Wrap wrap);
// Tangent-space normal: normalize(-S dh/dx, -S dh/dy, 1), green flipped for DirectX.
glm::vec3 normalAt(const HeightField& field, int x, int y, const NormalMapSettings& settings);

// c = 0.5 n + 0.5, rounded to nearest; alpha = 1.
uint32_t encodeUnorm8(glm::vec3 n);
void encodeUnorm16(glm::vec3 n, uint16_t out[4]);
glm::vec3 decodeNormal(glm::vec3 c); // normalize(2c - 1)

// The first texel (row-major) whose normal float arithmetic cannot make: a finite height step
// so steep that S times the gradient squared overflows, which would give a zero-length normal.
// Heights of any usual range are cleared at once by a bound on their span; only a field that
// fails the bound is searched texel by texel.
std::optional<glm::ivec2> firstUnrepresentableNormal(const HeightField& field, const NormalMapSettings& settings);

// CPU reference for rows [row0, row1) of the whole map, written in `encoding`'s texel layout.
void normalMapCpu(const HeightField& field, const NormalMapSettings& settings, Encoding encoding, void* out,
                  int row0 = 0, int row1 = -1);

} // namespace vkdemo
