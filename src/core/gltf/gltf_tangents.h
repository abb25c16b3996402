// glTF files rewritten with tangent frames (`vkdemo tangents`): read into a tinygltf::Model,
// TANGENT added to the triangle primitives, written back by writeGltfModel
// (core/gltf/gltf_writer.h) with everything else as it was.
#pragma once
#include "core/mesh/tangents.h"

#include <tiny_gltf.h>

#include <cstddef>
#include <string>
#include <vector>

namespace vkdemo {

// parseGltf (core/gltf/gltf_loader.h), then every image that came from a URI (external file or data
// URI) moved into a buffer view of its own, with its bytes unchanged, so that the Model alone
// holds the whole file and can be written anywhere.
tinygltf::Model readGltfModel(const std::string& path, uint64_t maxBytes = 0);

struct GltfTangentReport {
  size_t primitivesProcessed = 0; // TANGENT added (or, with force, replaced)
  size_t primitivesKept = 0;      // had TANGENT and kept it (no force)
  size_t primitivesSkipped = 0;   // points, lines, no NORMAL or no texture coordinates: left as they were
  size_t stripsConverted = 0;     // strips and fans of the processed primitives, now triangle lists
  size_t verticesIn = 0, verticesOut = 0; // of the processed primitives
  size_t verticesSplit = 0;       // copies made where a vertex's corners need different frames
  std::vector<std::string> notes; // one line per skipped primitive, saying why
  double tangentsMs = 0;          // in computeTangents; the rest of addTangents reads and copies
};

// Tangent frames (computeTangents) for every triangle primitive without TANGENT, or for every
// one with `force`. A vertex is split only where its corners got different frames; a split
// vertex's copy carries every attribute of the original (all TEXCOORD_n, COLOR_n, JOINTS_n,
// WEIGHTS_n, custom _ATTRIBUTES, morph targets; a target's TANGENT is dropped with the frames
// it moved). Strips and fans become triangle lists (their corner order is no longer one chain
// once vertices split). The new data goes to a buffer appended to the model; old accessors
// nothing uses any more are dropped by writeGltfModel (core/gltf/gltf_writer.h).
// Tangents follow the texture coordinates of the primitive's normal texture (TEXCOORD_0 unless
// it says otherwise). `file` names the model in messages; bad data is an InputError.
GltfTangentReport addTangents(tinygltf::Model& model, TangentMethod method, bool force, const std::string& file,
                              uint64_t maxBytes = 0);

} // namespace vkdemo
