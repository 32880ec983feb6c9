#pragma once
// The orientation step shared by estimate_normals() and triangulate().
#include <cstddef>
#include <string>
#include <vector>

#include "gmnf/core/point_cloud.hpp"
#include "gmnf/triangulate/normals.hpp"

namespace gmnf::detail {

/// Gives `normals` (finite, one per point of `points`) consistent signs as
/// params.orientation says; the viewpoint is the cloud's. Returns "viewpoint",
/// "propagated" or "outward"; `components` gets the propagation graph's
/// component count and `component_of_point` each point's (all 0 with a viewpoint).
std::string orient_point_normals(const std::vector<Vec3>& points, std::vector<Vec3>& normals,
                                 const NormalParams& params, const PointCloud& cloud, int threads,
                                 std::size_t* components = nullptr, std::vector<int>* component_of_point = nullptr);

}  // namespace gmnf::detail
