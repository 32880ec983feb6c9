#pragma once
// A slow, plainly written reference of guided mesh normal filtering (Zhang,
// Deng, Zhang, Bouaziz, Liu 2015, Algorithm 1, local scheme) for the tests.
// It shares nothing with modules/filter or modules/neighbors beyond the mesh
// types: neighbourhoods by brute force over all faces (O(F^2)), the guidance
// of Eq. 7-11 and Algorithm 2 straight from the definitions, Eq. 4 and Eq. 6
// one face and one vertex at a time. The conventions are the project's (see
// gmnf/filter/guided_filter.hpp): the radius is radius_scale x the mean
// distance between centroids of edge-adjacent faces of the input, sigma_s is
// sigma_s_scale x that distance of the current mesh, N_i is built once, and
// zero-area faces weigh nothing in Eq. 4 and take no part in the guidance.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "gmnf/core/mesh.hpp"

namespace gmnf::test::reference {

enum class Neighbours { Geometric, Topological };
enum class RangeInput { Patch, Self, None };

struct Params {
  int normal_iterations = 20;
  int vertex_iterations = 10;
  double sigma_r = 0.35;
  double sigma_s_scale = 1.0;
  double radius_scale = 2.0;
  Neighbours neighbours = Neighbours::Geometric;
  RangeInput range = RangeInput::Patch;
  bool fix_boundary = false;
};

struct FaceGeometry {
  std::vector<Vec3> normal;  // unit, or zero for a zero-area face
  std::vector<double> area;
  std::vector<Vec3> centroid;
};

inline FaceGeometry face_geometry_of(const std::vector<Vec3>& p, const std::vector<Triangle>& faces) {
  FaceGeometry g;
  for (const Triangle& t : faces) {
    const Vec3 cross = (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]);
    const double length = cross.norm();
    g.normal.push_back(length > 0.0 ? Vec3(cross / length) : Vec3::Zero());
    g.area.push_back(0.5 * length);
    g.centroid.push_back((p[t[0]] + p[t[1]] + p[t[2]]) / 3.0);
  }
  return g;
}

/// The topology Algorithm 1 keeps fixed.
struct Topology {
  std::vector<std::vector<int>> closed_ring;   // faces sharing a vertex with f, f included (the patch P_f)
  std::vector<std::array<int, 2>> edge_pairs;  // faces sharing an edge that has exactly these two faces
  std::vector<std::vector<int>> vertex_faces;  // F_v of Eq. 6
  std::vector<bool> boundary;                  // on an edge without exactly two faces
};

inline Topology topology_of(std::size_t vertex_count, const std::vector<Triangle>& faces) {
  Topology t;
  t.vertex_faces.resize(vertex_count);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int v : faces[f]) t.vertex_faces[static_cast<std::size_t>(v)].push_back(static_cast<int>(f));
  for (std::size_t f = 0; f < faces.size(); ++f) {
    std::vector<int> ring;
    for (int v : faces[f])
      for (int g : t.vertex_faces[static_cast<std::size_t>(v)]) ring.push_back(g);
    std::sort(ring.begin(), ring.end());
    ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
    t.closed_ring.push_back(ring);
  }
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % 3];
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(f));
    }
  t.boundary.assign(vertex_count, false);
  for (const auto& [edge, list] : edge_faces) {
    if (list.size() == 2 && list[0] != list[1]) {
      t.edge_pairs.push_back({std::min(list[0], list[1]), std::max(list[0], list[1])});
    } else {
      t.boundary[static_cast<std::size_t>(edge.first)] = true;
      t.boundary[static_cast<std::size_t>(edge.second)] = true;
    }
  }
  return t;
}

inline double mean_adjacent_distance(const Topology& t, const std::vector<Vec3>& centroid) {
  double sum = 0.0;
  for (const auto& e : t.edge_pairs) sum += (centroid[e[0]] - centroid[e[1]]).norm();
  return sum / static_cast<double>(t.edge_pairs.size());
}

/// N_i: every face whose centroid is within `radius` of c_i, kept when a
/// chain of such faces, each sharing a vertex with the next, leads to f_i.
inline std::vector<std::vector<int>> geometric_neighbourhoods(const Topology& t, const std::vector<Vec3>& centroid,
                                                              double radius) {
  const std::size_t n = centroid.size();
  std::vector<std::vector<int>> result(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<char> inside(n, 0), reached(n, 0);
    for (std::size_t j = 0; j < n; ++j) inside[j] = (centroid[j] - centroid[i]).norm() <= radius;
    std::vector<int> queue{static_cast<int>(i)};
    reached[i] = 1;
    for (std::size_t head = 0; head < queue.size(); ++head)
      for (int g : t.closed_ring[static_cast<std::size_t>(queue[head])])
        if (inside[g] && !reached[g]) {
          reached[g] = 1;
          queue.push_back(g);
        }
    std::sort(queue.begin(), queue.end());
    result[i] = queue;
  }
  return result;
}

/// Guidance normals g_i (Sec. 3): for each patch P_k (f_k and the faces
/// sharing a vertex with it), Phi(P) = max |n_a - n_b| over its faces (Eq. 8),
/// R(P) = max phi(e) / (eps + sum phi(e)) over its interior edges with
/// phi(e) = |n_e1 - n_e2| (Eq. 9, 11), H = Phi R (Eq. 10); each face takes the
/// area-weighted mean normal of the patch of least H among those containing
/// it (Algorithm 2; Eq. 7). Zero-area faces and their edges are left out.
inline std::vector<Vec3> patch_guidance(const Topology& t, const FaceGeometry& g) {
  const std::size_t n = g.normal.size();
  auto valid = [&](int f) { return g.area[f] > 0.0 && g.normal[f].squaredNorm() > 0.0; };
  std::vector<double> h(n);
  std::vector<Vec3> mean(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::vector<int>& patch = t.closed_ring[k];
    auto member = [&](int f) { return std::binary_search(patch.begin(), patch.end(), f); };
    double phi_patch = 0.0;
    Vec3 sum = Vec3::Zero();
    for (int a : patch) {
      if (!valid(a)) continue;
      sum += g.area[a] * g.normal[a];
      for (int b : patch)
        if (valid(b)) phi_patch = std::max(phi_patch, (g.normal[a] - g.normal[b]).norm());
    }
    double largest = 0.0, total = 0.0;
    for (const auto& e : t.edge_pairs) {
      if (!member(e[0]) || !member(e[1]) || !valid(e[0]) || !valid(e[1])) continue;
      const double phi = (g.normal[e[0]] - g.normal[e[1]]).norm();
      largest = std::max(largest, phi);
      total += phi;
    }
    h[k] = phi_patch * largest / (1e-9 + total);
    mean[k] = sum.norm() > 0.0 ? Vec3(sum.normalized()) : Vec3::Zero();
  }
  std::vector<Vec3> guidance(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t best = i;
    for (int k : t.closed_ring[i])
      if (h[k] < h[best]) best = static_cast<std::size_t>(k);
    guidance[i] = mean[best];
  }
  return guidance;
}

/// Algorithm 1: k_iter times guidance, Eq. 4, and v_iter steps of Eq. 6.
inline std::vector<Vec3> guided_filter(const TriangleSoup& mesh, const Params& p) {
  std::vector<Vec3> x = mesh.positions;
  const std::vector<Triangle>& faces = mesh.triangles;
  const std::size_t n = faces.size();
  const Topology t = topology_of(x.size(), faces);
  const FaceGeometry input = face_geometry_of(x, faces);
  const std::vector<std::vector<int>> neighbourhood =
      p.neighbours == Neighbours::Geometric
          ? geometric_neighbourhoods(t, input.centroid, p.radius_scale * mean_adjacent_distance(t, input.centroid))
          : t.closed_ring;  // Eq. 5
  for (int iteration = 0; iteration < p.normal_iterations; ++iteration) {
    const FaceGeometry g = face_geometry_of(x, faces);
    const double sigma_s = p.sigma_s_scale * mean_adjacent_distance(t, g.centroid);
    std::vector<Vec3> range(n, Vec3::Zero());
    if (p.range == RangeInput::Patch) range = patch_guidance(t, g);
    if (p.range == RangeInput::Self) range = g.normal;
    // Eq. 4 with the Gaussians of Eq. 2 (no range kernel when RangeInput::None).
    std::vector<Vec3> filtered(n);
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 sum = Vec3::Zero();
      for (int j : neighbourhood[i]) {
        const double spatial = std::exp(-(g.centroid[i] - g.centroid[j]).squaredNorm() / (2.0 * sigma_s * sigma_s));
        const double similar = p.range == RangeInput::None
                                   ? 1.0
                                   : std::exp(-(range[i] - range[j]).squaredNorm() / (2.0 * p.sigma_r * p.sigma_r));
        sum += g.area[j] * spatial * similar * g.normal[j];
      }
      filtered[i] = sum.norm() > 0.0 ? Vec3(sum.normalized()) : g.normal[i];
    }
    // Eq. 6, all vertices at once: v <- v + 1/|F_v| sum_j n_j (n_j . (c_j - v)).
    for (int step = 0; step < p.vertex_iterations; ++step) {
      std::vector<Vec3> next = x;
      for (std::size_t v = 0; v < x.size(); ++v) {
        const std::vector<int>& around = t.vertex_faces[v];
        if (around.empty() || (p.fix_boundary && t.boundary[v])) continue;
        Vec3 move = Vec3::Zero();
        for (int f : around) {
          const Triangle& tri = faces[static_cast<std::size_t>(f)];
          const Vec3 c = (x[tri[0]] + x[tri[1]] + x[tri[2]]) / 3.0;
          move += filtered[f] * filtered[f].dot(c - x[v]);
        }
        next[v] = x[v] + move / static_cast<double>(around.size());
      }
      x = next;
    }
  }
  return x;
}

}  // namespace gmnf::test::reference
