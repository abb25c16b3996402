// Parallax mapping with offset limiting (Welsh 2004): shift uv by the depth under the pixel
// along the view direction, without the 1/V.z that makes plain parallax explode at grazing angles.
vec2 parallaxUv(vec2 uv, vec3 viewTs, vec2 dx, vec2 dy) {
  float d = depthAt(uv, dx, dy) * reliefDepth();
  return uv + tangentToUv(-viewTs.xy * d);
}
