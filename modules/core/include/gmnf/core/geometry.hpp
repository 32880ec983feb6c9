#pragma once
/// Per-face and per-mesh geometry over plain arrays.
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

/// Twice the area vector of a triangle: (b - a) x (c - a).
inline Vec3 triangle_area_vector(const Vec3& a, const Vec3& b, const Vec3& c) {
  return (b - a).cross(c - a);
}

/// Unit normal of a triangle, or the zero vector when its area is zero.
inline Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = triangle_area_vector(a, b, c);
  const double length = n.norm();
  return length > 0.0 ? Vec3(n / length) : Vec3::Zero();
}

/// The angle between two directions in radians, atan2(|a x b|, a . b):
/// accurate near 0 where acos is not; 0 when either is zero.
inline double angle_between(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

/// Unit face normals (zero for zero-area faces), one per triangle.
std::vector<Vec3> face_normals(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles);
/// Face areas, one per triangle.
std::vector<double> face_areas(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles);
/// Face centroids, one per triangle.
std::vector<Vec3> face_centroids(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles);

/// Area-weighted vertex normals (unit; zero for isolated vertices).
std::vector<Vec3> vertex_normals(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles);

/// Mean length of the distinct edges of the triangles; 0 when there are none.
double mean_edge_length(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles);

/// Axis-aligned bounding box of the finite points.
struct BoundingBox {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  bool empty = true;
  double diagonal() const { return empty ? 0.0 : (max - min).norm(); }
};
BoundingBox bounding_box(const std::vector<Vec3>& points);

/// True when every coordinate is finite.
bool all_finite(const std::vector<Vec3>& points);

}  // namespace gmnf
