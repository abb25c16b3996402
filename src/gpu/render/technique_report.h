// The per-technique table (docs/techniques.md, `vkdemo compare-report`): each mode measured on what it
// claims against displacement at a high fixed level, the surface every mode approximates.
#pragma once
#include "core/scene/technique_metrics.h"
#include "gpu/render/frame.h"

#include <vector>

namespace vkdemo {

// The --debug channels (normal, uv, geometry normal) and the picture of one mode. `debugSetup`
// renders into a float target, `colourSetup` into an sRGB one; both made with the same relief depth.
// `geometry`: also read the geometry normal (the same for every mode but displacement).
DebugImages captureDebugImages(const Context& ctx, FrameSetup& debugSetup, FrameSetup& colourSetup, RenderMode mode,
                               const RenderSettings& settings, bool geometry = true);

struct TechniqueRow {
  RenderMode mode;
  TechniqueErrors errors;
};

// Every mode of `modes` against displacement at `referenceLevel` (clamped to the device's
// limit), same settings otherwise. `texels`: the height map's size (position errors in its texels).
std::vector<TechniqueRow> measureTechniques(const Context& ctx, FrameSetup& debugSetup, FrameSetup& colourSetup,
                                            const RenderSettings& settings, const std::vector<RenderMode>& modes,
                                            float texels, float referenceLevel = 64.0f);

} // namespace vkdemo
