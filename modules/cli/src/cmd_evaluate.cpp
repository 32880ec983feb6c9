// gmnf evaluate RESULT --truth TRUTH: normal error, exact distances, flips, error-coloured mesh.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <variant>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/io/atomic_file.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/io/report_check.hpp"
#include "gmnf/metrics/evaluate.hpp"

namespace gmnf::cli {
namespace {

struct EvaluateOptions {
  std::string result, truth, colored;
  std::string color_by = "distance";
  double color_max = 0.0;
  bool json = false;
  EvaluationParams params;
};

nlohmann::ordered_json summary_json(const EvaluationReport& report) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [key, value] : summary_fields(report)) std::visit([&, &k = key](const auto& v) { j[k] = v; }, value);
  return j;
}

void write_colored(const TriangleSoup& soup, const EvaluationReport& report, const EvaluateOptions& o) {
  if (extension_of(o.colored) != "ply") throw Error("an error-coloured mesh is written as .ply", o.colored);
  const std::vector<double>& values = o.color_by == "angle" ? report.vertex_angle_deg : report.vertex_distance;
  const double max_value = o.color_max > 0.0 ? o.color_max : largest_value(values);
  const std::vector<Color> colors = error_colors(values, max_value);
  MeshAttributes attributes;
  attributes.vertex_colors = &colors;
  write_mesh(soup, o.colored, {}, attributes);
  std::fprintf(stderr, "gmnf: wrote %s (vertex colours: %s, blue 0 to red %.6g)\n", o.colored.c_str(),
               o.color_by.c_str(), max_value);
}

void print_text(const EvaluateOptions& o, const EvaluationReport& r) {
  std::printf("%s against %s\n", o.result.c_str(), o.truth.c_str());
  std::printf("  faces, vertices       %zu, %zu\n", r.faces, r.vertices);
  std::printf("  correspondence        %s\n", correspondence_name(r.correspondence));
  if (r.compared_faces > 0)
    std::printf("  mean angle (delta)    %.6g deg over %zu faces\n", r.mean_angle_deg, r.compared_faces);
  else  // JSON: null
    std::printf("  mean angle (delta)    n/a (no face pair with two non-degenerate normals)\n");
  std::printf("  D_mean                %.6g (%.6g of the truth's bbox diagonal %.6g)\n", r.d_mean, r.d_mean_rel,
              r.truth_diagonal);
  std::printf("  D_max                 %.6g (%.6g)\n", r.d_max, r.d_max_rel);
  std::printf("  flipped faces         %zu\n", r.flipped_faces);
  std::printf("  degenerate faces      %zu (truth: %zu)\n", r.degenerate_faces, r.truth_degenerate_faces);
  std::printf("  seconds               index %.3f, distances %.3f, angles %.3f\n", r.seconds_index,
              r.seconds_distances, r.seconds_angles);
}

const RegisterCommand registration(50, "evaluate", [](CLI::App& app) {
  auto o = std::make_shared<EvaluateOptions>();
  CLI::App* sub = app.add_subcommand("evaluate", "Measure a mesh against its ground truth (delta, D_mean, D_max)");
  sub->add_option("RESULT", o->result, "mesh to measure (.obj .ply .off .stl)")->required();
  sub->add_option("--truth", o->truth, "ground-truth mesh")->required();
  sub->add_flag("--json", o->json, "print JSON instead of text");
  sub->add_option("--colored", o->colored, "also write RESULT coloured by error, blue (0) to red (max), as .ply");
  sub->add_option("--color-by", o->color_by, "per-vertex error to colour by: distance or angle")
      ->check(CLI::IsMember({"distance", "angle"}))
      ->default_val(o->color_by);
  sub->add_option("--color-max", o->color_max, "error shown as red (default: the largest)");
  const std::map<std::string, Correspondence> modes{{"auto", Correspondence::Automatic},
                                                    {"index", Correspondence::Index},
                                                    {"closest", Correspondence::Closest}};
  sub->add_option("--correspondence", o->params.correspondence,
                  "auto (index when the faces are the same, else closest), index, closest")
      ->transform(CLI::CheckedTransformer(modes, CLI::ignore_case))
      ->default_str("auto");
  sub->callback([o] {
    const MeshFileData result = read_oriented_mesh_file(o->result);
    register_input(o->result);
    const MeshFileData truth = read_oriented_mesh_file(o->truth);
    register_input(o->truth);
    EvaluationReport report;
    try {
      report = evaluate(result.soup, truth.soup, o->params);
    } catch (const Error& e) {
      const bool about_truth = e.element() == "truth" || e.reason().find("ground truth") != std::string::npos;
      throw Error(e.reason(), about_truth ? o->truth : o->result, e.element());
    }
    const nlohmann::ordered_json summary = summary_json(report);
    check_finite_json(summary, "evaluate report");  // before anything is written
    if (!o->colored.empty()) write_colored(result.soup, report, *o);
    if (o->json) std::cout << summary.dump(2) << "\n";
    else print_text(*o, report);
  });
});

}  // namespace
}  // namespace gmnf::cli
