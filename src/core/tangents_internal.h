// Shared by the two tangent methods (tangents.cpp, mikktspace.cpp); not part of the API.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "core/tangents.h"

namespace vkdemo {

TangentReport computeAverageTangents(Mesh& mesh);
TangentReport computeMikkTSpaceTangents(Mesh& mesh);

// Unit vector ⟂ n (n unit), from the axis least aligned with n, so the projection is well
// conditioned and the result does not flicker between nearby normals.
glm::dvec3 anyPerpendicular(const glm::dvec3& n);

// Per vertex, the unit normal used for the frames: the vertex's own, or the angle-weighted face
// normal where the vertex's is zero or not finite (+Z if that is unusable too). Empty when
// every vertex's own normal is usable: then it is normalize(vertex.normal).
std::vector<glm::dvec3> usableNormals(const Mesh& mesh);

} // namespace vkdemo
