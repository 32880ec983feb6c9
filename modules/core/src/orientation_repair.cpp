#include "gmnf/core/orientation_repair.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "gmnf/core/clean_soup.hpp"
#include "gmnf/core/edge_use_sort.hpp"
#include "gmnf/core/geometry.hpp"

namespace gmnf {

OrientationRepairReport repair_triangle_orientation(const std::vector<Vec3>& positions,
                                                    std::vector<Triangle>& triangles,
                                                    const std::vector<Vec3>* normals,
                                                    std::vector<int>* component_of_face) {
  OrientationRepairReport report;
  const std::size_t face_count = triangles.size();
  if (face_count == 0) return report;

  // Every directed edge as (undirected key, face, direction); sorting groups the uses of an edge.
  struct EdgeUse {
    std::uint64_t key;
    int face;
    bool forward;  // stored as (smaller, larger) in the face's order
  };
  std::vector<EdgeUse> uses;
  uses.reserve(3 * face_count);
  for (std::size_t f = 0; f < face_count; ++f) {
    const Triangle& t = triangles[f];
    for (int c = 0; c < 3; ++c) {
      const auto a = static_cast<std::uint32_t>(t[c]);
      const auto b = static_cast<std::uint32_t>(t[(c + 1) % 3]);
      if (a == b) continue;
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      uses.push_back({key, static_cast<int>(f), a < b});
    }
  }
  // Sorted by (key, face), in linear time at the usual valences (the mug
  // scan's orientation repair, 400,000 faces, 0.20 -> 0.14 s with it).
  sort_edge_uses(uses, [](const EdgeUse& u) { return u.key; });

  // Face adjacency over edges used by exactly two faces (manifold edges);
  // `same` marks neighbours that traverse the shared edge in the same direction.
  struct Link {
    int face;
    bool same;
  };
  std::vector<std::array<Link, 3>> links(face_count);
  std::vector<std::uint8_t> link_count(face_count, 0);
  std::vector<std::pair<int, int>> manifold_pairs;  // (index into uses) of both uses of each manifold edge
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    if (j - i == 2 && uses[i].face != uses[i + 1].face) {
      const EdgeUse& x = uses[i];
      const EdgeUse& y = uses[i + 1];
      const bool same = x.forward == y.forward;
      if (link_count[x.face] < 3) links[x.face][link_count[x.face]++] = {y.face, same};
      if (link_count[y.face] < 3) links[y.face][link_count[y.face]++] = {x.face, same};
      manifold_pairs.emplace_back(static_cast<int>(i), static_cast<int>(i + 1));
    } else if (j - i > 2) {
      ++report.nonmanifold_edges;
    }
    i = j;
  }

  // Propagation per component along a maximum spanning tree of the agreement
  // of neighbours: flip[g] = flip[f] xor same(f, g), taking first the edges
  // across which the two faces, once made consistent, are closest to
  // parallel. An edge that closes an odd cycle (a fold of greedy projection
  // laid over its neighbour) then stays off the tree where it agrees least,
  // instead of wherever a breadth-first order happens to meet it; breadth
  // first could carry a fold's turn across a third of a noisy scan.
  // Agreement of a link: c = +-n_f . n_g (minus when both faces run the edge
  // the same way), zero-area faces giving 0. Prim's algorithm with the weight
  // 1 - c in [0, 2] rounded down to kAgreementBuckets levels: a bucket queue,
  // first in first out within a level (a heap cost three times as much on
  // a 400,000-face scan, for a tree that differs only among near-equal edges).
  constexpr int kAgreementBuckets = 64;
  const std::vector<Vec3> unit_normals = face_normals(positions, triangles);
  auto bucket_of = [&](int f, const Link& link) {
    const double c = unit_normals[static_cast<std::size_t>(f)].dot(unit_normals[static_cast<std::size_t>(link.face)]);
    double weight = 1.0 - (link.same ? -c : c);
    if (std::isnan(weight)) weight = 1.0;  // non-finite corners: as a zero-area face
    return std::clamp(static_cast<int>(weight * (kAgreementBuckets / 2)), 0, kAgreementBuckets - 1);
  };
  struct Offer {
    int face;
    int from;
    bool same;
  };
  std::vector<std::vector<Offer>> buckets(kAgreementBuckets);
  std::vector<std::size_t> bucket_head(kAgreementBuckets, 0);
  std::vector<std::int8_t> flip(face_count, -1);
  std::vector<int> component(face_count, -1);
  std::vector<double> agreement;  // per component: area-weighted face normal . point normals
  for (std::size_t seed = 0; seed < face_count; ++seed) {
    if (flip[seed] >= 0) continue;
    const int id = static_cast<int>(report.components++);
    flip[seed] = 0;
    component[seed] = id;
    int f = static_cast<int>(seed);
    int lowest = 0;  // no bucket below holds an offer
    while (true) {
      for (int l = 0; l < link_count[f]; ++l) {
        const Link& link = links[f][l];
        if (flip[link.face] >= 0) continue;
        const int b = bucket_of(f, link);
        buckets[static_cast<std::size_t>(b)].push_back({link.face, f, link.same});
        lowest = std::min(lowest, b);
      }
      // The next face: the first offer of the lowest bucket still unplaced.
      int next = -1;
      while (lowest < kAgreementBuckets && next < 0) {
        std::vector<Offer>& bucket = buckets[static_cast<std::size_t>(lowest)];
        std::size_t& head = bucket_head[static_cast<std::size_t>(lowest)];
        while (head < bucket.size() && flip[bucket[head].face] >= 0) ++head;
        if (head == bucket.size()) {
          bucket.clear();
          head = 0;
          ++lowest;
          continue;
        }
        const Offer& offer = bucket[head++];
        flip[offer.face] = static_cast<std::int8_t>(flip[offer.from] ^ (offer.same ? 1 : 0));
        component[offer.face] = id;
        next = offer.face;
      }
      if (next < 0) break;
      f = next;
    }
  }

  // Global sign per component: agree with the oriented point normals, or,
  // without them, keep the orderings most of the component's faces had.
  if (!normals) {
    std::vector<std::size_t> flipped(report.components, 0), size(report.components, 0);
    for (std::size_t f = 0; f < face_count; ++f) flipped[component[f]] += flip[f], ++size[component[f]];
    for (std::size_t f = 0; f < face_count; ++f)
      if (2 * flipped[component[f]] > size[component[f]]) flip[f] ^= 1;
  } else if (normals->size() == positions.size()) {
    agreement.assign(report.components, 0.0);
    for (std::size_t f = 0; f < face_count; ++f) {
      const Triangle& t = triangles[f];
      const Vec3 area = triangle_area_vector(positions[t[0]], positions[t[1]], positions[t[2]]);
      const Vec3 vertex_normals = (*normals)[t[0]] + (*normals)[t[1]] + (*normals)[t[2]];
      const double dot = area.dot(vertex_normals);
      if (std::isfinite(dot)) agreement[component[f]] += flip[f] ? -dot : dot;
    }
    for (std::size_t f = 0; f < face_count; ++f)
      if (agreement[component[f]] < 0.0) flip[f] ^= 1;
  }

  for (std::size_t f = 0; f < face_count; ++f)
    if (flip[f]) {
      std::swap(triangles[f][1], triangles[f][2]);
      ++report.faces_flipped;
    }
  if (component_of_face) *component_of_face = std::move(component);
  // A manifold edge still used twice in the same direction closes an
  // odd cycle (a Moebius-like strip): no flip can fix it.
  for (const auto& [i, j] : manifold_pairs) {
    const bool forward_i = uses[i].forward != static_cast<bool>(flip[uses[i].face]);
    const bool forward_j = uses[j].forward != static_cast<bool>(flip[uses[j].face]);
    if (forward_i == forward_j) ++report.conflicts;
  }
  return report;
}

std::size_t repair_soup_orderings(TriangleSoup& soup) {
  const long long n = static_cast<long long>(soup.positions.size());
  for (const Triangle& t : soup.triangles)
    for (int v : t)
      if (v < 0 || v >= n) return 0;
  return repair_triangle_orientation(soup.positions, soup.triangles).faces_flipped;
}

std::size_t make_orderings_consistent(TriangleSoup& soup) { return orderings_agree(soup) ? 0 : repair_soup_orderings(soup); }

}  // namespace gmnf
