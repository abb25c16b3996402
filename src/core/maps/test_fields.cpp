#include "core/maps/test_fields.h"

#include <algorithm>
#include <cmath>

namespace vkdemo {

static constexpr double kTwoPi = 6.283185307179586;

double SineField::heightAt(double x, double y) const {
  double h = offset;
  for (const auto& w : waves)
    h += w.amplitude * std::sin(kTwoPi * (w.cyclesX * x / width + w.cyclesY * y / height) + w.phase);
  return h;
}

glm::dvec2 SineField::gradientAt(double x, double y) const {
  glm::dvec2 g(0.0);
  for (const auto& w : waves) {
    double c = w.amplitude * std::cos(kTwoPi * (w.cyclesX * x / width + w.cyclesY * y / height) + w.phase);
    g += c * glm::dvec2(kTwoPi * w.cyclesX / width, kTwoPi * w.cyclesY / height);
  }
  return g;
}

glm::dvec3 SineField::normalAtTexel(int i, int j, double strength) const {
  glm::dvec2 g = gradientAt(i + 0.5, height - j - 0.5);
  return glm::normalize(glm::dvec3(-strength * g.x, -strength * g.y, 1.0));
}

HeightField SineField::sample() const {
  HeightField f;
  f.width = width;
  f.height = height;
  f.sourceBits = 32;
  f.h.resize(size_t(width) * height);
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) f.h[size_t(j) * width + i] = float(heightAt(i + 0.5, height - j - 0.5));
  return f;
}

SineField makeSineField(int width, int height, double minWavelength, double strength, double maxSlopeDeg,
                        unsigned seed) {
  SineField f;
  f.width = width;
  f.height = height;
  // A small linear congruential generator: the same field on every platform.
  unsigned state = seed * 2654435761u + 12345u;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return double(state >> 8) / double(1u << 24);
  };
  const int maxCyclesX = std::max(1, int(width / minWavelength));
  const int maxCyclesY = std::max(1, int(height / minWavelength));
  // From the longest waves to the shortest the spec allows, with decreasing amplitude.
  for (int k = 0; k < 8; ++k) {
    double t = k / 7.0;
    int cx = std::max(1, int(std::lround(1 + t * (maxCyclesX - 1) * (0.6 + 0.4 * next()))));
    int cy = int(std::lround(t * (maxCyclesY - 1) * next())) * (next() < 0.5 ? -1 : 1);
    if (k == 7) cx = maxCyclesX; // the shortest wavelength is always present
    if (k % 2) std::swap(cx, cy);
    // keep |wavelength| >= minWavelength along the wave vector
    double len = std::hypot(cx / double(width), cy / double(height));
    if (len > 1.0 / minWavelength) {
      cx = int(cx / (len * minWavelength));
      cy = int(cy / (len * minWavelength));
      if (cx == 0 && cy == 0) cx = 1;
    }
    f.waves.push_back({1.0 / (1.0 + k), double(cx), double(cy), kTwoPi * next()});
  }
  // Scale so the steepest point on the grid has the requested slope at `strength`.
  double maxGrad = 0, maxAbs = 0;
  for (int j = 0; j < height; j += std::max(1, height / 256))
    for (int i = 0; i < width; i += std::max(1, width / 256)) {
      maxGrad = std::max(maxGrad, glm::length(f.gradientAt(i + 0.5, j + 0.5)));
      maxAbs = std::max(maxAbs, std::abs(f.heightAt(i + 0.5, j + 0.5) - f.offset));
    }
  double scale = std::tan(maxSlopeDeg * kTwoPi / 360.0) / (strength * maxGrad);
  if (maxAbs * scale > 0.49) scale = 0.49 / maxAbs; // stay inside [0, 1]
  for (auto& w : f.waves) w.amplitude *= scale;
  return f;
}

HeightField smoothTestField(int width, int height) { return makeSineField(width, height, 100.0, 8.0, 25.0).sample(); }

} // namespace vkdemo
