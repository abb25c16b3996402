// A small glTF reader for test fixtures: the float POSITION, NORMAL, TEXCOORD_0 and TANGENT of
// every triangle primitive, one Mesh per primitive. Only what the tangent tests need; the
// program's own glTF loader replaces it when it lands.
#pragma once

#include <string>
#include <vector>

#include "core/mesh.h"

namespace vkdemo::test {

struct FixturePrimitive {
  Mesh mesh; // vertex.tangent = the file's TANGENT, or 0 without one
  bool hasTexcoords = false, hasTangents = false;
};

// Throws std::runtime_error naming the file and what is wrong.
std::vector<FixturePrimitive> loadFixturePrimitives(const std::string& path);

} // namespace vkdemo::test
