// Reading a tangent-space normal map back as the gradient field it implies, and that field's
// Poisson right-hand side (`vkdemo heights`).
#pragma once
#include "core/maps/heights.h"
#include "core/maps/height_image.h"

#include <functional>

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
// The image's heights problem: f = poissonRhs of those gradients (bit for bit), made band by band
// as the image decodes, so the gradients are never held whole (half the memory, and no pass over
// them after the decoding). Into problem.f, or, given `destination`, into the width × height
// floats it returns once the size is known (mapped GPU memory: no copy; problem.f stays empty).
struct PoissonProblem {
  int width = 0, height = 0;
  std::vector<float> f;
};
// A normal map already in memory (a model's texture) as the gradient field it implies, decoded
// and checked as readNormalMapRhs does, each error an InputError naming `name`. `row(y, rgb)`
// fills row y as c in [0, 1]³, 3 floats a texel (rows are asked for in parallel).
GradientField decodeNormalMap(const std::string& name, int width, int height,
                              const std::function<void(int y, float* rgb)>& row, float strength, Convention convention);

PoissonProblem readNormalMapRhs(const std::string& path, float strength, Convention convention, Wrap wrap,
                                const DecodeLimits& limits = {},
                                const std::function<float*(int width, int height)>& destination = {});

} // namespace vkdemo
