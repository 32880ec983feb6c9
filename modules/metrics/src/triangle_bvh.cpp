#include "gmnf/metrics/triangle_bvh.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Geometry>  // cross()

#include "gmnf/metrics/closest_point.hpp"

namespace gmnf {
namespace {

constexpr int kLeafSize = 4;
constexpr int kStackSize = 128;  // depth of a median-split tree over 2^31 triangles is < 32
constexpr int kParallelRange = 50000;  // ranges at least this long are built as separate OpenMP tasks

/// Nodes of the subtree over `count` triangles: fixed by the count alone
/// (median splits), which lets subtrees be built in parallel at known places.
int subtree_nodes(int count) { return count <= kLeafSize ? 1 : 1 + subtree_nodes(count / 2) + subtree_nodes(count - count / 2); }

}  // namespace

/// Depth-first layout: a node's left child follows it, its right child
/// follows the left subtree. Boxes are merged bottom-up.
struct TriangleBVH::Builder {
  /// A triangle being sorted: its box centre and its index (contiguous, so that splits stream through memory).
  struct Item {
    double centre[3];
    int face;
  };
  std::vector<Node>& nodes;
  std::vector<Item>& items;
  const std::vector<Vec3>& positions;
  const std::vector<Triangle>& triangles;

  void build(int node, int begin, int end) {
    Node& n = nodes[node];
    if (end - begin <= kLeafSize) {
      Vec3 box_lo = positions[triangles[items[begin].face][0]], box_hi = box_lo;
      for (int i = begin; i < end; ++i)
        for (int corner : triangles[items[i].face]) {
          box_lo = box_lo.cwiseMin(positions[corner]);
          box_hi = box_hi.cwiseMax(positions[corner]);
        }
      for (int k = 0; k < 3; ++k) n.lo[k] = box_lo[k], n.hi[k] = box_hi[k];
      n.first = begin;
      n.count = end - begin;
      return;
    }
    // Median split along the widest extent of the centroids: balanced, so the depth stays log2(n).
    double c_lo[3], c_hi[3];
    for (int k = 0; k < 3; ++k) c_lo[k] = c_hi[k] = items[begin].centre[k];
    for (int i = begin + 1; i < end; ++i)
      for (int k = 0; k < 3; ++k) {
        c_lo[k] = std::min(c_lo[k], items[i].centre[k]);
        c_hi[k] = std::max(c_hi[k], items[i].centre[k]);
      }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (c_hi[k] - c_lo[k] > c_hi[axis] - c_lo[axis]) axis = k;
    const int mid = begin + (end - begin) / 2;
    std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                     [axis](const Item& x, const Item& y) {
                       return x.centre[axis] < y.centre[axis] || (x.centre[axis] == y.centre[axis] && x.face < y.face);
                     });
    const int left = node + 1, right = node + 1 + subtree_nodes(mid - begin);
    if (end - begin >= kParallelRange) {
#pragma omp task default(shared)
      build(left, begin, mid);
#pragma omp task default(shared)
      build(right, mid, end);
#pragma omp taskwait
    } else {
      build(left, begin, mid);
      build(right, mid, end);
    }
    Node& m = nodes[node];
    for (int k = 0; k < 3; ++k) {
      m.lo[k] = std::min(nodes[left].lo[k], nodes[right].lo[k]);
      m.hi[k] = std::max(nodes[left].hi[k], nodes[right].hi[k]);
    }
    m.first = right;
    m.count = 0;
  }
};

TriangleBVH::TriangleBVH(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles) {
  const int n = static_cast<int>(triangles.size());
  if (n == 0) return;
  std::vector<Builder::Item> items(n);
  for (int f = 0; f < n; ++f) {
    const Vec3& a = positions[triangles[f][0]];
    const Vec3& b = positions[triangles[f][1]];
    const Vec3& c = positions[triangles[f][2]];
    const Vec3 centre = 0.5 * (a.cwiseMin(b).cwiseMin(c) + a.cwiseMax(b).cwiseMax(c));
    for (int k = 0; k < 3; ++k) items[f].centre[k] = centre[k];
    items[f].face = f;
  }
  nodes_.resize(subtree_nodes(n));
  Builder builder{nodes_, items, positions, triangles};
#pragma omp parallel if (n >= kParallelRange)
#pragma omp single
  builder.build(0, 0, n);
  face_of_.resize(n);
  for (int slot = 0; slot < n; ++slot) face_of_[slot] = items[slot].face;
  corners_.resize(9 * static_cast<std::size_t>(n));
  for (int slot = 0; slot < n; ++slot)
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) corners_[9 * slot + 3 * k + d] = positions[triangles[face_of_[slot]][k]][d];
}

namespace {

inline double box_squared_distance(const double* lo, const double* hi, const Vec3& q) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double d = std::max(std::max(lo[k] - q[k], 0.0), q[k] - hi[k]);
    sum += d * d;
  }
  return sum;
}

}  // namespace

ClosestHit TriangleBVH::closest(const Vec3& query, double max_squared_distance) const {
  ClosestHit best;
  best.squared_distance = max_squared_distance;
  if (nodes_.empty()) return best;
  struct Entry {
    int node;
    double distance;
  };
  Entry stack[kStackSize];
  int top = 0;
  stack[top++] = {0, box_squared_distance(nodes_[0].lo, nodes_[0].hi, query)};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.distance > best.squared_distance) continue;  // a box is never farther than what it holds
    const Node& node = nodes_[e.node];
    if (node.count > 0) {
      for (int slot = node.first; slot < node.first + node.count; ++slot) {
        const double* t = &corners_[9 * static_cast<std::size_t>(slot)];
        const Vec3 a(t[0], t[1], t[2]), b(t[3], t[4], t[5]), c(t[6], t[7], t[8]);
        const Vec3 p = closest_point_on_triangle(query, a, b, c);
        const double d = (p - query).squaredNorm();
        if (d < best.squared_distance || (best.face < 0 && d <= best.squared_distance)) {
          best.squared_distance = d;
          best.point = p;
          best.face = face_of_[slot];
        }
      }
      continue;
    }
    const int left = e.node + 1, right = node.first;
    const double dl = box_squared_distance(nodes_[left].lo, nodes_[left].hi, query);
    const double dr = box_squared_distance(nodes_[right].lo, nodes_[right].hi, query);
    // Nearer child on top of the stack, so that the bound shrinks early.
    if (dl <= dr) {
      if (dr <= best.squared_distance) stack[top++] = {right, dr};
      if (dl <= best.squared_distance) stack[top++] = {left, dl};
    } else {
      if (dl <= best.squared_distance) stack[top++] = {left, dl};
      if (dr <= best.squared_distance) stack[top++] = {right, dr};
    }
  }
  return best;
}

/// Visits every triangle the ray (origin + t direction, t in (t_min, limit))
/// meets; `on_hit(t, face)` returns the new limit (the current one to keep all hits).
template <typename OnHit>
void TriangleBVH::trace(const Vec3& origin, const Vec3& direction, double t_min, double t_max,
                        OnHit&& on_hit) const {
  if (nodes_.empty()) return;
  const Vec3 inverse(1.0 / direction.x(), 1.0 / direction.y(), 1.0 / direction.z());
  auto enters = [&](const Node& node, double limit) {
    double t0 = t_min, t1 = limit;
    for (int k = 0; k < 3; ++k) {
      double a = (node.lo[k] - origin[k]) * inverse[k];
      double b = (node.hi[k] - origin[k]) * inverse[k];
      if (std::isnan(a) || std::isnan(b)) {  // direction 0 on this axis and origin on a slab plane
        if (origin[k] < node.lo[k] || origin[k] > node.hi[k]) return false;
        continue;
      }
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      if (t0 > t1) return false;
    }
    return true;
  };
  int stack[kStackSize];
  int top = 0;
  stack[top++] = 0;
  double limit = t_max;
  while (top > 0) {
    const int index = stack[--top];
    const Node& node = nodes_[index];
    if (!enters(node, limit)) continue;
    if (node.count == 0) {
      stack[top++] = node.first;
      stack[top++] = index + 1;
      continue;
    }
    for (int slot = node.first; slot < node.first + node.count; ++slot) {
      const double* t = &corners_[9 * static_cast<std::size_t>(slot)];
      const Vec3 a(t[0], t[1], t[2]), b(t[3], t[4], t[5]), c(t[6], t[7], t[8]);
      const Vec3 e1 = b - a, e2 = c - a;
      const Vec3 h = direction.cross(e2);
      const double det = e1.dot(h);
      if (det == 0.0) continue;  // parallel, or a degenerate triangle
      const double inv_det = 1.0 / det;
      const Vec3 s = origin - a;
      const double u = s.dot(h) * inv_det;
      if (u < 0.0 || u > 1.0) continue;
      const Vec3 q = s.cross(e1);
      const double v = direction.dot(q) * inv_det;
      if (v < 0.0 || u + v > 1.0) continue;
      const double distance = e2.dot(q) * inv_det;
      if (distance > t_min && distance < limit) limit = on_hit(distance, face_of_[slot], limit);
    }
  }
}

RayHit TriangleBVH::first_hit(const Vec3& origin, const Vec3& direction, double t_min, double t_max) const {
  RayHit hit;
  trace(origin, direction, t_min, t_max, [&](double t, int face, double) {
    hit.t = t;
    hit.face = face;
    return t;
  });
  return hit;
}

std::size_t TriangleBVH::count_hits(const Vec3& origin, const Vec3& direction, double t_min, double t_max) const {
  std::size_t hits = 0;
  trace(origin, direction, t_min, t_max, [&](double, int, double limit) {
    ++hits;
    return limit;
  });
  return hits;
}

}  // namespace gmnf
