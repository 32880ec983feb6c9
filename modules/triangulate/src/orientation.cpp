// Normal orientation (viewpoint, MST propagation) and triangle orientation repair.
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <numeric>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/neighbors/point_index.hpp"
#include "gmnf/triangulate/triangulate.hpp"

namespace gmnf {
namespace {

/// A centroid vote decides only when the mean of n . (p - c) / |p - c| is at
/// least this far from 0 (a flat patch gives about 0 and keeps its sign).
constexpr double kDecisiveCentroidVote = 0.05;

/// The vertices waiting to join Prim's tree, each once, keyed by (weight,
/// from, vertex) in lexicographic order: a binary heap with positions.
class PrimHeap {
 public:
  explicit PrimHeap(std::size_t n) : position_(n, kNever), weight_(n), from_(n) {}
  bool empty() const { return heap_.empty(); }
  int from(int v) const { return from_[static_cast<std::size_t>(v)]; }
  /// Keys v with (weight, from) if v is new or that key is smaller than its own.
  void offer(int v, double weight, int from) {
    const std::size_t vs = static_cast<std::size_t>(v);
    if (position_[vs] == kTaken) return;
    if (position_[vs] == kNever) {
      position_[vs] = static_cast<int>(heap_.size());
      heap_.push_back(v);
    } else if (!(weight < weight_[vs] || (weight == weight_[vs] && from < from_[vs]))) {
      return;
    }
    weight_[vs] = weight;
    from_[vs] = from;
    up(static_cast<std::size_t>(position_[vs]));
  }
  int pop_min() {
    const int top = heap_.front();
    position_[static_cast<std::size_t>(top)] = kTaken;
    const int last = heap_.back();
    heap_.pop_back();
    if (!heap_.empty()) {
      heap_.front() = last;
      position_[static_cast<std::size_t>(last)] = 0;
      down(0);
    }
    return top;
  }

 private:
  static constexpr int kNever = -1, kTaken = -2;  // not offered yet; popped (in the tree)
  bool less(int a, int b) const {
    const std::size_t as = static_cast<std::size_t>(a), bs = static_cast<std::size_t>(b);
    if (weight_[as] != weight_[bs]) return weight_[as] < weight_[bs];
    if (from_[as] != from_[bs]) return from_[as] < from_[bs];
    return a < b;
  }
  void place(std::size_t i, int v) {
    heap_[i] = v;
    position_[static_cast<std::size_t>(v)] = static_cast<int>(i);
  }
  void up(std::size_t i) {
    const int v = heap_[i];
    while (i > 0) {
      const std::size_t parent = (i - 1) / 2;
      if (!less(v, heap_[parent])) break;
      place(i, heap_[parent]);
      i = parent;
    }
    place(i, v);
  }
  void down(std::size_t i) {
    const int v = heap_[i];
    const std::size_t size = heap_.size();
    while (true) {
      std::size_t child = 2 * i + 1;
      if (child >= size) break;
      if (child + 1 < size && less(heap_[child + 1], heap_[child])) ++child;
      if (!less(heap_[child], v)) break;
      place(i, heap_[child]);
      i = child;
    }
    place(i, v);
  }
  std::vector<int> heap_;
  std::vector<int> position_;  // index in heap_, or kNever, or kTaken
  std::vector<double> weight_;
  std::vector<int> from_;
};

}  // namespace

void orient_normals_towards(const std::vector<Vec3>& points, const Vec3& viewpoint, std::vector<Vec3>& normals) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(points.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i)
    if (normals[i].dot(viewpoint - points[i]) < 0.0) normals[i] = -normals[i];
}

std::size_t orient_normals_by_propagation(const std::vector<Vec3>& points, std::vector<Vec3>& normals, int k,
                                          int threads, std::vector<int>* component_of_point) {
  if (normals.size() != points.size()) throw Error("orient_normals_by_propagation: one normal per point needed");
  if (k < 1) throw Error("orient_normals_by_propagation: k must be at least 1");
  const std::size_t n = points.size();
  if (n == 0) return 0;
  if (threads <= 0) threads = omp_get_max_threads();
  for (std::size_t i = 0; i < n; ++i)
    if (!points[i].allFinite() || !normals[i].allFinite())
      throw Error("orient_normals_by_propagation: point " + std::to_string(i) + " or its normal is not finite");

  // Riemannian graph (Hoppe et al. 1992, Sec. 3.3): the k nearest neighbours
  // of each point, made symmetric, stored as CSR.
  const PointIndex index(points);
  const int query_k = k + 1;  // the point itself comes back first
  std::vector<int> knn(n * static_cast<std::size_t>(k), -1);
#pragma omp parallel num_threads(threads)
  {
    std::vector<int> found;
    std::vector<double> squared;
#pragma omp for schedule(dynamic, 1024)
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
      index.nearest(points[i], query_k, found, squared);
      int stored = 0;
      for (int j : found)
        if (j != i && stored < k) knn[static_cast<std::size_t>(i) * k + stored++] = j;
    }
  }
  std::vector<std::size_t> offsets(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (int s = 0; s < k; ++s) {
      const int j = knn[i * k + s];
      if (j < 0) continue;
      ++offsets[i + 1];
      ++offsets[static_cast<std::size_t>(j) + 1];
    }
  for (std::size_t i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
  std::vector<int> adjacency(offsets[n]);
  std::vector<std::size_t> fill(offsets.begin(), offsets.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    for (int s = 0; s < k; ++s) {
      const int j = knn[i * k + s];
      if (j < 0) continue;
      adjacency[fill[i]++] = j;
      adjacency[fill[j]++] = static_cast<int>(i);
    }

  // Seeds: each graph component starts at its highest point, whose normal is
  // turned to +z (on a closed surface the topmost point's outward normal is +z).
  std::vector<int> by_height(n);
  std::iota(by_height.begin(), by_height.end(), 0);
  std::sort(by_height.begin(), by_height.end(), [&](int a, int b) {
    return points[a].z() != points[b].z() ? points[a].z() > points[b].z() : a < b;
  });

  // Prim's algorithm over weights 1 - |n_i . n_j| + |n_i . d| |n_j . d| (d the
  // unit offset p_j - p_i): the sign travels along the edges between nearly
  // parallel normals of the same surface first, where flipping is
  // unambiguous; an edge across a thin sheet, whose offset runs along both
  // normals, comes last.
  // Each vertex outside the tree waits in the heap once, keyed by its best
  // (weight, tree neighbour); the tree grows by the smallest (weight, from, to),
  // ties broken by the lower `from`, then the lower `to`.
  PrimHeap heap(n);
  std::vector<char> done(n, 0);
  std::size_t components = 0;
  if (component_of_point) component_of_point->assign(n, -1);
  for (int seed : by_height) {
    if (done[seed]) continue;
    ++components;
    if (normals[seed].z() < 0.0) normals[seed] = -normals[seed];
    heap.offer(seed, 0.0, seed);
    while (!heap.empty()) {
      const int to = heap.pop_min();
      const int from = heap.from(to);
      done[to] = 1;
      if (component_of_point) (*component_of_point)[to] = static_cast<int>(components - 1);
      if (normals[from].dot(normals[to]) < 0.0) normals[to] = -normals[to];
      for (std::size_t e = offsets[to]; e < offsets[to + 1]; ++e) {
        const int next = adjacency[e];
        if (done[next]) continue;
        const Vec3 d = (points[next] - points[to]).normalized();
        const double across = std::abs(normals[to].dot(d)) * std::abs(normals[next].dot(d));
        heap.offer(next, 1.0 - std::abs(normals[to].dot(normals[next])) + across, to);
      }
    }
  }
  return components;
}

std::size_t orient_point_components_outward(const std::vector<Vec3>& points, std::vector<Vec3>& normals,
                                            const std::vector<int>& component_of_point) {
  int count = 0;
  for (int c : component_of_point) count = std::max(count, c + 1);
  std::vector<Vec3> centroid(count, Vec3::Zero());
  std::vector<std::size_t> size(count, 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    centroid[component_of_point[i]] += points[i];
    ++size[component_of_point[i]];
  }
  for (int c = 0; c < count; ++c) centroid[c] /= static_cast<double>(size[c]);
  // Vote: sum of n_i . (p_i - centroid) / |p_i - centroid|. A near-zero vote
  // (a flat patch, seen from either side) keeps the propagation's seed sign.
  std::vector<double> vote(count, 0.0), weight(count, 0.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int c = component_of_point[i];
    const Vec3 away = points[i] - centroid[c];
    const double length = away.norm();
    if (!(length > 0.0)) continue;
    vote[c] += normals[i].dot(away) / length;
    weight[c] += 1.0;
  }
  std::size_t reversed = 0;
  std::vector<char> flip(count, 0);
  for (int c = 0; c < count; ++c)
    if (vote[c] < -kDecisiveCentroidVote * weight[c]) flip[c] = 1, ++reversed;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (flip[component_of_point[i]]) normals[i] = -normals[i];
  return reversed;
}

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
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });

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
    if (!(weight >= 0.0)) weight = 1.0;  // NaN from non-finite corners: as a zero-area face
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

  // Global sign per component: agree with the oriented point normals.
  if (normals && normals->size() == positions.size()) {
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

std::vector<std::vector<Mesh::HalfedgeHandle>> boundary_loops(const Mesh& mesh) {
  std::vector<std::vector<Mesh::HalfedgeHandle>> loops;
  std::vector<char> seen(mesh.n_halfedges(), 0);
  for (const auto start : mesh.halfedges()) {
    if (seen[start.idx()] || !mesh.is_boundary(start)) continue;
    std::vector<Mesh::HalfedgeHandle> loop;
    auto h = start;
    do {
      seen[h.idx()] = 1;
      loop.push_back(h);
      h = mesh.next_halfedge_handle(h);
    } while (h != start && !seen[h.idx()]);
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::size_t count_boundary_loops(const Mesh& mesh) { return boundary_loops(mesh).size(); }

}  // namespace gmnf
