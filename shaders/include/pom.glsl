// Steep parallax and parallax occlusion mapping: march the view ray down through the relief in
// layers until it passes below the height field. The layer count grows toward grazing angles
// between min and max layers. Steep parallax stops at the first layer below the surface;
// POM interpolates between the last two layers to place the hit between them.
// All reads use one mip level, chosen from the gradients of the unshifted uv (dx, dy) before the
// loop: inside the loop implicit derivatives are undefined, and the shifted uv's derivatives jump
// at every relief edge, which picks the wrong level there (shimmer). A fixed level is also far
// cheaper per read than textureGrad, which recomputes it.
// The layer count follows the view angle between min and max layers, and never exceeds the
// number of texels (at that level) the ray crosses: more layers than texels find nothing new,
// which keeps distant, minified relief cheap.

struct ReliefHit {
  vec2 uv;
  float depth; // in units of D
};

float depthAtLod(vec2 uv, float lod) { return 1.0 - textureLod(heightMap, uv, lod).r; }

// A whole number, so that `layers` steps of 1/layers reach exactly from one end to the other.
float layerCount(vec2 shiftUv, float cosAngle, float lod) {
  float byAngle = mix(frame.maxLayers, frame.minLayers, clamp(cosAngle, 0.0, 1.0));
  float texelsCrossed = length(shiftUv * heightTexels()) * exp2(-lod);
  return ceil(clamp(min(byAngle, ceil(texelsCrossed) + 1.0), frame.minLayers, frame.maxLayers));
}

ReliefHit marchRelief(vec2 uv, vec3 viewTs, vec2 dx, vec2 dy, bool refine) {
  // Clamp |V.z|: at grazing angles the ray would otherwise cross many tiles in one layer.
  float vz = max(viewTs.z, frame.minViewCosine);
  // Texture offset of the whole ray from depth 0 to depth D.
  vec2 totalShift = tangentToUv(-viewTs.xy / vz * reliefDepth());
  float lod = reliefLod(dx, dy);
  float layers = layerCount(totalShift, viewTs.z, lod);
  float layerDepth = 1.0 / layers;
  vec2 stepUv = totalShift * layerDepth;

  vec2 cur = uv;
  float curDepth = 0.0;
  float mapDepth = depthAtLod(cur, lod);
  vec2 prev = cur;
  float prevDepth = 0.0, prevMap = mapDepth;
  int maxSteps = int(frame.maxLayers) + 1;
  for (int i = 0; i < maxSteps && curDepth < mapDepth; ++i) {
    prev = cur;
    prevDepth = curDepth;
    prevMap = mapDepth;
    cur += stepUv;
    curDepth += layerDepth;
    mapDepth = depthAtLod(cur, lod);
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
  float lz = max(lightTs.z, frame.minViewCosine);
  vec2 shift = tangentToUv(lightTs.xy / lz * reliefDepth()) * hit.depth; // from the hit up to depth 0
  float lod = reliefLod(dx, dy);
  float layers = layerCount(shift, lightTs.z, lod);
  float stepDepth = hit.depth / layers;
  vec2 stepUv = shift / layers;
  float shadow = 0.0;
  vec2 p = hit.uv;
  float rayDepth = hit.depth;
  int steps = int(layers);
  for (int i = 1; i <= steps; ++i) {
    p += stepUv;
    rayDepth -= stepDepth;
    float above = rayDepth - depthAtLod(p, lod); // > 0: relief above the ray
    shadow = max(shadow, above * 12.0 * (1.0 - float(i) / float(steps + 1)));
  }
  return 1.0 - clamp(shadow, 0.0, 1.0);
}
