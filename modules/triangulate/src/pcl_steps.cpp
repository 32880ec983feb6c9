// The PCL steps through the plugin; its errors become gmnf::Error here.
#include "pcl_steps.hpp"

#include "gmnf/core/error.hpp"

namespace gmnf::detail {

std::vector<Vec3> estimate_normals_pcl(const std::vector<Vec3>& points, int k, double radius, int threads) {
  std::vector<Vec3> normals;
  std::string error;
  if (!pcl_plugin::functions().estimate_normals(points, k, radius, threads, normals, error))
    throw Error("normal estimation (PCL): " + error);
  return normals;
}

std::vector<Triangle> greedy_projection_pcl(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                            const GreedyProjectionOptions& options) {
  std::vector<Triangle> triangles;
  std::string error;
  if (!pcl_plugin::functions().greedy_projection(points, normals, options, triangles, error))
    throw Error("greedy projection (PCL): " + error);
  return triangles;
}

}  // namespace gmnf::detail
