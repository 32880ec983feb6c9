#pragma once
/// The registry of denoising methods: every denoiser of gmnf under one name,
/// run on plain arrays with its default parameters or with parameters given
/// as (name, value) text pairs. Used by `gmnf denoise --method`, `gmnf compare`
/// and the pipeline's denoise stages.
///
///   | name                    | paper   | function                       |
///   | guided                  | ZDZBL15 | guided_filter (Guidance::Patch) |
///   | guided-auto             | ZDZBL15 | guided_filter with choose_parameters() (`--auto`) |
///   | bilateral-normal        | ZFAT11  | guided_filter (Guidance::Self), local scheme |
///   | bilateral-normal-global | ZFAT11  | bilateral_normal_global (as the reference) |
///   | bilateral-normal-global-zheng | after ZFAT11 | bilateral_normal_global_zheng |
///   | sun07                   | SRML07  | thresholded_normal_filter      |
///   | fleishman03             | FDCO03  | bilateral_mesh_denoise         |
///   | jones03                 | JDD03   | robust_mollified_smoothing     |
///   | l0                      | HS13    | l0_denoise                     |
///
/// Example:
///   const DenoiseMethod& m = denoise_method("sun07");          // throws gmnf::Error for unknown names
///   DenoiseReport r = m.run(positions, triangles, {{"threshold", "0.6"}, {"threads", "2"}});
///
/// Parameter names are those of the method's parameter struct (snake_case,
/// *_scale suffixes dropped: "sigma_s" sets sigma_s_scale). Values are text:
/// integers, numbers, true/false, or one of the listed choices. Every method
/// takes "threads". An unknown name or a bad value throws gmnf::Error naming
/// the method and the parameter, before anything runs.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/filter/denoise_report.hpp"

namespace gmnf {

/// (name, value) pairs, applied in order over the defaults.
using ParameterValues = std::vector<std::pair<std::string, std::string>>;

/// One parameter of a method, for help texts and validation.
struct MethodParameter {
  std::string name;
  std::string default_value;  ///< as text, e.g. "0.35"
  std::string help;           ///< meaning, range and unit
};

/// A parameter sweep: for each listed parameter, the values to try (the
/// Cartesian product of all of them is run).
using ParameterSweep = std::vector<std::pair<std::string, std::vector<std::string>>>;

struct DenoiseMethod {
  std::string name;       ///< the `--method` name
  std::string reference;  ///< short citation, e.g. "Sun, Rosin, Martin, Langbein 2007 [SRML07]"
  std::string summary;    ///< one line
  std::vector<MethodParameter> parameters;
  /// A small default sweep around the defaults, for best-of-sweep comparisons.
  ParameterSweep sweep;
  /// Checks `values` (names and values) without running anything; throws gmnf::Error.
  std::function<void(const ParameterValues& values)> check;
  /// Denoises `positions` in place with the defaults overridden by `values`.
  std::function<DenoiseReport(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                              const ParameterValues& values)>
      run;
  /// The value every parameter takes with `values` applied (for reports), in `parameters` order.
  std::function<ParameterValues(const ParameterValues& values)> resolve;
  /// Set for the methods whose state after k normal iterations is exactly the
  /// result of a run of k iterations (the guided filter and bilateral-normal):
  /// runs max(counts) iterations once, with `values` (their normal_iterations
  /// ignored), and calls `at(k, positions)` after each k in `counts` (k = 0:
  /// the input). A sweep over the iteration count then costs one run.
  std::function<void(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                     const ParameterValues& values, const std::vector<int>& counts,
                     const std::function<void(int count, const std::vector<Vec3>& positions)>& at)>
      run_counts;
};

/// Every method, in the order above.
const std::vector<DenoiseMethod>& denoise_methods();
/// The method called `name`; throws gmnf::Error listing the known names.
const DenoiseMethod& denoise_method(const std::string& name);
/// The names, in order.
std::vector<std::string> denoise_method_names();

/// Every combination of a sweep (one ParameterValues each; one empty set for an empty sweep).
std::vector<ParameterValues> expand_sweep(const ParameterSweep& sweep);

/// Splits "name=value" at the first '='; throws gmnf::Error when there is none or the name is empty.
std::pair<std::string, std::string> parse_parameter_assignment(const std::string& text);

}  // namespace gmnf
