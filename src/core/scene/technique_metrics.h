// What each technique gets right, measured against the displaced surface (SPEC.md §1): one
// number per claim, from the renderer's --debug channels, instead of one pixel difference that
// mixes them. Pure C++ over images already read back; the GPU side is gpu/render/technique_report.h.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vkdemo {

// One view of one mode as measurements: RGBA float images, row 0 at the top, background alpha 0.
struct DebugImages {
  uint32_t width = 0, height = 0;
  std::vector<float> normal;         // --debug normal: 0.5·n + 0.5 of the world shading normal
  std::vector<float> uv;             // --debug uv: (s, t) of the texel the pixel shows
  std::vector<float> geometryNormal; // --debug geometry-normal: which surface the pixel belongs to
  std::vector<uint8_t> rgba;         // the picture (sRGB), for the plain colour difference
};

struct TechniqueErrors {
  // Shading at the pixel: mean angle (degrees) between the shading normals where both show the
  // same surface. It mixes in the position error: a right normal at the wrong texel counts.
  double shadingDeg = 0;
  // Shading at the texel: the same angle against the reference pixel (within kTexelSearch
  // pixels) that shows the nearest texel, when it is nearer than a reference pixel's footprint.
  // What a technique does to the normal of the texel it shows, apart from where it shows it.
  double texelShadingDeg = 0;
  double texelMatchedPct = 0; // share of the same-surface pixels whose texel the reference shows
  // Texture position: how far (in texels of the height map) the texel a pixel shows is from the
  // one the true surface shows there; median and 90th percentile over the same pixels.
  double positionMedian = 0, positionP90 = 0;
  // Silhouette: pixels that show background where the reference shows the surface or the other
  // way round, or another surface (geometric normals more than 10° apart: the cylinder's side
  // in front of the slab), as a percentage of the reference's covered pixels.
  double silhouettePct = 0;
  // Mean absolute RGB difference (0..255) where both are covered: the old single metric.
  double colourMad = 0;
  size_t samePixels = 0; // pixels the shading and position errors are taken over
};

// Half-width of the window searched for the reference pixel showing the same texel.
constexpr int kTexelSearch = 12;

// `texels`: the height map's size, converting uv offsets to texels.
TechniqueErrors measureAgainst(const DebugImages& reference, const DebugImages& candidate, float texels);

} // namespace vkdemo
