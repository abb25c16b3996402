// Reading a tangent-space normal map back as the gradient field it implies (`vkdemo heights`).
#pragma once
#include "core/heights.h"
#include "core/image_io.h"

#include <string>

namespace vkdemo {

// Any RGB(A) image OpenImageIO reads (through readImageInBands: the same file checks and
// declared-size limits as height images), decoded as SPEC.md §1 says (n = normalize(2c − 1), green
// flipped for DirectX), then ∂h/∂x = −n_x/(S n_z), ∂h/∂y = −n_y/(S n_z). Throws InputError naming
// the file for: anything readHeightField refuses, fewer than 3 channels, a non-finite value, and
// an image whose texels decode to vectors far from unit length (|2c − 1| off 1 by more than
// kNormalLengthTolerance in more than kMaxOffUnitFraction of the texels): a height or colour image.
constexpr float kNormalLengthTolerance = 0.25f;
constexpr double kMaxOffUnitFraction = 0.01;
GradientField readNormalMapGradients(const std::string& path, float strength, Convention convention,
                                     const DecodeLimits& limits = {});

} // namespace vkdemo
