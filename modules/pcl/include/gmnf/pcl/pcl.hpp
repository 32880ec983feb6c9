#pragma once
/// PCL types in and out of gmnf, for software built on PCL:
///
///   pcl::PolygonMesh triangles = ...;                 // e.g. from pcl::GreedyProjectionTriangulation
///   gmnf::GuidedFilterParams params;                  // the paper's defaults
///   gmnf::FilterReport r = gmnf::guided_filter(triangles, params);  // positions denoised in place
///
/// Conversions copy. PCL stores points in single precision (PointXYZ), gmnf in
/// double: a gmnf mesh or cloud written into a PCL type is rounded to float.
/// Every function throws gmnf::Error for input it cannot convert, naming the
/// problem (a polygon that is not a triangle, an index out of range, a cloud
/// without x, y, z fields).
#include <pcl/PolygonMesh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "gmnf/core/mesh.hpp"
#include "gmnf/core/point_cloud.hpp"
#include "gmnf/core/progress.hpp"
#include "gmnf/filter/guided_filter.hpp"

namespace gmnf {

/// The vertices (the x, y, z fields of mesh.cloud, float or double) and
/// triangles of a PCL mesh. Throws gmnf::Error for a polygon that is not a
/// triangle or refers to a vertex that does not exist.
TriangleSoup to_soup(const pcl::PolygonMesh& mesh);

/// The same as a halfedge mesh (make_mesh: faces that would be non-manifold are
/// left out and counted in `report`).
Mesh to_mesh(const pcl::PolygonMesh& mesh, FaceInsertionReport* report = nullptr);

/// A PCL mesh with a pcl::PointXYZ vertex cloud (rounded to float) and one
/// pcl::Vertices triangle per face, in the same order.
pcl::PolygonMesh to_polygon_mesh(const TriangleSoup& soup);
pcl::PolygonMesh to_polygon_mesh(const Mesh& mesh);

/// PCL clouds as gmnf clouds: points (and normals of PointNormal) in the same
/// order, width and height (organized clouds stay organized), and the sensor
/// pose (sensor_origin_, sensor_orientation_) as the viewpoint unless it is
/// PCL's default (origin 0, identity).
PointCloud to_point_cloud(const pcl::PointCloud<pcl::PointXYZ>& cloud);
PointCloud to_point_cloud(const pcl::PointCloud<pcl::PointNormal>& cloud);

/// gmnf clouds as PCL clouds (points rounded to float, width, height and
/// viewpoint kept). to_pcl_point_normal throws gmnf::Error when the cloud has no normals.
pcl::PointCloud<pcl::PointXYZ> to_pcl_xyz(const PointCloud& cloud);
pcl::PointCloud<pcl::PointNormal> to_pcl_point_normal(const PointCloud& cloud);

/// Guided mesh normal filtering (gmnf::guided_filter) of a PCL mesh: the x, y,
/// z fields of mesh.cloud are replaced by the denoised positions, every other
/// field (colour, intensity, ...) and the polygons stay as they were; normal
/// fields, if any, are not recomputed. Throws gmnf::Error as to_soup() and
/// guided_filter() do; the mesh is then unchanged.
FilterReport guided_filter(pcl::PolygonMesh& mesh, const GuidedFilterParams& params = {},
                           const Progress& progress = {});

}  // namespace gmnf
