#include "gmnf/filter/auto_parameters.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "denoise_common.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"

namespace gmnf {
namespace {

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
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
  out.mean_edge_length = mean_edge_length(positions, triangles);
  const MeshAdjacency adjacency = mesh_adjacency(triangles, positions.size());
  const CsrLists rings = vertex_neighbors(triangles, adjacency);
  const std::vector<Vec3> normal = vertex_normals(positions, triangles);  // area-weighted, unit
  std::vector<double> distances;
  std::size_t boundary = 0, used = 0;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    if (rings.count(v) == 0) continue;
    ++used;
    if (adjacency.boundary_vertex[v]) {
      ++boundary;
      continue;
    }
    if (normal[v].squaredNorm() == 0.0) continue;
    Vec3 centroid = Vec3::Zero();
    for (const int* w = rings.begin(v); w != rings.end(v); ++w) centroid += positions[static_cast<std::size_t>(*w)];
    centroid /= static_cast<double>(rings.count(v));
    distances.push_back(std::abs(normal[v].dot(positions[v] - centroid)));
  }
  if (!distances.empty() && out.mean_edge_length > 0.0) {
    auto middle = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2);
    std::nth_element(distances.begin(), middle, distances.end());
    out.noise_estimate = 1.4826 * *middle / out.mean_edge_length;
  }
  out.boundary_vertex_fraction = used > 0 ? static_cast<double>(boundary) / static_cast<double>(used) : 0.0;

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
