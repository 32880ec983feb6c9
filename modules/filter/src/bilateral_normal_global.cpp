#include "gmnf/filter/bilateral_normal_global.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <limits>

#include "denoise_common.hpp"
#include "gmnf/filter/vertex_update.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"

namespace gmnf {

void validate(const BilateralNormalGlobalParams& p) {
  if (!(p.smoothness > 0.0 && p.smoothness <= 1.0))
    throw Error("smoothness must lie in (0, 1], got " + std::to_string(p.smoothness));
  detail::require_positive("sigma_c", p.sigma_c_scale);
  detail::require_positive("sigma_s", p.sigma_s);
  detail::require_non_negative("vertex_iterations", p.vertex_iterations);
  detail::require_non_negative("threads", p.threads);
}

DenoiseReport bilateral_normal_global(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                      const BilateralNormalGlobalParams& params) {
  validate(params);
  detail::DenoiseRun run(positions, triangles, params.threads);
  DenoiseReport& report = run.report;
  const MeshAdjacency adjacency = mesh_adjacency(triangles, positions.size());
  if (adjacency.interior_edges.empty()) throw Error("the mesh has no edge-adjacent faces");
  const std::size_t n = triangles.size();
  std::vector<Vec3> normals, centroids;
  std::vector<double> areas;
  detail::face_geometry(positions, triangles, normals, areas, centroids);
  report.length_unit = mean_adjacent_centroid_distance(centroids, adjacency);
  if (!(report.length_unit > 0.0)) throw Error("the mesh is collapsed (all edge-adjacent centroids coincide)");

  // N(i) without f_i: the vertex ring, or the faces across f_i's edges.
  CsrLists neighborhoods;
  if (params.neighborhood == FaceRing::Vertex) {
    neighborhoods = adjacency.face_ring;
  } else {
    neighborhoods.offsets.assign(n + 1, 0);
    for (std::size_t f = 0; f < n; ++f) {
      for (int g : adjacency.edge_neighbors[f])
        if (g >= 0) neighborhoods.indices.push_back(g);
      neighborhoods.offsets[f + 1] = static_cast<int>(neighborhoods.indices.size());
    }
  }
  report.setup_seconds = run.elapsed();

  // w_ij = A_j W_c W_s on the input's normals (ZFAT11 Sec. 4.2, the reference's weights).
  const double sigma_c = params.sigma_c_scale * report.length_unit;
  const double spatial_factor = std::max(-0.5 / (sigma_c * sigma_c), std::numeric_limits<double>::lowest());
  const double range_factor = std::max(-0.5 / (params.sigma_s * params.sigma_s), std::numeric_limits<double>::lowest());
  std::vector<double> weights(neighborhoods.indices.size());
  const long long faces = static_cast<long long>(n);
#pragma omp parallel for schedule(static)
  for (long long f = 0; f < faces; ++f) {
    const std::size_t i = static_cast<std::size_t>(f);
    for (int e = neighborhoods.offsets[i]; e < neighborhoods.offsets[i + 1]; ++e) {
      const std::size_t j = static_cast<std::size_t>(neighborhoods.indices[static_cast<std::size_t>(e)]);
      weights[static_cast<std::size_t>(e)] =
          areas[j] * std::exp(spatial_factor * (centroids[i] - centroids[j]).squaredNorm() +
                              range_factor * (normals[i] - normals[j]).squaredNorm());
    }
  }
  GlobalNormalParams solve;
  solve.smoothness = params.smoothness;
  solve.solver = params.solver;
  std::vector<Vec3> filtered;
  solve_global_normals(neighborhoods, weights, normals, solve, filtered);
  const VertexUpdateParams vertex_params{params.vertex_iterations, params.fix_boundary, 0, VertexUpdate::Paper};
  update_vertices(positions, triangles, adjacency, filtered, vertex_params);
  report.iterations = 1;
  report.total_seconds = run.elapsed();
  return report;
}

void validate(const BilateralNormalZhengParams& p) {
  if (!(p.lambda > 0.0 && p.lambda < 1.0)) throw Error("lambda must lie in (0, 1), got " + std::to_string(p.lambda));
  detail::require_positive("sigma_c", p.sigma_c_scale);
  detail::require_positive("sigma_s", p.sigma_s);
  detail::require_non_negative("iterations", p.iterations);
  detail::require_non_negative("vertex_iterations", p.vertex_iterations);
  detail::require_non_negative("threads", p.threads);
}

DenoiseReport bilateral_normal_global_zheng(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                            const BilateralNormalZhengParams& params) {
  validate(params);
  detail::DenoiseRun run(positions, triangles, params.threads);
  DenoiseReport& report = run.report;

  const MeshAdjacency adjacency = mesh_adjacency(triangles, positions.size());
  if (adjacency.interior_edges.empty()) throw Error("the mesh has no edge-adjacent faces");
  const std::size_t n = triangles.size();
  const std::size_t edge_count = adjacency.interior_edges.size();
  std::vector<Vec3> normals, centroids;
  std::vector<double> areas;
  std::vector<Vec3> filtered(n);
  Eigen::MatrixX3d rhs(static_cast<Eigen::Index>(n), 3);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(n + 4 * edge_count);
  Eigen::SparseMatrix<double> system(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  VertexUpdateWorkspace vertex_workspace;
  const VertexUpdateParams vertex_params{params.vertex_iterations, params.fix_boundary, 0};
  report.setup_seconds = run.elapsed();

  for (int iteration = 0; iteration < params.iterations; ++iteration) {
    detail::face_geometry(positions, triangles, normals, areas, centroids);
    const double unit = mean_adjacent_centroid_distance(centroids, adjacency);
    if (!(unit > 0.0)) throw Error("the mesh collapsed (all edge-adjacent centroids coincide)");
    if (iteration == 0) report.length_unit = unit;
    double mean_area = 0.0;
    for (double a : areas) mean_area += a;
    mean_area /= static_cast<double>(n);
    if (!(mean_area > 0.0)) throw Error("every face has zero area");
    const double sigma_c = params.sigma_c_scale * unit;
    const double spatial_factor = -0.5 / (sigma_c * sigma_c);
    const double range_factor = -0.5 / (params.sigma_s * params.sigma_s);

    // Areas in units of the mean area keep the system well scaled; a small
    // floor keeps zero-area faces (held only by their neighbours) solvable.
    triplets.clear();
    std::vector<double> diagonal(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = std::max(areas[i] / mean_area, 1e-6);
      diagonal[i] = (1.0 - params.lambda) * a;
      rhs.row(static_cast<Eigen::Index>(i)) = (1.0 - params.lambda) * a * normals[i].transpose();
    }
    for (const auto& e : adjacency.interior_edges) {
      const std::size_t i = static_cast<std::size_t>(e[0]), j = static_cast<std::size_t>(e[1]);
      const double kernel = std::exp(spatial_factor * (centroids[i] - centroids[j]).squaredNorm() +
                                     range_factor * (normals[i] - normals[j]).squaredNorm());
      // Both ordered pairs (i, j) and (j, i) of the double sum, each weighted by its own A_i.
      const double w = params.lambda * kernel * (areas[i] + areas[j]) / mean_area;
      diagonal[i] += w;
      diagonal[j] += w;
      triplets.emplace_back(static_cast<int>(i), static_cast<int>(j), -w);
      triplets.emplace_back(static_cast<int>(j), static_cast<int>(i), -w);
    }
    for (std::size_t i = 0; i < n; ++i) triplets.emplace_back(static_cast<int>(i), static_cast<int>(i), diagonal[i]);
    system.setFromTriplets(triplets.begin(), triplets.end());
    if (iteration == 0) solver.analyzePattern(system);  // the pattern is that of the face graph: fixed
    solver.factorize(system);
    if (solver.info() != Eigen::Success) throw Error("bilateral_normal_global_zheng: the sparse factorization failed");
    const Eigen::MatrixX3d solution = solver.solve(rhs);
    if (solver.info() != Eigen::Success) throw Error("bilateral_normal_global_zheng: the sparse solve failed");
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 v = solution.row(static_cast<Eigen::Index>(i)).transpose();
      const double length = v.norm();
      filtered[i] = length > 0.0 ? Vec3(v / length) : normals[i];
    }
    update_vertices(positions, triangles, adjacency, filtered, vertex_params, &vertex_workspace);
    report.iterations = iteration + 1;
  }
  report.total_seconds = run.elapsed();
  return report;
}

}  // namespace gmnf
