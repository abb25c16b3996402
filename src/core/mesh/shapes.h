// The built-in scene's meshes. Shapes give positions, normals and uvs; tangents always come
// from computeTangents(), so the built-in scene exercises the same code path as loaded models.
#pragma once

#include "core/mesh/mesh.h"

namespace vkdemo {

// Flat grid in the XZ plane at y = 0, normal +Y, centred at the origin, cellsX × cellsZ cells
// of two triangles each (tessellation patches for the displacement mode). uv = (x + sizeX/2,
// z + sizeZ/2) / tileWorldSize: one texture repeat per tileWorldSize world units along both
// axes, exactly square; seen from above with −Z up, the image is upright (T' = +X, m = +1).
Mesh makeSlab(float sizeX, float sizeZ, int cellsX, int cellsZ, float tileWorldSize);

// Open cylinder standing on y = 0 around the +Y axis, with a top cap and no bottom cap.
// Chosen over a sphere or torus because it is developable: its side unrolls onto the texture
// with no distortion, so the texel footprint is square and uniform and the relief depth means
// the same everywhere, while it still shows curved silhouettes (parallax vs. displacement) on
// the side, a flat cap seen at grazing angles, and a sharp rim, with no pole singularity.
// Side and cap meet at a hard edge (split vertices, different normals), so displacement opens
// a crack along the rim there, as on any hard edge.
// `segments` around, `rings` along the side; the cap gets concentric rings spaced like the
// side's segments so its patches are about as large as the side's.
//
// Side: u runs around the circumference (T' = direction of increasing angle, seen upright from
// outside, m = +1) with an integer number of repeats n = max(1, round(2πr / tileWorldSize)), so
// the seam tiles; the seam is a column of split vertices. v uses the same world size per repeat,
// C/n, so the footprint is square (up to the chord-vs-arc factor 1 − (2π/segments)²/24 along u)
// but differs from tileWorldSize by the factor C/(n·tileWorldSize) ∈ [1 − 1/(2n), 1 + 1/(2n)];
// choose r = n·tileWorldSize/(2π) to make it exact. Cap: planar uv like the slab, exact.
Mesh makeCylinder(float radius, float height, int segments, int rings, float tileWorldSize);

// World size of one texture repeat on the cylinder's side (C/n above).
float cylinderSideRepeatSize(float radius, float tileWorldSize);

} // namespace vkdemo
