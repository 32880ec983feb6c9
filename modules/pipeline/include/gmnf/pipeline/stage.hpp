#pragma once
/// Stages of a pipeline: what each one declares (options with type, default,
/// range and help; the artifacts it takes and produces) and the registry the
/// validator, the runner and `gmnf stages` all read, so that they cannot drift.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "gmnf/core/mesh.hpp"
#include "gmnf/core/point_cloud.hpp"
#include "gmnf/core/progress.hpp"
#include "gmnf/io/atomic_file.hpp"
#include "gmnf/io/mesh_io.hpp"

namespace gmnf {

/// Kinds of artifacts, as bit flags (a stage may produce several at once).
enum ArtifactKind : unsigned { kNoArtifact = 0, kCloud = 1, kMesh = 2, kMetrics = 4 };
/// "point cloud", "mesh", "metrics", or "mesh or point cloud" for several bits.
std::string describe_kinds(unsigned kinds);

/// Curves of an iterative filter, one value per normal iteration (from the
/// filter's iteration observer).
struct Convergence {
  std::vector<double> mean_normal_change_deg;  ///< mean angle between each face's normal before and after
  std::vector<double> delta_deg;  ///< mean face-normal angle against the ground truth; empty when none is known
};

/// What one stage hands to the next. Only the members the stage produced are
/// set; they are shared, never modified after the stage returns.
struct Artifact {
  std::shared_ptr<const PointCloud> cloud;
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const std::vector<Color>> vertex_colors;  ///< one per mesh vertex (e.g. error colours)
  std::shared_ptr<const nlohmann::json> metrics;            ///< object: metric name -> number
  std::shared_ptr<const std::vector<double>> face_angle_deg;  ///< filters.evaluate: per result face; NaN: not compared
  std::shared_ptr<const Convergence> convergence;           ///< iterative filters
  std::string label;  ///< tag (or "type#index") of the stage that produced it; set by the runner

  unsigned kinds() const {
    return (cloud ? kCloud : 0u) | (mesh ? kMesh : 0u) | (metrics ? kMetrics : 0u);
  }
};

/// Value of an option after validation.
using OptionValue = std::variant<bool, long long, double, std::string>;
std::string format_option_value(const OptionValue& value);

enum class OptionType { Bool, Int, Double, String, Choice, InputFile, OutputFile };
const char* to_string(OptionType type);

/// One declared option. A value outside [min, max] (or equal to min when
/// min_exclusive) is a validation error.
struct OptionSpec {
  std::string name;
  OptionType type = OptionType::String;
  std::optional<OptionValue> default_value;  ///< none: the option is required
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  std::vector<std::string> choices;  ///< Choice only
  std::string help;

  /// "[0, 1]", "> 0", "one of a|b|c", "" when unrestricted.
  std::string range_text() const;
};

OptionSpec bool_option(std::string name, bool value, std::string help);
OptionSpec int_option(std::string name, long long value, long long min, long long max, std::string help);
OptionSpec double_option(std::string name, double value, double min, double max, std::string help,
                         bool min_exclusive = false);
OptionSpec string_option(std::string name, std::string value, std::string help);
OptionSpec choice_option(std::string name, std::string value, std::vector<std::string> choices, std::string help);
OptionSpec input_file_option(std::string name, std::string help);   ///< required; must exist
OptionSpec output_file_option(std::string name, std::string help);  ///< required; see the no-overwrite rule

/// One input slot of a stage: a name for messages and the kinds it accepts.
struct InputSpec {
  std::string name;
  unsigned kinds = 0;
};

class StageContext;

/// The run up to the running stage, for writers that report on all of it
/// (writers.html). Set by the runner; empty in contexts made by hand.
struct RunSoFar {
  const nlohmann::json* provenance = nullptr;  ///< versions, pipeline, variables, overrides
  const nlohmann::json* report = nullptr;      ///< stages done so far, inputs, warnings, metrics, seeds
  const std::map<std::string, Artifact>* artifacts = nullptr;  ///< by stage label
};

/// A registered stage type: a thin adapter from options to one library call.
struct StageSpec {
  std::string type;         ///< PDAL-style name, e.g. "filters.guided"
  std::string description;  ///< one line for `gmnf stages`
  std::vector<OptionSpec> options;
  std::vector<InputSpec> inputs;  ///< empty for readers
  bool variadic_inputs = false;   ///< the last input slot takes one or more artifacts
  unsigned produces = 0;          ///< artifact kinds of the output
  bool passes_input = false;      ///< writers: the output is the (first) input, unchanged
  std::function<Artifact(StageContext&)> run;
  /// Optional check of the resolved options together (e.g. the algorithm's own
  /// parameter validation), run by the validator; throws gmnf::Error.
  std::function<void(const StageContext&)> check;

  const OptionSpec* find_option(const std::string& name) const;
};

/// All stage types known to the validator and the runner. The built-in stages
/// of every linked algorithm module are registered on first use of global().
class StageRegistry {
 public:
  static StageRegistry& global();
  /// Adds (or replaces) a stage type. Throws gmnf::Error for a spec without type or run.
  void add(StageSpec spec);
  const StageSpec* find(const std::string& type) const;
  std::vector<std::string> types() const;  ///< sorted
  const std::map<std::string, StageSpec>& all() const { return stages_; }

 private:
  std::map<std::string, StageSpec> stages_;
};

/// What a running stage sees: its options (validated), its inputs, progress
/// and the run record (computed parameters, warnings, files).
struct StageRunResult;
StageRunResult run_stage(const std::string& type, const std::vector<std::pair<std::string, std::string>>& options,
                         const std::vector<Artifact>& inputs, const Progress& progress,
                         const StageRegistry* registry);

class StageContext {
 public:
  /// A context holding only options (for StageSpec::check and tests).
  explicit StageContext(std::map<std::string, OptionValue> options = {}) : options_(std::move(options)) {}

  bool flag(const std::string& name) const;
  long long integer(const std::string& name) const;
  double number(const std::string& name) const;  ///< Double or Int options
  const std::string& text(const std::string& name) const;
  bool has(const std::string& name) const { return options_.count(name) > 0; }
  const std::map<std::string, OptionValue>& options() const { return options_; }
  std::filesystem::path path(const std::string& name) const { return text(name); }

  std::size_t input_count() const { return inputs_.size(); }
  const Artifact& input(std::size_t i) const;
  /// The mesh of input i (throws gmnf::Error when it carries none).
  const Mesh& input_mesh(std::size_t i = 0) const;
  const PointCloud& input_cloud(std::size_t i = 0) const;

  const std::string& label() const { return label_; }
  const RunSoFar& run_so_far() const { return run_so_far_; }
  /// The ground truth of this stage's output, when the pipeline names one that
  /// exists already: the truth input of a later filters.evaluate whose result
  /// input is this stage, made before this stage runs. nullptr otherwise.
  const Mesh* known_truth() const { return known_truth_; }
  /// The types of the later stages that take this stage's output as an
  /// input, directly or through writers that pass it on. Set by the runner;
  /// empty in contexts made by hand.
  const std::vector<std::string>& consumers() const { return consumers_; }
  const Progress& progress() const { return progress_; }
  /// Overwrite permission for writers: --overwrite, or `overwrite: true` on the stage.
  WriteOptions write_options() const;

  /// A parameter the stage computed (e.g. the derived radius), for the run report.
  void parameter(const std::string& name, nlohmann::json value) { parameters_[name] = std::move(value); }
  void warning(const std::string& message) { warnings_.push_back(message); }
  /// A file the stage read (size and hash go into the run report).
  void read_file(const std::filesystem::path& path) { files_read_.push_back(path); }
  void wrote_file(const std::filesystem::path& path) { files_written_.push_back(path); }

 private:
  friend class PipelineRunner;
  friend StageRunResult run_stage(const std::string&, const std::vector<std::pair<std::string, std::string>>&,
                                  const std::vector<Artifact>&, const Progress&, const StageRegistry*);
  const OptionValue& value(const std::string& name) const;
  std::map<std::string, OptionValue> options_;
  std::vector<const Artifact*> inputs_;
  std::string label_;
  RunSoFar run_so_far_;
  const Mesh* known_truth_ = nullptr;
  std::vector<std::string> consumers_;
  Progress progress_;
  bool overwrite_ = false;
  nlohmann::json parameters_ = nlohmann::json::object();
  std::vector<std::string> warnings_;
  std::vector<std::filesystem::path> files_read_;
  std::vector<std::filesystem::path> files_written_;
};

/// What run_stage() returns: the stage's output and its run record.
struct StageRunResult {
  Artifact output;
  nlohmann::json parameters = nlohmann::json::object();  ///< computed by the stage, as in the run report
  std::vector<std::string> warnings;
};

/// Runs one registered stage outside a pipeline, on artifacts in memory (for
/// embedding: the Python module's triangulate, add_noise and evaluate). The
/// options are text, converted and range-checked against the stage's
/// declarations as a pipeline's are (defaults for the rest), then the stage's
/// own check runs. Throws gmnf::Error naming the stage and the option (an
/// unknown stage or option, a bad value, a missing required option, the
/// wrong number of inputs), or the stage's error.
StageRunResult run_stage(const std::string& type, const std::vector<std::pair<std::string, std::string>>& options,
                         const std::vector<Artifact>& inputs, const Progress& progress = {},
                         const StageRegistry* registry = nullptr);

}  // namespace gmnf
