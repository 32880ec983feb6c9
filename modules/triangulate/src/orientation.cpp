// Normal orientation (viewpoint, MST propagation) and boundary loops (the
// triangle orientation repair is gmnf/core/orientation_repair.hpp).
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
