#pragma once
// The two steps that run through PCL, behind plain types. PCL's code is in
// libgmnf_pcl_plugin.so, loaded on first use (gmnf/core/pcl_plugin.hpp).
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/core/pcl_plugin.hpp"

namespace gmnf::detail {

/// PCA normals (pcl::NormalEstimationOMP) over the k nearest neighbours, or
/// over all neighbours within `radius` when radius > 0. A point with too few
/// neighbours gets a non-finite normal. The sign is arbitrary.
std::vector<Vec3> estimate_normals_pcl(const std::vector<Vec3>& points, int k, double radius, int threads);

using GreedyProjectionOptions = pcl_plugin::GreedyProjectionOptions;

/// pcl::GreedyProjectionTriangulation over points with finite unit normals;
/// triangles index into `points`.
std::vector<Triangle> greedy_projection_pcl(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                            const GreedyProjectionOptions& options);

}  // namespace gmnf::detail
