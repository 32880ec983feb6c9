// gmnf compare: every denoising method over (noisy, truth) pairs, at default
// parameters and optionally best-of-sweep (Zhang et al. 2015, Table 1 protocol),
// into a Markdown and a CSV table, and an HTML page with a thumbnail per result.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "command.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/filter/denoise.hpp"
#include "gmnf/io/atomic_file.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/io/report_check.hpp"
#if __has_include("gmnf/metrics/evaluate.hpp")
#include "gmnf/metrics/evaluate.hpp"
#define GMNF_COMPARE_HAS_METRICS 1
#include "gmnf/pipeline/html_report.hpp"
#include "gmnf/render/rasterizer.hpp"
#else
#define GMNF_COMPARE_HAS_METRICS 0
#endif

namespace gmnf::cli {
namespace {

namespace fs = std::filesystem;

struct CompareOptions {
  std::vector<std::string> data_dirs;
  std::vector<std::string> pairs;       ///< NOISY TRUTH, NOISY TRUTH, ...
  std::vector<std::string> methods;     ///< empty: all
  std::vector<std::string> settings;    ///< METHOD:NAME=VALUE
  std::vector<std::string> sweep_axes;  ///< METHOD:NAME=V1,V2,...
  std::vector<std::string> sweep_methods;  ///< methods whose sweep runs (empty: all)
  std::string correspondence = "auto";
  bool sweep = false;
  std::string markdown, csv, html;
  double color_max = 30.0;  ///< --html: error shown red in every thumbnail, degrees
  std::string view = "30,20";
  int threads = 0;
  bool quiet = false;
};

struct Model {
  std::string name;
  std::string noisy_path, truth_path;
  TriangleSoup noisy, truth;
  Correspondence correspondence = Correspondence::Index;  ///< how results meet the truth (resolved)
};

/// One method on one model with one parameter set, measured.
struct Result {
  std::string model, method;
  std::string parameters;  ///< the values that differ from the defaults, "name=value ..."
  double delta = NAN;      ///< mean face-normal angle, degrees; NaN when no face could be compared
  double d_mean = NAN, d_max = NAN, d_mean_rel = NAN, d_max_rel = NAN;
  std::size_t flipped = 0;
  double seconds = 0.0;
  int runs = 1;            ///< parameter sets tried (best-of-sweep)
  std::string thumbnail;   ///< --html: PNG data URI of the result coloured by its face errors
};

/// --html: how thumbnails are drawn (none when html is off).
struct Thumbnails {
  bool enabled = false;
  double color_max = 30.0;
  ViewDirection view;
};

/// The folder name for ".../Fandisk0.3/Noisy.obj", else the file's stem.
std::string model_name(const fs::path& noisy) {
  const std::string stem = noisy.stem().string();
  if ((stem == "Noisy" || stem == "noisy") && noisy.has_parent_path() && !noisy.parent_path().filename().empty())
    return noisy.parent_path().filename().string();
  return stem;
}

std::vector<std::pair<std::string, std::string>> collect_pairs(const CompareOptions& o) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const std::string& dir : o.data_dirs) {
    std::vector<fs::path> folders;
    if (fs::exists(fs::path(dir) / "Noisy.obj")) folders.push_back(dir);
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (entry.is_directory() && fs::exists(entry.path() / "Noisy.obj") && fs::exists(entry.path() / "Original.obj"))
        folders.push_back(entry.path());
    if (ec) throw Error("cannot list the folder: " + ec.message(), dir);
    if (folders.empty()) throw Error("no Noisy.obj/Original.obj pairs in the folder or its subfolders", dir);
    std::sort(folders.begin(), folders.end());
    for (const fs::path& f : folders) pairs.emplace_back((f / "Noisy.obj").string(), (f / "Original.obj").string());
  }
  if (o.pairs.size() % 2 != 0) throw Error("--pair takes two files: NOISY TRUTH");
  for (std::size_t k = 0; k < o.pairs.size(); k += 2) pairs.emplace_back(o.pairs[k], o.pairs[k + 1]);
  if (pairs.empty()) throw Error("nothing to compare: give --data DIR or --pair NOISY TRUTH");
  return pairs;
}

/// "METHOD:REST" -> (METHOD, REST), METHOD checked against the registry.
std::pair<std::string, std::string> split_method(const std::string& text, const char* option) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos || colon == 0)
    throw Error(std::string(option) + " expects METHOD:NAME=VALUE, got '" + text + "'");
  const std::string method = text.substr(0, colon);
  denoise_method(method);
  return {method, text.substr(colon + 1)};
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) items.push_back(item);
  return items;
}

/// Every run of a method: the default set first, then the sweep's sets.
struct MethodPlan {
  const DenoiseMethod* method = nullptr;
  ParameterValues fixed;               ///< --set values and threads, applied to every run
  std::vector<ParameterValues> sweep;  ///< the sweep's sets (empty without --sweep)
};

std::vector<MethodPlan> plan(const CompareOptions& o) {
  std::vector<std::string> names = o.methods.empty() ? denoise_method_names() : o.methods;
  std::vector<MethodPlan> plans;
  for (const std::string& name : names) {
    MethodPlan p;
    p.method = &denoise_method(name);
    for (const std::string& s : o.settings) {
      const auto [method, assignment] = split_method(s, "--set");
      if (method == name) p.fixed.push_back(parse_parameter_assignment(assignment));
    }
    p.fixed.emplace_back("threads", std::to_string(o.threads));
    const bool swept = o.sweep_methods.empty() ||
                       std::find(o.sweep_methods.begin(), o.sweep_methods.end(), name) != o.sweep_methods.end();
    if (o.sweep && swept) {
      ParameterSweep axes = p.method->sweep;
      for (const std::string& s : o.sweep_axes) {
        const auto [method, assignment] = split_method(s, "--sweep-values");
        if (method != name) continue;
        const std::pair<std::string, std::string> axis_text = parse_parameter_assignment(assignment);
        const std::string parameter = axis_text.first;
        const std::vector<std::string> list = split_list(axis_text.second);
        if (list.empty()) throw Error("--sweep-values " + s + ": no values");
        auto axis = std::find_if(axes.begin(), axes.end(), [&](const auto& a) { return a.first == parameter; });
        if (axis != axes.end()) axis->second = list;
        else axes.emplace_back(parameter, list);
      }
      p.sweep = expand_sweep(axes);
    }
    // Validate every run before anything is read or computed.
    p.method->check(p.fixed);
    for (const ParameterValues& set : p.sweep) {
      ParameterValues all = p.fixed;
      all.insert(all.end(), set.begin(), set.end());
      p.method->check(all);
    }
    plans.push_back(std::move(p));
  }
  for (const std::string& s : o.settings) split_method(s, "--set");
  for (const std::string& s : o.sweep_axes) split_method(s, "--sweep-values");
  return plans;
}

std::string describe(const ParameterValues& values) {
  std::string text;
  for (const auto& [name, value] : values)
    if (name != "threads") text += (text.empty() ? "" : " ") + name + "=" + value;
  return text;
}

void measure(const TriangleSoup& result, const Model& model, Result& r, const Thumbnails& thumbnails) {
#if GMNF_COMPARE_HAS_METRICS
  EvaluationParams params;
  params.correspondence = model.correspondence;
  const EvaluationReport e = evaluate(result, model.truth, params);
  if (thumbnails.enabled) {  // one camera per model (the truth's box), one colour scale for all
    RenderParams rp;
    rp.width = 240;
    rp.height = 180;
    rp.view = thumbnails.view;
    rp.bounds = bounds_of(model.truth.positions);
    rp.margin = 0.05;
    const std::vector<Rgb> colors = error_colors(e.face_angle_deg, thumbnails.color_max);
    r.thumbnail = png_data_uri(render_mesh(result.positions, result.triangles, rp, &colors));
  }
  r.delta = e.mean_angle_deg;
  r.d_mean = e.d_mean;
  r.d_max = e.d_max;
  r.d_mean_rel = e.d_mean_rel;
  r.d_max_rel = e.d_max_rel;
  r.flipped = e.flipped_faces;
#else
  (void)thumbnails;
  // Without the metrics module: delta and flips, face i against face i.
  const std::vector<Vec3> a = face_normals(result.positions, result.triangles);
  const std::vector<Vec3> b = face_normals(model.truth.positions, model.truth.triangles);
  double sum = 0.0;
  std::size_t counted = 0;
  r.flipped = 0;
  for (std::size_t f = 0; f < a.size(); ++f) {
    if (a[f].squaredNorm() == 0.0 || b[f].squaredNorm() == 0.0) continue;
    const double c = std::clamp(a[f].dot(b[f]), -1.0, 1.0);
    sum += std::acos(c);
    ++counted;
    if (c < 0.0) ++r.flipped;
  }
  r.delta = counted ? sum / static_cast<double>(counted) * 180.0 / M_PI : NAN;
#endif
}

Result run_once(const Model& model, const MethodPlan& p, const ParameterValues& extra, const Thumbnails& thumbnails) {
  ParameterValues values = p.fixed;
  values.insert(values.end(), extra.begin(), extra.end());
  TriangleSoup work = model.noisy;
  Result r;
  r.model = model.name;
  r.method = p.method->name;
  r.parameters = describe(extra);
  const auto start = std::chrono::steady_clock::now();
  try {
    p.method->run(work.positions, work.triangles, values);
  } catch (const Error& e) {
    throw Error(p.method->name + ": " + e.reason(), model.noisy_path, e.element());
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  measure(work, model, r, thumbnails);
  return r;
}

/// The results of every set of `sweep`, in its order. Sets that differ only in
/// normal_iterations share one run where the method has run_counts (the
/// guided family): the state after k iterations is the k-iteration result.
std::vector<Result> run_sweep(const Model& model, const MethodPlan& p, const std::vector<ParameterValues>& sweep,
                              const Thumbnails& thumbnails) {
  std::vector<Result> results(sweep.size());
  std::vector<char> done(sweep.size(), 0);
  auto count_of = [](const ParameterValues& set) -> int {
    for (const auto& [name, value] : set)
      if (name == "normal_iterations") {
        char* end = nullptr;
        const long k = std::strtol(value.c_str(), &end, 10);
        return end != value.c_str() && *end == '\0' && k >= 0 && k <= 1000000 ? static_cast<int>(k) : -1;
      }
    return -1;
  };
  auto without_count = [](ParameterValues set) {
    set.erase(std::remove_if(set.begin(), set.end(), [](const auto& v) { return v.first == "normal_iterations"; }),
              set.end());
    return set;
  };
  if (p.method->run_counts)
    for (std::size_t k = 0; k < sweep.size(); ++k) {
      if (done[k] || count_of(sweep[k]) < 0) continue;
      const ParameterValues rest = without_count(sweep[k]);
      std::vector<std::size_t> members;
      std::vector<int> counts;
      for (std::size_t m = k; m < sweep.size(); ++m)
        if (!done[m] && count_of(sweep[m]) >= 0 && without_count(sweep[m]) == rest) {
          members.push_back(m);
          counts.push_back(count_of(sweep[m]));
        }
      if (members.size() < 2) continue;
      ParameterValues values = p.fixed;
      values.insert(values.end(), rest.begin(), rest.end());
      const auto start = std::chrono::steady_clock::now();
      double measuring = 0.0;  // evaluation time, not the filter's
      try {
        p.method->run_counts(model.noisy.positions, model.noisy.triangles, values, counts,
                             [&](int count, const std::vector<Vec3>& positions) {
                               const auto reached = std::chrono::steady_clock::now();
                               TriangleSoup state{positions, model.noisy.triangles};
                               for (std::size_t i = 0; i < members.size(); ++i) {
                                 if (counts[i] != count || done[members[i]]) continue;
                                 Result& r = results[members[i]];
                                 r.model = model.name;
                                 r.method = p.method->name;
                                 r.parameters = describe(sweep[members[i]]);
                                 r.seconds = std::chrono::duration<double>(reached - start).count() - measuring;
                                 measure(state, model, r, thumbnails);
                                 done[members[i]] = 1;
                               }
                               measuring += std::chrono::duration<double>(std::chrono::steady_clock::now() - reached).count();
                             });
      } catch (const Error& e) {
        throw Error(p.method->name + ": " + e.reason(), model.noisy_path, e.element());
      }
    }
  for (std::size_t k = 0; k < sweep.size(); ++k)
    if (!done[k]) results[k] = run_once(model, p, sweep[k], thumbnails);
  return results;
}

std::string number(double v, const char* format = "%.4g") {
  if (std::isnan(v)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

std::string markdown_table(const std::string& title, const std::vector<Result>& results,
                           const std::vector<std::string>& models, const std::vector<std::string>& methods,
                           bool with_parameters) {
  std::ostringstream out;
  out << "### " << title << "\n\n";
  // Table 1 layout first: delta, model x method.
  out << "delta (mean face-normal angle, degrees):\n\n| model |";
  for (const std::string& m : methods) out << " " << m << " |";
  out << "\n| --- |";
  for (std::size_t k = 0; k < methods.size(); ++k) out << " ---: |";
  out << "\n";
  for (const std::string& model : models) {
    out << "| " << model << " |";
    double best = INFINITY;
    for (const Result& r : results)
      if (r.model == model && !std::isnan(r.delta)) best = std::min(best, r.delta);
    for (const std::string& m : methods) {
      auto it = std::find_if(results.begin(), results.end(),
                             [&](const Result& r) { return r.model == model && r.method == m; });
      if (it == results.end()) out << " |";
      else if (it->delta == best) out << " **" << number(it->delta, "%.3f") << "** |";
      else out << " " << number(it->delta, "%.3f") << " |";
    }
    out << "\n";
  }
  out << "\n| model | method | delta (deg) | D_mean | D_max | flipped | time (s) |"
      << (with_parameters ? " runs | best parameters |" : "") << "\n"
      << "| --- | --- | ---: | ---: | ---: | ---: | ---: |" << (with_parameters ? " ---: | --- |" : "") << "\n";
  for (const Result& r : results) {
    out << "| " << r.model << " | " << r.method << " | " << number(r.delta, "%.3f") << " | " << number(r.d_mean)
        << " | " << number(r.d_max) << " | " << r.flipped << " | " << number(r.seconds, "%.2f") << " |";
    if (with_parameters) out << " " << r.runs << " | " << (r.parameters.empty() ? "defaults" : r.parameters) << " |";
    out << "\n";
  }
  out << "\n";
  return out.str();
}

/// The CSV table; NaN (not measured: no metrics module) is an empty cell.
std::string csv_table(const std::vector<Result>& defaults, const std::vector<Result>& best) {
  std::ostringstream out;
  out << "protocol,model,method,delta_deg,d_mean,d_max,d_mean_rel,d_max_rel,flipped_faces,seconds,runs,parameters\n";
  auto rows = [&](const char* protocol, const std::vector<Result>& results) {
    for (const Result& r : results) {
      auto num = [](double v) { return std::isnan(v) ? std::string() : number(v, "%.8g"); };
      out << protocol << ',' << r.model << ',' << r.method << ',' << num(r.delta) << ',' << num(r.d_mean) << ','
          << num(r.d_max) << ',' << num(r.d_mean_rel) << ',' << num(r.d_max_rel) << ',' << r.flipped << ','
          << num(r.seconds) << ',' << r.runs << ",\"" << r.parameters << "\"\n";
    }
  };
  rows("default", defaults);
  rows("best-of-sweep", best);
  return out.str();
}

#if GMNF_COMPARE_HAS_METRICS
/// The comparison as one HTML page: per table, a row per model, a cell per method with its thumbnail and delta.
std::string html_page(const std::vector<Result>& noisy, const std::vector<Result>& defaults,
                      const std::vector<Result>& best, const std::vector<std::string>& models,
                      const std::vector<std::string>& methods, const CompareOptions& o) {
  std::ostringstream h;
  h << html_page_start("gmnf compare") << "<h1>gmnf compare</h1>\n<p class=\"sub\">Each thumbnail: the result "
    << "coloured by its per-face normal error against the truth, blue 0 to red " << number(o.color_max, "%.3g")
    << " degrees and above (the colour map of gmnf evaluate --colored), view " << html_escape(o.view)
    << ". delta: mean face-normal angle in degrees; the best of each row is bold.</p>\n";
  auto table = [&](const std::string& title, const std::vector<Result>& results, bool with_parameters) {
    h << "<h2>" << html_escape(title) << "</h2>\n<table><tr><th>model</th><th>noisy input</th>";
    for (const std::string& m : methods) h << "<th>" << html_escape(m) << "</th>";
    h << "</tr>\n";
    for (const std::string& model : models) {
      double lowest = INFINITY;
      for (const Result& r : results)
        if (r.model == model && !std::isnan(r.delta)) lowest = std::min(lowest, r.delta);
      h << "<tr><td>" << html_escape(model) << "</td>";
      auto cell = [&](const Result& r, bool bold, bool parameters) {
        h << "<td><img width=\"240\" height=\"180\" alt=\"" << html_escape(r.model + " " + r.method) << "\" src=\""
          << r.thumbnail << "\"><br>delta " << (bold ? "<b>" : "") << number(r.delta, "%.3f") << (bold ? "</b>" : "")
          << (r.method == "noisy" ? std::string() : ", " + number(r.seconds, "%.2f") + " s");
        if (parameters) h << "<br><code>" << html_escape(r.parameters.empty() ? "defaults" : r.parameters) << "</code>";
        h << "</td>";
      };
      for (const Result& r : noisy)
        if (r.model == model) cell(r, false, false);
      for (const std::string& m : methods) {
        auto it = std::find_if(results.begin(), results.end(),
                               [&](const Result& r) { return r.model == model && r.method == m; });
        if (it == results.end()) h << "<td></td>";
        else cell(*it, it->delta == lowest, with_parameters);
      }
      h << "</tr>\n";
    }
    h << "</table>\n";
  };
  table("Default parameters", defaults, false);
  if (!best.empty()) table("Best of sweep (lowest delta per model and method)", best, true);
  h << "</body></html>\n";
  return h.str();
}
#endif

void write_text(const std::string& path, const std::string& text) {
  AtomicFile file(path, WriteOptions{}, false);
  file.stream() << text;
  file.commit();
}

void run_compare(const CompareOptions& o) {
  const std::vector<MethodPlan> plans = plan(o);
  std::vector<Model> models;
  for (const auto& [noisy, truth] : collect_pairs(o)) {
    Model m;
    m.name = model_name(noisy);
    m.noisy_path = noisy;
    m.truth_path = truth;
    m.noisy = read_oriented_mesh_file(noisy).soup;
    register_input(noisy);
    m.truth = read_oriented_mesh_file(truth).soup;
    register_input(truth);
    const bool same_faces =
        m.noisy.triangles == m.truth.triangles && m.noisy.positions.size() == m.truth.positions.size();
    if (o.correspondence == "index" && !same_faces)
      throw Error("the noisy mesh and its truth " + truth +
                      " do not have the same vertices and faces (--correspondence closest compares such pairs)",
                  noisy);
    m.correspondence = o.correspondence == "closest" || !same_faces ? Correspondence::Closest : Correspondence::Index;
    models.push_back(std::move(m));
  }
  for (const std::string& path : {o.markdown, o.csv, o.html})
    if (!path.empty() && is_registered_input(path)) throw Error("refusing to overwrite an input file", path);
  Thumbnails thumbnails;
  if (!o.html.empty()) {
    if (!GMNF_COMPARE_HAS_METRICS) throw Error("--html needs the metrics and render modules, which this build lacks");
    if (extension_of(o.html) != "html") throw Error("the page is written as .html", o.html);
    thumbnails.enabled = true;
    thumbnails.color_max = o.color_max;
    thumbnails.view = parse_view(o.view);
  }
  // The noisy inputs measured as they are, for the page's first column.
  std::vector<Result> noisy;
  if (thumbnails.enabled)
    for (const Model& m : models) {
      Result r;
      r.model = m.name;
      r.method = "noisy";
      measure(m.noisy, m, r, thumbnails);
      noisy.push_back(r);
    }
  if (o.threads > 0) omp_set_num_threads(o.threads);  // the metrics too

  std::vector<Result> defaults, best;
  std::vector<std::string> model_names, method_names;
  for (const Model& m : models) model_names.push_back(m.name);
  for (const MethodPlan& p : plans) method_names.push_back(p.method->name);
  for (const Model& model : models)
    for (const MethodPlan& p : plans) {
      Result r = run_once(model, p, {}, thumbnails);
      if (!o.quiet)
        std::fprintf(stderr, "%s %s defaults: delta %.3f deg, %.2f s\n", model.name.c_str(), p.method->name.c_str(),
                     r.delta, r.seconds);
      defaults.push_back(r);
      if (!o.sweep) continue;
      Result winner = r;
      winner.runs = 1;
      const std::vector<Result> candidates = run_sweep(model, p, p.sweep, thumbnails);
      for (std::size_t k = 0; k < p.sweep.size(); ++k) {
        if (p.sweep[k].empty()) continue;  // a method without a sweep: its defaults, run above
        const Result& candidate = candidates[k];
        if (!o.quiet)
          std::fprintf(stderr, "%s %s %s: delta %.3f deg, %.2f s\n", model.name.c_str(), p.method->name.c_str(),
                       candidate.parameters.c_str(), candidate.delta, candidate.seconds);
        if (candidate.delta < winner.delta || (std::isnan(winner.delta) && !std::isnan(candidate.delta))) {
          const int runs = winner.runs;
          winner = candidate;
          winner.runs = runs;
        }
        ++winner.runs;
      }
      best.push_back(winner);
    }

  std::string text = markdown_table("Default parameters", defaults, model_names, method_names, false);
  if (o.sweep) text += markdown_table("Best of sweep (lowest delta per model and method)", best, model_names, method_names, true);
  if (!GMNF_COMPARE_HAS_METRICS) text += "D_mean and D_max need the metrics module, which this build lacks.\n";
  // Both tables are checked before anything is printed or written: an infinite
  // number is an error, not a cell ("n/a" and empty cells mean not measured).
  const std::string csv = csv_table(defaults, best);
  check_finite_table(text, o.markdown.empty() ? "compare table" : o.markdown, TableFormat::Markdown);
  check_finite_table(csv, o.csv.empty() ? "compare table" : o.csv, TableFormat::Csv);
  std::cout << text;
  if (!o.markdown.empty()) write_text(o.markdown, text);
  if (!o.csv.empty()) write_text(o.csv, csv);
#if GMNF_COMPARE_HAS_METRICS
  if (!o.html.empty()) write_text(o.html, html_page(noisy, defaults, best, model_names, method_names, o));
#endif
}

const RegisterCommand registration(60, "compare", [](CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* sub = app.add_subcommand(
      "compare", "Run every denoising method over noisy/truth pairs; Markdown and CSV tables of delta, D_mean, D_max");
  sub->add_option("--data", o->data_dirs, "folder whose subfolders hold Noisy.obj and Original.obj (repeatable)");
  sub->add_option("--pair", o->pairs, "NOISY TRUTH: one pair of meshes (repeatable)")
      ->expected(2)
      ->type_name("NOISY TRUTH");
  sub->add_option("--methods", o->methods, "methods to run, comma-separated (default: all)")
      ->delimiter(',')
      ->check(CLI::IsMember(denoise_method_names()));
  sub->add_option("--set", o->settings, "METHOD:NAME=VALUE, a parameter for every run of METHOD (repeatable)");
  sub->add_flag("--sweep", o->sweep, "also run each method's parameter sweep and keep the best result per model");
  sub->add_option("--sweep-methods", o->sweep_methods,
                  "methods whose sweep runs, comma-separated (default: all; implies --sweep)")
      ->delimiter(',')
      ->check(CLI::IsMember(denoise_method_names()));
  sub->add_option("--correspondence", o->correspondence,
                  "auto: face i against face i when the pair has the same faces, else the closest truth face; "
                  "index; closest (pairs with different triangulations, e.g. scans)")
      ->check(CLI::IsMember({"auto", "index", "closest"}))
      ->capture_default_str();
  sub->add_option("--sweep-values", o->sweep_axes,
                  "METHOD:NAME=V1,V2,...: replace or add a sweep axis (repeatable; implies --sweep)");
  sub->add_option("--markdown", o->markdown, "write the Markdown tables here");
  sub->add_option("--csv", o->csv, "write the CSV table here");
  sub->add_option("--html", o->html,
                  "write the tables as one HTML page with a thumbnail per model and method (coloured by error)");
  sub->add_option("--color-max", o->color_max, "--html: face error shown red in every thumbnail, degrees")
      ->default_val(o->color_max)
      ->check(CLI::PositiveNumber);
  sub->add_option("--view", o->view, "--html: camera of the thumbnails (front, ..., or AZIMUTH,ELEVATION)")
      ->default_val(o->view);
  sub->add_option("--threads", o->threads, "OpenMP threads for every method (0: all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  std::string sweeps = "Default sweeps (--sweep):\n";
  for (const DenoiseMethod& m : denoise_methods()) {
    sweeps += "  " + m.name + ":";
    for (const auto& [name, values] : m.sweep) {
      sweeps += " " + name + "=";
      for (std::size_t k = 0; k < values.size(); ++k) sweeps += (k ? "," : "") + values[k];
    }
    sweeps += "\n";
  }
  sub->footer(sweeps);
  sub->callback([o] {
    if (!o->sweep_axes.empty() || !o->sweep_methods.empty()) o->sweep = true;
    run_compare(*o);
  });
});

}  // namespace
}  // namespace gmnf::cli
