// gmnf denoise INPUT OUTPUT [--method guided] [filter options | --set NAME=VALUE ...]
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/io/report_check.hpp"
#include "gmnf/core/log.hpp"
#include "gmnf/filter/auto_parameters.hpp"
#include "gmnf/filter/denoise.hpp"
#include "gmnf/filter/guided_filter.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/io/mesh_soup_io.hpp"

namespace gmnf::cli {
namespace {

// What the reader changed or left out of the input's faces.
void warn_about_faces(const std::string& input, const FaceInsertionReport& faces) {
  if (faces.faces_reoriented > 0)
    log::warning(input + ": " + std::to_string(faces.faces_reoriented) +
                 " faces were turned to agree with their neighbours' corner order");
  if (faces.faces_lost() > 0)
    log::warning(input + ": " + std::to_string(faces.faces_lost()) +
                 " faces could not be used (refused, degenerate or duplicate)");
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct DenoiseOptions {
  std::string input;
  std::string output;
  std::string method = "guided";
  GuidedFilterParams params;
  std::string neighborhood = "geometric";
  std::string guidance = "patch";
  std::string scheme = "local";
  std::string vertex_update = "paper";
  std::string solver = "cg";
  std::vector<std::string> settings;  ///< --set NAME=VALUE for the comparison methods
  bool auto_parameters = false;
  std::string auto_method = "recorrupted";
  std::size_t auto_probe_faces = AutoRules{}.probe_faces;
  bool stop_when_converged = false;
  double stop_change_deg = kConvergedChangeDeg;
  bool json = false;
  bool quiet = false;
};

/// The guided filter's own options; the other methods take --set instead.
const char* const kGuidedOptions[] = {"--normal-iterations", "--vertex-iterations", "--sigma-r",  "--sigma-s",
                                      "--radius",            "--neighborhood",      "--guidance", "--fix-boundary",
                                      "--limit-boundary-drift", "--scheme",         "--smoothness", "--solver",
                                      "--vertex-update", "--stop-when-converged", "--stop-change", "--auto", "--auto-method", "--auto-probe-faces", "--white-threshold"};

bool is_guided(const std::string& method) { return method == "guided" || method == "bilateral-normal"; }

/// `gmnf denoise --help` lists every method's parameters from the registry.
std::string methods_help() {
  std::string text = "Methods and their --set parameters (defaults in brackets):\n";
  for (const DenoiseMethod& m : denoise_methods()) {
    text += "  " + m.name + ": " + m.summary + " (" + m.reference + ")\n";
    if (is_guided(m.name)) {
      text += "      takes the named options above\n";
      continue;
    }
    for (const MethodParameter& p : m.parameters)
      if (p.name != "threads") text += "      " + p.name + " [" + p.default_value + "]  " + p.help + "\n";
  }
  return text;
}

nlohmann::json values_json(const ParameterValues& values) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, value] : values) j[name] = value;
  return j;
}

/// A comparison method (not the guided filter) through the registry.
void run_registered(const DenoiseOptions& o, CLI::App* sub) {
  for (const char* option : kGuidedOptions)
    if (sub->count(option) > 0)
      throw Error(std::string(option) + " is an option of the guided filter; use --set NAME=VALUE with --method " +
                  o.method);
  const DenoiseMethod& method = denoise_method(o.method);
  ParameterValues values;
  for (const std::string& text : o.settings) values.push_back(parse_parameter_assignment(text));
  if (sub->count("--threads") > 0) values.emplace_back("threads", std::to_string(o.params.threads));
  method.check(values);  // before reading anything
  MeshSoupReadResult read = read_mesh_soup(o.input);
  warn_about_faces(o.input, read.faces);
  TriangleSoup& soup = read.soup;
  DenoiseReport report;
  try {
    report = method.run(soup.positions, soup.triangles, values);
  } catch (const Error& e) {
    throw Error(e.reason(), o.input, e.element());
  }
  const ParameterValues used = method.resolve(values);
  const nlohmann::json summary{{"method", o.method},
                               {"faces", report.faces},
                               {"vertices", report.vertices},
                               {"threads", report.threads},
                               {"iterations", report.iterations},
                               {"length_unit", report.length_unit},
                               {"parameters", values_json(used)},
                               {"seconds", {{"total", report.total_seconds}, {"setup", report.setup_seconds}}}};
  check_finite_json(summary, "denoise report");  // before the mesh is written
  write_mesh(soup, o.output);
  if (o.json) {
    std::cout << summary.dump(2) << "\n";
  } else if (!o.quiet) {
    std::string parameters;
    for (const auto& [name, value] : used) parameters += (parameters.empty() ? "" : ", ") + name + " " + value;
    std::fprintf(stderr, "%s (%s): %zu faces, %zu vertices, %d threads\n  %s\n  time %.3f s (setup %.3f)\n",
                 o.method.c_str(), method.reference.c_str(), report.faces, report.vertices, report.threads,
                 parameters.c_str(), report.total_seconds, report.setup_seconds);
  }
}

void print_report(const FilterReport& r, const std::string& method) {
  const IterationTiming t = r.sum();
  std::fprintf(stderr,
               "%s: %zu faces, %zu vertices, %d threads\n"
               "  scheme %s%s, vertex update %s (faces folded by the update: %zu)\n"
               "  normal_iterations %d, vertex_iterations %d, sigma_r %g, neighborhood %s, guidance %s%s\n"
               "  mean centroid distance %.6g -> radius %.6g (%.3g x), sigma_s %.6g .. %.6g (%.3g x)\n"
               "  mean neighbourhood %.1f faces\n"
               "  time %.3f s: setup %.3f, normals %.3f, guidance %.3f, filtering %.3f, vertex update %.3f\n",
               method.c_str(), r.faces, r.vertices, r.threads, to_string(r.params.scheme).c_str(),
               r.params.scheme == Scheme::Global
                   ? (", smoothness " + std::to_string(r.params.smoothness) + ", " + to_string(r.params.solver) + " " +
                      std::to_string(r.solver_iterations) + " iterations")
                         .c_str()
                   : "",
               to_string(r.params.vertex_update).c_str(), r.faces_folded_by_update, r.params.normal_iterations,
               r.params.vertex_iterations, r.params.sigma_r, to_string(r.params.neighborhood).c_str(),
               to_string(r.params.guidance).c_str(), r.params.fix_boundary ? ", boundary fixed" : "",
               r.mean_centroid_distance, r.radius, r.params.radius_scale, r.sigma_s_first, r.sigma_s_last,
               r.params.sigma_s_scale, r.mean_neighborhood_size, r.total_seconds, r.setup_seconds, t.normals,
               t.guidance, t.filtering, t.vertex_update);
}

nlohmann::json report_json(const FilterReport& r, const std::string& method) {
  const IterationTiming t = r.sum();
  return {{"method", method},
          {"faces", r.faces},
          {"vertices", r.vertices},
          {"threads", r.threads},
          {"normal_iterations", r.params.normal_iterations},
          {"vertex_iterations", r.params.vertex_iterations},
          {"sigma_r", r.params.sigma_r},
          {"sigma_s_scale", r.params.sigma_s_scale},
          {"radius_scale", r.params.radius_scale},
          {"neighborhood", to_string(r.params.neighborhood)},
          {"guidance", to_string(r.params.guidance)},
          {"fix_boundary", r.params.fix_boundary},
          {"limit_boundary_drift", r.params.limit_boundary_drift},
          {"boundary_vertices_limited", r.boundary_vertices_limited},
          {"scheme", to_string(r.params.scheme)},
          {"smoothness", r.params.smoothness},
          {"solver", to_string(r.params.solver)},
          {"solver_iterations", r.solver_iterations},
          {"solver_residual", r.solver_residual},
          {"vertex_update", to_string(r.params.vertex_update)},
          {"faces_folded_by_update", r.faces_folded_by_update},
          {"vertex_moves_shortened", r.vertex_moves_shortened},
          {"mean_centroid_distance", r.mean_centroid_distance},
          {"radius", r.radius},
          {"sigma_s_first", r.sigma_s_first},
          {"sigma_s_last", r.sigma_s_last},
          {"mean_neighborhood_size", r.mean_neighborhood_size},
          {"normal_iterations_run", r.normal_iterations_run},
          {"stop_change_deg", r.params.stop_change_deg},
          {"converged", r.converged},
          {"normal_change_deg", r.normal_change_deg},
          {"stop_when_residual_white", r.params.stop_when_residual_white},
          {"residual_correlation", r.residual_correlation},
          {"residual_value_correlation", r.residual_value_correlation},
          {"seconds",
           {{"total", r.total_seconds},
            {"setup", r.setup_seconds},
            {"setup_order", r.order_seconds},
            {"setup_adjacency", r.adjacency_seconds},
            {"setup_neighborhoods", r.neighborhood_seconds},
            {"setup_patches", r.patch_seconds},
            {"normals", t.normals},
            {"guidance", t.guidance},
            {"filtering", t.filtering},
            {"vertex_update", t.vertex_update}}}};
}

nlohmann::json auto_report_json(const AutoParameters& chosen, const GuidedFilterParams& used,
                                const std::vector<std::string>& given) {
  std::string reason = chosen.reason;
  if (!given.empty()) {
    reason += "; given on the command line:";
    for (const std::string& option : given)
      reason += " " + option + (option == "--normal-iterations" ? " (the most the count may be)"
                                : option == "--sigma-r"          ? " (the only sigma_r probed)"
                                                                 : " (not chosen)");
  }
  nlohmann::json probes = nlohmann::json::array();
  for (const RecorruptionProbe& probe : chosen.probes)
    probes.push_back({{"sigma_r", probe.sigma_r},
                      {"best_iterations", probe.best_iterations},
                      {"best_score", probe.best_score},
                      {"still_falling", probe.still_falling},
                      {"scores", probe.scores}});
  return {{"method", to_string(chosen.method)},
          {"noise_estimate", chosen.noise_estimate},
          {"noise_rms", chosen.noise_rms},
          {"probes", probes},
          {"probe_faces", chosen.probe_faces},
          {"probe_scored_vertices", chosen.probe_scored_vertices},
          {"count_by_whiteness", chosen.count_by_whiteness},
          {"choose_seconds", chosen.choose_seconds},
          {"mean_edge_length", chosen.mean_edge_length},
          {"boundary_vertex_fraction", chosen.boundary_vertex_fraction},
          {"residual_correlation", chosen.residual_correlation},
          {"residual_profile", chosen.residual_profile},
          {"recorruption_passes", chosen.recorruption_passes},
          // The count run, or with count_by_whiteness the most the whiteness test may run.
          {"normal_iterations", used.normal_iterations},
          {"sigma_r", used.sigma_r},
          {"limit_boundary_drift", used.limit_boundary_drift},
          {"white_threshold", used.residual_white_threshold},
          {"white_value_threshold", used.residual_white_value_threshold},
          {"reason", reason},
          {"given", given}};
}

const RegisterCommand registration(30, "denoise", [](CLI::App& app) {
  auto o = std::make_shared<DenoiseOptions>();
  CLI::App* sub = app.add_subcommand("denoise", "Denoise a mesh (guided mesh normal filtering by default)");
  sub->add_option("INPUT", o->input, "noisy mesh (.obj .ply .off .stl)")->required();
  sub->add_option("OUTPUT", o->output, "denoised mesh (.ply .obj .off .stl); never an input file")->required();
  sub->add_option("--method", o->method, "denoising method")
      ->check(CLI::IsMember(denoise_method_names()))
      ->capture_default_str();
  sub->add_option("--normal-iterations", o->params.normal_iterations, "normal filtering iterations (k_iter)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--vertex-iterations", o->params.vertex_iterations, "vertex update steps per iteration (Eq. 6)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--sigma-r", o->params.sigma_r, "range kernel width (Eq. 2)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--sigma-s", o->params.sigma_s_scale,
                  "spatial kernel width, in mean distances between adjacent face centroids")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--radius", o->params.radius_scale,
                  "geometric neighbourhood radius, in mean distances between adjacent face centroids")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--neighborhood", o->neighborhood, "faces in the bilateral sum")
      ->check(CLI::IsMember({"geometric", "topological"}))
      ->capture_default_str();
  sub->add_option("--guidance", o->guidance, "range kernel input: patch (the paper), self (Zheng et al. 2011), none")
      ->check(CLI::IsMember({"patch", "self", "none"}))
      ->capture_default_str();
  sub->add_flag("--fix-boundary", o->params.fix_boundary, "keep boundary vertices in place");
  sub->add_flag("--limit-boundary-drift", o->params.limit_boundary_drift,
                "open meshes (scans): boundary vertices move no further than 90 % of the interior vertices do");
  sub->add_option("--scheme", o->scheme,
                  "local (Eq. 4) or global (one linear solve per iteration; default --normal-iterations 1)")
      ->check(CLI::IsMember({"local", "global"}))
      ->capture_default_str();
  sub->add_option("--smoothness", o->params.smoothness, "global scheme: lambda of the linear system, in (0, 1]")
      ->capture_default_str();
  sub->add_option("--solver", o->solver, "global scheme: cg (preconditioned conjugate gradient) or cholesky")
      ->check(CLI::IsMember({"cg", "cholesky"}))
      ->capture_default_str();
  sub->add_option("--vertex-update", o->vertex_update,
                  "paper (Eq. 6), flip-safe (moves shortened where they would fold a face) or no-turnover "
                  "(where they would turn a face over; what --auto uses)")
      ->check(CLI::IsMember({"paper", "flip-safe", "no-turnover"}))
      ->capture_default_str();
  sub->add_flag("--auto", o->auto_parameters,
                "choose sigma_r and the normal iterations from the mesh (no ground truth; docs/auto_parameters.md); "
                "--normal-iterations is then the most, --sigma-r the only one probed, other options given as well "
                "override the choice");
  sub->add_option("--auto-method", o->auto_method,
                  "with --auto: recorrupted (probe runs on the input with extra noise pick sigma_r and the count) "
                  "or whiteness (sigma_r 0.2, iterate until the residual is white, at most 75; cheaper)")
      ->check(CLI::IsMember({"recorrupted", "whiteness"}))
      ->capture_default_str();
  sub->add_option("--auto-probe-faces", o->auto_probe_faces,
                  "with --auto (recorrupted): larger meshes are probed on a sample of this many faces, at least "
                  "2500 (0: the whole mesh)")
      ->capture_default_str();
  sub->add_option("--white-threshold", o->params.residual_white_threshold,
                  "with --auto-method whiteness (or --auto on a mesh without measurable noise): stop once the "
                  "residual's sign correlation between edge neighbours reaches this (and its value correlation "
                  "reaches 0)")
      ->check(CLI::Range(-1.0, 1.0))
      ->capture_default_str();
  sub->add_flag("--stop-when-converged", o->stop_when_converged,
                "stop before --normal-iterations once an iteration changes the normals by less than "
                "--stop-change degrees (area-weighted mean)");
  sub->add_option("--stop-change", o->stop_change_deg,
                  "the convergence tolerance of --stop-when-converged, degrees")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--threads", o->params.threads, "OpenMP threads (0: all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--set", o->settings,
                  "NAME=VALUE: a parameter of a method other than guided/bilateral-normal (repeatable)");
  sub->footer(methods_help());
  sub->add_flag("--json", o->json, "print the parameters used and timings as JSON on stdout");
  sub->add_flag("--quiet", o->quiet, "print nothing but errors");
  sub->callback([o, sub] {
    if (!is_guided(o->method)) return run_registered(*o, sub);
    if (!o->settings.empty())
      throw Error("--set is for the comparison methods; the guided filter takes its named options");
    o->params.neighborhood = parse_neighborhood(o->neighborhood);
    o->params.guidance = o->method == "bilateral-normal" ? Guidance::Self : parse_guidance(o->guidance);
    o->params.scheme = parse_scheme(o->scheme);
    o->params.solver = parse_global_solver(o->solver);
    o->params.vertex_update = parse_vertex_update(o->vertex_update);
    if (sub->count("--normal-iterations") == 0)
      o->params.normal_iterations = default_normal_iterations(o->params.scheme);
    if (sub->count("--stop-change") > 0 && !o->stop_when_converged)
      throw Error("--stop-change is the tolerance of --stop-when-converged; give both");
    if (o->stop_when_converged) o->params.stop_change_deg = o->stop_change_deg;
    validate(o->params);  // before reading anything
    const auto read_start = std::chrono::steady_clock::now();
    MeshSoupReadResult read = read_mesh_soup(o->input);
    const double read_seconds = seconds_since(read_start);
    warn_about_faces(o->input, read.faces);
    FilterReport report;
    nlohmann::json auto_json;
    try {
      if (o->auto_parameters) {
        AutoRules rules;
        rules.method = parse_auto_method(o->auto_method);
        rules.probe_faces = o->auto_probe_faces;
        // What the user gave explicitly stays as given, and the report says so.
        std::vector<std::string> given;
        if (sub->count("--normal-iterations") > 0) {
          rules.max_normal_iterations = o->params.normal_iterations;
          given.emplace_back("--normal-iterations");
        }
        if (sub->count("--sigma-r") > 0) {  // probed alone (the probe then picks the count)
          rules.sigma_r_candidates = {o->params.sigma_r};
          rules.sigma_r = o->params.sigma_r;
          given.emplace_back("--sigma-r");
        }
        const AutoParameters chosen = choose_parameters(read.soup.positions, read.soup.triangles, o->params, rules);
        GuidedFilterParams p = chosen.params;
        auto keep = [&](const char* option, auto apply) {
          if (sub->count(option) == 0) return;
          apply();
          given.emplace_back(option);
        };
        keep("--vertex-update", [&] { p.vertex_update = o->params.vertex_update; });
        keep("--limit-boundary-drift", [&] { p.limit_boundary_drift = true; });
        keep("--white-threshold", [&] { p.residual_white_threshold = o->params.residual_white_threshold; });
        o->params = p;
        auto_json = auto_report_json(chosen, p, given);
      }
      report = guided_filter(read.soup.positions, read.soup.triangles, o->params);
    } catch (const Error& e) {
      throw Error(e.reason(), o->input, e.element());
    }
    nlohmann::json summary = report_json(report, o->method);
    if (o->auto_parameters) {
      auto_json["normal_iterations_run"] = report.normal_iterations_run;
      auto_json["residual_white"] = report.residual_white;
      summary["auto"] = auto_json;
    }
    check_finite_json(summary, "denoise report");  // before the mesh is written
    const auto write_start = std::chrono::steady_clock::now();
    write_mesh(read.soup, o->output);
    // What the process spent around the filter (scripts/bench --process).
    summary["seconds"]["read"] = read_seconds;
    summary["seconds"]["write"] = seconds_since(write_start);
    if (o->json) std::cout << summary.dump(2) << "\n";
    else if (!o->quiet) print_report(report, o->method);
  });
});

}  // namespace
}  // namespace gmnf::cli
