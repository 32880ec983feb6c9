#pragma once
/// YAML pipelines: parsing, validation before anything runs, execution and
/// the run report. See the README section "Pipelines" for the format.
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "gmnf/core/error.hpp"
#include "gmnf/pipeline/stage.hpp"

namespace gmnf {

/// One validation problem, located in a file (1-based line and column; 0 when
/// the problem is not in a file, e.g. a bad --set).
struct Diagnostic {
  std::string file;
  int line = 0;
  int column = 0;
  std::string stage;   ///< "stage 3 (filters.guided)", or empty
  std::string option;  ///< option or key at fault, or empty
  std::string message;
  /// "FILE:LINE:COLUMN: stage 3 (filters.guided): option 'x': MESSAGE"
  std::string to_string() const;
};

/// Thrown by Pipeline::run() (and from_file for unreadable files) when the
/// pipeline is invalid; holds every problem found, not just the first.
class ValidationError : public Error {
 public:
  explicit ValidationError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// How a pipeline is configured from outside its file.
struct PipelineOptions {
  /// ${NAME} values (from `--set NAME=value`); they win over the environment.
  std::map<std::string, std::string> variables;
  bool use_environment = true;  ///< ${NAME} may come from the environment
  /// Option overrides "TAG_OR_TYPE.option" -> value (from `--set`), applied in order.
  std::vector<std::pair<std::string, std::string>> overrides;
  bool overwrite = false;  ///< writers may replace existing files (never inputs)
  /// Folders searched last for a preset name's config/NAME.yaml (`include: scan`);
  /// `gmnf run` adds its installation's share/gmnf.
  std::vector<std::filesystem::path> preset_directories;
  const StageRegistry* registry = nullptr;  ///< default: StageRegistry::global()
};

/// A validated option value and where it came from.
struct ResolvedOption {
  std::string name;
  OptionValue value;
  std::string source;  ///< "default", "pipeline", "preset config/cad.yaml", "--set", "sweep"
};

/// A stage ready to run: options resolved (defaults included), inputs as stage indices.
struct PlannedStage {
  std::size_t index = 0;  ///< position in the pipeline list (0-based)
  std::string type;
  std::string tag;    ///< empty when the pipeline gave none
  std::string label;  ///< tag, or "type#N" (N 1-based)
  std::vector<std::size_t> inputs;
  std::vector<ResolvedOption> options;  ///< in declaration order
};

/// The resolved pipeline: stages in execution order.
struct Plan {
  std::vector<PlannedStage> stages;
  std::string describe() const;  ///< human-readable, every option with its value and source
  nlohmann::json to_json() const;
};

/// Callbacks of a run; all optional.
struct RunOptions {
  std::function<void(const PlannedStage&)> on_stage_start;
  std::function<void(const PlannedStage&, double seconds)> on_stage_end;
  /// Progress of the running stage (fraction in [0, 1], phase name).
  std::function<void(const PlannedStage&, double fraction, std::string_view phase)> on_progress;
  /// Sweeps: called before each combination (1-based index, count, values).
  std::function<void(std::size_t index, std::size_t count, const std::string& values)> on_combination;
};

/// Result of a run: the JSON run report and the artifacts of the last run.
struct RunResult {
  nlohmann::json report;
  std::map<std::string, Artifact> artifacts;  ///< by stage label
  std::vector<std::filesystem::path> files_written;
};

class Pipeline {
 public:
  /// Reads a pipeline file. Never throws for problems inside the file: they
  /// are reported by validate().
  static Pipeline from_file(const std::filesystem::path& path, PipelineOptions options = {});
  /// A pipeline from YAML text; `name` stands for the file name in messages.
  /// Relative includes resolve against the current folder.
  static Pipeline from_string(const std::string& yaml, PipelineOptions options = {}, std::string name = "<string>");

  Pipeline(Pipeline&&) noexcept;
  Pipeline& operator=(Pipeline&&) noexcept;
  ~Pipeline();

  /// Every problem found (empty when the pipeline is valid). Checks syntax,
  /// tabs, duplicate keys, includes, ${NAME}, stage types, options (name,
  /// type, range), inputs and tags, cycles, input files, the no-overwrite
  /// rule, --set overrides and every sweep combination.
  std::vector<Diagnostic> validate() const;
  /// The resolved plan (of the first sweep combination). Throws ValidationError.
  Plan plan() const;
  /// Number of runs: the product of the sweep list lengths (1 without sweep).
  std::size_t combinations() const;
  /// Validates, then runs every combination. Throws ValidationError before
  /// anything runs, gmnf::Error when a stage fails.
  RunResult run(const RunOptions& options = {}) const;

  const std::string& name() const;

  struct Impl;  ///< opaque

 private:
  explicit Pipeline(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Edit distance, for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The candidate nearest to `word` when it is close enough, else empty.
std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace gmnf
