#include "gltf_fixture.h"

#include "core/gltf/gltf_loader.h"

namespace vkdemo::test {

std::vector<FixturePrimitive> loadFixturePrimitives(const std::string& path) {
  GltfLoadReport report;
  Scene scene = loadGltf(path, &report);
  std::vector<FixturePrimitive> out(scene.objects.size());
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    out[i].mesh = std::move(scene.objects[i].mesh);
    out[i].hasTexcoords = report.fileAttributes[i].texcoords;
    out[i].hasTangents = report.fileAttributes[i].tangents;
    // Where the loader made the tangents, they are not the file's.
    if (!out[i].hasTangents)
      for (Vertex& v : out[i].mesh.vertices) v.tangent = glm::vec4(0.0f);
  }
  return out;
}

} // namespace vkdemo::test
