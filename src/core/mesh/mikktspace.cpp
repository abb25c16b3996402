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
// Deliberate differences: sums and angles are in double (the reference: float, Blender an
// approximate acos), which moves results by about 1e-5°. Where the reference leaves a corner at
// its placeholder frame (1, 0, 0), w = −1 (a "group with any" face that no group reached), this
// copies the first frame at the same welded vertex, or else, like a group whose tangents cancel
// (where the reference outputs a zero tangent), takes a fixed perpendicular to N with w = +1:
// every output is unit and ⟂ N.
//
// Speed: everything after welding is done per welded vertex, in parallel, on that vertex's own
// corners: neighbours across the edges at a vertex are found among the corners at that vertex
// (every half-edge of such an edge starts or ends there), so no global edge table is built.
// Memory is kept to a few arrays of 4 bytes a corner, because on the machines this runs on
// touching fresh memory costs more than the arithmetic.
#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <tuple>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/mesh/tangents_internal.h"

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

template <class F> void parallelFor(size_t n, size_t grain, F body) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) body(i);
  });
}

uint64_t mix(uint64_t h, float f) {
  uint32_t bits;
  f = f == 0.0f ? 0.0f : f; // −0 welds with +0, as float == says
  std::memcpy(&bits, &f, 4);
  h = (h ^ bits) * 0x9E3779B97F4A7C15ull;
  return h ^ (h >> 29);
}

bool sameWeldData(const Vertex& a, const Vertex& b) {
  return a.position == b.position && a.normal == b.normal && texcoordVUp(a) == texcoordVUp(b);
}

// weld[v] = the smallest vertex index with v's exact position, normal and texcoord, whatever the
// order of insertion: an open-addressing table filled in parallel, where a slot keeps the
// smallest index of its class (compare-and-swap).
std::vector<uint32_t> weldVertices(const std::vector<Vertex>& verts) {
  size_t size = 1024;
  while (size < 2 * verts.size()) size *= 2;
  const size_t mask = size - 1;
  std::vector<uint32_t> table(size, kNone);
  const auto hashOf = [&](uint32_t v) {
    const Vertex& x = verts[v];
    const glm::vec2 st = texcoordVUp(x);
    uint64_t h = 0x243F6A8885A308D3ull;
    for (float f : {x.position.x, x.position.y, x.position.z, x.normal.x, x.normal.y, x.normal.z, st.x, st.y})
      h = mix(h, f);
    return size_t(h) & mask;
  };
  // weld[v] first holds the slot v's class went to; once every vertex is in, the slot holds
  // the class's smallest index.
  std::vector<uint32_t> weld(verts.size());
  parallelFor(verts.size(), 4096, [&](size_t i) {
    const uint32_t v = uint32_t(i);
    for (size_t h = hashOf(v);; h = (h + 1) & mask) {
      std::atomic_ref<uint32_t> slot(table[h]);
      uint32_t held = slot.load(std::memory_order_acquire);
      while (held == kNone && !slot.compare_exchange_weak(held, v, std::memory_order_acq_rel)) {
      }
      if (held != kNone && !sameWeldData(verts[held], verts[v])) continue;
      while (held != kNone && v < held && !slot.compare_exchange_weak(held, v, std::memory_order_acq_rel)) {
      }
      weld[v] = uint32_t(h);
      return;
    }
  });
  parallelFor(verts.size(), 4096, [&](size_t v) { weld[v] = table[weld[v]]; });
  return weld;
}

// Unit ∂p/∂u of a triangle, times its orientation sign, in the reference's float expressions
// (0 where the texcoord area or ∂p/∂u vanish), and its flags.
struct FaceTangent {
  glm::vec3 tangent{0};
  uint8_t flags = 0;
};

FaceTangent faceTangent(const Vertex& a, const Vertex& b, const Vertex& c) {
  FaceTangent f;
  if (a.position == b.position || a.position == c.position || b.position == c.position) {
    f.flags = kDegenerate;
    return f;
  }
  const glm::vec2 ta = texcoordVUp(a), tb = texcoordVUp(b), tc = texcoordVUp(c);
  const float t21x = tb.x - ta.x, t21y = tb.y - ta.y, t31x = tc.x - ta.x, t31y = tc.y - ta.y;
  const glm::vec3 d1 = b.position - a.position, d2 = c.position - a.position;
  const float signedArea = t21x * t31y - t21y * t31x;
  const glm::vec3 os = t31y * d1 - t21y * d2;  // ∂p/∂u times the area
  const glm::vec3 ot = -t31x * d1 + t21x * d2; // ∂p/∂v times the area
  f.flags = kGroupWithAny | (signedArea > 0 ? kOrientPreserving : 0);
  if (notZero(signedArea)) {
    const float lenOs2 = glm::dot(os, os), lenOt2 = glm::dot(ot, ot);
    if (notZero(lenOs2)) f.tangent = os * ((signedArea > 0 ? 1.0f : -1.0f) / std::sqrt(lenOs2));
    if (notZero(lenOs2) && notZero(lenOt2)) f.flags &= uint8_t(~kGroupWithAny);
  }
  return f;
}

// Unit v − (n·v)n, or 0 where that vanishes (the reference leaves zero vectors as they are).
dvec3 projectUnit(const dvec3& n, const dvec3& v) {
  const dvec3 p = v - glm::dot(n, v) * n;
  const double len = glm::length(p);
  return len > 0 ? p * (1.0 / len) : dvec3(0); // one division, not three: this is the hot loop
}

glm::vec4 fallbackFrame(const dvec3& n) {
  const dvec3 t = projectUnit(n, dvec3(1, 0, 0));
  return glm::vec4(glm::vec3(glm::length(t) > 0.5 ? t : anyPerpendicular(n)), 1.0f);
}

struct Mikk {
  const std::vector<Vertex>& verts;
  const std::vector<uint32_t>& idx;
  std::vector<uint32_t> weld;            // per vertex, its welded representative
  std::vector<dvec3> normals;            // per vertex, only where some normal is unusable
  std::vector<uint8_t> flags;            // per triangle
  std::vector<uint32_t> start, list;     // corners by welded vertex, each list in corner order
  std::vector<uint32_t> group;           // per corner, only with "group with any" faces
  std::vector<uint8_t> ordered;          // per vertex: touches a "group with any" face

  uint32_t weldOf(uint32_t c) const { return weld[idx[c]]; }
  dvec3 normal(uint32_t v) const { return normals.empty() ? glm::normalize(dvec3(verts[v].normal)) : normals[v]; }
  bool good(uint32_t t) const { return !(flags[t] & kDegenerate); }
  bool contributes(uint32_t t) const { return !(flags[t] & (kDegenerate | kGroupWithAny)); }
};

// The corners at one welded vertex, with the neighbour relation between their faces (steps 4
// and 5). Buffers are reused from vertex to vertex.
struct Fan {
  struct Corner {
    uint32_t corner, next, prev; // the corner, and the welded vertices after and before it
    bool good;                   // its face is not degenerate
    uint32_t out = kNone, in = kNone; // local index of the face across (v → next), (prev → v)
    uint32_t group = kNone;           // local index of the corner that seeded its group
  };
  std::vector<Corner> c;
  std::vector<std::pair<uint32_t, uint32_t>> byNext, byPrev; // (welded vertex, local index), sorted
  struct HalfEdge {
    uint32_t id, local; // reference order: corner where the half-edge starts
    bool outgoing;      // v → x, else x → v
    uint32_t partner = kNone;
  };
  std::vector<HalfEdge> edges;
  std::vector<uint32_t> stack;

  void build(const Mikk& m, uint32_t w) {
    c.clear();
    for (uint32_t i = m.start[w]; i < m.start[w + 1]; ++i) {
      const uint32_t k = m.list[i];
      c.push_back({k, m.weldOf(nextCorner(k)), m.weldOf(prevCorner(k)), m.good(k / 3)});
    }
    // Small fans are searched directly; large ones (a disc's centre) through sorted lists.
    const bool large = c.size() > 32;
    if (large) {
      byNext.clear();
      byPrev.clear();
      for (uint32_t j = 0; j < c.size(); ++j)
        if (c[j].good) byNext.push_back({c[j].next, j}), byPrev.push_back({c[j].prev, j});
      std::sort(byNext.begin(), byNext.end());
      std::sort(byPrev.begin(), byPrev.end());
    }
    for (uint32_t j = 0; j < c.size(); ++j) {
      if (!c[j].good) continue;
      c[j].out = partner(j, c[j].next, true, large);
      c[j].in = partner(j, c[j].prev, false, large);
    }
  }

  // The face paired with local corner j's half-edge on edge {v, x} (outgoing: v → x). Half-edges
  // v → x are corners with next = x, half-edges x → v corners with prev = x.
  uint32_t partner(uint32_t j, uint32_t x, bool outgoing, bool large) {
    if (!large) {
      // A manifold edge, nearly always: one half-edge each way.
      uint32_t same = 0, other = 0, found = kNone;
      for (uint32_t i = 0; i < c.size(); ++i) {
        if (!c[i].good) continue;
        if ((outgoing ? c[i].next : c[i].prev) == x) ++same;
        if ((outgoing ? c[i].prev : c[i].next) == x) ++other, found = i;
      }
      if (same == 1 && other == 1) return found;
      if (other == 0) return kNone;
    }
    edges.clear();
    const auto add = [&](uint32_t i, bool out) {
      edges.push_back({out ? c[i].corner : prevCorner(c[i].corner), i, out});
    };
    if (large) {
      for (auto it = std::lower_bound(byNext.begin(), byNext.end(), std::pair(x, 0u)); it != byNext.end() && it->first == x; ++it)
        add(it->second, true);
      for (auto it = std::lower_bound(byPrev.begin(), byPrev.end(), std::pair(x, 0u)); it != byPrev.end() && it->first == x; ++it)
        add(it->second, false);
    } else {
      for (uint32_t i = 0; i < c.size(); ++i) {
        if (!c[i].good) continue;
        if (c[i].next == x) add(i, true);
        if (c[i].prev == x) add(i, false);
      }
    }
    // Otherwise the reference's rule: in half-edge order, each unpaired one takes the first later
    // unpaired one of the other direction.
    std::sort(edges.begin(), edges.end(), [](const HalfEdge& a, const HalfEdge& b) { return a.id < b.id; });
    for (size_t i = 0; i < edges.size(); ++i) {
      if (edges[i].partner != kNone) continue;
      for (size_t k = i + 1; k < edges.size(); ++k)
        if (edges[k].partner == kNone && edges[k].outgoing != edges[i].outgoing) {
          edges[i].partner = edges[k].local;
          edges[k].partner = edges[i].local;
          break;
        }
    }
    for (const HalfEdge& e : edges)
      if (e.local == j && e.outgoing == outgoing) return e.partner;
    return kNone;
  }

  // Step 5 at this vertex: a group grown from `seed` through neighbour edges, faces of the
  // seed's orientation only. `mark` records membership; with `global` a "group with any" face
  // seen for the first time takes the group's orientation (flags and group are shared then).
  template <class Group> void grow(Mikk& m, uint32_t seed, Group&& groupOf, bool global) {
    const uint8_t orient = m.flags[c[seed].corner / 3] & kOrientPreserving;
    groupOf(seed) = seed;
    stack.assign({c[seed].out, c[seed].in});
    while (!stack.empty()) {
      const uint32_t j = stack.back();
      stack.pop_back();
      if (j == kNone || groupOf(j) != kNone) continue;
      const uint32_t t = c[j].corner / 3;
      uint8_t& f = m.flags[t];
      if (global && (f & kGroupWithAny) && m.group[3 * t] == kNone && m.group[3 * t + 1] == kNone &&
          m.group[3 * t + 2] == kNone)
        f = uint8_t((f & ~kOrientPreserving) | orient);
      if ((f & kOrientPreserving) != orient) continue;
      groupOf(j) = seed;
      stack.push_back(c[j].out);
      stack.push_back(c[j].in);
    }
  }
};

} // namespace

TangentReport computeMikkTSpaceTangents(Mesh& mesh) {
  std::vector<Vertex>& verts = mesh.vertices;
  std::vector<uint32_t>& idx = mesh.indices;
  const size_t nVertices = verts.size(), nTriangles = idx.size() / 3, nCorners = 3 * nTriangles;
  TangentReport report;
  Mikk m{verts, idx, weldVertices(verts), usableNormals(mesh)};

  m.flags.resize(nTriangles);
  parallelFor(nTriangles, 4096, [&](size_t t) {
    m.flags[t] = faceTangent(verts[idx[3 * t]], verts[idx[3 * t + 1]], verts[idx[3 * t + 2]]).flags;
  });
  for (uint8_t f : m.flags) {
    report.degenerateTriangles += (f & kDegenerate) != 0;
    report.zeroUvAreaTriangles += (f & (kDegenerate | kGroupWithAny)) == kGroupWithAny;
  }

  {
    CornerLists lists = cornersByKey(nCorners, nVertices, [&](size_t c) { return m.weldOf(uint32_t(c)); });
    m.start = std::move(lists.start);
    m.list = std::move(lists.list);
  }

  // Grouping is independent per welded vertex except through "group with any" faces, whose
  // orientation the first group to reach them decides. Vertices that touch such faces are
  // grouped first, all together, in the reference's order (by seed corner); the others each on
  // their own below.
  if (report.zeroUvAreaTriangles) {
    m.group.assign(nCorners, kNone);
    m.ordered.assign(nVertices, 0);
    parallelFor(nVertices, 1024, [&](size_t w) {
      for (uint32_t i = m.start[w]; i < m.start[w + 1]; ++i)
        if ((m.flags[m.list[i] / 3] & (kDegenerate | kGroupWithAny)) == kGroupWithAny) m.ordered[w] = 1;
    });
    Fan fan;
    for (uint32_t c = 0; c < nCorners; ++c) {
      const uint32_t w = m.weldOf(c);
      if (!m.ordered[w] || !m.contributes(c / 3) || m.group[c] != kNone) continue;
      fan.build(m, w);
      uint32_t seed = 0;
      while (fan.c[seed].corner != c) ++seed;
      fan.grow(m, seed, [&](uint32_t j) -> uint32_t& { return m.group[fan.c[j].corner]; }, true);
    }
    // The marks hold each group's seed as an index into the vertex's fan, which is rebuilt in
    // the same order below.
  }

  // w = 0 marks vertices no triangle uses: they get a well-formed frame at the end.
  parallelFor(nVertices, 8192, [&](size_t v) { verts[v].tangent.w = 0; });

  // Per welded vertex: groups, their frames, and the output. A vertex keeps the frame of its
  // first corner; corners that need another frame are recorded, and get copies afterwards.
  struct Split {
    uint32_t corner;
    glm::vec4 frame;
  };
  tbb::enumerable_thread_specific<std::vector<Split>> splits;
  tbb::enumerable_thread_specific<size_t> fallbacks(0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nVertices, 512), [&](const tbb::blocked_range<size_t>& r) {
    Fan fan;
    std::vector<dvec3> sums;                      // per group, by its seed's local index
    std::vector<glm::vec4> frames;                // per local corner
    std::vector<std::pair<uint32_t, glm::vec4>> kept; // (vertex, the frame it keeps)
    std::vector<Split>& mySplits = splits.local();
    size_t& myFallbacks = fallbacks.local();
    for (size_t w = r.begin(); w != r.end(); ++w) {
      if (m.start[w] == m.start[w + 1]) continue;
      fan.build(m, uint32_t(w));
      const size_t d = fan.c.size();
      if (!m.ordered.empty() && m.ordered[w]) {
        for (size_t j = 0; j < d; ++j) fan.c[j].group = m.group[fan.c[j].corner];
      } else {
        for (uint32_t j = 0; j < d; ++j)
          if (m.contributes(fan.c[j].corner / 3) && fan.c[j].group == kNone)
            fan.grow(m, j, [&](uint32_t k) -> uint32_t& { return fan.c[k].group; }, false);
      }
      const dvec3 n = m.normal(uint32_t(w));
      sums.assign(d, dvec3(0));
      for (size_t j = 0; j < d; ++j) {
        const uint32_t k = fan.c[j].corner, t = k / 3;
        // Outside any group, or in one but adding nothing ("group with any").
        if (fan.c[j].group == kNone || !m.contributes(t)) continue;
        const FaceTangent f = faceTangent(verts[idx[3 * t]], verts[idx[3 * t + 1]], verts[idx[3 * t + 2]]);
        const dvec3 p(verts[idx[k]].position);
        const dvec3 toNext = projectUnit(n, dvec3(verts[idx[nextCorner(k)]].position) - p);
        const dvec3 toPrev = projectUnit(n, dvec3(verts[idx[prevCorner(k)]].position) - p);
        sums[fan.c[j].group] += std::acos(std::clamp(glm::dot(toNext, toPrev), -1.0, 1.0)) * projectUnit(n, dvec3(f.tangent));
      }
      frames.assign(d, glm::vec4(0));
      const glm::vec4* first = nullptr;
      for (size_t j = 0; j < d; ++j) {
        const uint32_t g = fan.c[j].group;
        if (g == kNone) continue;
        const dvec3& sum = sums[g];
        const double len = glm::length(sum);
        // The group's orientation is its seed's (a seed never changes orientation).
        const uint32_t seedTriangle = fan.c[g].corner / 3;
        if (len > 0 && std::isfinite(len))
          frames[j] = glm::vec4(glm::vec3(sum * (1.0 / len)), (m.flags[seedTriangle] & kOrientPreserving) ? 1.0f : -1.0f);
        else
          frames[j] = fallbackFrame(n), ++myFallbacks;
        if (!first) first = &frames[j];
      }
      for (size_t j = 0; j < d; ++j)
        if (fan.c[j].group == kNone) {
          if (first) frames[j] = *first;
          else frames[j] = fallbackFrame(n), ++myFallbacks;
        }
      kept.clear();
      for (size_t j = 0; j < d; ++j) {
        const uint32_t v = idx[fan.c[j].corner];
        auto it = std::find_if(kept.begin(), kept.end(), [&](const auto& k) { return k.first == v; });
        if (it == kept.end()) {
          kept.push_back({v, frames[j]});
          verts[v].tangent = frames[j];
        } else if (it->second != frames[j]) {
          mySplits.push_back({fan.c[j].corner, frames[j]});
        }
      }
    }
  });
  for (size_t f : fallbacks) report.fallbackCorners += f;
  parallelFor(nVertices, 8192, [&](size_t v) {
    if (verts[v].tangent.w == 0) verts[v].tangent = fallbackFrame(m.normal(uint32_t(v)));
  });

  // One copy per (vertex, frame), numbered in the order of their first corners.
  std::vector<Split> all;
  for (const auto& s : splits) all.insert(all.end(), s.begin(), s.end());
  const auto key = [&](const Split& s) {
    return std::tuple(idx[s.corner], s.frame.x, s.frame.y, s.frame.z, s.frame.w, s.corner);
  };
  std::sort(all.begin(), all.end(), [&](const Split& a, const Split& b) { return key(a) < key(b); });
  std::vector<std::pair<uint32_t, size_t>> firstOfCopy; // (first corner, its position in `all`)
  for (size_t i = 0; i < all.size(); ++i)
    if (i == 0 || idx[all[i].corner] != idx[all[i - 1].corner] || all[i].frame != all[i - 1].frame)
      firstOfCopy.push_back({all[i].corner, i});
  std::sort(firstOfCopy.begin(), firstOfCopy.end());
  std::vector<uint32_t> copyIndex(all.size());
  for (const auto& [corner, i] : firstOfCopy) {
    Vertex copy = verts[idx[corner]];
    copy.tangent = all[i].frame;
    verts.push_back(copy);
    copyIndex[i] = uint32_t(verts.size() - 1);
  }
  for (size_t i = 0; i < all.size(); ++i) {
    if (!(i == 0 || idx[all[i].corner] != idx[all[i - 1].corner] || all[i].frame != all[i - 1].frame))
      copyIndex[i] = copyIndex[i - 1];
  }
  for (size_t i = 0; i < all.size(); ++i) idx[all[i].corner] = copyIndex[i];
  report.verticesAdded = verts.size() - nVertices;
  return report;
}

} // namespace vkdemo
