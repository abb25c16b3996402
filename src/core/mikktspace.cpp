// MikkTSpace, written from Mikkelsen's thesis ("Simulation of wrinkled surfaces revisited",
// 2008) and the documented behaviour of the reference implementation that glTF points to (as
// used by Blender 3.4), for indexed triangle meshes, in parallel with TBB.
//
// The algorithm, and where the reference's choices are kept on purpose:
//  1. Corners are welded where position, normal and texcoord are bit-for-bit equal (−0 = +0):
//     faces meet only through welded corners.
//  2. A triangle with two corners at the same position is degenerate: it takes no part and its
//     corners copy a frame from another corner at the same welded vertex.
//  3. Per face, the unit ∂p/∂u (sign flipped on orientation-reversing faces, so it always points
//     the way the face's handedness says) and the orientation, sign of the texcoord area. A face
//     without texcoord area, or whose ∂p/∂u or ∂p/∂v vanishes, is "group with any": it adds
//     nothing, and joins (and takes the orientation of) the first group that reaches it.
//  4. Faces are neighbours across an edge whose two welded corners they share in opposite order
//     (equal orientation of the surface); non-manifold edges are paired first come, first served
//     in triangle order, as in the reference.
//  5. At each welded vertex, a group is a fan of faces joined through neighbour edges around that
//     vertex, all of one orientation (mirrored UVs are never mixed). Each group's tangent is the
//     sum of its faces' ∂p/∂u projected into the vertex's tangent plane, unit, weighted by the
//     corner angle measured in that plane; its sign is the group's orientation. (The reference
//     also splits a group where tangents are more than a threshold apart; at its default of 180°
//     it never does, so groups are whole here.)
// Texcoords enter as (s, 1 − t): MikkTSpace is defined with v up the image and glTF's t grows
// down, so the group's sign is glTF's w with bitangent = w·cross(N, T) toward −t.
//
// Deliberate differences: sums and angles are in double (the reference: float, Blender 3.4 an
// approximate acos), which moves results by about 1e-5°. Where the reference leaves a corner at
// its placeholder frame (1, 0, 0), w = −1 (a "group with any" face that no group reached, or a
// group whose tangents cancel), this copies the first frame at the same welded vertex, else
// uses a fixed perpendicular to N with w = +1, so every output is unit and ⟂ N.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "core/tangents_internal.h"

namespace vkdemo {
namespace {

using glm::dvec3;

constexpr uint32_t kNone = UINT32_MAX;

// Triangle flags.
constexpr uint8_t kDegenerate = 1, kGroupWithAny = 2, kOrientPreserving = 4;

// The reference's "not zero": above the smallest normal float. It decides which faces are
// "group with any", so it is kept exactly, in float, on the same float expressions.
bool notZero(float x) { return std::abs(x) > FLT_MIN; }

uint32_t nextCorner(uint32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }
uint32_t prevCorner(uint32_t c) { return c % 3 == 0 ? c + 2 : c - 1; }

// Texcoord as MikkTSpace sees it: v up the image.
glm::vec2 texcoordVUp(const Vertex& v) { return {v.uv.x, 1.0f - v.uv.y}; }

// Parallel loop over [0, n) in blocks, with the body taking one index.
template <class F> void parallelFor(size_t n, F body) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) body(i);
  });
}

uint64_t mix(uint64_t h, float f) {
  uint32_t bits;
  f = f == 0.0f ? 0.0f : f; // −0 welds with +0, as float == says
  std::memcpy(&bits, &f, 4);
  h ^= bits;
  h *= 0x9E3779B97F4A7C15ull;
  return h ^ (h >> 29);
}

bool sameWeldData(const Vertex& a, const Vertex& b) {
  return a.position == b.position && a.normal == b.normal && texcoordVUp(a) == texcoordVUp(b);
}

// weld[v] = the smallest vertex index with v's exact position, normal and texcoord. Sorting by
// a hash puts equal vertices next to each other; runs are then compared exactly.
std::vector<uint32_t> weldVertices(const std::vector<Vertex>& verts) {
  struct Key {
    uint64_t hash;
    uint32_t vertex;
  };
  std::vector<Key> keys(verts.size());
  parallelFor(verts.size(), [&](size_t v) {
    const Vertex& x = verts[v];
    const glm::vec2 st = texcoordVUp(x);
    uint64_t h = 0x243F6A8885A308D3ull;
    for (float f : {x.position.x, x.position.y, x.position.z, x.normal.x, x.normal.y, x.normal.z, st.x, st.y})
      h = mix(h, f);
    keys[v] = {h, uint32_t(v)};
  });
  tbb::parallel_sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    return a.hash != b.hash ? a.hash < b.hash : a.vertex < b.vertex;
  });
  std::vector<uint32_t> weld(verts.size());
  parallelFor(keys.size(), [&](size_t i) {
    if (i > 0 && keys[i - 1].hash == keys[i].hash) return; // not the start of a run
    size_t end = i + 1;
    while (end < keys.size() && keys[end].hash == keys[i].hash) ++end;
    for (size_t k = i; k < end; ++k) {
      uint32_t rep = keys[k].vertex;
      for (size_t l = i; l < k; ++l)
        if (sameWeldData(verts[keys[l].vertex], verts[keys[k].vertex])) {
          rep = weld[keys[l].vertex];
          break;
        }
      weld[keys[k].vertex] = rep;
    }
  });
  return weld;
}

struct Faces {
  std::vector<uint8_t> flags;
  std::vector<glm::vec3> tangent; // unit ∂p/∂u times the orientation sign; 0 where none
};

// Step 3, in float, in the reference's own expressions, so its zero tests fall the same way.
Faces classifyFaces(const std::vector<Vertex>& verts, const std::vector<uint32_t>& cornerWeld, size_t nTriangles) {
  Faces f;
  f.flags.resize(nTriangles);
  f.tangent.resize(nTriangles, glm::vec3(0));
  parallelFor(nTriangles, [&](size_t t) {
    const Vertex& a = verts[cornerWeld[3 * t]];
    const Vertex& b = verts[cornerWeld[3 * t + 1]];
    const Vertex& c = verts[cornerWeld[3 * t + 2]];
    if (a.position == b.position || a.position == c.position || b.position == c.position) {
      f.flags[t] = kDegenerate;
      return;
    }
    const glm::vec2 ta = texcoordVUp(a), tb = texcoordVUp(b), tc = texcoordVUp(c);
    const float t21x = tb.x - ta.x, t21y = tb.y - ta.y, t31x = tc.x - ta.x, t31y = tc.y - ta.y;
    const glm::vec3 d1 = b.position - a.position, d2 = c.position - a.position;
    const float signedArea = t21x * t31y - t21y * t31x;
    const glm::vec3 os = t31y * d1 - t21y * d2;  // ∂p/∂u times the area
    const glm::vec3 ot = -t31x * d1 + t21x * d2; // ∂p/∂v times the area
    uint8_t flags = kGroupWithAny | (signedArea > 0 ? kOrientPreserving : 0);
    if (notZero(signedArea)) {
      const float lenOs2 = glm::dot(os, os), lenOt2 = glm::dot(ot, ot);
      if (notZero(lenOs2)) f.tangent[t] = os * ((signedArea > 0 ? 1.0f : -1.0f) / std::sqrt(lenOs2));
      if (notZero(lenOs2) && notZero(lenOt2)) flags &= uint8_t(~kGroupWithAny);
    }
    f.flags[t] = flags;
  });
  return f;
}

// Corners by welded vertex, each list in corner order (= triangle order, which the reference's
// tie-breaks follow).
struct CornerLists {
  std::vector<uint32_t> start; // welded vertex w's corners: list[start[w] .. start[w + 1])
  std::vector<uint32_t> list;
};

CornerLists cornersByVertex(const std::vector<uint32_t>& cornerWeld, size_t nVertices) {
  CornerLists l;
  l.start.assign(nVertices + 1, 0);
  for (uint32_t w : cornerWeld) ++l.start[w + 1];
  for (size_t v = 0; v < nVertices; ++v) l.start[v + 1] += l.start[v];
  l.list.resize(cornerWeld.size());
  std::vector<uint32_t> fill(l.start.begin(), l.start.end() - 1);
  for (size_t c = 0; c < cornerWeld.size(); ++c) l.list[fill[cornerWeld[c]]++] = uint32_t(c);
  return l;
}

// Step 4: the triangle across the edge that starts at corner c (c → next), or kNone.
uint32_t neighbourAcross(uint32_t c, const std::vector<uint32_t>& cornerWeld, const CornerLists& lists,
                         const std::vector<uint8_t>& flags) {
  const uint32_t a = cornerWeld[c], b = cornerWeld[nextCorner(c)];
  // Half-edges of this edge: b → a (opposite, the candidates) and a → b (this one and any copies).
  uint32_t opposite = kNone;
  int nOpposite = 0, nSame = 0;
  for (uint32_t i = lists.start[b]; i < lists.start[b + 1]; ++i) {
    const uint32_t k = lists.list[i];
    if (!(flags[k / 3] & kDegenerate) && cornerWeld[nextCorner(k)] == a) opposite = k, ++nOpposite;
  }
  for (uint32_t i = lists.start[a]; i < lists.start[a + 1]; ++i) {
    const uint32_t k = lists.list[i];
    if (!(flags[k / 3] & kDegenerate) && cornerWeld[nextCorner(k)] == b) ++nSame;
  }
  if (nOpposite == 0) return kNone;
  if (nOpposite == 1 && nSame == 1) return opposite / 3; // a manifold edge: nearly always
  // Non-manifold: pair the half-edges in corner order, each unpaired one with the first later
  // unpaired one of the other direction, and read off c's partner.
  struct HalfEdge {
    uint32_t corner;
    bool forward;
    uint32_t partner = kNone;
  };
  std::vector<HalfEdge> edges;
  for (uint32_t i = lists.start[a]; i < lists.start[a + 1]; ++i) {
    const uint32_t k = lists.list[i];
    if (!(flags[k / 3] & kDegenerate) && cornerWeld[nextCorner(k)] == b) edges.push_back({k, true});
  }
  for (uint32_t i = lists.start[b]; i < lists.start[b + 1]; ++i) {
    const uint32_t k = lists.list[i];
    if (!(flags[k / 3] & kDegenerate) && cornerWeld[nextCorner(k)] == a) edges.push_back({k, false});
  }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& x, const HalfEdge& y) { return x.corner < y.corner; });
  for (size_t i = 0; i < edges.size(); ++i) {
    if (edges[i].partner != kNone) continue;
    for (size_t j = i + 1; j < edges.size(); ++j)
      if (edges[j].partner == kNone && edges[j].forward != edges[i].forward) {
        edges[i].partner = edges[j].corner;
        edges[j].partner = edges[i].corner;
        break;
      }
    if (edges[i].corner == c) break;
  }
  for (const HalfEdge& e : edges)
    if (e.corner == c) return e.partner == kNone ? kNone : e.partner / 3;
  return kNone;
}

struct Grouping {
  const std::vector<uint32_t>& cornerWeld;
  const std::vector<uint32_t>& neighbour; // per corner: the triangle across edge (c → next)
  std::vector<uint8_t>& flags;
  std::vector<uint32_t>& group; // per corner: the corner that started its group, or kNone
  std::vector<uint32_t> stack;

  // Step 5: a group at the welded vertex of corner `seed`, grown through neighbour edges around
  // that vertex. Only faces of the group's orientation join; a "group with any" face not yet in
  // any group takes the group's orientation first (the reference's one order dependence).
  void grow(uint32_t seed) {
    const uint32_t v = cornerWeld[seed];
    const uint8_t orient = flags[seed / 3] & kOrientPreserving;
    group[seed] = seed;
    stack.assign({neighbour[seed], neighbour[prevCorner(seed)]});
    while (!stack.empty()) {
      const uint32_t t = stack.back();
      stack.pop_back();
      if (t == kNone) continue;
      uint32_t k = 3 * t;
      while (cornerWeld[k] != v) ++k; // a neighbour across an edge at v has a corner at v
      if (group[k] != kNone) continue;
      uint8_t& f = flags[t];
      if ((f & kGroupWithAny) && group[3 * t] == kNone && group[3 * t + 1] == kNone && group[3 * t + 2] == kNone)
        f = uint8_t((f & ~kOrientPreserving) | orient);
      if ((f & kOrientPreserving) != orient) continue;
      group[k] = seed;
      stack.push_back(neighbour[k]);
      stack.push_back(neighbour[prevCorner(k)]);
    }
  }
};

// Unit v − (n·v)n, or 0 where that vanishes (the reference leaves zero vectors as they are).
dvec3 projectUnit(const dvec3& n, const dvec3& v) {
  const dvec3 p = v - glm::dot(n, v) * n;
  const double len = glm::length(p);
  return len > 0 ? p / len : dvec3(0);
}

glm::vec4 fallbackFrame(const dvec3& n) {
  const dvec3 t = projectUnit(n, dvec3(1, 0, 0));
  return glm::vec4(glm::vec3(glm::length(t) > 0.5 ? t : anyPerpendicular(n)), 1.0f);
}

} // namespace



TangentReport computeMikkTSpaceTangents(Mesh& mesh) {
  std::vector<Vertex>& verts = mesh.vertices;
  std::vector<uint32_t>& idx = mesh.indices;
  const size_t nVertices = verts.size(), nTriangles = idx.size() / 3, nCorners = 3 * nTriangles;
  TangentReport report;

  const std::vector<uint32_t> weld = weldVertices(verts);
  std::vector<uint32_t> cornerWeld(nCorners);
  parallelFor(nCorners, [&](size_t c) { cornerWeld[c] = weld[idx[c]]; });
  const std::vector<dvec3> normal = usableNormals(mesh); // by vertex; read at welded indices
  Faces faces = classifyFaces(verts, cornerWeld, nTriangles);
  std::vector<uint8_t>& flags = faces.flags;
  const CornerLists lists = cornersByVertex(cornerWeld, nVertices);

  std::vector<uint32_t> neighbour(nCorners, kNone);
  parallelFor(nCorners, [&](size_t c) {
    if (!(flags[c / 3] & kDegenerate)) neighbour[c] = neighbourAcross(uint32_t(c), cornerWeld, lists, flags);
  });

  // Grouping is independent per welded vertex except through "group with any" faces, whose
  // orientation the first group to reach them decides. Vertices without such faces are grouped
  // in parallel; the others afterwards in the reference's order (by seed corner).
  bool anyGroupWithAny = false;
  for (uint8_t f : flags) {
    report.degenerateTriangles += (f & kDegenerate) != 0;
    if ((f & (kDegenerate | kGroupWithAny)) == kGroupWithAny) ++report.zeroUvAreaTriangles, anyGroupWithAny = true;
  }
  const auto touchesGroupWithAny = [&](size_t w) {
    for (uint32_t i = lists.start[w]; i < lists.start[w + 1]; ++i)
      if ((flags[lists.list[i] / 3] & (kDegenerate | kGroupWithAny)) == kGroupWithAny) return true;
    return false;
  };
  std::vector<uint32_t> group(nCorners, kNone);
  const auto seedsGroup = [&](uint32_t c) { return !(flags[c / 3] & (kDegenerate | kGroupWithAny)) && group[c] == kNone; };
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nVertices, 1024), [&](const tbb::blocked_range<size_t>& r) {
    Grouping g{cornerWeld, neighbour, flags, group, {}};
    for (size_t w = r.begin(); w != r.end(); ++w) {
      if (anyGroupWithAny && touchesGroupWithAny(w)) continue;
      for (uint32_t i = lists.start[w]; i < lists.start[w + 1]; ++i)
        if (seedsGroup(lists.list[i])) g.grow(lists.list[i]);
    }
  });
  if (anyGroupWithAny) {
    std::vector<uint8_t> ordered(nVertices, 0);
    parallelFor(nVertices, [&](size_t w) { ordered[w] = touchesGroupWithAny(w); });
    Grouping g{cornerWeld, neighbour, flags, group, {}};
    for (uint32_t c = 0; c < nCorners; ++c)
      if (ordered[cornerWeld[c]] && seedsGroup(c)) g.grow(c);
  }

  // Each group's frame, per welded vertex; corners outside any group copy the vertex's first.
  std::vector<glm::vec4> frame(nCorners);
  const size_t fallbacks = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, nVertices, 1024), size_t(0),
      [&](const tbb::blocked_range<size_t>& r, size_t count) {
        std::vector<std::pair<uint32_t, dvec3>> sums; // (seed corner, sum of contributions)
        for (size_t w = r.begin(); w != r.end(); ++w) {
          const uint32_t begin = lists.start[w], end = lists.start[w + 1];
          if (begin == end) continue;
          const dvec3& n = normal[w];
          sums.clear();
          for (uint32_t i = begin; i < end; ++i) {
            const uint32_t c = lists.list[i], t = c / 3;
            if (group[c] == kNone) continue;
            auto slot = std::find_if(sums.begin(), sums.end(), [&](const auto& s) { return s.first == group[c]; });
            if (slot == sums.end()) slot = sums.insert(sums.end(), {group[c], dvec3(0)});
            if (flags[t] & kGroupWithAny) continue; // joins the group, adds nothing
            const dvec3 p(verts[cornerWeld[c]].position);
            const dvec3 toNext = projectUnit(n, dvec3(verts[cornerWeld[nextCorner(c)]].position) - p);
            const dvec3 toPrev = projectUnit(n, dvec3(verts[cornerWeld[prevCorner(c)]].position) - p);
            const double angle = std::acos(std::clamp(glm::dot(toNext, toPrev), -1.0, 1.0));
            slot->second += angle * projectUnit(n, dvec3(faces.tangent[t]));
          }
          glm::vec4 first(0);
          bool haveFirst = false;
          for (uint32_t i = begin; i < end; ++i) {
            const uint32_t c = lists.list[i];
            if (group[c] == kNone) continue;
            const dvec3 sum = std::find_if(sums.begin(), sums.end(), [&](const auto& s) { return s.first == group[c]; })->second;
            const double len = glm::length(sum);
            if (len > 0 && std::isfinite(len)) {
              const float w = (flags[group[c] / 3] & kOrientPreserving) ? 1.0f : -1.0f;
              frame[c] = glm::vec4(glm::vec3(sum / len), w);
            } else {
              frame[c] = fallbackFrame(n);
              ++count;
            }
            if (!haveFirst) first = frame[c], haveFirst = true;
          }
          for (uint32_t i = begin; i < end; ++i) {
            const uint32_t c = lists.list[i];
            if (group[c] != kNone) continue;
            frame[c] = haveFirst ? first : fallbackFrame(n);
            count += !haveFirst;
          }
        }
        return count;
      },
      [](size_t a, size_t b) { return a + b; });
  report.fallbackCorners = fallbacks;

  // Vertices whose corners got different frames are split: a vertex keeps the frame of its
  // first corner, and each further distinct frame gets a copy. Counted, then written.
  const auto assign = [&](size_t w, uint32_t firstNew, bool write) {
    struct Out {
      uint32_t vertex;
      glm::vec4 frame;
      uint32_t index;
    };
    thread_local std::vector<Out> outs;
    outs.clear();
    uint32_t added = 0;
    for (uint32_t i = lists.start[w]; i < lists.start[w + 1]; ++i) {
      const uint32_t c = lists.list[i], v = idx[c];
      const glm::vec4& f = frame[c];
      uint32_t index = kNone;
      bool seen = false;
      for (const Out& o : outs) {
        if (o.vertex != v) continue;
        seen = true;
        if (o.frame == f) {
          index = o.index;
          break;
        }
      }
      if (index == kNone) {
        index = seen ? firstNew + added++ : v;
        outs.push_back({v, f, index});
        if (write) {
          if (seen) verts[index] = verts[v];
          verts[index].tangent = f;
        }
      }
      if (write) idx[c] = index;
    }
    return added;
  };
  std::vector<uint32_t> firstNew(nVertices + 1, 0);
  parallelFor(nVertices, [&](size_t w) { firstNew[w + 1] = assign(w, 0, false); });
  for (size_t w = 0; w < nVertices; ++w) firstNew[w + 1] += firstNew[w];
  report.verticesAdded = firstNew[nVertices];
  // Vertices no triangle uses still get a well-formed frame.
  parallelFor(nVertices, [&](size_t v) { verts[v].tangent = fallbackFrame(normal[v]); });
  verts.resize(nVertices + report.verticesAdded);
  parallelFor(nVertices, [&](size_t w) { assign(w, uint32_t(nVertices + firstNew[w]), true); });
  return report;
}

} // namespace vkdemo
