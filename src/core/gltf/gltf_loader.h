// glTF 2.0 (.gltf with external or data-URI buffers and images, .glb) into a Scene, with
// tinygltf for the parsing and OpenImageIO for the images. Every problem with the file is an
// InputError "FILE: what is wrong"; nothing is trusted before it is checked (accessor ranges,
// indices, finite positions, image sizes).
#pragma once
#include "core/scene/scene.h"
#include "core/mesh/tangents.h"

#include <tiny_gltf.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vkdemo {

// The material extras key the loader reads heights from ({"index": texture, "scale": relief
// depth}; written by `vkdemo bake --gltf`).
constexpr const char* kHeightExtrasKey = "vkdemo_height";

// Which attributes a primitive had in the file (tests compare the file's own TANGENT with ours).
struct GltfFileAttributes {
  bool normals = false;
  bool texcoords = false; // those the normal texture reads (TEXCOORD_0 unless it names 1)
  bool tangents = false;  // used as they are: false where flat normals replaced the file's vertices
};

struct GltfLoadReport {
  std::vector<std::string> warnings; // one line each, already naming what they are about
  size_t triangles = 0;
  size_t primitivesWithTangents = 0;    // TANGENT taken from the file
  size_t primitivesTangentsComputed = 0; // no TANGENT: computed (SPEC.md §4)
  size_t primitivesFlatNormals = 0;      // no NORMAL: flat normals
  size_t verticesSplitForTangents = 0;   // copies the tangent frames needed
  std::vector<GltfFileAttributes> fileAttributes; // one per Scene object, in the same order
  double parseMs = 0, imagesMs = 0, meshesMs = 0, tangentsMs = 0;
};

// Largest image a model may bring, in texels (side and total): checked before decoding.
constexpr int kMaxTextureSide = 16384;
constexpr int64_t kMaxTextureTexels = int64_t(8192) * 8192;

// `tangents`: the method for primitives without TANGENT (glTF asks for MikkTSpace).
// `maxBytes`: what the file may make the loader allocate in all (its buffers, images, every
// copy sized by a count in it; --max-memory), 0 for half of this machine's memory. External
// files are read only from inside the model's folder, and images only if a material uses them.
Scene loadGltf(const std::string& path, GltfLoadReport* report = nullptr,
               TangentMethod tangents = TangentMethod::MikkTSpace, uint64_t maxBytes = 0);

// The same from bytes in memory (the fuzz target); `name` is used in messages and to tell
// .glb from .gltf when the bytes do not start with the binary magic. External files are
// resolved relative to `baseDir` (empty: none can be found).
Scene loadGltfFromMemory(const std::vector<uint8_t>& bytes, const std::string& name, const std::string& baseDir,
                         GltfLoadReport* report = nullptr, TangentMethod tangents = TangentMethod::MikkTSpace,
                         uint64_t maxBytes = 0);

// The file as tinygltf holds it, for tools that rewrite it (vkdemo tangents), parsed with the
// same container checks and file access as loadGltf. Images are not decoded: an image that came
// from a URI (an external file or a data URI) has its file's bytes in encodedImages[i]; one in a
// buffer view stays in its buffer (encodedImages[i] empty). Every image is read, used or not
// (a rewritten model carries them all), under the same folder rule and budget as loadGltf.
struct ParsedGltf {
  tinygltf::Model model;
  std::vector<std::vector<unsigned char>> encodedImages;
  uint64_t budgetUsed = 0; // charged so far against maxBytes, for the rewriting that follows
};
ParsedGltf parseGltf(const std::string& path, uint64_t maxBytes = 0);

} // namespace vkdemo
