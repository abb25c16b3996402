// Meshes for the bake tests, made here from analytic surfaces, and a .glb of one (GltfBuilder).
#pragma once
#include "core/mesh/mesh.h"

#include <functional>
#include <string>

namespace vkdemo::test {

// Writes `mesh` as a .glb (POSITION, NORMAL; TEXCOORD_0 and TANGENT when asked).
void writeMeshGlb(const std::string& path, const Mesh& mesh, bool uvs = true, bool tangents = false);

// The flat case. Height z = A·sin(2πx/λ)·sin(2πy/λ) over [0,1]² (λ = 0.5, A = 0.02) and its normal.
double flatCaseHeight(double x, double y);
glm::dvec3 flatCaseNormal(double x, double y);
// A grid of n × n quads over [0,1]² displaced by flatCaseHeight, with the analytic normals.
Mesh displacedGrid(int n);
// The low-poly: [0,1]² at z = 0 facing +Z, uv s = x, t = 1 − y (y up the image). `mirrored`: the
// half x < 0.5 has s = 0.9x, the half x > 0.5 is mirrored, s = 1 − 0.9(x − 0.5), an island of its
// own (tangent w = −1 there): the mirror line x = 0.5 is at s = 0.45 on one side, s = 1 on the other.
Mesh flatLowPoly(bool mirrored = false);

// The curved case: a unit sphere. `smoothSphere`: segments × rings, positions on the sphere,
// normals radial. `facetedSphere`: flat-shaded quads (planar trapezoids) and pole triangles, each
// facet its own uv island, inset from its cell of the segments × rings grid so padding fits.
Mesh smoothSphere(int segments, int rings);
Mesh facetedSphere(int segments, int rings);

// `mesh` with every position scaled by `factor` (a cage for a sphere at the origin).
Mesh scaled(const Mesh& mesh, float factor);

} // namespace vkdemo::test
