// estimate_normals(): PCA normals and their orientation over a whole cloud, in place.
#include "gmnf/triangulate/normals.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "gmnf/core/error.hpp"
#include "gmnf/triangulate/triangulate.hpp"
#include "normal_steps.hpp"
#include "pcl_steps.hpp"

namespace gmnf {
namespace {

double seconds_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

void validate_normal_params(const NormalParams& p, const std::string& element) {
  auto fail = [&](const std::string& what) { throw Error(what, "", element); };
  if (!(p.normal_radius >= 0.0) || !std::isfinite(p.normal_radius)) fail("normal_radius must be >= 0");
  if (p.normal_radius == 0.0 && p.normal_k < 3) fail("normal_k must be at least 3");
  if (p.orientation_k < 1) fail("orientation_k must be at least 1");
  if (p.threads < 0) fail("threads must be >= 0");
}

namespace detail {

std::string orient_point_normals(const std::vector<Vec3>& points, std::vector<Vec3>& normals,
                                 const NormalParams& params, const PointCloud& cloud, int threads,
                                 std::size_t* components, std::vector<int>* component_of_point) {
  const std::optional<Vec3> sensor = sensor_position(cloud);
  if (params.orientation == NormalOrientation::Viewpoint ||
      (params.orientation == NormalOrientation::Auto && sensor)) {
    orient_normals_towards(points, sensor.value_or(cloud.viewpoint.origin), normals);
    if (components) *components = 0;
    if (component_of_point) component_of_point->assign(points.size(), 0);
    return "viewpoint";
  }
  std::vector<int> labels;
  const bool outward = params.orientation == NormalOrientation::Auto;
  const std::size_t parts = orient_normals_by_propagation(points, normals, params.orientation_k, threads, &labels);
  if (components) *components = parts;
  if (outward) orient_point_components_outward(points, normals, labels);
  if (component_of_point) *component_of_point = std::move(labels);
  return outward ? "outward" : "propagated";
}

}  // namespace detail

NormalsReport estimate_normals(PointCloud& cloud, const NormalParams& params, const Progress& progress) {
  validate_normal_params(params);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const int threads = params.threads > 0 ? params.threads : omp_get_max_threads();
  NormalsReport r;
  r.points_in = cloud.size();

  // PCL's search cannot take NaN coordinates: estimate over the finite points only.
  std::vector<Vec3> points;
  std::vector<std::size_t> source;
  points.reserve(cloud.size());
  source.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.points[i].allFinite()) points.push_back(cloud.points[i]), source.push_back(i);
  r.points_non_finite = cloud.size() - points.size();
  if (points.size() < 3)
    throw Error("only " + std::to_string(points.size()) + " finite points; 3 needed", "", "normals");
  std::vector<Vec3> normals = detail::estimate_normals_pcl(points, params.normal_k, params.normal_radius, threads);
  const auto estimated = Clock::now();
  r.estimation_seconds = seconds_between(start, estimated);
  progress(0.7, "normals");

  // Orient only the points that got a normal: propagation needs finite ones.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (normals[i].allFinite()) points[kept] = points[i], normals[kept] = normals[i], source[kept] = source[i], ++kept;
  points.resize(kept);
  normals.resize(kept);
  source.resize(kept);
  r.points_with_normal = kept;
  r.points_without_normal = r.points_in - r.points_non_finite - kept;
  r.orientation = detail::orient_point_normals(points, normals, params, cloud, threads, &r.orientation_components);
  const auto oriented = Clock::now();
  r.orientation_seconds = seconds_between(estimated, oriented);

  cloud.normals.assign(cloud.size(), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (std::size_t j = 0; j < kept; ++j) cloud.normals[source[j]] = normals[j];
  r.total_seconds = seconds_between(start, Clock::now());
  progress(1.0, "orientation");
  return r;
}

}  // namespace gmnf
