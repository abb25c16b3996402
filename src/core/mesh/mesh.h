// The mesh every part of vkdemo works on, whatever made it (built-in shapes, glTF, bake).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace vkdemo {

// Texture coordinates follow glTF: uv = (s, t), origin at the top-left of the image, t growing
// DOWN the image, so textures are sampled with uv as-is. The bitangent ("up the image",
// SPEC.md §1) therefore points toward decreasing t, and B' = tangent.w · cross(N, tangent.xyz).
struct Vertex {
  glm::vec3 position;
  glm::vec3 normal;
  glm::vec2 uv;
  glm::vec4 tangent; // xyz = T' (unit, ⟂ normal), w = handedness m = ±1
  glm::vec2 uv1{0.0f}; // glTF TEXCOORD_1 (a second set some textures may use)
};

// The GPU code uploads Vertex verbatim as one tightly packed 56-byte attribute stream.
static_assert(sizeof(Vertex) == 56, "Vertex must be tightly packed");
static_assert(offsetof(Vertex, position) == 0 && offsetof(Vertex, normal) == 12 &&
                  offsetof(Vertex, uv) == 24 && offsetof(Vertex, tangent) == 32 && offsetof(Vertex, uv1) == 48,
              "Vertex layout is part of the GPU interface");

// Triangle list. Triangles are counter-clockwise seen from the side their normals point to (glTF).
struct Mesh {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
};

} // namespace vkdemo
