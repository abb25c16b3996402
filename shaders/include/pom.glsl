// Steep parallax and parallax occlusion mapping: march the view ray down through the relief in
// layers until it passes below the height field. The layer count grows toward grazing angles
// between min and max layers. Steep parallax stops at the first layer below the surface;
// POM interpolates between the last two layers to place the hit between them.
// All reads use the gradients of the unshifted uv (dx, dy), taken before the loop: inside the
// loop implicit derivatives are undefined, and the shifted uv's derivatives jump at every relief
// edge, which picks the wrong mip level there (shimmer).

struct ReliefHit {
  vec2 uv;
  float depth; // in units of D
};

ReliefHit marchRelief(vec2 uv, vec3 viewTs, vec2 dx, vec2 dy, bool refine) {
  // Clamp |V.z|: at grazing angles the ray would otherwise cross many tiles in one layer.
  float vz = max(viewTs.z, frame.relief.w);
  float layers = mix(frame.layers.y, frame.layers.x, clamp(viewTs.z, 0.0, 1.0));
  float layerDepth = 1.0 / layers;
  // Texture offset of the whole ray from depth 0 to depth D.
  vec2 totalShift = tangentToUv(-viewTs.xy / vz * reliefDepth());
  vec2 stepUv = totalShift * layerDepth;

  vec2 cur = uv;
  float curDepth = 0.0;
  float mapDepth = depthAt(cur, dx, dy);
  vec2 prev = cur;
  float prevDepth = 0.0, prevMap = mapDepth;
  int maxSteps = int(frame.layers.y) + 1;
  for (int i = 0; i < maxSteps && curDepth < mapDepth; ++i) {
    prev = cur;
    prevDepth = curDepth;
    prevMap = mapDepth;
    cur += stepUv;
    curDepth += layerDepth;
    mapDepth = depthAt(cur, dx, dy);
  }
  if (!refine) return ReliefHit(cur, curDepth);
  // The ray is above the surface at prev and below it at cur: intersect the two segments.
  float after = mapDepth - curDepth;
  float before = prevMap - prevDepth;
  float denom = after - before;
  float w = abs(denom) > 1e-6 ? after / denom : 0.0;
  return ReliefHit(mix(cur, prev, w), mix(curDepth, prevDepth, w));
}

// Self-shadowing: march from the hit toward the light; the deepest the relief rises above the
// ray, the darker, faded with distance along the ray for a soft edge.
float reliefShadow(ReliefHit hit, vec3 lightTs, vec2 dx, vec2 dy) {
  if (lightTs.z <= 0.0) return 0.0;
  if (hit.depth <= 0.0) return 1.0;
  float lz = max(lightTs.z, frame.relief.w);
  float layers = mix(frame.layers.y, frame.layers.x, clamp(lightTs.z, 0.0, 1.0));
  float stepDepth = hit.depth / layers;
  vec2 stepUv = tangentToUv(lightTs.xy / lz * reliefDepth()) * stepDepth;
  float shadow = 0.0;
  vec2 p = hit.uv;
  float rayDepth = hit.depth;
  int steps = int(layers);
  for (int i = 1; i <= steps; ++i) {
    p += stepUv;
    rayDepth -= stepDepth;
    float above = rayDepth - depthAt(p, dx, dy); // > 0: relief above the ray
    shadow = max(shadow, above * 12.0 * (1.0 - float(i) / float(steps + 1)));
  }
  return 1.0 - clamp(shadow, 0.0, 1.0);
}
