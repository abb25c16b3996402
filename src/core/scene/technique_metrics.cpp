#include "core/scene/technique_metrics.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vkdemo {
namespace {

glm::dvec3 decoded(const std::vector<float>& img, size_t i) {
  return glm::dvec3(img[4 * i], img[4 * i + 1], img[4 * i + 2]) * 2.0 - 1.0;
}

// atan2 keeps precision near 0°, where acos of a dot product has none.
double angleDeg(glm::dvec3 a, glm::dvec3 b) {
  return glm::degrees(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  size_t k = std::min(v.size() - 1, size_t(p * double(v.size())));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

} // namespace

TechniqueErrors measureAgainst(const DebugImages& ref, const DebugImages& img, float texels) {
  const size_t n = size_t(ref.width) * ref.height;
  if (img.width != ref.width || img.height != ref.height || ref.normal.size() != 4 * n || img.normal.size() != 4 * n ||
      ref.uv.size() != 4 * n || img.uv.size() != 4 * n || ref.geometryNormal.size() != 4 * n ||
      img.geometryNormal.size() != 4 * n)
    throw std::invalid_argument("measureAgainst: images of different sizes");
  const double sameSurfaceCos = std::cos(glm::radians(10.0));
  TechniqueErrors e;
  std::vector<double> position;
  double shading = 0, colour = 0, texelShading = 0;
  size_t matched = 0;
  size_t refCovered = 0, silhouette = 0, bothCovered = 0;
  for (size_t i = 0; i < n; ++i) {
    const bool a = ref.normal[4 * i + 3] > 0.5f, b = img.normal[4 * i + 3] > 0.5f;
    refCovered += a;
    if (a != b) {
      ++silhouette;
      continue;
    }
    if (!a) continue;
    ++bothCovered;
    if (!ref.rgba.empty() && !img.rgba.empty())
      for (int c = 0; c < 3; ++c) colour += std::abs(int(ref.rgba[4 * i + c]) - int(img.rgba[4 * i + c]));
    const glm::dvec3 ga = glm::normalize(decoded(ref.geometryNormal, i)), gb = glm::normalize(decoded(img.geometryNormal, i));
    if (glm::dot(ga, gb) < sameSurfaceCos) {
      ++silhouette;
      continue;
    }
    shading += angleDeg(decoded(ref.normal, i), decoded(img.normal, i));
    const glm::dvec2 d(img.uv[4 * i] - ref.uv[4 * i], img.uv[4 * i + 1] - ref.uv[4 * i + 1]);
    position.push_back(glm::length(d) * texels);
    // The reference pixel showing the texel nearest to this pixel's, on the same surface.
    const int x = int(i % ref.width), y = int(i / ref.width);
    double best = HUGE_VAL;
    size_t bestJ = 0;
    for (int dy = -kTexelSearch; dy <= kTexelSearch; ++dy)
      for (int dx = -kTexelSearch; dx <= kTexelSearch; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= int(ref.width) || yy >= int(ref.height)) continue;
        const size_t j = size_t(yy) * ref.width + size_t(xx);
        if (ref.normal[4 * j + 3] < 0.5f || glm::dot(glm::normalize(decoded(ref.geometryNormal, j)), gb) < sameSurfaceCos)
          continue;
        const double du = img.uv[4 * i] - ref.uv[4 * j], dv = img.uv[4 * i + 1] - ref.uv[4 * j + 1];
        if (du * du + dv * dv < best) best = du * du + dv * dv, bestJ = j;
      }
    // Matched when nearer than the reference's own step to its neighbour pixel (its footprint).
    const size_t k = bestJ % ref.width + 1 < ref.width ? bestJ + 1 : bestJ - 1;
    const double footprint = glm::length(glm::dvec2(ref.uv[4 * k] - ref.uv[4 * bestJ], ref.uv[4 * k + 1] - ref.uv[4 * bestJ + 1]));
    if (best < HUGE_VAL && std::sqrt(best) <= std::max(footprint, 1.0 / texels)) {
      texelShading += angleDeg(decoded(ref.normal, bestJ), decoded(img.normal, i));
      ++matched;
    }
  }
  e.texelShadingDeg = matched ? texelShading / double(matched) : 0.0;
  e.texelMatchedPct = position.empty() ? 0.0 : 100.0 * double(matched) / double(position.size());
  e.samePixels = position.size();
  e.shadingDeg = position.empty() ? 0.0 : shading / double(position.size());
  e.positionMedian = percentile(position, 0.5);
  e.positionP90 = percentile(position, 0.9);
  e.silhouettePct = refCovered ? 100.0 * double(silhouette) / double(refCovered) : 0.0;
  e.colourMad = bothCovered ? colour / (3.0 * double(bothCovered)) : 0.0;
  return e;
}

} // namespace vkdemo
