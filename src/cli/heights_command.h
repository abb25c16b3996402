// `vkdemo heights`: a normal map back to the height field it implies (least squares).
#pragma once
#include "core/maps/heightfield.h"
#include "core/io/image_io.h"
#include "cli/session.h"

#include <optional>
#include <string>

namespace vkdemo {

struct HeightsOptions {
  std::string input, output;
  float strength = 8.0f;
  Wrap wrap = Wrap::Repeat;
  Convention convention = Convention::OpenGL;
  int bits = 16;
  bool cpu = false;
  DecodeLimits limits;
  DeviceOptions device;
};

struct HeightsTimes {
  double decodeMs = 0, uploadMs = 0, solveMs = 0, solveWallMs = 0, normaliseMs = 0, encodeMs = 0, totalMs = 0;
  double range = 0; // max − min of the integrated heights, in units of h at the given strength
};

HeightsTimes runHeights(const HeightsOptions& options, bool quiet = false);

} // namespace vkdemo
