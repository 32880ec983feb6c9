#include "gmnf/noise/noise.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"
#include "gmnf/noise/random.hpp"

namespace gmnf {
namespace {

// NoiseParams::spread: each offset replaced by the mean of itself and its
// edge neighbours' mean, `passes` times, then all scaled back to their
// former root mean square.
void spread_offsets(std::vector<Vec3>& offsets, const std::vector<Triangle>& triangles, int passes) {
  auto square_sum = [&] {
    double total = 0.0;
    for (const Vec3& d : offsets) total += d.squaredNorm();
    return total;
  };
  const double before = square_sum();
  average_with_neighbors(offsets, vertex_neighbors(triangles, vertex_face_lists(triangles, offsets.size())), passes);
  const double after = square_sum();
  if (after > 0.0)
    for (Vec3& d : offsets) d *= std::sqrt(before / after);
}

}  // namespace

NoiseReport add_noise(TriangleSoup& soup, const NoiseParams& params) {
  if (!(params.level >= 0.0) || !std::isfinite(params.level))
    throw Error("noise level must be a finite number >= 0, got " + std::to_string(params.level), {}, "level");
  if (!(params.fraction >= 0.0 && params.fraction <= 1.0))
    throw Error("impulsive fraction must be in [0, 1], got " + std::to_string(params.fraction), {}, "fraction");
  if (params.spread < 0) throw Error("spread must be >= 0, got " + std::to_string(params.spread), {}, "spread");
  if (soup.triangles.empty()) throw Error("the mesh has no edges: noise is scaled by the mean edge length", {}, "mesh");
  const int n = static_cast<int>(soup.positions.size());
  for (std::size_t f = 0; f < soup.triangles.size(); ++f)
    for (int i : soup.triangles[f])
      if (i < 0 || i >= n) throw Error("vertex index out of range", {}, "face " + std::to_string(f));

  NoiseReport report;
  report.mean_edge_length = mean_edge_length(soup.positions, soup.triangles);
  if (!(report.mean_edge_length > 0.0))
    throw Error("the mesh's mean edge length is zero: noise is scaled by it", {}, "mesh");
  report.sigma = params.level * report.mean_edge_length;

  // Which vertices move, in increasing order: all, or a partial Fisher-Yates
  // shuffle (each subset of the requested size equally likely, no repeats).
  std::vector<int> moving(soup.positions.size());
  std::iota(moving.begin(), moving.end(), 0);
  if (params.kind == NoiseKind::Impulsive) {
    const auto count = static_cast<std::size_t>(std::llround(params.fraction * static_cast<double>(moving.size())));
    RandomStream pick(params.seed ^ 0x9E3779B97F4A7C15ull);  // its own stream: the choice does not shift the offsets
    for (std::size_t i = 0; i < count; ++i) std::swap(moving[i], moving[i + pick.below(moving.size() - i)]);
    moving.resize(count);
    std::sort(moving.begin(), moving.end());
  }

  // Directions from the unmoved mesh, so that the order of moves does not matter.
  std::vector<Vec3> normals;
  if (params.direction == NoiseDirection::Normal) normals = vertex_normals(soup.positions, soup.triangles);
  RandomStream random(params.seed);
  std::vector<Vec3> offsets(soup.positions.size(), Vec3::Zero());
  for (int v : moving) {
    const Vec3 direction = params.direction == NoiseDirection::Normal ? normals[v] : random.unit_vector();
    const double offset = report.sigma * random.normal();
    if (direction.squaredNorm() == 0.0) continue;
    offsets[static_cast<std::size_t>(v)] = offset * direction;
  }
  if (params.spread > 0) spread_offsets(offsets, soup.triangles, params.spread);
  double sum = 0.0;
  for (std::size_t v = 0; v < offsets.size(); ++v) {
    const double length = offsets[v].norm();
    if (length == 0.0) continue;
    soup.positions[v] += offsets[v];
    ++report.vertices_moved;
    sum += length;
    report.max_displacement = std::max(report.max_displacement, length);
  }
  if (report.vertices_moved) report.mean_displacement = sum / static_cast<double>(report.vertices_moved);
  return report;
}

}  // namespace gmnf
