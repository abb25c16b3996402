// `vkdemo normals`: options and the job, shared by the command and its benchmark.
#pragma once
#include "core/maps/heightfield.h"
#include "core/maps/height_image.h"
#include "cli/session.h"

#include <optional>
#include <string>

namespace vkdemo {

struct NormalsOptions {
  std::string input, output;
  std::optional<float> strength;
  std::optional<GradientFilter> filter; // none: --filter auto (chooseFilter)
  Wrap wrap = Wrap::Repeat;
  Convention convention = Convention::OpenGL;
  Channel channel = Channel::Luma;
  std::optional<int> bits;
  bool cpu = false;
  DecodeLimits limits;
  DeviceOptions device;
};

constexpr float kDefaultStrength = 8.0f;

struct NormalsTimes {
  double decodeMs = 0, chooseMs = 0, uploadMs = 0, kernelMs = 0, computeWallMs = 0, encodeMs = 0, totalMs = 0;
  // GPU only, and only where the readback memory is not host-coherent (NormalMapStats::invalidateMs);
  // otherwise the encoder reads each band in place and its time is part of encodeMs.
  std::optional<double> downloadMs;
  int bands = 0;
};

// Reads, computes (GPU or CPU), writes. Returns where the time went.
NormalsTimes runNormals(const NormalsOptions& options, bool quiet = false);

} // namespace vkdemo
