#include "gmnf/filter/bilateral_mesh_denoise.hpp"

#include <algorithm>

#include "denoise_common.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"
#include "vertex_graph.hpp"

namespace gmnf {

void validate(const BilateralMeshParams& p) {
  detail::require_non_negative("iterations", p.iterations);
  detail::require_positive("sigma_c", p.sigma_c_scale);
  detail::require_positive("sigma_s", p.sigma_s_scale);
  detail::require_non_negative("threads", p.threads);
}

DenoiseReport bilateral_mesh_denoise(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                     const BilateralMeshParams& params) {
  validate(params);
  detail::DenoiseRun run(positions, triangles, params.threads);
  DenoiseReport& report = run.report;

  const MeshAdjacency adjacency = mesh_adjacency(triangles, positions.size());
  const CsrLists neighbors = vertex_neighbors(triangles, adjacency);
  report.length_unit = mean_edge_length(positions, triangles);
  if (!(report.length_unit > 0.0)) throw Error("the mesh has no edges of non-zero length");
  const double sigma_c = params.sigma_c_scale * report.length_unit;
  const double radius = 2.0 * sigma_c;
  const double spatial_factor = -0.5 / (sigma_c * sigma_c);
  const double tiny = 1e-12 * report.length_unit;
  const std::size_t n = positions.size();
  std::vector<Vec3> next(n);
  std::vector<detail::VertexBallScratch> scratch(static_cast<std::size_t>(omp_get_max_threads()));
  report.setup_seconds = run.elapsed();

  const long long vertex_count = static_cast<long long>(n);
  for (int iteration = 0; iteration < params.iterations; ++iteration) {
    const std::vector<Vec3> normals = vertex_normals(positions, triangles);
#pragma omp parallel for schedule(dynamic, 256)
    for (long long vl = 0; vl < vertex_count; ++vl) {
      const std::size_t v = static_cast<std::size_t>(vl);
      const Vec3& p = positions[v];
      if (normals[v].squaredNorm() == 0.0 || (params.fix_boundary && adjacency.boundary_vertex[v])) {
        next[v] = p;
        continue;
      }
      detail::VertexBallScratch& s = scratch[static_cast<std::size_t>(omp_get_thread_num())];
      detail::vertex_ball(positions, neighbors, v, radius, s);
      Vec3 normal = normals[v];
      if (params.smooth_normal) {  // the neighbourhood's W_c-weighted normal
        normal = Vec3::Zero();
        for (int q : s.ball)
          normal += std::exp(spatial_factor * (positions[static_cast<std::size_t>(q)] - p).squaredNorm()) *
                    normals[static_cast<std::size_t>(q)];
        if (normal.squaredNorm() == 0.0) {
          next[v] = p;
          continue;
        }
        normal.normalize();
      }
      // sigma_s adaptive: the standard deviation of the offsets (the paper, Sec. 3).
      double sum_h = 0.0, sum_hh = 0.0;
      for (std::size_t k = 1; k < s.ball.size(); ++k) {  // ball[0] is v itself
        const double h = normal.dot(positions[static_cast<std::size_t>(s.ball[k])] - p);
        sum_h += h;
        sum_hh += h * h;
      }
      const std::size_t m = s.ball.size() - 1;
      if (m == 0) {
        next[v] = p;
        continue;
      }
      const double mean_h = sum_h / static_cast<double>(m);
      const double sigma_s = params.sigma_s_scale * std::sqrt(std::max(0.0, sum_hh / static_cast<double>(m) - mean_h * mean_h));
      const double range_factor = sigma_s > tiny ? -0.5 / (sigma_s * sigma_s) : 0.0;
      double sum = 0.0, normalizer = 0.0;
      for (std::size_t k = 1; k < s.ball.size(); ++k) {
        const Vec3 d = positions[static_cast<std::size_t>(s.ball[k])] - p;
        const double h = normal.dot(d);
        const double w = std::exp(spatial_factor * d.squaredNorm() + range_factor * h * h);
        sum += w * h;
        normalizer += w;
      }
      next[v] = normalizer > 0.0 ? Vec3(p + normal * (sum / normalizer)) : p;
    }
    positions.swap(next);
    report.iterations = iteration + 1;
  }
  report.total_seconds = run.elapsed();
  return report;
}

}  // namespace gmnf
