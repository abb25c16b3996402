// Image-based lighting, prefiltered by compute shaders at start-up: the specular environment
// (one mip level per roughness), the diffuse irradiance and the split-sum BRDF table.
#pragma once
#include "core/scene/environment.h"
#include "gpu/resources.h"

namespace vkdemo {

struct EnvironmentGpu {
  Image source;     // the radiance, mip-mapped (read by the prefilters)
  Image specular;   // ENV_SPECULAR_LEVELS levels, roughness = level / (levels − 1)
  Image irradiance;
  Image brdfLut;
  VkSampler equirect = VK_NULL_HANDLE; // repeat around, clamp at the poles, trilinear
  VkSampler lut = VK_NULL_HANDLE;      // clamp, bilinear
  double uploadMs = 0, prefilterMs = 0; // GPU times
};

void createEnvironmentGpu(const Context& ctx, EnvironmentGpu& env, const EnvironmentImage& image);
void destroyEnvironmentGpu(const Context& ctx, EnvironmentGpu& env);

} // namespace vkdemo
