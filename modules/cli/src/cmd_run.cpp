// gmnf run PIPELINE [--set TAG_OR_TYPE.option=value | NAME=value ...] [--report FILE]
//                   [--html FILE] [--overwrite] [--quiet] [--validate]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/core/log.hpp"
#include "gmnf/io/atomic_file.hpp"
#include "gmnf/io/report_check.hpp"
#include "gmnf/pipeline/html_report.hpp"
#include "gmnf/pipeline/pipeline.hpp"

namespace gmnf::cli {
namespace {

struct RunCommandOptions {
  std::string pipeline;
  std::vector<std::string> settings;
  std::string report;
  std::string html;
  bool overwrite = false;
  bool quiet = false;
  bool validate_only = false;
};

using Clock = std::chrono::steady_clock;

std::string seconds_text(double s) {
  char buffer[32];
  if (s < 60) std::snprintf(buffer, sizeof buffer, "%.1fs", s);
  else std::snprintf(buffer, sizeof buffer, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return buffer;
}

/// Progress on stderr: a bar with percentage and ETA on a terminal, a line
/// every few seconds otherwise.
class StderrProgress {
 public:
  explicit StderrProgress(bool quiet) : quiet_(quiet), terminal_(::isatty(STDERR_FILENO) == 1) {}

  void start(const PlannedStage& stage, std::size_t position, std::size_t count) {
    stage_start_ = last_ = Clock::now();
    name_ = "[" + std::to_string(position) + "/" + std::to_string(count) + "] " + stage.type +
            (stage.tag.empty() ? "" : " (" + stage.tag + ")");
    if (!quiet_ && !terminal_) std::fprintf(stderr, "%s\n", name_.c_str());
    drawn_ = false;
  }

  void update(double fraction, std::string_view phase) {
    if (quiet_) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (since < (terminal_ ? 0.1 : 5.0)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
    fraction = std::min(1.0, std::max(0.0, fraction));
    const std::string eta = fraction > 0.01 ? seconds_text(elapsed * (1 - fraction) / fraction) : "?";
    const int percent = static_cast<int>(fraction * 100);
    if (terminal_) {
      const int width = 24, filled = static_cast<int>(fraction * width);
      std::fprintf(stderr, "\r\033[K%s [%s%s] %3d%% %.*s ETA %s", name_.c_str(), std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), percent, static_cast<int>(phase.size()), phase.data(),
                   eta.c_str());
      drawn_ = true;
    } else {
      std::fprintf(stderr, "  %3d%% %.*s, ETA %s\n", percent, static_cast<int>(phase.size()), phase.data(),
                   eta.c_str());
    }
    std::fflush(stderr);
  }

  void end(double seconds) {
    if (quiet_) return;
    if (terminal_) std::fprintf(stderr, "\r\033[K%s %s\n", name_.c_str(), seconds_text(seconds).c_str());
    else if (seconds >= 1.0) std::fprintf(stderr, "  done in %s\n", seconds_text(seconds).c_str());
  }

 private:
  bool quiet_;
  bool terminal_;
  bool drawn_ = false;
  std::string name_;
  Clock::time_point stage_start_, last_;
};

[[noreturn]] void fail_validation(const std::vector<Diagnostic>& problems) {
  for (const Diagnostic& d : problems) std::fprintf(stderr, "gmnf: error: %s\n", d.to_string().c_str());
  std::fprintf(stderr, "gmnf: %zu problem%s; nothing was run\n", problems.size(), problems.size() == 1 ? "" : "s");
  throw ExitRequest{kValidationError};
}

std::string number(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (!v.is_number()) return v.dump();
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", v.get<double>());
  return buffer;
}

void print_stage_table(const nlohmann::json& stages) {
  std::size_t width = 5;
  for (const auto& s : stages) width = std::max(width, s["label"].get<std::string>().size());
  for (const auto& s : stages) {
    const std::string label = s["label"].get<std::string>();
    std::printf("  %-*s  %-24s %9.3f s\n", static_cast<int>(width), label.c_str(),
                s["type"].get<std::string>().c_str(), s["seconds"].get<double>());
  }
}

void print_summary(const nlohmann::json& report) {
  if (report.contains("sweep")) {
    std::printf("sweep: %zu runs\n", report["sweep"]["runs"].size());
    for (const auto& t : report["sweep"]["tables"]) std::printf("  table %s\n", t.get<std::string>().c_str());
    double total = 0;
    for (const auto& run : report["sweep"]["runs"]) total += run["total_seconds"].get<double>();
    std::printf("total %.3f s\n", total);
    return;
  }
  std::printf("stages (%zu, %.3f s):\n", report["stages"].size(), report["total_seconds"].get<double>());
  print_stage_table(report["stages"]);
  for (const auto& s : report["stages"]) {
    if (s["parameters"].empty()) continue;
    std::printf("computed by %s:", s["label"].get<std::string>().c_str());
    for (const auto& [k, v] : s["parameters"].items()) std::printf(" %s=%s", k.c_str(), number(v).c_str());
    std::printf("\n");
  }
  for (const auto& [label, metrics] : report["metrics"].items()) {
    std::printf("metrics (%s):\n", label.c_str());
    for (const auto& [k, v] : metrics.items())
      if (!v.is_object() && !v.is_array()) std::printf("  %-32s %s\n", k.c_str(), number(v).c_str());
  }
  for (const auto& w : report["warnings"]) std::printf("warning: %s\n", w.get<std::string>().c_str());
  if (!report["files_written"].empty()) {
    std::printf("files written:\n");
    for (const auto& f : report["files_written"]) std::printf("  %s\n", f.get<std::string>().c_str());
  }
}

/// The data folder of an installed gmnf (PREFIX/share/gmnf beside PREFIX/bin/gmnf,
/// with pipelines/ and config/), or empty for a build tree. $GMNF_DATA_DIR wins.
std::filesystem::path installed_data_dir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const char* env = std::getenv("GMNF_DATA_DIR"); env && *env) return fs::path(env);
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path data = exe.parent_path().parent_path() / "share" / "gmnf";
  return fs::is_directory(data / "pipelines", ec) ? data : fs::path();
}

/// PIPELINE as given when it exists; otherwise, when installed, the shipped
/// pipeline it names: `demo`, `demo.yaml` or `pipelines/demo.yaml`.
std::filesystem::path resolve_pipeline(const std::string& name, const std::filesystem::path& data) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (data.empty() || fs::exists(name, ec) || fs::path(name).is_absolute()) return name;
  for (const fs::path& candidate : {data / "pipelines" / name, data / "pipelines" / (name + ".yaml"), data / name})
    if (fs::is_regular_file(candidate, ec)) return candidate;
  return name;
}

void run_command(const RunCommandOptions& o) {
  PipelineOptions options;
  options.overwrite = o.overwrite;
  const std::filesystem::path data = installed_data_dir();
  if (!data.empty()) {
    options.preset_directories.push_back(data);  // `include: scan` finds share/gmnf/config/scan.yaml
    if (!std::getenv("GMNF_DATA")) options.variables["GMNF_DATA"] = data.string();  // ${GMNF_DATA:-.}/samples
  }
  for (const std::string& setting : o.settings) {
    const std::size_t eq = setting.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("--set " + setting + ": expected TAG_OR_TYPE.option=value or NAME=value");
    const std::string key = setting.substr(0, eq), value = setting.substr(eq + 1);
    if (key.find('.') != std::string::npos) options.overrides.emplace_back(key, value);
    else options.variables[key] = value;  // ${NAME}
  }
  const Pipeline pipeline = Pipeline::from_file(resolve_pipeline(o.pipeline, data), options);
  std::vector<Diagnostic> problems = pipeline.validate();
  for (const auto& [flag, file] : {std::pair<const char*, const std::string&>{"--report", o.report}, {"--html", o.html}}) {
    if (file.empty()) continue;
    std::error_code ec;
    if (std::filesystem::exists(file, ec) && !o.overwrite) {
      Diagnostic d;
      d.file = flag;
      d.message = std::string(flag == std::string("--html") ? "page" : "report") + " file exists: '" + file +
                  "' (use --overwrite to replace it)";
      problems.push_back(d);
    }
  }
  if (!o.html.empty() && extension_of(o.html) != "html") {
    Diagnostic d;
    d.file = "--html";
    d.message = "the page is written as .html, not '" + o.html + "'";
    problems.push_back(d);
  }
  if (!problems.empty()) fail_validation(problems);
  const Plan plan = pipeline.plan();
  if (o.validate_only) {
    std::cout << plan.describe();
    std::cout << o.pipeline << ": valid, " << plan.stages.size() << " stages";
    if (pipeline.combinations() > 1) std::cout << ", " << pipeline.combinations() << " sweep combinations";
    std::cout << "\n";
    return;
  }
  if (o.quiet) log::set_level(log::Level::Warning);
  StderrProgress progress(o.quiet);
  std::size_t position = 0;
  RunOptions run;
  run.on_stage_start = [&](const PlannedStage& s) {
    position = position % plan.stages.size() + 1;
    progress.start(s, position, plan.stages.size());
  };
  run.on_progress = [&](const PlannedStage&, double f, std::string_view phase) { progress.update(f, phase); };
  run.on_stage_end = [&](const PlannedStage&, double seconds) { progress.end(seconds); };
  run.on_combination = [&](std::size_t k, std::size_t n, const std::string& values) {
    if (!o.quiet) std::fprintf(stderr, "sweep %zu/%zu: %s\n", k, n, values.c_str());
  };
  const RunResult result = pipeline.run(run);
  if (!o.report.empty()) {
    WriteOptions w;
    w.overwrite = o.overwrite;
    write_json_file(result.report, o.report, w);  // checked: no NaN or infinity
  }
  if (!o.html.empty()) {
    WriteOptions w;
    w.overwrite = o.overwrite;
    write_html_report(result.report, result.artifacts, o.html, {}, w);
  }
  print_summary(result.report);
  if (!o.report.empty()) std::printf("run report: %s\n", o.report.c_str());
  if (!o.html.empty()) std::printf("HTML report: %s\n", o.html.c_str());
}

const RegisterCommand registration(50, "run", [](CLI::App& app) {
  auto options = std::make_shared<RunCommandOptions>();
  CLI::App* sub = app.add_subcommand("run", "Validate and run a YAML pipeline (see `gmnf stages`)");
  sub->add_option("PIPELINE", options->pipeline,
                  "pipeline file (.yaml); an installed gmnf also finds its shipped pipelines by name (demo)")
      ->required();
  sub->add_option("--set", options->settings,
                  "TAG_OR_TYPE.option=value overrides an option (by tag, or for every stage of a type); "
                  "NAME=value sets ${NAME}")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);  // one value per --set, so `--set A=1 PIPELINE` works
  sub->add_option("--report", options->report, "write the run report (JSON) to FILE")->type_name("FILE");
  sub->add_option("--html", options->html,
                  "write one self-contained HTML page on the run (renders, histograms, convergence) to FILE")
      ->type_name("FILE");
  sub->add_flag("--overwrite", options->overwrite, "replace existing output files (never an input)");
  sub->add_flag("--quiet,-q", options->quiet, "no progress on stderr");
  sub->add_flag("--validate", options->validate_only,
                "check the pipeline and print the resolved plan (every option, defaults included); run nothing");
  sub->footer("Exit codes: 0 success, 1 a stage failed, 2 bad command line, 3 invalid pipeline (nothing ran).");
  sub->callback([options] { run_command(*options); });
});

}  // namespace
}  // namespace gmnf::cli
