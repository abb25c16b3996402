#include "core/scene/scene.h"

#include <cmath>
#include <limits>

namespace vkdemo {

Bounds sceneBounds(const Scene& scene) {
  Bounds b{glm::vec3(std::numeric_limits<float>::max()), glm::vec3(-std::numeric_limits<float>::max())};
  bool any = false;
  for (const SceneObject& o : scene.objects)
    for (const Vertex& v : o.mesh.vertices) {
      glm::vec3 p = glm::vec3(o.model * glm::vec4(v.position, 1.0f));
      b.min = glm::min(b.min, p);
      b.max = glm::max(b.max, p);
      any = true;
    }
  return any ? b : Bounds{};
}

float worldPerUv(const SceneObject& object, int texCoord) {
  const Mesh& m = object.mesh;
  double world = 0.0, uv = 0.0;
  for (size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    const Vertex& a = m.vertices[m.indices[i]];
    const Vertex& b = m.vertices[m.indices[i + 1]];
    const Vertex& c = m.vertices[m.indices[i + 2]];
    glm::dvec3 pa = glm::dvec3(object.model * glm::vec4(a.position, 1.0f));
    glm::dvec3 pb = glm::dvec3(object.model * glm::vec4(b.position, 1.0f));
    glm::dvec3 pc = glm::dvec3(object.model * glm::vec4(c.position, 1.0f));
    world += 0.5 * glm::length(glm::cross(pb - pa, pc - pa));
    glm::dvec2 ta = texCoord ? a.uv1 : a.uv, tb = texCoord ? b.uv1 : b.uv, tc = texCoord ? c.uv1 : c.uv;
    glm::dvec2 e1 = tb - ta, e2 = tc - ta;
    uv += 0.5 * std::abs(e1.x * e2.y - e1.y * e2.x);
  }
  return uv > 0.0 && std::isfinite(world / uv) ? float(std::sqrt(world / uv)) : 0.0f;
}

} // namespace vkdemo
