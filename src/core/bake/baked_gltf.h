// The `vkdemo bake --gltf` output: the low-poly as a .glb with TANGENT, the baked normal map as
// its normalTexture and the heights where vkdemo's loader finds them (material extras
// "vkdemo_height": {"index": texture, "scale": relief depth}), all in one binary file.
#pragma once
#include "core/bake/bake.h"
#include "core/mesh/mesh.h"
#include "core/io/output_file.h"

#include <string>
#include <vector>

namespace vkdemo {

// `mesh` alone as a .glb (POSITION, NORMAL, TEXCOORD_0, TANGENT), written atomically.
void writeMeshGlb(const std::string& path, const Mesh& mesh);

// Throws InputError unless `path` is a .glb in an existing folder.
void checkBakedGltfPath(const std::string& path);

// Encodes and writes the file under its temporary name, into `outputs` for the caller to publish
// with the maps. `heights` in [0, 1] (empty: none), `heightScale` their depth in world units.
void writeBakedGltf(OutputSet& outputs, const std::string& path, const Mesh& low, const BakeResult& bake,
                    const std::vector<float>& heights, float heightScale);

} // namespace vkdemo
