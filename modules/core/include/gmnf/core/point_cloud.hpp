#pragma once
/// The point cloud type of gmnf: plain arrays, as read from a scan.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

/// Sensor pose from a PCD header (VIEWPOINT tx ty tz qw qx qy qz).
struct Viewpoint {
  Vec3 origin = Vec3::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// A scan. Non-finite points are kept (an organized cloud keeps its grid);
/// algorithms that cannot use them drop them and say so.
struct PointCloud {
  std::vector<Vec3> points;
  std::vector<Vec3> normals;           ///< empty, or one per point
  std::vector<std::uint32_t> colors;   ///< empty, or one packed 0x00RRGGBB per point
  std::vector<float> intensity;        ///< empty, or one per point
  std::uint32_t width = 0;             ///< points per row (PCD WIDTH)
  std::uint32_t height = 1;            ///< rows; > 1 for organized clouds
  /// The file stated a real viewpoint. PCL's default line (VIEWPOINT 0 0 0 1 0 0 0),
  /// which every PCD writer emits when nothing is known, does not count: see default_viewpoint_line.
  bool has_viewpoint = false;
  bool default_viewpoint_line = false;  ///< the file had PCL's default VIEWPOINT line (not used)
  Viewpoint viewpoint;
  std::vector<std::string> fields;     ///< field names as stored in the file

  std::size_t size() const { return points.size(); }
  bool organized() const { return height > 1; }
  bool has_normals() const { return !normals.empty(); }
};

/// True for PCL's default sensor pose: origin at 0, identity rotation.
bool is_default_viewpoint(const Viewpoint& viewpoint);

/// Where a sensor stood, when it is known: a stated viewpoint, or the origin of
/// an organized cloud (a range image, whose sensor is at the origin of its own
/// frame by construction). Nothing for an unorganized cloud without a stated viewpoint.
std::optional<Vec3> sensor_position(const PointCloud& cloud);

/// The points whose `keep` flag is set, with their normals, colours and
/// intensities, as an unorganized cloud. The sensor position stays known: an
/// organized cloud's origin becomes the stated viewpoint of the result.
PointCloud select_points(const PointCloud& cloud, const std::vector<char>& keep);

/// Number of points with a non-finite coordinate.
std::size_t count_non_finite(const std::vector<Vec3>& points);

}  // namespace gmnf
