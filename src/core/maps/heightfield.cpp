#include "core/maps/heightfield.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace vkdemo {

const char* toString(GradientFilter f) {
  switch (f) {
  case GradientFilter::Central: return "central";
  case GradientFilter::Central4: return "central4";
  case GradientFilter::Sobel: return "sobel";
  case GradientFilter::Scharr: return "scharr";
  }
  return "?";
}

const char* toString(Wrap w) {
  switch (w) {
  case Wrap::Repeat: return "repeat";
  case Wrap::Clamp: return "clamp";
  case Wrap::Mirror: return "mirror";
  }
  return "?";
}

size_t bytesPerTexel(Encoding e) {
  switch (e) {
  case Encoding::Unorm8: return 4;
  case Encoding::Unorm16: return 8;
  case Encoding::Float32: return 16;
  }
  return 0;
}

int wrapIndex(int i, int n, Wrap wrap) {
  switch (wrap) {
  case Wrap::Repeat: return ((i % n) + n) % n;
  case Wrap::Clamp: return i < 0 ? 0 : (i >= n ? n - 1 : i);
  case Wrap::Mirror: {
    int period = 2 * n;
    int m = ((i % period) + period) % period;
    return m < n ? m : period - 1 - m;
  }
  }
  return 0;
}

glm::vec2 gradientAt(const HeightField& f, int x, int y, GradientFilter filter, Wrap wrap) {
  auto h = [&](int dx, int dy) {
    return f.at(wrapIndex(x + dx, f.width, wrap), wrapIndex(y + dy, f.height, wrap));
  };
  float gx = 0, gRow = 0; // gRow: derivative down the rows; "up the image" is its negative
  switch (filter) {
  case GradientFilter::Central:
    gx = (h(1, 0) - h(-1, 0)) * 0.5f;
    gRow = (h(0, 1) - h(0, -1)) * 0.5f;
    break;
  case GradientFilter::Central4:
    // Differences first: equal heights then give exactly 0, so a flat field encodes to exactly
    // (128,128,255); summing the taps in order leaves a rounding residue that can round to 127.
    gx = (8.0f * (h(1, 0) - h(-1, 0)) - (h(2, 0) - h(-2, 0))) * (1.0f / 12.0f);
    gRow = (8.0f * (h(0, 1) - h(0, -1)) - (h(0, 2) - h(0, -2))) * (1.0f / 12.0f);
    break;
  case GradientFilter::Sobel:
  case GradientFilter::Scharr: {
    // Smoothing weights across the derivative: (1 2 1)/4 for Sobel, (3 10 3)/16 for Scharr;
    // times the central difference /2 gives unit gain.
    float side = filter == GradientFilter::Sobel ? 1.0f : 3.0f;
    float mid = filter == GradientFilter::Sobel ? 2.0f : 10.0f;
    float norm = 1.0f / (2.0f * (2.0f * side + mid));
    gx = (side * (h(1, -1) - h(-1, -1)) + mid * (h(1, 0) - h(-1, 0)) + side * (h(1, 1) - h(-1, 1))) * norm;
    gRow = (side * (h(-1, 1) - h(-1, -1)) + mid * (h(0, 1) - h(0, -1)) + side * (h(1, 1) - h(1, -1))) * norm;
    break;
  }
  }
  return {gx, -gRow};
}

glm::vec3 normalAt(const HeightField& field, int x, int y, const NormalMapSettings& s) {
  glm::vec2 g = gradientAt(field, x, y, s.filter, s.wrap);
  glm::vec3 n = glm::normalize(glm::vec3(-s.strength * g.x, -s.strength * g.y, 1.0f));
  if (s.convention == Convention::DirectX) n.y = -n.y;
  return n;
}

// floor(x + 0.5) rather than std::round: the shader does the same, so ties agree bit for bit.
static uint32_t quantize(float c, float maxValue) {
  // NaN (from a gradient that overflowed) becomes 0 rather than an undefined conversion.
  c = c >= 0.0f ? std::min(c, 1.0f) : 0.0f;
  float v = std::floor(c * maxValue + 0.5f);
  return static_cast<uint32_t>(v);
}

uint32_t encodeUnorm8(glm::vec3 n) {
  glm::vec3 c = 0.5f * n + 0.5f;
  return quantize(c.x, 255.0f) | (quantize(c.y, 255.0f) << 8) | (quantize(c.z, 255.0f) << 16) | (255u << 24);
}

void encodeUnorm16(glm::vec3 n, uint16_t out[4]) {
  glm::vec3 c = 0.5f * n + 0.5f;
  out[0] = static_cast<uint16_t>(quantize(c.x, 65535.0f));
  out[1] = static_cast<uint16_t>(quantize(c.y, 65535.0f));
  out[2] = static_cast<uint16_t>(quantize(c.z, 65535.0f));
  out[3] = 65535;
}

glm::vec3 decodeNormal(glm::vec3 c) { return glm::normalize(2.0f * c - 1.0f); }

void normalMapCpu(const HeightField& field, const NormalMapSettings& settings, Encoding encoding, void* out,
                  int row0, int row1) {
  if (row1 < 0) row1 = field.height;
  const size_t stride = bytesPerTexel(encoding);
  // DirectX flips green after quantisation (G' = max − G), so its map is the OpenGL map with
  // green flipped exactly, ties included; rounding n.y's negation could differ by one at a tie.
  NormalMapSettings opengl = settings;
  opengl.convention = Convention::OpenGL;
  const bool flip = settings.convention == Convention::DirectX;
  tbb::parallel_for(row0, row1, [&](int y) {
    auto* row = static_cast<uint8_t*>(out) + size_t(y - row0) * field.width * stride;
    for (int x = 0; x < field.width; ++x) {
      glm::vec3 n = normalAt(field, x, y, opengl);
      uint8_t* texel = row + size_t(x) * stride;
      switch (encoding) {
      case Encoding::Unorm8: {
        uint32_t packed = encodeUnorm8(n);
        if (flip) packed ^= 0xffu << 8;
        std::memcpy(texel, &packed, 4);
        break;
      }
      case Encoding::Unorm16: {
        uint16_t c[4];
        encodeUnorm16(n, c);
        if (flip) c[1] = uint16_t(65535 - c[1]);
        std::memcpy(texel, c, 8);
        break;
      }
      case Encoding::Float32: {
        float c[4] = {0.5f * n.x + 0.5f, 0.5f * n.y + 0.5f, 0.5f * n.z + 0.5f, 1.0f};
        if (flip) c[1] = 1.0f - c[1];
        std::memcpy(texel, c, 16);
        break;
      }
      }
    }
  });
}

std::optional<glm::ivec2> firstUnrepresentableNormal(const HeightField& field, const NormalMapSettings& settings) {
  if (field.h.empty()) return std::nullopt;
  auto [lo, hi] = std::minmax_element(field.h.begin(), field.h.end());
  // Every filter has |gradient| <= 0.75 span per axis (central4: |8 d1 - d2| / 12 <= 9 span / 12;
  // the others span / 2), so 0.75 S span < 1e18 keeps 1 + x^2 + y^2 far below FLT_MAX.
  const float span = *hi - *lo;
  if (std::isfinite(span) && 0.75 * double(settings.strength) * double(span) < 1e18) return std::nullopt;
  for (int y = 0; y < field.height; ++y)
    for (int x = 0; x < field.width; ++x) {
      glm::vec2 g = gradientAt(field, x, y, settings.filter, settings.wrap) * settings.strength;
      float length2 = g.x * g.x + g.y * g.y + 1.0f;
      if (!std::isfinite(length2)) return glm::ivec2(x, y);
    }
  return std::nullopt;
}

} // namespace vkdemo
