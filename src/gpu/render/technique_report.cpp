#include "gpu/render/technique_report.h"

namespace vkdemo {
namespace {

std::vector<float> debugChannel(const Context& ctx, FrameSetup& setup, RenderMode mode, RenderSettings s,
                                DebugChannel channel) {
  s.debug = channel;
  return renderFrame(ctx, setup, {View{mode, {{0, 0}, setup.target.extent}}}, s).values;
}

} // namespace

DebugImages captureDebugImages(const Context& ctx, FrameSetup& debugSetup, FrameSetup& colourSetup, RenderMode mode,
                               const RenderSettings& settings, bool geometry) {
  DebugImages d;
  d.width = debugSetup.target.extent.width;
  d.height = debugSetup.target.extent.height;
  d.normal = debugChannel(ctx, debugSetup, mode, settings, DebugChannel::Normal);
  d.uv = debugChannel(ctx, debugSetup, mode, settings, DebugChannel::Uv);
  if (geometry) d.geometryNormal = debugChannel(ctx, debugSetup, mode, settings, DebugChannel::GeometryNormal);
  RenderSettings colour = settings;
  colour.debug = DebugChannel::None;
  d.rgba = renderFrame(ctx, colourSetup, {View{mode, {{0, 0}, colourSetup.target.extent}}}, colour).rgba;
  return d;
}

std::vector<TechniqueRow> measureTechniques(const Context& ctx, FrameSetup& debugSetup, FrameSetup& colourSetup,
                                            const RenderSettings& settings, const std::vector<RenderMode>& modes,
                                            float texels, float referenceLevel) {
  RenderSettings reference = settings;
  reference.tessLevel = referenceLevel;
  const DebugImages truth = captureDebugImages(ctx, debugSetup, colourSetup, RenderMode::Displacement, reference);
  // Every mode but displacement draws the base mesh: one geometry normal serves them all.
  std::vector<float> meshGeometry;
  std::vector<TechniqueRow> rows;
  for (RenderMode mode : modes) {
    const bool moves = mode == RenderMode::Displacement;
    DebugImages d = captureDebugImages(ctx, debugSetup, colourSetup, mode, settings, moves || meshGeometry.empty());
    if (!moves && meshGeometry.empty()) meshGeometry = d.geometryNormal;
    if (!moves) d.geometryNormal = meshGeometry;
    rows.push_back({mode, measureAgainst(truth, d, texels)});
  }
  return rows;
}

} // namespace vkdemo
