#include "core/environment.h"

#include "core/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace vkdemo {

EnvironmentImage makeSkyEnvironment(int width) {
  EnvironmentImage env;
  env.name = "built-in sky";
  env.width = width;
  env.height = width / 2;
  env.rgba.resize(size_t(env.width) * env.height * 4);
  for (int y = 0; y < env.height; ++y) {
    // Elevation above the horizon, in radians, at the texel's centre.
    const float elevation = float(M_PI) * (0.5f - (float(y) + 0.5f) / float(env.height));
    float rgb[3];
    if (elevation >= 0.0f) {
      // Haze at the horizon to deep blue at the zenith.
      const float t = std::pow(std::sin(elevation), 0.5f);
      const float horizon[3] = {0.8f, 0.82f, 0.85f}, zenith[3] = {0.12f, 0.24f, 0.55f};
      for (int c = 0; c < 3; ++c) rgb[c] = horizon[c] + (zenith[c] - horizon[c]) * t;
    } else {
      // A dark, warm ground, slightly lighter toward the horizon; the step at 0 is the horizon.
      const float t = std::min(1.0f, -elevation / 0.6f);
      const float nearHorizon[3] = {0.16f, 0.14f, 0.11f}, nadir[3] = {0.05f, 0.045f, 0.04f};
      for (int c = 0; c < 3; ++c) rgb[c] = nearHorizon[c] + (nadir[c] - nearHorizon[c]) * t;
    }
    for (int x = 0; x < env.width; ++x) {
      float* p = &env.rgba[(size_t(y) * env.width + x) * 4];
      p[0] = rgb[0];
      p[1] = rgb[1];
      p[2] = rgb[2];
      p[3] = 1.0f;
    }
  }
  return env;
}

EnvironmentImage readEnvironment(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": no such file");
  auto in = guardedRead(path, [&] { return OIIO::ImageInput::open(path); });
  if (!in) throw InputError(path + ": cannot read as an image (" + OIIO::geterror() + ")");
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width < 8 || spec.height < 4) throw InputError(path + ": too small for an environment (at least 8x4)");
  if (spec.width != 2 * spec.height)
    throw InputError(path + ": " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                     " is not an equirectangular (2:1) environment");
  if (spec.width > 16384) throw InputError(path + ": wider than 16384 texels");
  EnvironmentImage env;
  env.name = path;
  env.width = spec.width;
  env.height = spec.height;
  const int nc = spec.nchannels;
  std::vector<float> pixels(size_t(spec.width) * spec.height * size_t(nc));
  if (!guardedRead(path, [&] { return in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, pixels.data()); }))
    throw InputError(path + ": cannot decode (" + in->geterror() + ")");
  env.rgba.resize(size_t(spec.width) * spec.height * 4);
  for (size_t i = 0, n = size_t(spec.width) * spec.height; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      float v = pixels[i * size_t(nc) + size_t(std::min(c, nc - 1))];
      if (!std::isfinite(v) || v < 0.0f)
        throw InputError(path + ": texel (" + std::to_string(i % size_t(spec.width)) + ", " +
                         std::to_string(i / size_t(spec.width)) + ") is not a finite, non-negative radiance");
      env.rgba[4 * i + size_t(c)] = std::min(v, 65000.0f); // half-float textures hold up to 65504
    }
    env.rgba[4 * i + 3] = 1.0f;
  }
  return env;
}

} // namespace vkdemo
