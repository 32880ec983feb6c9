#include "gmnf/core/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace gmnf {

std::vector<Vec3> face_normals(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles) {
  std::vector<Vec3> normals(triangles.size());
  const long long faces = static_cast<long long>(triangles.size());
  // Each face on its own: the same result on any number of threads.
#pragma omp parallel for schedule(static) if (faces >= 65536)
  for (long long f = 0; f < faces; ++f) {
    const Triangle& t = triangles[static_cast<std::size_t>(f)];
    normals[static_cast<std::size_t>(f)] = triangle_normal(positions[t[0]], positions[t[1]], positions[t[2]]);
  }
  return normals;
}

std::vector<double> face_areas(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles) {
  std::vector<double> areas(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const Triangle& t = triangles[f];
    areas[f] = 0.5 * triangle_area_vector(positions[t[0]], positions[t[1]], positions[t[2]]).norm();
  }
  return areas;
}

std::vector<Vec3> face_centroids(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles) {
  std::vector<Vec3> centroids(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const Triangle& t = triangles[f];
    centroids[f] = (positions[t[0]] + positions[t[1]] + positions[t[2]]) / 3.0;
  }
  return centroids;
}

std::vector<Vec3> vertex_normals(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles) {
  std::vector<Vec3> normals(positions.size(), Vec3::Zero());
  for (const Triangle& t : triangles) {
    // The unnormalized cross product weights each face by twice its area.
    const Vec3 n = triangle_area_vector(positions[t[0]], positions[t[1]], positions[t[2]]);
    for (int v : t) normals[v] += n;
  }
  for (Vec3& n : normals) {
    const double length = n.norm();
    n = length > 0.0 ? Vec3(n / length) : Vec3::Zero();
  }
  return normals;
}

double mean_edge_length(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles) {
  // Each undirected edge once: collect (min, max) vertex pairs and drop repeats.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(triangles.size() * 3);
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  if (edges.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& [a, b] : edges) sum += (positions[a] - positions[b]).norm();
  return sum / static_cast<double>(edges.size());
}

BoundingBox bounding_box(const std::vector<Vec3>& points) {
  BoundingBox box;
  for (const Vec3& p : points) {
    if (!p.allFinite()) continue;
    if (box.empty) {
      box.min = box.max = p;
      box.empty = false;
    } else {
      box.min = box.min.cwiseMin(p);
      box.max = box.max.cwiseMax(p);
    }
  }
  return box;
}

bool all_finite(const std::vector<Vec3>& points) {
  return std::all_of(points.begin(), points.end(), [](const Vec3& p) { return p.allFinite(); });
}

}  // namespace gmnf

#include "gmnf/core/point_cloud.hpp"

namespace gmnf {
std::size_t count_non_finite(const std::vector<Vec3>& points) {
  return static_cast<std::size_t>(
      std::count_if(points.begin(), points.end(), [](const Vec3& p) { return !p.allFinite(); }));
}

bool is_default_viewpoint(const Viewpoint& viewpoint) {
  const Eigen::Quaterniond& q = viewpoint.orientation;
  return viewpoint.origin == Vec3::Zero() && q.w() == 1.0 && q.x() == 0.0 && q.y() == 0.0 && q.z() == 0.0;
}

PointCloud select_points(const PointCloud& cloud, const std::vector<char>& keep) {
  PointCloud kept;
  if (const std::optional<Vec3> sensor = sensor_position(cloud)) {
    kept.has_viewpoint = true;
    kept.viewpoint = cloud.has_viewpoint ? cloud.viewpoint : Viewpoint{*sensor, Eigen::Quaterniond::Identity()};
  }
  kept.default_viewpoint_line = cloud.default_viewpoint_line && !kept.has_viewpoint;
  kept.fields = cloud.fields;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!keep[i]) continue;
    kept.points.push_back(cloud.points[i]);
    if (cloud.has_normals()) kept.normals.push_back(cloud.normals[i]);
    if (!cloud.colors.empty()) kept.colors.push_back(cloud.colors[i]);
    if (!cloud.intensity.empty()) kept.intensity.push_back(cloud.intensity[i]);
  }
  kept.width = static_cast<std::uint32_t>(kept.points.size());
  kept.height = 1;
  return kept;
}

std::optional<Vec3> sensor_position(const PointCloud& cloud) {
  if (cloud.has_viewpoint) return cloud.viewpoint.origin;
  if (cloud.organized()) return Vec3::Zero();
  return std::nullopt;
}
}  // namespace gmnf
