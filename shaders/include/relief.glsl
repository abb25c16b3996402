// The one physical relief every mode approximates (SPEC.md §1): the mesh moved along N by
// D·(h − 1), so h = 1 lies on the mesh and h = 0 is D below it. In tangent space a world
// distance d along T moves d / worldPerUv in s; along B ("up the image") it moves −d / worldPerUv in t,
// where worldPerUv is the draw's world units per unit of texture coordinate.

float reliefDepth() { return frame.reliefDepth; }
float worldPerUv() { return draw.worldPerUv; }
vec2 heightTexels() { return vec2(textureSize(heightMap, 0)); }

// Depth below the mesh, in units of D: 0 at h = 1, 1 at h = 0.
float depthAt(vec2 uv, vec2 dx, vec2 dy) { return 1.0 - textureGrad(heightMap, uv, dx, dy).r; }

// A tangent-space offset (world units) as a texture-coordinate offset.
vec2 tangentToUv(vec2 t) { return vec2(t.x, -t.y) / worldPerUv(); }

// Mip level of the height texture for the unshifted uv's derivatives (isotropic, like the
// sampler's own choice), computed once so reads inside loops need no derivatives.
float reliefLod(vec2 dx, vec2 dy) {
  vec2 texels = vec2(length(dx * heightTexels()), length(dy * heightTexels()));
  return max(log2(max(texels.x, texels.y)), 0.0);
}
