#include "core/maps/material.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace vkdemo {
namespace {

// Stones per tile along each axis. Must be ≥ 5 so the 5×5 site search never meets the same
// wrapped cell twice.
constexpr int kCells = 8;
// In cell units: half the mortar gap, and the range of the stones' rounded shoulders.
constexpr float kMortarHalfWidth = 0.035f;
constexpr float kShoulderMin = 0.20f, kShoulderRange = 0.10f;

// Integer mixing hash (multiply / xor-shift rounds): the only source of randomness, so the
// output is the same on every platform and standard library.
uint32_t mix(uint32_t x) {
  x ^= x >> 16;
  x *= 0x45d9f3b5u;
  x ^= x >> 15;
  x *= 0x119de1f3u;
  x ^= x >> 16;
  return x;
}

uint32_t hash(uint32_t seed, uint32_t key, uint32_t a, uint32_t b = 0) {
  return mix(mix(mix(seed * 0x9e3779b9u + key) ^ a) + b * 0x632be5abu);
}

// [0, 1) with 24 bits, exact in float.
float unit(uint32_t h) { return float(h >> 8) * (1.0f / 16777216.0f); }

int wrap(int a, int n) { return ((a % n) + n) % n; }

// Value noise on a lattice of `period` cells per tile; the lattice wraps, so the noise tiles.
float valueNoise(float u, float v, int period, uint32_t seed, uint32_t key) {
  const float x = u * float(period), y = v * float(period);
  const float fx = std::floor(x), fy = std::floor(y);
  const int ix = int(fx), iy = int(fy);
  const float tx = x - fx, ty = y - fy;
  const float sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const auto at = [&](int i, int j) {
    return unit(hash(seed, key, uint32_t(wrap(i, period)), uint32_t(wrap(j, period))));
  };
  const float top = at(ix, iy) + (at(ix + 1, iy) - at(ix, iy)) * sx;
  const float bottom = at(ix, iy + 1) + (at(ix + 1, iy + 1) - at(ix, iy + 1)) * sx;
  return top + (bottom - top) * sy;
}

// Three octaves from `period`, in [0, 1].
float fbm(float u, float v, int period, uint32_t seed, uint32_t key) {
  return (4 * valueNoise(u, v, period, seed, key) + 2 * valueNoise(u, v, 2 * period, seed, key + 1) +
          valueNoise(u, v, 4 * period, seed, key + 2)) /
         7;
}

enum Key : uint32_t { kSiteX = 1, kSiteY, kStone, kStoneNoise = 16, kColourNoise = 32, kGrain = 48, kMortar = 64 };

struct Cobble {
  float edge;   // distance to the nearest Voronoi edge, cell units
  float dx, dy; // pixel minus the stone's site, cell units
  uint32_t id;  // wrapped cell of the stone
};

Cobble nearestCobble(float u, float v, uint32_t seed) {
  const float x = u * kCells, y = v * kCells;
  const int cx = int(std::floor(x)), cy = int(std::floor(y));
  // Sites jittered within [0.1, 0.9] of their cell keep stones from getting too thin; a 5×5
  // search is then sure to contain the nearest site and all its Voronoi neighbours near x, y.
  float sx[25], sy[25];
  uint32_t id[25];
  int nearest = 0;
  float best = 1e30f;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) {
      const int n = j * 5 + i, gx = cx + i - 2, gy = cy + j - 2;
      id[n] = uint32_t(wrap(gy, kCells) * kCells + wrap(gx, kCells));
      sx[n] = float(gx) + 0.1f + 0.8f * unit(hash(seed, kSiteX, id[n]));
      sy[n] = float(gy) + 0.1f + 0.8f * unit(hash(seed, kSiteY, id[n]));
      const float d2 = (sx[n] - x) * (sx[n] - x) + (sy[n] - y) * (sy[n] - y);
      if (d2 < best) {
        best = d2;
        nearest = n;
      }
    }
  // Distance to each bisector between the nearest site and another: the true edge distance,
  // unlike F2 − F1, so the mortar keeps a constant width.
  float edge = 1e30f;
  for (int n = 0; n < 25; ++n) {
    if (n == nearest) continue;
    const float ax = sx[n] - sx[nearest], ay = sy[n] - sy[nearest];
    const float len = std::sqrt(ax * ax + ay * ay);
    const float mx = 0.5f * (sx[n] + sx[nearest]) - x, my = 0.5f * (sy[n] + sy[nearest]) - y;
    edge = std::min(edge, (mx * ax + my * ay) / len);
  }
  return {edge, x - sx[nearest], y - sy[nearest], id[nearest]};
}

} // namespace

Material makeCobbles(int size, uint32_t seed) {
  Material m;
  m.size = std::max(1, size);
  const size_t n = size_t(m.size);
  m.height.resize(n * n);
  m.albedo.resize(n * n * 4);
  // sRGB colours, mixed in sRGB: a texture's look, not light transport, so no pow() is needed
  // (and pow() is not guaranteed identical across C libraries).
  static constexpr float palette[4][3] = {{150, 142, 130}, {128, 130, 135}, {152, 124, 98}, {172, 164, 150}};
  static constexpr float mortarColour[3] = {104, 97, 86};
  const float pixelInCells = float(kCells) / float(m.size);

  tbb::parallel_for(tbb::blocked_range<int>(0, m.size), [&](const tbb::blocked_range<int>& rows) {
    for (int j = rows.begin(); j < rows.end(); ++j)
      for (int i = 0; i < m.size; ++i) {
        const float u = (float(i) + 0.5f) / float(m.size), v = (float(j) + 0.5f) / float(m.size);
        const Cobble c = nearestCobble(u, v, seed);
        const uint32_t s = hash(seed, kStone, c.id);
        const float top = 0.72f + 0.14f * unit(mix(s));
        const float tiltX = 0.08f * (unit(mix(s + 1)) - 0.5f), tiltY = 0.08f * (unit(mix(s + 2)) - 0.5f);
        const float shoulder = kShoulderMin + kShoulderRange * unit(mix(s + 3));

        // Rounded shoulder 1 − (1 − x)²: finite slope where it leaves the mortar, flat on top.
        const float x = std::clamp((c.edge - kMortarHalfWidth) / shoulder, 0.0f, 1.0f);
        const float profile = x * (2 - x);
        const float grain = 0.5f * valueNoise(u, v, 256, seed, kGrain) + 0.5f * fbm(u, v, 16, seed, kMortar);
        const float mortar = 0.03f + 0.06f * grain;
        // Dome around the site so the top is rounded, not a ridge along the cell's medial axis.
        const float dome = 0.06f * (1 - std::min((c.dx * c.dx + c.dy * c.dy) / 0.25f, 1.0f));
        const float stone =
            top + dome + tiltX * c.dx + tiltY * c.dy + 0.05f * (fbm(u, v, 32, seed, kStoneNoise) - 0.5f);
        const size_t p = size_t(j) * n + size_t(i);
        m.height[p] = std::clamp(mortar + (stone - mortar) * profile, 0.0f, 1.0f);

        // Stone colour darkens toward its edges; the stone/mortar boundary is one pixel wide.
        const float* base = palette[mix(s + 4) >> 30];
        const float shade = (0.85f + 0.25f * unit(mix(s + 5))) * (0.88f + 0.24f * fbm(u, v, 32, seed, kColourNoise)) *
                            (0.7f + 0.3f * profile);
        const float mortarShade = 0.75f + 0.4f * grain;
        const float w = std::clamp((c.edge - kMortarHalfWidth) / pixelInCells + 0.5f, 0.0f, 1.0f);
        for (int k = 0; k < 3; ++k) {
          const float mc = mortarColour[k] * mortarShade;
          const float value = mc + (base[k] * shade - mc) * w;
          m.albedo[p * 4 + size_t(k)] = uint8_t(std::clamp(value, 0.0f, 255.0f) + 0.5f);
        }
        m.albedo[p * 4 + 3] = 255;
      }
  });
  return m;
}

} // namespace vkdemo
