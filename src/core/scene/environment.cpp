#include "core/scene/environment.h"

#include "core/io/image_io.h"

#include <algorithm>
#include <cmath>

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
  EnvironmentImage env;
  env.name = path;
  int colour = 0; // channels read: 3, or 1 for a grey image (each colour channel)
  readImageInBands(
      path, DecodeLimits{}, 4 * sizeof(float), "environments",
      [&](const OIIO::ImageSpec& spec) {
        if (spec.width < 8 || spec.height < 4) throw InputError(path + ": too small for an environment (at least 8x4)");
        if (spec.width != 2 * spec.height)
          throw InputError(path + ": " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                           " is not an equirectangular (2:1) environment");
        if (spec.width > 16384) throw InputError(path + ": wider than 16384 texels");
        env.width = spec.width;
        env.height = spec.height;
        env.rgba.resize(size_t(spec.width) * spec.height * 4);
        colour = spec.nchannels >= 3 ? 3 : 1;
        return colour;
      },
      [&](int y0, int y1, const float* rows) {
        const size_t first = size_t(y0) * size_t(env.width), n = size_t(y1 - y0) * size_t(env.width);
        for (size_t k = 0; k < n; ++k) {
          const size_t i = first + k;
          for (int c = 0; c < 3; ++c) {
            const float v = rows[k * size_t(colour) + size_t(std::min(c, colour - 1))];
            if (!std::isfinite(v) || v < 0.0f)
              throw InputError(path + ": texel (" + std::to_string(i % size_t(env.width)) + ", " +
                               std::to_string(i / size_t(env.width)) + ") is not a finite, non-negative radiance");
            env.rgba[4 * i + size_t(c)] = std::min(v, 65000.0f); // half-float textures hold up to 65504
          }
          env.rgba[4 * i + 3] = 1.0f;
        }
      });
  return env;
}

} // namespace vkdemo
