// libgmnf_pcl_plugin.so: the only code of the gmnf executable that includes
// and links PCL, loaded on first use (gmnf/core/pcl_plugin.hpp says why).
// Plain types in and out; exceptions end here and cross as text.
#include "gmnf/core/pcl_plugin.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <flann/flann.hpp>
#include <pcl/features/normal_3d.h>
#include <pcl/features/normal_3d_omp.h>
// PCL's own template code of the two normal estimators, instantiated here:
// then libpcl_features.so, which holds nothing else this plugin uses, is not
// loaded (50 of the plugin's 115 ms of loading, for its static objects and
// relocations).
#include <pcl/features/impl/normal_3d.hpp>
#include <pcl/features/impl/normal_3d_omp.hpp>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>

#include <algorithm>
#include <cmath>
#include <omp.h>
#include <exception>
#include <limits>

namespace gmnf::pcl_plugin {
namespace {

// PCL works in float: shift the points to the centre of their bounding box
// first so that scans in large coordinates (e.g. UTM) keep their precision.
// On an axis where a few strays stretch the box far beyond the bulk (its
// extent more than 4 times that of the central 98 % of the points), the
// median instead: one point at 1e8 beside a unit sphere put the box's centre
// at 5e7, where a float's step is 4, and the sphere collapsed to a point.
Vec3 float_origin(const std::vector<Vec3>& points) {
  std::vector<double> along;
  along.reserve(points.size());
  Vec3 origin = Vec3::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    along.clear();
    for (const Vec3& p : points)
      if (p.allFinite()) along.push_back(p[axis]);
    if (along.empty()) return Vec3::Zero();
    const auto [lo, hi] = std::minmax_element(along.begin(), along.end());
    const double centre = 0.5 * (*lo + *hi), extent = *hi - *lo;
    auto at = [&](double q) {
      auto it = along.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(along.size() - 1));
      std::nth_element(along.begin(), it, along.end());
      return *it;
    };
    const double low = at(0.01), high = at(0.99);
    origin[axis] = extent <= 4.0 * (high - low) ? centre : at(0.5);
  }
  return origin;
}

bool read_pcd(const std::string& path, PcdBlob& out, std::string& error) try {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // errors become gmnf::Error in the caller
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  pcl::PCDReader reader;
  if (reader.read(path, blob, origin, orientation, version, 0) < 0) {
    error = "not a readable PCD file (bad header or truncated data)";
    return false;
  }
  out.width = blob.width;
  out.height = blob.height;
  out.point_step = blob.point_step;
  out.fields.clear();
  for (const auto& f : blob.fields) out.fields.push_back({f.name, f.offset, f.datatype, f.count});
  out.data = std::move(blob.data);
  for (int k = 0; k < 3; ++k) out.origin[k] = origin[k];
  out.orientation[0] = orientation.w();
  out.orientation[1] = orientation.x();
  out.orientation[2] = orientation.y();
  out.orientation[3] = orientation.z();
  return true;
} catch (const std::exception& e) {
  error = e.what();
  return false;
}

// The k nearest neighbours of every point by one batch search of the k-d tree
// that pcl::search::KdTree builds (FLANN's single k-d tree, leaves of 15,
// exact, sorted), then each point's normal as pcl::NormalEstimationOMP
// computes it: computePointNormal over those neighbours, flipped towards the
// origin. The same neighbours in the same order give the same normals as
// NormalEstimationOMP, whose per-point search opens an OpenMP region of its
// own inside FLANN for every point (about three futex calls per point). Bit
// for bit only while this file and PCL's libraries compile
// computeMeanAndCovarianceMatrix and eigen33 alike (no -march or -mfma of
// our own here). The points must be finite (PCL's tree leaves out the others).
void normals_by_batch_knn(const pcl::PointCloud<pcl::PointXYZ>& cloud, int k, int threads,
                          pcl::PointCloud<pcl::Normal>& normals) {
  if (threads <= 0) threads = omp_get_max_threads();
  const std::size_t n = cloud.size();
  normals.clear();
  if (n == 0) return;
  std::vector<float> xyz(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    xyz[3 * i] = cloud[i].x;
    xyz[3 * i + 1] = cloud[i].y;
    xyz[3 * i + 2] = cloud[i].z;
  }
  const flann::Matrix<float> points(xyz.data(), n, 3);
  flann::KDTreeSingleIndex<flann::L2_Simple<float>> index(points, flann::KDTreeSingleIndexParams(15));
  index.buildIndex();
  const std::size_t neighbours = std::min<std::size_t>(static_cast<std::size_t>(k), n);
  flann::SearchParams search(-1, 0.0f, true);
  search.cores = threads;
  normals.resize(n);
  // Blocks of queries bound the memory of the neighbour lists.
  constexpr std::size_t kBlock = std::size_t{1} << 16;
  std::vector<std::size_t> found(std::min(n, kBlock) * neighbours);
  std::vector<float> distances(found.size());
  for (std::size_t first = 0; first < n; first += kBlock) {
    const std::size_t rows = std::min(kBlock, n - first);
    const flann::Matrix<float> queries(xyz.data() + 3 * first, rows, 3);
    flann::Matrix<std::size_t> found_matrix(found.data(), rows, neighbours);
    flann::Matrix<float> distance_matrix(distances.data(), rows, neighbours);
    index.knnSearch(queries, found_matrix, distance_matrix, neighbours, search);
    const long long count = static_cast<long long>(rows);
#pragma omp parallel num_threads(threads)
    {
      pcl::Indices indices(neighbours);
#pragma omp for schedule(dynamic, 256)
      for (long long r = 0; r < count; ++r) {
        const std::size_t rs = static_cast<std::size_t>(r);
        for (std::size_t j = 0; j < neighbours; ++j) indices[j] = static_cast<pcl::index_t>(found[rs * neighbours + j]);
        pcl::Normal& out = normals[first + rs];
        Eigen::Vector4f plane;
        if (!pcl::computePointNormal(cloud, indices, plane, out.curvature)) {
          out.normal_x = out.normal_y = out.normal_z = out.curvature = std::numeric_limits<float>::quiet_NaN();
          continue;
        }
        out.normal_x = plane[0];
        out.normal_y = plane[1];
        out.normal_z = plane[2];
        pcl::flipNormalTowardsViewpoint(cloud[first + rs], 0.0f, 0.0f, 0.0f, out.normal_x, out.normal_y,
                                        out.normal_z);
      }
    }
  }
}

bool estimate_normals(const std::vector<Vec3>& points, int k, double radius, int threads, std::vector<Vec3>& result,
                      std::string& error) try {
  const Vec3 origin = float_origin(points);
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 p = points[i] - origin;
    (*cloud)[i] = pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  pcl::PointCloud<pcl::Normal> normals;
  // A finite double beyond float's range becomes an infinite float: PCL's own
  // search leaves such points out (they get no normal), the batch one cannot.
  const bool finite = std::all_of(cloud->begin(), cloud->end(), [](const pcl::PointXYZ& p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  });
  if (radius > 0.0 || !finite) {
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation(static_cast<unsigned>(threads));
    estimation.setInputCloud(cloud);
    estimation.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
    if (radius > 0.0)
      estimation.setRadiusSearch(radius);
    else
      estimation.setKSearch(k);
    estimation.compute(normals);
  } else {
    normals_by_batch_knn(*cloud, k, threads, normals);
  }
  if (normals.size() != points.size()) {
    error = "normal estimation returned " + std::to_string(normals.size()) + " normals for " +
            std::to_string(points.size()) + " points";
    return false;
  }
  result.assign(points.size(), Vec3::Zero());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const pcl::Normal& n = normals[i];
    result[i] = Vec3(n.normal_x, n.normal_y, n.normal_z);
    const double length = result[i].norm();
    if (std::isfinite(length) && length > 0.0)
      result[i] /= length;
    else
      result[i].setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  return true;
} catch (const std::exception& e) {
  error = e.what();
  return false;
}

bool greedy_projection(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                       const GreedyProjectionOptions& options, std::vector<Triangle>& triangles,
                       std::string& error) try {
  const Vec3 origin = float_origin(points);
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  cloud->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 p = points[i] - origin;
    pcl::PointNormal& q = (*cloud)[i];
    q.x = static_cast<float>(p.x());
    q.y = static_cast<float>(p.y());
    q.z = static_cast<float>(p.z());
    q.normal_x = static_cast<float>(normals[i].x());
    q.normal_y = static_cast<float>(normals[i].y());
    q.normal_z = static_cast<float>(normals[i].z());
  }
  pcl::GreedyProjectionTriangulation<pcl::PointNormal> projection;
  projection.setInputCloud(cloud);
  projection.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointNormal>>());
  projection.setSearchRadius(options.search_radius);
  projection.setMu(options.mu);
  projection.setMaximumNearestNeighbors(options.max_nearest_neighbors);
  projection.setMaximumSurfaceAngle(options.max_surface_angle_rad);
  projection.setMinimumAngle(options.min_angle_rad);
  projection.setMaximumAngle(options.max_angle_rad);
  projection.setNormalConsistency(options.normal_consistency);
  projection.setConsistentVertexOrdering(options.consistent_vertex_ordering);
  std::vector<pcl::Vertices> polygons;
  projection.reconstruct(polygons);

  triangles.clear();
  triangles.reserve(polygons.size());
  const int count = static_cast<int>(points.size());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& v = polygons[f].vertices;
    if (v.size() != 3) {
      error = "triangle " + std::to_string(f) + ": greedy projection produced a polygon with " +
              std::to_string(v.size()) + " vertices";
      return false;
    }
    Triangle t{};
    for (int k = 0; k < 3; ++k) {
      t[k] = static_cast<int>(v[k]);
      if (t[k] < 0 || t[k] >= count) {
        error = "triangle " + std::to_string(f) + ": greedy projection produced vertex index " + std::to_string(v[k]);
        return false;
      }
    }
    triangles.push_back(t);
  }
  return true;
} catch (const std::exception& e) {
  error = e.what();
  return false;
}

const Functions kFunctions{kVersion, read_pcd, estimate_normals, greedy_projection};

}  // namespace
}  // namespace gmnf::pcl_plugin

extern "C" __attribute__((visibility("default"))) const gmnf::pcl_plugin::Functions* gmnf_pcl_plugin_functions() {
  return &gmnf::pcl_plugin::kFunctions;
}
