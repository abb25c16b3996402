// The light that surrounds a scene: an equirectangular radiance image (linear RGB, +Y up, the
// centre column looking toward −Z), built in or read from an EXR/HDR file.
#pragma once
#include <string>
#include <vector>

namespace vkdemo {

struct EnvironmentImage {
  std::string name;
  int width = 0, height = 0;
  std::vector<float> rgba; // width*height*4, row 0 = straight up
};

// A procedural sky with a sharp horizon: blue overhead fading to a bright haze at the horizon,
// then a dark ground. The Khronos tangent test models ask for a clear horizon, so that a wrong
// tangent frame shows as a tilted horizon in their mirror spheres.
EnvironmentImage makeSkyEnvironment(int width = 512);

// An equirectangular EXR or HDR (any format OpenImageIO reads as floats), 2:1. InputError on failure.
EnvironmentImage readEnvironment(const std::string& path);

} // namespace vkdemo
