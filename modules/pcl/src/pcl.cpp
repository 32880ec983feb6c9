#include "gmnf/pcl/pcl.hpp"

#include <pcl/PCLPointField.h>
#include <pcl/conversions.h>

#include <array>
#include <cstring>
#include <string>

#include "gmnf/core/error.hpp"

namespace gmnf {
namespace {

/// Where x, y and z are in each point of a PCLPointCloud2, and their type.
struct CoordinateLayout {
  std::array<std::uint32_t, 3> offset{};
  bool is_double = false;
  std::size_t points = 0;
};

CoordinateLayout coordinate_layout(const pcl::PCLPointCloud2& cloud) {
  CoordinateLayout layout;
  const char* names[3] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    const pcl::PCLPointField* found = nullptr;
    for (const pcl::PCLPointField& field : cloud.fields)
      if (field.name == names[axis]) found = &field;
    if (!found) throw Error(std::string("PCL mesh: the vertex cloud has no '") + names[axis] + "' field");
    const bool is_double = found->datatype == pcl::PCLPointField::FLOAT64;
    if (!is_double && found->datatype != pcl::PCLPointField::FLOAT32)
      throw Error(std::string("PCL mesh: the '") + names[axis] + "' field is neither float32 nor float64");
    if (axis > 0 && is_double != layout.is_double) throw Error("PCL mesh: x, y and z fields differ in type");
    const std::size_t size = is_double ? 8 : 4;
    if (found->offset + size > cloud.point_step)
      throw Error(std::string("PCL mesh: the '") + names[axis] + "' field lies outside the point step");
    layout.is_double = is_double;
    layout.offset[axis] = found->offset;
  }
  if (cloud.is_bigendian) throw Error("PCL mesh: big-endian point data is not supported");
  layout.points = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (layout.points > 0 && (cloud.row_step < static_cast<std::size_t>(cloud.width) * cloud.point_step ||
                            cloud.data.size() < static_cast<std::size_t>(cloud.row_step) * cloud.height))
    throw Error("PCL mesh: the vertex cloud's data is shorter than width x height points");
  return layout;
}

std::size_t point_offset(const pcl::PCLPointCloud2& cloud, std::size_t i) {
  const std::size_t row = i / cloud.width, column = i % cloud.width;
  return row * cloud.row_step + column * cloud.point_step;
}

double read_coordinate(const std::uint8_t* at, bool is_double) {
  if (is_double) {
    double v;
    std::memcpy(&v, at, sizeof v);
    return v;
  }
  float v;
  std::memcpy(&v, at, sizeof v);
  return v;
}

void write_coordinate(std::uint8_t* at, bool is_double, double value) {
  if (is_double) {
    std::memcpy(at, &value, sizeof value);
  } else {
    const float v = static_cast<float>(value);
    std::memcpy(at, &v, sizeof v);
  }
}

std::vector<Vec3> read_positions(const pcl::PCLPointCloud2& cloud, const CoordinateLayout& layout) {
  std::vector<Vec3> positions(layout.points);
  for (std::size_t i = 0; i < layout.points; ++i) {
    const std::uint8_t* point = cloud.data.data() + point_offset(cloud, i);
    for (int axis = 0; axis < 3; ++axis)
      positions[i][axis] = read_coordinate(point + layout.offset[axis], layout.is_double);
  }
  return positions;
}

std::vector<Triangle> read_triangles(const std::vector<pcl::Vertices>& polygons, std::size_t vertices) {
  std::vector<Triangle> triangles;
  triangles.reserve(polygons.size());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const std::vector<pcl::index_t>& v = polygons[f].vertices;
    if (v.size() != 3)
      throw Error("PCL mesh: polygon " + std::to_string(f) + " has " + std::to_string(v.size()) +
                  " vertices; gmnf needs triangles");
    Triangle t;
    for (int k = 0; k < 3; ++k) {
      if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= vertices)
        throw Error("PCL mesh: polygon " + std::to_string(f) + " refers to vertex " + std::to_string(v[k]) + " of " +
                    std::to_string(vertices));
      t[k] = static_cast<int>(v[k]);
    }
    triangles.push_back(t);
  }
  return triangles;
}

template <typename PointT>
void copy_header(const PointCloud& from, pcl::PointCloud<PointT>& to) {
  to.width = from.width ? from.width : static_cast<std::uint32_t>(from.size());
  to.height = from.height ? from.height : 1;
  if (static_cast<std::size_t>(to.width) * to.height != from.size()) {
    to.width = static_cast<std::uint32_t>(from.size());
    to.height = 1;
  }
  to.is_dense = count_non_finite(from.points) == 0;
  if (from.has_viewpoint) {
    to.sensor_origin_ =
        Eigen::Vector4f(static_cast<float>(from.viewpoint.origin.x()), static_cast<float>(from.viewpoint.origin.y()),
                        static_cast<float>(from.viewpoint.origin.z()), 0.0f);
    to.sensor_orientation_ = from.viewpoint.orientation.cast<float>();
  }
}

template <typename PointT>
PointCloud cloud_points(const pcl::PointCloud<PointT>& cloud) {
  PointCloud out;
  out.points.reserve(cloud.size());
  for (const PointT& p : cloud.points) out.points.emplace_back(p.x, p.y, p.z);
  out.width = cloud.width;
  out.height = cloud.height;
  if (static_cast<std::size_t>(out.width) * out.height != out.points.size()) {
    out.width = static_cast<std::uint32_t>(out.points.size());
    out.height = 1;
  }
  out.viewpoint.origin = cloud.sensor_origin_.template head<3>().template cast<double>();
  out.viewpoint.orientation = cloud.sensor_orientation_.template cast<double>();
  out.has_viewpoint = !is_default_viewpoint(out.viewpoint);
  out.fields = {"x", "y", "z"};
  return out;
}

}  // namespace

TriangleSoup to_soup(const pcl::PolygonMesh& mesh) {
  const CoordinateLayout layout = coordinate_layout(mesh.cloud);
  TriangleSoup soup;
  soup.positions = read_positions(mesh.cloud, layout);
  soup.triangles = read_triangles(mesh.polygons, soup.positions.size());
  return soup;
}

Mesh to_mesh(const pcl::PolygonMesh& mesh, FaceInsertionReport* report) {
  return make_mesh(to_soup(mesh), report);
}

pcl::PolygonMesh to_polygon_mesh(const TriangleSoup& soup) {
  pcl::PointCloud<pcl::PointXYZ> vertices;
  vertices.reserve(soup.positions.size());
  for (const Vec3& p : soup.positions)
    vertices.push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  pcl::PolygonMesh out;
  pcl::toPCLPointCloud2(vertices, out.cloud);
  out.polygons.reserve(soup.triangles.size());
  for (const Triangle& t : soup.triangles) {
    pcl::Vertices face;
    face.vertices = {t[0], t[1], t[2]};
    out.polygons.push_back(std::move(face));
  }
  return out;
}

pcl::PolygonMesh to_polygon_mesh(const Mesh& mesh) {
  return to_polygon_mesh(to_soup(mesh));
}

PointCloud to_point_cloud(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  return cloud_points(cloud);
}

PointCloud to_point_cloud(const pcl::PointCloud<pcl::PointNormal>& cloud) {
  PointCloud out = cloud_points(cloud);
  out.normals.reserve(cloud.size());
  for (const pcl::PointNormal& p : cloud.points) out.normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
  out.fields = {"x", "y", "z", "normal_x", "normal_y", "normal_z", "curvature"};
  return out;
}

pcl::PointCloud<pcl::PointXYZ> to_pcl_xyz(const PointCloud& cloud) {
  pcl::PointCloud<pcl::PointXYZ> out;
  out.points.reserve(cloud.size());
  for (const Vec3& p : cloud.points)
    out.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  copy_header(cloud, out);
  return out;
}

pcl::PointCloud<pcl::PointNormal> to_pcl_point_normal(const PointCloud& cloud) {
  if (cloud.normals.size() != cloud.points.size())
    throw Error("to_pcl_point_normal: the cloud has " + std::to_string(cloud.normals.size()) + " normals for " +
                std::to_string(cloud.points.size()) + " points (estimate them first, e.g. gmnf::estimate_normals)");
  pcl::PointCloud<pcl::PointNormal> out;
  out.points.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    pcl::PointNormal& p = out.points[i];
    p.x = static_cast<float>(cloud.points[i].x());
    p.y = static_cast<float>(cloud.points[i].y());
    p.z = static_cast<float>(cloud.points[i].z());
    p.normal_x = static_cast<float>(cloud.normals[i].x());
    p.normal_y = static_cast<float>(cloud.normals[i].y());
    p.normal_z = static_cast<float>(cloud.normals[i].z());
    p.curvature = 0.0f;
  }
  copy_header(cloud, out);
  return out;
}

FilterReport guided_filter(pcl::PolygonMesh& mesh, const GuidedFilterParams& params, const Progress& progress) {
  const CoordinateLayout layout = coordinate_layout(mesh.cloud);
  std::vector<Vec3> positions = read_positions(mesh.cloud, layout);
  const std::vector<Triangle> triangles = read_triangles(mesh.polygons, positions.size());
  const FilterReport report = guided_filter(positions, triangles, params, progress);  // throws before any change
  for (std::size_t i = 0; i < positions.size(); ++i) {
    std::uint8_t* point = mesh.cloud.data.data() + point_offset(mesh.cloud, i);
    for (int axis = 0; axis < 3; ++axis)
      write_coordinate(point + layout.offset[axis], layout.is_double, positions[i][axis]);
  }
  return report;
}

}  // namespace gmnf
