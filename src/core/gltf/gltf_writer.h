// The one way vkdemo writes glTF. Models made from vkdemo meshes (GltfBuilder: the baker's
// --gltf output, bench models, test inputs) and models read and rewritten (`vkdemo tangents`,
// core/gltf/gltf_tangents.h) both go to disk through writeGltfModel: checked, atomic, .glb or
// .gltf + .bin.
#pragma once
#include "core/io/output_file.h"
#include "core/mesh/mesh.h"

#include <tiny_gltf.h>

#include <cstddef>
#include <string>
#include <vector>

namespace vkdemo {

// Appends `bytes` bytes of `data` (zeros where `data` is null, for the caller to fill) to
// model.buffers[buffer] as a new buffer view, starting on a 4-byte boundary as every accessor
// needs; returns the view's index.
int appendBufferView(tinygltf::Model& model, int buffer, const void* data, size_t bytes, int target, size_t stride = 0);

// `count` tightly packed elements of `data` (componentType × type) as a new accessor over a new
// buffer view in model.buffers[buffer], without min and max; returns the accessor's index.
int appendAccessor(tinygltf::Model& model, int buffer, const void* data, size_t count, int componentType, int type,
                   int target);

// The MIME type glTF names for encoded image bytes (PNG, JPEG, WebP, KTX2), from their signature;
// "application/octet-stream" for anything else.
std::string imageMimeType(const std::vector<unsigned char>& bytes);

// Which of a Vertex's attributes a primitive made from a Mesh carries. POSITION and NORMAL
// always; TEXCOORD_1 (Vertex::uv1) never, as nothing vkdemo makes has a second set.
struct GltfAttributes {
  bool texcoord0 = true; // Vertex::uv
  bool tangent = true;   // Vertex::tangent
};

// A tinygltf::Model made from meshes, materials and encoded images, all data in one buffer,
// every node in one scene (the default). POSITION gets the min and max glTF requires; indices
// are 32-bit, as in a Mesh.
class GltfBuilder {
public:
  explicit GltfBuilder(const std::string& generator = "vkdemo");

  // `mesh` as a glTF mesh of one triangle-list primitive drawn with `material` (-1: glTF's
  // default material); returns the mesh's index. An empty mesh is a std::invalid_argument.
  int addMesh(const Mesh& mesh, int material = -1, GltfAttributes attributes = {});
  // Returns the index of each.
  int addMaterial(const tinygltf::Material& material);
  int addSampler(const tinygltf::Sampler& sampler);
  // Encoded bytes (PNG, JPEG ...) stored in the buffer, their MIME type from their signature.
  int addImage(const std::vector<unsigned char>& encoded, const std::string& name = "");
  int addTexture(int image, int sampler = -1);
  // A node drawing mesh `mesh`, in the scene; returns its index.
  int addNode(int mesh, const std::string& name = "");

  // The model so far, for what the builder has no call for (extras, a material's textures).
  tinygltf::Model& model() { return model_; }
  // The finished model, for writeGltfModel: the last call on a builder.
  tinygltf::Model finish();

private:
  tinygltf::Model model_;
};

// Writes `model` to `path`: .glb (one file), or .gltf with its buffer beside it as NAME.bin, or
// NAME.1.bin, NAME.2.bin ... where that name is taken: the first that is no file yet. Buffers
// are packed into one, without accessors and buffer views no part of the file refers to; images
// must be in buffer views (readGltfModel and GltfBuilder put them there). Written under temporary
// names and renamed into place when complete (core/io/output_file.h): a .gltf's new .bin first,
// then the .gltf, then the .bin that the replaced NAME.gltf used (one of those names, beside it)
// removed, so that the pair on disk always loads. Throws InputError naming the file: an extension
// other than .glb or .gltf, a folder that does not exist, a failed write, or an extension (Draco,
// meshopt, GPU instancing) whose references into the buffers vkdemo cannot rewrite.
void writeGltfModel(tinygltf::Model& model, const std::string& path);
// The same files, complete under their temporary names, added to `outputs` to be published with
// the caller's other files.
void writeGltfModel(tinygltf::Model& model, const std::string& path, OutputSet& outputs);
// The checks of writeGltfModel that need no model (extension, folder), to fail before any work.
void checkGltfOutputPath(const std::string& path);

// Whether extension `name` refers to accessors or buffer views from places that writeGltfModel
// does not rewrite (Draco, meshopt, GPU instancing): a model using it cannot be repacked.
bool refersIntoBuffers(const std::string& name);

} // namespace vkdemo
