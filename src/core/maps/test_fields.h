// Height fields with known derivatives: sums of sines whose periods divide the image, so they
// tile exactly. Tests check normal maps against their analytic normals; the benchmark uses them
// as input.
#pragma once
#include "core/maps/heightfield.h"

#include <glm/glm.hpp>

#include <vector>

namespace vkdemo {

struct SineField {
  struct Wave {
    double amplitude, cyclesX, cyclesY, phase; // cycles across the whole image
  };
  int width = 0, height = 0;
  double offset = 0.5;
  std::vector<Wave> waves;

  // x to the right and y up the image, in texels (texel (i, j) centre: x = i + 0.5, y = H − j − 0.5).
  double heightAt(double x, double y) const;
  glm::dvec2 gradientAt(double x, double y) const;
  // normalize(−S ∂h/∂x, −S ∂h/∂y, 1) at texel (i, j)'s centre.
  glm::dvec3 normalAtTexel(int i, int j, double strength) const;
  HeightField sample() const; // float heights at texel centres, sourceBits = 32
};

// Wavelengths of `minWavelength` texels and more; amplitudes scaled so that with `strength`
// the steepest normal tilts `maxSlopeDeg`, and heights stay inside [0, 1].
SineField makeSineField(int width, int height, double minWavelength, double strength, double maxSlopeDeg,
                        unsigned seed = 1);

// The benchmark's input: wavelengths of 100 texels and more, slopes up to 25° at strength 8.
HeightField smoothTestField(int width, int height);

} // namespace vkdemo
