// Running a validated plan: stages in order, the artifact store, the run
// report, and sweeps (one run per combination, one table of metrics).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

#include <Eigen/Core>
#include <OpenMesh/Core/System/config.h>
#include <flann/config.h>

#include "gmnf/core/error.hpp"
#include "gmnf/io/report_check.hpp"
#include "metrics_table.hpp"
#include "pipeline_impl.hpp"

namespace fs = std::filesystem;

namespace gmnf {
namespace {

/// FNV-1a, 64 bit: a fingerprint of input files for the run report (not cryptographic).
std::string fnv1a64(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t hash = 1469598103934665603ull;
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof buffer);
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      hash ^= static_cast<unsigned char>(buffer[i]);
      hash *= 1099511628211ull;
    }
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

nlohmann::json versions() {
  auto three = [](int a, int b, int c) {
    return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
  };
  return {{"gmnf", GMNF_VERSION},
          {"yaml-cpp", GMNF_YAML_CPP_VERSION},
          {"nlohmann-json", three(NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH)},
          {"eigen", three(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
          {"openmesh", three(OM_GET_VER, OM_GET_MAJ, OM_GET_MIN)},
          {"flann", FLANN_VERSION_},
          {"pcl", GMNF_PCL_VERSION}};
}

/// The types of the stages after stages[k] that take its output, following
/// writers that pass their input on (StageContext::consumers).
std::vector<std::string> consumers_of(const Plan& plan, std::size_t k, const StageRegistry& registry) {
  std::vector<std::string> found;
  std::vector<std::size_t> producers{plan.stages[k].index};
  for (std::size_t later = k + 1; later < plan.stages.size(); ++later) {
    const PlannedStage& q = plan.stages[later];
    if (std::none_of(q.inputs.begin(), q.inputs.end(), [&](std::size_t i) {
          return std::find(producers.begin(), producers.end(), i) != producers.end();
        }))
      continue;
    found.push_back(q.type);
    const StageSpec* spec = registry.find(q.type);
    if (spec && spec->passes_input) producers.push_back(q.index);
  }
  return found;
}

}  // namespace

/// Runs one plan; friend of StageContext.
class PipelineRunner {
 public:
  PipelineRunner(const Pipeline::Impl& impl, const RunOptions& options) : impl_(impl), options_(options) {}

  nlohmann::json run(const Plan& plan, RunResult& result) {
    const StageRegistry& registry = impl_.registry();
    std::map<std::size_t, Artifact> store;
    nlohmann::json report;
    report["stages"] = nlohmann::json::array();
    report["inputs"] = nlohmann::json::array();
    report["files_written"] = nlohmann::json::array();
    report["warnings"] = nlohmann::json::array();
    report["metrics"] = nlohmann::json::object();
    report["seeds"] = nlohmann::json::object();
    const nlohmann::json planned = plan.to_json();
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < plan.stages.size(); ++k) {
      const PlannedStage& p = plan.stages[k];
      const StageSpec* spec = registry.find(p.type);
      if (!spec) throw Error("unknown stage type '" + p.type + "'", impl_.name);
      StageContext ctx;
      for (const ResolvedOption& o : p.options) {
        ctx.options_[o.name] = o.value;
        if (o.name == "seed") report["seeds"][p.label] = detail::option_json(o.value);
      }
      for (std::size_t i : p.inputs) ctx.inputs_.push_back(&store.at(i));
      ctx.label_ = p.label;
      ctx.run_so_far_ = {&result.report, &report, &result.artifacts};
      for (std::size_t later = k + 1; later < plan.stages.size() && !ctx.known_truth_; ++later) {
        const PlannedStage& q = plan.stages[later];
        if (q.type == "filters.evaluate" && q.inputs.size() == 2 && q.inputs[0] == p.index && store.count(q.inputs[1]))
          ctx.known_truth_ = store.at(q.inputs[1]).mesh.get();
      }
      ctx.consumers_ = consumers_of(plan, k, registry);
      ctx.overwrite_ = impl_.options.overwrite;
      ctx.progress_.callback = [this, &p](double fraction, std::string_view phase) {
        if (options_.on_progress) options_.on_progress(p, fraction, phase);
      };
      if (options_.on_stage_start) options_.on_stage_start(p);
      const auto t0 = std::chrono::steady_clock::now();
      Artifact out;
      const std::string element = "stage " + std::to_string(p.index + 1) + " (" + p.type + ")";
      try {
        out = spec->run(ctx);
      } catch (const std::exception& e) {
        throw Error(exception_reason(e), impl_.name, element);
      }
      // A stage that computed a non-finite metric or parameter fails here, before
      // a later writer puts it in a table or the report (as a silent null).
      for (const auto& [what, json] : {std::pair<const char*, const nlohmann::json*>{"metrics", out.metrics.get()},
                                       {"parameters", &ctx.parameters_}})
        if (json)
          if (const std::string bad = first_non_finite(*json, what); !bad.empty())
            throw Error(bad + " is not a finite number; a report never holds NaN or infinity", impl_.name, element);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (options_.on_stage_end) options_.on_stage_end(p, seconds);
      if (!spec->passes_input) out.label = p.label;

      nlohmann::json stage = planned[k];
      stage["seconds"] = seconds;
      stage["parameters"] = ctx.parameters_;
      stage["warnings"] = ctx.warnings_;
      stage["files_written"] = nlohmann::json::array();
      for (const std::string& w : ctx.warnings_) report["warnings"].push_back(p.label + ": " + w);
      for (const fs::path& f : ctx.files_read_) {
        std::error_code ec;
        report["inputs"].push_back(
            {{"path", f.string()}, {"bytes", fs::file_size(f, ec)}, {"fnv1a64", fnv1a64(f)}, {"stage", p.label}});
      }
      for (const fs::path& f : ctx.files_written_) {
        stage["files_written"].push_back(f.string());
        report["files_written"].push_back(f.string());
        result.files_written.push_back(f);
      }
      if (out.metrics && !spec->passes_input) {
        stage["metrics"] = *out.metrics;
        report["metrics"][p.label] = *out.metrics;
      }
      report["stages"].push_back(std::move(stage));
      store[p.index] = out;
      result.artifacts[p.label] = std::move(out);
    }
    report["total_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  }

 private:
  const Pipeline::Impl& impl_;
  const RunOptions& options_;
};

RunResult Pipeline::run(const RunOptions& options) const {
  std::vector<Diagnostic> problems = validate();
  if (!problems.empty()) throw ValidationError(std::move(problems));
  RunResult result;
  nlohmann::json& report = result.report;
  report["versions"] = versions();
  report["pipeline"] = impl_->name;
  report["variables"] = impl_->options.variables;
  report["overrides"] = nlohmann::json::array();
  for (const auto& [key, value] : impl_->options.overrides) report["overrides"].push_back(key + "=" + value);
  report["overwrite"] = impl_->options.overwrite;

  const auto combos = detail::combinations(impl_->doc);
  PipelineRunner runner(*impl_, options);
  if (combos.size() == 1) {
    const Plan plan = detail::resolve(*impl_, combos.front(), 1).plan;
    nlohmann::json run = runner.run(plan, result);
    for (auto& [key, value] : run.items()) report[key] = value;
    check_finite_json(report, impl_->name, "run report");
    return result;
  }

  // A sweep: every combination, then one CSV and one Markdown table with a row each.
  std::vector<detail::MetricsRow> rows;
  report["sweep"]["runs"] = nlohmann::json::array();
  for (const detail::SweepAxis& axis : impl_->doc.sweep)
    for (const detail::RawValue& v : axis.values) report["sweep"]["axes"][axis.key].push_back(v.text);
  for (const detail::Combination& c : combos) {
    if (options.on_combination) options.on_combination(c.index + 1, combos.size(), c.describe(impl_->doc));
    const Plan plan = detail::resolve(*impl_, c, combos.size()).plan;
    nlohmann::json run = runner.run(plan, result);
    detail::MetricsRow row;
    row.keys.emplace_back("run", std::to_string(c.index + 1));
    nlohmann::json values = nlohmann::json::object();
    for (std::size_t a = 0; a < impl_->doc.sweep.size(); ++a) {
      const std::string& text = impl_->doc.sweep[a].values[c.choice[a]].text;
      row.keys.emplace_back(impl_->doc.sweep[a].key, text);
      values[impl_->doc.sweep[a].key] = text;
    }
    const nlohmann::json& metrics = run["metrics"];
    row.metrics = metrics.size() == 1 ? metrics.begin().value() : metrics;
    rows.push_back(std::move(row));
    run["combination"] = c.index + 1;
    run["values"] = values;
    report["sweep"]["runs"].push_back(std::move(run));
  }
  WriteOptions w;
  w.overwrite = impl_->options.overwrite;
  const fs::path stem = detail::sweep_table_stem(*impl_);
  for (const char* ext : {".csv", ".md"}) {
    const fs::path table = stem.string() + ext;
    detail::write_metrics_table(rows, table, w);
    report["sweep"]["tables"].push_back(table.string());
    report["files_written"].push_back(table.string());
    result.files_written.push_back(table);
  }
  check_finite_json(report, impl_->name, "run report");
  return result;
}

}  // namespace gmnf
