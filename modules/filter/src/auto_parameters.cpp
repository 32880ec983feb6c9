#include "gmnf/filter/auto_parameters.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "denoise_common.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"

namespace gmnf {
namespace {

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

struct MeshEvidence {
  double mean_edge_length = 0.0;
  double noise_estimate = 0.0;  // in mean edge lengths
  double boundary_vertex_fraction = 0.0;
};

// The evidence auto reports, in one pass over each vertex's faces (no edge
// table, no sort of the whole mesh): per vertex, its neighbours from its
// faces with how often each occurs. An edge at the vertex is interior when
// exactly two of its faces hold it, so a vertex is on the boundary when some
// neighbour occurs other than twice (an open fan, a fold-over edge). The
// residual of an interior vertex is its distance from its neighbours'
// centroid along its area-weighted normal (the faces' area vectors summed in
// face order); the noise estimate is their median / 0.6745 (= 1.4826 x the
// median absolute value), in mean edge lengths, each undirected edge counted
// once (from its lower vertex; the sum grouped by vertex, so it agrees with
// mean_edge_length() to round-off). Faces with a repeated corner have no edges
// or area to measure and are left out.
MeshEvidence mesh_evidence(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles) {
  const std::size_t n = positions.size();
  auto degenerate = [](const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; };
  const CsrLists faces_of = vertex_face_lists(triangles, n);
  std::vector<double> residual(n, -1.0), edge_sum(n, 0.0);  // residual -1: none (boundary, unused, no normal)
  std::vector<int> edge_count(n, 0);
  std::vector<std::uint8_t> used(n, 0), boundary(n, 0);
  const long long count = static_cast<long long>(n);
#pragma omp parallel
  {
    std::vector<int> around;
#pragma omp for schedule(dynamic, 1024)
    for (long long i = 0; i < count; ++i) {
      const std::size_t v = static_cast<std::size_t>(i);
      around.clear();
      Vec3 normal = Vec3::Zero();
      for (const int* f = faces_of.begin(v); f != faces_of.end(v); ++f) {
        const Triangle& t = triangles[static_cast<std::size_t>(*f)];
        if (degenerate(t)) continue;
        normal += triangle_area_vector(positions[t[0]], positions[t[1]], positions[t[2]]);
        for (int u : t)
          if (u != static_cast<int>(v)) around.push_back(u);
      }
      if (around.empty()) continue;  // no face with three corners: unused
      used[v] = 1;
      std::sort(around.begin(), around.end());
      Vec3 centroid = Vec3::Zero();
      std::size_t distinct = 0;
      bool open = false;
      for (std::size_t a = 0; a < around.size();) {
        std::size_t b = a + 1;
        while (b < around.size() && around[b] == around[a]) ++b;
        const std::size_t u = static_cast<std::size_t>(around[a]);
        open = open || b - a != 2;
        centroid += positions[u];
        ++distinct;
        if (u > v) {
          edge_sum[v] += (positions[v] - positions[u]).norm();
          ++edge_count[v];
        }
        a = b;
      }
      boundary[v] = open;
      const double length = normal.norm();
      if (open || !(length > 0.0)) continue;
      centroid /= static_cast<double>(distinct);
      residual[v] = std::abs((normal / length).dot(positions[v] - centroid));
    }
  }
  MeshEvidence e;
  double length_sum = 0.0;
  long long edges = 0;
  std::size_t used_count = 0, boundary_count = 0;
  std::vector<double> distances;
  distances.reserve(n);
  for (std::size_t v = 0; v < n; ++v) {
    length_sum += edge_sum[v];
    edges += edge_count[v];
    used_count += used[v];
    boundary_count += boundary[v];
    if (residual[v] >= 0.0) distances.push_back(residual[v]);
  }
  if (edges > 0) e.mean_edge_length = length_sum / static_cast<double>(edges);
  if (!distances.empty() && e.mean_edge_length > 0.0) {
    auto middle = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2);
    std::nth_element(distances.begin(), middle, distances.end());
    e.noise_estimate = 1.4826 * *middle / e.mean_edge_length;
  }
  e.boundary_vertex_fraction =
      used_count > 0 ? static_cast<double>(boundary_count) / static_cast<double>(used_count) : 0.0;
  return e;
}

}  // namespace

AutoParameters choose_parameters(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                 const GuidedFilterParams& base, const AutoRules& rules) {
  try {
    detail::check_mesh(positions, triangles);  // faces, finite coordinates, indices in range
  } catch (const Error& e) {
    throw Error("auto parameters: " + e.reason(), "", e.element());
  }
  AutoParameters out;
  const MeshEvidence evidence = mesh_evidence(positions, triangles);
  out.mean_edge_length = evidence.mean_edge_length;
  out.noise_estimate = evidence.noise_estimate;
  out.boundary_vertex_fraction = evidence.boundary_vertex_fraction;

  GuidedFilterParams& p = out.params;
  p = base;
  p.scheme = Scheme::Local;
  p.normal_iterations = rules.max_normal_iterations;
  p.stop_when_residual_white = true;
  p.residual_white_threshold = rules.white_threshold;
  p.residual_white_value_threshold = rules.white_value_threshold;
  p.sigma_r = rules.sigma_r;
  p.vertex_update = VertexUpdate::FlipSafe;
  out.reason = "normal iterations: until the residual is white (correlation between edge neighbours >= " +
               number_text(rules.white_threshold) + " by sign and >= " + number_text(rules.white_value_threshold) +
               " by value), at most " + std::to_string(rules.max_normal_iterations) +
               "; sigma_r " + number_text(rules.sigma_r) + "; flip-safe vertex update; other parameters as given";
  return out;
}

}  // namespace gmnf
