// gmnf info FILE [--json]: what a mesh or point cloud file holds.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/io/cloud_io.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/io/report_check.hpp"
#include "gmnf/neighbors/point_index.hpp"

namespace gmnf::cli {
namespace {

nlohmann::json vec_json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json mesh_info(const std::string& file) {
  const MeshReadResult read = read_mesh(file);
  const MeshStatistics s = mesh_statistics(read.mesh);
  const FaceInsertionReport& f = read.faces;
  return {{"file", file},
          {"kind", "mesh"},
          {"format", read.file.format},
          {"vertices", s.vertices},
          {"faces", s.faces},
          {"edges", s.edges},
          {"boundary_edges", s.boundary_edges},
          {"isolated_vertices", s.isolated_vertices},
          {"components", s.components},
          {"faces_in_file", read.file.polygons_in},
          {"polygons_triangulated", read.file.polygons_triangulated},
          {"faces_refused", f.faces_refused},
          {"faces_reoriented", f.faces_reoriented},
          {"faces_degenerate", f.faces_degenerate + read.file.faces_too_small},
          {"faces_duplicate", f.faces_duplicate},
          {"faces_zero_area", s.zero_area_faces},
          {"bbox_min", vec_json(s.bbox_min)},
          {"bbox_max", vec_json(s.bbox_max)},
          {"bbox_diagonal", s.bbox_diagonal},
          {"mean_edge_length", s.mean_edge_length}};
}

nlohmann::json cloud_info(const std::string& file) {
  const PointCloud cloud = read_cloud(file);
  const BoundingBox box = bounding_box(cloud.points);
  return {{"file", file},
          {"kind", "cloud"},
          {"points", cloud.size()},
          {"non_finite_points", count_non_finite(cloud.points)},
          {"fields", cloud.fields},
          {"organized", cloud.organized()},
          {"width", cloud.width},
          {"height", cloud.height},
          {"has_normals", cloud.has_normals()},
          {"has_viewpoint", cloud.has_viewpoint},
          {"viewpoint", cloud.has_viewpoint            ? "stated"
                        : cloud.default_viewpoint_line ? "default (not used)"
                        : cloud.organized()            ? "sensor at the origin (organized)"
                                                       : "none"},
          {"bbox_min", vec_json(box.min)},
          {"bbox_max", vec_json(box.max)},
          {"bbox_diagonal", box.diagonal()},
          {"mean_nn_spacing", mean_nearest_neighbor_spacing(cloud.points)}};
}

void print_text(const nlohmann::json& j) {
  auto num = [](const nlohmann::json& v) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.6g", v.get<double>());
    return std::string(buffer);
  };
  auto vec = [&](const nlohmann::json& v) { return num(v[0]) + " " + num(v[1]) + " " + num(v[2]); };
  std::cout << j["file"].get<std::string>() << "\n";
  if (j["kind"] == "mesh") {
    std::cout << "  format             " << j["format"].get<std::string>() << "\n"
              << "  vertices           " << j["vertices"] << "\n"
              << "  faces              " << j["faces"] << "\n"
              << "  edges              " << j["edges"] << "\n"
              << "  boundary edges     " << j["boundary_edges"] << "\n"
              << "  components         " << j["components"] << "\n"
              << "  isolated vertices  " << j["isolated_vertices"] << "\n"
              << "  faces in file      " << j["faces_in_file"] << " (" << j["polygons_triangulated"]
              << " polygons split into triangles)\n"
              << "  faces refused      " << j["faces_refused"] << " (non-manifold)\n"
              << "  faces reoriented   " << j["faces_reoriented"] << " (turned to agree with their neighbours)\n"
              << "  faces degenerate   " << j["faces_degenerate"] << "\n"
              << "  faces duplicate    " << j["faces_duplicate"] << "\n"
              << "  faces zero area    " << j["faces_zero_area"] << "\n"
              << "  bbox min           " << vec(j["bbox_min"]) << "\n"
              << "  bbox max           " << vec(j["bbox_max"]) << "\n"
              << "  bbox diagonal      " << num(j["bbox_diagonal"]) << "\n"
              << "  mean edge length   " << num(j["mean_edge_length"]) << "\n";
  } else {
    std::cout << "  points             " << j["points"] << "\n"
              << "  non-finite points  " << j["non_finite_points"] << "\n"
              << "  fields             ";
    for (const auto& f : j["fields"]) std::cout << f.get<std::string>() << ' ';
    std::cout << "\n  organized          "
              << (j["organized"].get<bool>()
                      ? "yes, " + std::to_string(j["width"].get<unsigned>()) + "x" +
                            std::to_string(j["height"].get<unsigned>())
                      : std::string("no"))
              << "\n"
              << "  normals            " << (j["has_normals"].get<bool>() ? "yes" : "no") << "\n"
              << "  viewpoint          " << j["viewpoint"].get<std::string>() << "\n"
              << "  bbox min           " << vec(j["bbox_min"]) << "\n"
              << "  bbox max           " << vec(j["bbox_max"]) << "\n"
              << "  bbox diagonal      " << num(j["bbox_diagonal"]) << "\n"
              << "  mean NN spacing    " << num(j["mean_nn_spacing"]) << "\n";
  }
}

struct InfoOptions {
  std::string file;
  bool json = false;
};

const RegisterCommand registration(10, "info", [](CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* sub = app.add_subcommand("info", "Describe a mesh or point cloud file");
  sub->add_option("FILE", options->file, "mesh (.obj .ply .off .stl) or cloud (.pcd .ply .xyz)")->required();
  sub->add_flag("--json", options->json, "print JSON instead of text");
  sub->callback([options] {
    const nlohmann::json j = is_cloud_file(options->file) ? cloud_info(options->file) : mesh_info(options->file);
    check_finite_json(j, options->file);
    if (options->json) std::cout << j.dump(2) << "\n";
    else print_text(j);
  });
});

}  // namespace
}  // namespace gmnf::cli
