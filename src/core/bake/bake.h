// Baking (SPEC.md §3): the normals and heights of a detailed mesh, as seen from a simple one
// through rays cast from a cage, into the simple mesh's texture space. Ray casting by Embree.
#pragma once
#include "core/maps/heightfield.h"
#include "core/mesh/mesh.h"
#include "core/scene/scene.h"

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace vkdemo {

enum class BakeSpace { Tangent, Object };

// Largest side of a bake: the rasteriser's fixed-point coordinates stay exact well beyond it.
constexpr int kMaxBakeSide = 32768;

// The furthest a cage may lie from the low-poly, in multiples of the low-poly's bounding radius.
// A ray's origin is a float, so what it finds loses precision with its distance (measured on a
// tilted relief: docs/baking.md, "Bad input"), and Embree aborts on an origin beyond ±1.8e18.
constexpr float kMaxCageReach = 100.0f;

struct BakeSettings {
  int width = 1024, height = 1024;
  BakeSpace space = BakeSpace::Tangent;
  // The cage: `cage` (per low-poly corner, the same triangles) if given, else the low-poly pushed
  // out by `cageOffset` along its smoothed normals.
  float cageOffset = 0.0f;
  const Mesh* cage = nullptr;
  // How far a ray goes from the cage; none: twice the cage's distance from the surface, so it
  // reaches as far below the surface as the cage lies above it.
  std::optional<float> maxDistance;
  int samples = 1;   // per texel, a √samples × √samples grid (a perfect square, at most 225)
  int padding = 16;  // texels of dilation beyond the islands' borders
  Convention convention = Convention::OpenGL;
};

// Per texel, row 0 at the top (SPEC.md §1).
struct BakeResult {
  int width = 0, height = 0;
  // Unit normals in the requested space (DirectX: green flipped). Texels no sample covers hold the
  // flat normal (tangent space) or 0 (object space) unless padding reached them.
  std::vector<glm::vec3> normals;
  // Signed distance from the low-poly surface to the hit along the ray, in world units, positive
  // toward the cage, averaged over the texel's hits; 0 (the surface itself) where none hit.
  std::vector<float> heights;
  std::vector<uint8_t> covered;  // 1: some sample of the texel lies on the low-poly
  std::vector<uint8_t> missed;   // 1: covered, and no ray of the texel hit the detailed mesh
  std::vector<uint8_t> written;  // 1: covered, or filled by padding
  size_t texelsCovered = 0, rays = 0, misses = 0, missedTexels = 0;
  size_t overlappingSamples = 0; // samples more than one low-poly triangle covers (overlapping UV islands)
  float heightMin = 0, heightMax = 0; // range of the covered texels' heights
  double buildMs = 0, traceMs = 0, padMs = 0; // traceMs: rasterisation and rays together
};

// Progress: fraction of the rays cast so far, in [0, 1]; called from any thread, one call at a time.
using BakeProgress = std::function<void(double)>;

// Both meshes in one space (worldMesh below). Throws std::invalid_argument where the inputs make
// no bake: a low-poly without UV area, a cage with another topology or beyond kMaxCageReach, bad
// settings.
BakeResult bakeMaps(const Mesh& low, const Mesh& high, const BakeSettings& settings,
                    const BakeProgress& progress = {});

// Every object of `scene` in world space, as one mesh: positions by the model matrix, normals by
// its inverse transpose, tangents by the matrix with w times the sign of its determinant — what
// the renderer's vertex shader does — then normals and tangents made unit, as glTF stores them,
// so the mesh written by `bake --gltf` is the one the bake's frames came from.
Mesh worldMesh(const Scene& scene);

// Normals at each vertex from the angle-weighted normals of the faces around its position
// (vertices split at seams or hard edges share one), for a cage without cracks.
std::vector<glm::vec3> smoothedNormals(const Mesh& mesh);

// The renderer's tangent-to-object transform at a point: N and T as interpolated (unnormalised),
// B = sign(w)·N×T (shaders/scene.frag.glsl). toTangent() is its exact inverse on directions.
struct TangentFrame {
  glm::dvec3 t, b, n;
};
TangentFrame interpolatedFrame(const Mesh& mesh, uint32_t triangle, glm::dvec3 barycentric);
glm::dvec3 toTangent(const TangentFrame& frame, glm::dvec3 objectNormal);
glm::dvec3 toObject(const TangentFrame& frame, glm::dvec3 tangentNormal);

// Which low-poly triangle covers each texel centre (UV rasterisation with the top-left rule:
// shared edges are covered once), and the barycentric coordinates there; ~0u where none.
// Offsets (ox, oy) in [0, 1) move the sample point within each texel (supersampling).
struct UvCoverage {
  std::vector<uint32_t> triangle;
  std::vector<glm::dvec3> barycentric;
  size_t overlapping = 0;
};
UvCoverage rasterizeUv(const Mesh& mesh, int width, int height, double ox = 0.5, double oy = 0.5);

} // namespace vkdemo
