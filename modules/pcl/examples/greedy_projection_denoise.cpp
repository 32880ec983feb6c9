// Fast triangulation of an unordered point cloud, as in PCL's tutorial
// "greedy_projection", followed by gmnf's guided normal filter on the result.
//   gmnf_pcl_example INPUT.pcd OUTPUT.ply [search_radius]
// Without a search radius, 5 x the mean distance to the nearest neighbour is used.
#include <pcl/common/io.h>
#include <pcl/common/point_tests.h>
#include <pcl/features/normal_3d.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "gmnf/core/error.hpp"
#include "gmnf/pcl/pcl.hpp"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::cerr << "usage: gmnf_pcl_example INPUT.pcd OUTPUT.ply [search_radius]\n";
    return 2;
  }
  // Load input file into a PointCloud<T> with an appropriate type.
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  if (pcl::io::loadPCDFile(argv[1], *cloud) != 0 || cloud->empty()) {
    std::cerr << "gmnf_pcl_example: cannot read a point cloud from " << argv[1] << "\n";
    return 1;
  }
  cloud->erase(std::remove_if(cloud->begin(), cloud->end(), [](const pcl::PointXYZ& p) { return !pcl::isFinite(p); }),
               cloud->end());  // organized clouds keep NaN points in their grid

  // Normal estimation.
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> n;
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  n.setInputCloud(cloud);
  n.setSearchMethod(tree);
  n.setKSearch(20);
  n.compute(*normals);

  // Concatenate the XYZ and normal fields.
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud_with_normals(new pcl::PointCloud<pcl::PointNormal>);
  pcl::concatenateFields(*cloud, *normals, *cloud_with_normals);
  pcl::search::KdTree<pcl::PointNormal>::Ptr tree2(new pcl::search::KdTree<pcl::PointNormal>);
  tree2->setInputCloud(cloud_with_normals);

  double search_radius = argc == 4 ? std::stod(argv[3]) : 0.0;
  if (search_radius <= 0) {  // 5 x the mean nearest-neighbour distance
    double sum = 0;
    pcl::Indices k_indices(2);
    std::vector<float> k_distances(2);
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      tree->nearestKSearch(static_cast<pcl::index_t>(i), 2, k_indices, k_distances);
      sum += std::sqrt(k_distances[1]);
    }
    search_radius = 5 * sum / static_cast<double>(cloud->size());
  }

  // Greedy projection, with the tutorial's values (and its maximum edge length as a parameter).
  pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp3;
  pcl::PolygonMesh triangles;
  gp3.setSearchRadius(search_radius);
  gp3.setMu(2.5);
  gp3.setMaximumNearestNeighbors(100);
  gp3.setMaximumSurfaceAngle(M_PI / 4);  // 45 degrees
  gp3.setMinimumAngle(M_PI / 18);        // 10 degrees
  gp3.setMaximumAngle(2 * M_PI / 3);     // 120 degrees
  gp3.setNormalConsistency(false);
  gp3.setInputCloud(cloud_with_normals);
  gp3.setSearchMethod(tree2);
  gp3.reconstruct(triangles);

  // gmnf: guided mesh normal filtering of the triangulation, in place.
  try {
    gmnf::GuidedFilterParams params;  // the paper's defaults
    params.normal_iterations = 10;
    params.vertex_update = gmnf::VertexUpdate::NoTurnover;  // as gmnf's scan preset (auto's update)
    params.limit_boundary_drift = true;
    const gmnf::FilterReport report = gmnf::guided_filter(triangles, params);
    std::cout << "points " << cloud->size() << ", triangles " << triangles.polygons.size() << ", search radius "
              << search_radius << ", filter radius " << report.radius << ", " << report.normal_iterations_run
              << " iterations\n";
  } catch (const gmnf::Error& e) {
    std::cerr << "gmnf_pcl_example: " << e.what() << "\n";
    return 1;
  }
  if (pcl::io::savePLYFileBinary(argv[2], triangles) != 0) {
    std::cerr << "gmnf_pcl_example: cannot write " << argv[2] << "\n";
    return 1;
  }
  return 0;
}
