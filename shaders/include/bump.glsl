// Bump mapping: the normal from the height texture's gradient, taken here in the fragment
// shader by central differences. The spacing follows the mip level being sampled, so the
// difference never straddles less than one texel of the level it reads (no noise when minified).
vec3 bumpNormal(vec2 uv, vec2 dx, vec2 dy) {
  float size = frame.relief.z;
  float lod = reliefLod(dx, dy);
  float step = exp2(lod) / size;
  float hs = textureLod(heightMap, uv + vec2(step, 0.0), lod).r - textureLod(heightMap, uv - vec2(step, 0.0), lod).r;
  float ht = textureLod(heightMap, uv + vec2(0.0, step), lod).r - textureLod(heightMap, uv - vec2(0.0, step), lod).r;
  // dz/ds along T and dz/d(up) = −dz/dt along B, z = D·h, one uv unit = tileSize world units.
  float k = reliefDepth() / tileSize() / (2.0 * step);
  return normalize(vec3(-k * hs, k * ht, 1.0));
}
