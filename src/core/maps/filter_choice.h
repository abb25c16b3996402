// `--filter auto`: the gradient filter with the least expected normal error for this image.
//
// Each fixed filter F errs in two ways: truncation (F is not the true derivative on the detail
// the image holds) and noise (the input's quantisation steps, amplified by F's weights). Both are
// estimated from the data:
//   truncation² ≈ mean |(F − R) ∗ h|² − σ² ‖F − R‖²   (R: 8th-order central difference, nearly exact)
//   noise²      = σ² ‖F‖²                             (σ² = q²/12 for quantisation step q)
// where q is read from the data (the spacing of the stored codes), not assumed from the file type.
// Errors are weighted by 1/(1 + S²|∇h|²), the rate at which a gradient error tilts the normal.
// The filter with the least estimated mean-square angle wins; the choice is the fixed filter, so
// GPU and CPU still agree exactly and the kernel costs what that filter costs.
#pragma once
#include "core/maps/heightfield.h"

#include <array>

namespace vkdemo {

struct FilterChoice {
  GradientFilter filter = GradientFilter::Central4;
  double quantisationStep = 0; // q found in the data, in units of h (0: float, no steps)
  // Estimated RMS angular error of each filter, degrees, indexed by GradientFilter.
  std::array<double, 4> rmsErrorDeg{};
  bool estimated = false;      // false: the image was too small to sample; the rule by file type was used
};

// The quantisation step of the stored heights: 1/(2^b − 1) times the greatest common divisor of
// the codes' differences for integer sources (a 16-bit file holding 8-bit data has q = 1/255), the
// half-float spacing where every value is a half, else 0.
double quantisationStep(const HeightField& field);

FilterChoice chooseFilter(const HeightField& field, float strength, Wrap wrap);

} // namespace vkdemo
