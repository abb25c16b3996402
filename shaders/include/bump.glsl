// Bump mapping: the normal from the height texture's gradient, taken here in the fragment
// shader by central differences. The spacing follows the mip level being sampled, so the
// difference never straddles less than one texel of the level it reads (no noise when minified).
vec3 bumpNormal(vec2 uv, vec2 dx, vec2 dy) {
  float lod = reliefLod(dx, dy);
  vec2 step = exp2(lod) / heightTexels();
  float hs = textureLod(heightMap, uv + vec2(step.x, 0.0), lod).r - textureLod(heightMap, uv - vec2(step.x, 0.0), lod).r;
  float ht = textureLod(heightMap, uv + vec2(0.0, step.y), lod).r - textureLod(heightMap, uv - vec2(0.0, step.y), lod).r;
  // dz/ds along T and dz/d(up) = −dz/dt along B, z = D·h, one uv unit = worldPerUv world units.
  vec2 k = reliefDepth() / worldPerUv() / (2.0 * step);
  return normalize(vec3(-k.x * hs, k.y * ht, 1.0));
}
