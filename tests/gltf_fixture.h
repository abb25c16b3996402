// Test fixtures read through the program's own glTF loader (core/gltf/gltf_loader.h): one Mesh per
// triangle primitive, with what the file itself gave.
#pragma once

#include <string>
#include <vector>

#include "core/mesh/mesh.h"

namespace vkdemo::test {

struct FixturePrimitive {
  Mesh mesh; // vertex.tangent = the file's TANGENT (w = ±1), or 0 without one
  bool hasTexcoords = false, hasTangents = false;
};

// Throws InputError naming the file and what is wrong.
std::vector<FixturePrimitive> loadFixturePrimitives(const std::string& path);

} // namespace vkdemo::test
