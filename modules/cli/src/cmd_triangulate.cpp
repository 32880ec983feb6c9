// gmnf triangulate INPUT OUTPUT [options]: a point cloud becomes a clean, consistently oriented mesh.
#include <cmath>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/io/cloud_io.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/io/report_check.hpp"
#include "gmnf/triangulate/mesh_repair.hpp"
#include "gmnf/triangulate/triangulate.hpp"

namespace gmnf::cli {
namespace {

struct TriangulateOptions {
  std::string input;
  std::string output;
  TriangulateParams params;
  std::string search_radius = "auto";
  std::string orientation = "auto";
  bool keep_duplicates = false;
  bool json = false;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

nlohmann::ordered_json report_json(const TriangulateOptions& o, const TriangulateReport& r, double read_seconds,
                           double write_seconds) {
  nlohmann::ordered_json timings = nlohmann::ordered_json::object();
  timings["read"] = read_seconds;
  for (const StepTiming& t : r.timings) timings[t.step] = t.seconds;
  timings["write"] = write_seconds;
  timings["total"] = read_seconds + r.total_seconds + write_seconds;
  return {{"input", o.input},
          {"output", o.output},
          {"points_in", r.points_in},
          {"points_finite", r.points_finite},
          {"points_after_voxel", r.points_after_voxel},
          {"points_duplicate", r.points_duplicate},
          {"points_without_normal", r.points_without_normal},
          {"points_used", r.points_used},
          {"triangles", r.triangles},
          {"faces", r.faces},
          {"vertices", r.vertices},
          {"faces_flipped", r.faces_flipped},
          {"orientation_conflicts", r.orientation_conflicts},
          {"nonmanifold_edges", r.nonmanifold_edges},
          {"faces_refused", r.faces_refused},
          {"faces_degenerate", r.faces_degenerate},
          {"faces_duplicate", r.faces_duplicate},
          {"components", r.components},
          {"faces_folded", r.faces_folded},
          {"folds_kept", r.folds_kept},
          {"fold_angle_used", r.fold_angle_used},
          {"point_fold_angle_used", r.point_fold_angle_used},
          {"face_deviation_p90", std::isfinite(r.face_deviation_p90) ? nlohmann::ordered_json(r.face_deviation_p90)
                                                                     : nlohmann::ordered_json(nullptr)},
          {"boundary_loops_before", r.boundary_loops_before},
          {"holes_filled", r.holes_filled},
          {"hole_faces", r.hole_faces},
          {"hole_faces_replaced", r.hole_faces_replaced},
          {"holes_too_large", r.holes_too_large},
          {"holes_refused", r.holes_refused},
          {"holes_widened", r.holes_widened},
          {"components_removed", r.components_removed},
          {"faces_removed", r.faces_removed},
          {"boundary_loops", r.boundary_loops},
          {"euler_characteristic", r.euler_characteristic},
          {"normals", r.normals},
          {"orientation", r.orientation},
          {"orientation_rules",
           {{"point_normals", r.components_by_point_normals},
            {"signed_volume", r.components_by_signed_volume},
            {"ray_parity", r.components_by_ray_parity},
            {"centroid", r.components_by_centroid},
            {"group", r.components_by_group},
            {"components_reversed", r.components_reversed}}},
          {"mean_spacing", r.mean_spacing},
          {"search_radius", r.search_radius},
          {"timings", timings}};
}

void print_text(const nlohmann::ordered_json& j) {
  auto line = [&](const char* label, const std::string& key) {
    std::printf("  %-22s %s\n", label, j[key].dump().c_str());
  };
  std::printf("%s -> %s\n", j["input"].get<std::string>().c_str(), j["output"].get<std::string>().c_str());
  line("points in", "points_in");
  line("points finite", "points_finite");
  line("after voxel grid", "points_after_voxel");
  line("duplicates removed", "points_duplicate");
  line("without normal", "points_without_normal");
  line("points used", "points_used");
  std::printf("  %-22s %s (%s)\n", "normals", j["normals"].get<std::string>().c_str(),
              j["orientation"].get<std::string>().c_str());
  std::printf("  %-22s %.6g (mean spacing %.6g)\n", "search radius", j["search_radius"].get<double>(),
              j["mean_spacing"].get<double>());
  line("triangles", "triangles");
  line("faces flipped", "faces_flipped");
  line("orientation conflicts", "orientation_conflicts");
  line("non-manifold edges", "nonmanifold_edges");
  line("faces refused", "faces_refused");
  line("faces degenerate", "faces_degenerate");
  line("faces duplicate", "faces_duplicate");
  line("faces folded", "faces_folded");
  if (j["face_deviation_p90"].is_null())
    std::printf("  %-22s %.3g deg\n", "fold angle used", j["fold_angle_used"].get<double>());
  else
    std::printf("  %-22s %.3g deg (face deviation p90 %.3g deg)\n", "fold angle used",
                j["fold_angle_used"].get<double>(), j["face_deviation_p90"].get<double>());
  std::printf("  %-22s %.3g deg\n", "point fold angle used", j["point_fold_angle_used"].get<double>());
  line("boundary loops before", "boundary_loops_before");
  line("holes filled", "holes_filled");
  line("components removed", "components_removed");
  line("faces removed", "faces_removed");
  line("faces", "faces");
  line("vertices", "vertices");
  line("components", "components");
  line("boundary loops", "boundary_loops");
  line("Euler characteristic", "euler_characteristic");
  std::printf("  timings (s)\n");
  for (const auto& [step, seconds] : j["timings"].items())
    std::printf("    %-20s %.3f\n", step.c_str(), seconds.get<double>());
}

bool parse_bool(const std::string& text, const std::string& flag) {
  if (text == "true" || text == "1" || text == "yes") return true;
  if (text == "false" || text == "0" || text == "no") return false;
  throw CLI::ValidationError(flag, "expected true or false, got '" + text + "'");
}

const RegisterCommand registration(40, "triangulate", [](CLI::App& app) {
  auto o = std::make_shared<TriangulateOptions>();
  TriangulateParams& p = o->params;
  CLI::App* sub = app.add_subcommand("triangulate", "Triangulate a point cloud (greedy projection) into a clean mesh");
  sub->add_option("INPUT", o->input, "point cloud (.pcd .ply .xyz)")->required();
  sub->add_option("OUTPUT", o->output, "mesh (.ply .obj .off .stl); never an input file")->required();
  auto* normal_k = sub->add_option("--normal-k", p.normal_k, "neighbours per estimated normal")
                       ->check(CLI::Range(3, 100000))
                       ->capture_default_str();
  auto* normal_radius = sub->add_option("--normal-radius", p.normal_radius, "estimate normals over this radius instead")
                            ->check(CLI::PositiveNumber);
  normal_k->excludes(normal_radius);
  sub->add_option("--orientation", o->orientation,
                  "normal signs: viewpoint (PCD VIEWPOINT), propagate (MST, Hoppe 1992), auto (a stated viewpoint or an "
                  "organized cloud's sensor, else MST and outward per component)")
      ->check(CLI::IsMember({"auto", "viewpoint", "propagate"}))
      ->capture_default_str();
  sub->add_option("--search-radius", o->search_radius,
                  "longest edge, or auto = 2 x mu x mean nearest-neighbour spacing")
      ->capture_default_str();
  sub->add_option("--mu", p.mu, "neighbourhood radius in units of the nearest-neighbour distance")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--max-neighbors", p.max_nearest_neighbors, "neighbours considered per point")
      ->check(CLI::Range(3, 100000))
      ->capture_default_str();
  sub->add_option("--max-surface-angle", p.max_surface_angle, "ignore neighbours whose normal deviates more (deg)")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  sub->add_option("--min-angle", p.min_angle, "smallest triangle angle aimed for (deg)")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  sub->add_option("--max-angle", p.max_angle, "largest triangle angle (deg)")
      ->check(CLI::Range(60.0, 180.0))
      ->capture_default_str();
  sub->add_option_function<std::string>(
         "--normal-consistency",
         [o](const std::string& v) { o->params.normal_consistency = parse_bool(v, "--normal-consistency"); },
         "true: trust the normal signs, oriented before greedy projection; false: PCL may flip them (default true)")
      ->type_name("true|false");
  sub->add_option_function<std::string>(
         "--consistent-vertex-ordering",
         [o](const std::string& v) {
           o->params.consistent_vertex_ordering = parse_bool(v, "--consistent-vertex-ordering");
         },
         "PCL's own vertex ordering (default true; orientation is repaired afterwards anyway)")
      ->type_name("true|false");
  sub->add_option("--voxel", p.voxel_size, "voxel-grid leaf size for downsampling (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--keep-duplicates", o->keep_duplicates, "do not remove exact duplicate points");
  sub->add_option("--fold-angle", p.fold_angle,
                  "remove faces whose normal is more than the fold angle, at most this, from their neighbours' "
                  "(deg; 180: no repair at all)")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  sub->add_option("--fold-angle-min", p.fold_angle_min,
                  "on scans with little noise the fold angle drops towards this (deg; >= --fold-angle: fixed)")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  sub->add_option("--point-fold-angle", p.point_fold_angle,
                  "remove faces more than this (or the fold angle when lower) from their points' normals (deg)")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  sub->add_option("--max-hole-edges", p.max_hole_edges, "close boundary loops of at most this many edges (0: none)")
      ->check(CLI::Range(std::size_t{0}, kMaxHoleEdges))
      ->capture_default_str();
  sub->add_option("--min-component-faces", p.min_component_faces, "remove components with fewer faces (0: keep all)")
      ->capture_default_str();
  sub->add_option("--threads", p.threads, "OpenMP threads (0: OMP_NUM_THREADS or all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--json", o->json, "print the report as JSON");

  sub->callback([o] {
    TriangulateParams params = o->params;
    params.remove_duplicates = !o->keep_duplicates;
    if (o->search_radius == "auto") {
      params.search_radius = 0.0;
    } else {
      try {
        std::size_t used = 0;
        params.search_radius = std::stod(o->search_radius, &used);
        if (used != o->search_radius.size() || !(params.search_radius > 0.0)) throw std::invalid_argument("");
      } catch (const std::exception&) {
        throw CLI::ValidationError("--search-radius", "expected a positive number or 'auto', got '" +
                                                          o->search_radius + "'");
      }
    }
    params.orientation = o->orientation == "viewpoint"   ? NormalOrientation::Viewpoint
                         : o->orientation == "propagate" ? NormalOrientation::Propagate
                                                         : NormalOrientation::Auto;

    auto start = std::chrono::steady_clock::now();
    const PointCloud cloud = read_cloud(o->input);
    const double read_seconds = seconds_since(start);
    TriangulateResult result;
    try {
      result = triangulate(cloud, params);
    } catch (const Error& e) {
      throw Error(e.what(), o->input);
    }

    check_finite_json(report_json(*o, result.report, read_seconds, 0.0), "triangulate report");  // before writing
    start = std::chrono::steady_clock::now();
    std::vector<Color> colors;
    MeshAttributes attributes;
    if (!cloud.colors.empty() && extension_of(o->output) == "ply") {
      colors.reserve(result.source_indices.size());
      for (std::size_t source : result.source_indices) {
        const std::uint32_t c = cloud.colors[source];
        colors.push_back({static_cast<std::uint8_t>(c >> 16), static_cast<std::uint8_t>(c >> 8),
                          static_cast<std::uint8_t>(c)});
      }
      attributes.vertex_colors = &colors;
    }
    write_mesh(result.mesh, o->output, {}, attributes);
    const double write_seconds = seconds_since(start);

    const nlohmann::ordered_json j = report_json(*o, result.report, read_seconds, write_seconds);
    check_finite_json(j, "triangulate report");
    if (o->json) std::cout << j.dump(2) << "\n";
    else print_text(j);
  });
});

}  // namespace
}  // namespace gmnf::cli
