#pragma once
/// PCL's code (PCD reading, normal estimation, greedy projection) lives in a
/// shared object, libgmnf_pcl_plugin.so, loaded on first use. Linking PCL
/// into the gmnf executable made every process, `gmnf --help` included, pay
/// for resolving the symbols of about 70 PCL and VTK libraries at start-up
/// (0.25 to 0.3 s on the development machine); commands that never touch a
/// point cloud now start in a few milliseconds.
///
/// This header is the interface between the plugin and gmnf: plain types,
/// no PCL. Errors cross it as text (never as exceptions).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace gmnf::pcl_plugin {

using Vec3 = Eigen::Vector3d;         // as gmnf::Vec3 (gmnf/core/mesh.hpp)
using Triangle = std::array<int, 3>;  // as gmnf::Triangle

/// One field of a PCD record (PCL's PCLPointField).
struct PcdField {
  std::string name;
  std::uint32_t offset = 0;
  /// PCL's codes: 1 int8, 2 uint8, 3 int16, 4 uint16, 5 int32, 6 uint32, 7 float32, 8 float64.
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};

/// A PCD file as PCL's PCDReader returns it (pcl::PCLPointCloud2).
struct PcdBlob {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t point_step = 0;
  std::vector<PcdField> fields;
  std::vector<std::uint8_t> data;
  double origin[3] = {0, 0, 0};
  double orientation[4] = {1, 0, 0, 0};  ///< w, x, y, z
};

/// Options of pcl::GreedyProjectionTriangulation.
struct GreedyProjectionOptions {
  double search_radius = 0.0;
  double mu = 2.5;
  int max_nearest_neighbors = 100;
  double max_surface_angle_rad = 0.0;
  double min_angle_rad = 0.0;
  double max_angle_rad = 0.0;
  bool normal_consistency = true;
  bool consistent_vertex_ordering = true;
};

/// The plugin's entry points; each returns false and sets `error` on failure.
struct Functions {
  int version;
  bool (*read_pcd)(const std::string& path, PcdBlob& blob, std::string& error);
  bool (*estimate_normals)(const std::vector<Vec3>& points, int k, double radius, int threads,
                           std::vector<Vec3>& normals, std::string& error);
  bool (*greedy_projection)(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                            const GreedyProjectionOptions& options, std::vector<Triangle>& triangles,
                            std::string& error);
};
constexpr int kVersion = 1;
/// The symbol the plugin exports: extern "C" const Functions* gmnf_pcl_plugin_functions().
constexpr const char* kEntryPoint = "gmnf_pcl_plugin_functions";

/// Loads the plugin once (thread-safe) and returns its functions. Looks in
/// $GMNF_PCL_PLUGIN (a file), the build tree, beside the object that holds
/// this code (../lib/gmnf, ../../gmnf, ...), the install prefix, then the
/// loader's search path. Throws gmnf::Error naming every place it tried.
const Functions& functions();

}  // namespace gmnf::pcl_plugin
