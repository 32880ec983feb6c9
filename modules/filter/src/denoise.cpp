#include "gmnf/filter/denoise.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>

#include "gmnf/core/error.hpp"
#include "gmnf/filter/auto_parameters.hpp"
#include "gmnf/filter/bilateral_mesh_denoise.hpp"
#include "gmnf/filter/bilateral_normal_global.hpp"
#include "gmnf/filter/guided_filter.hpp"
#include "gmnf/filter/l0_denoise.hpp"
#include "gmnf/filter/robust_mollified_smoothing.hpp"
#include "gmnf/filter/thresholded_normal_filter.hpp"

namespace gmnf {
namespace {

// --- text values ------------------------------------------------------------

int parse_int(const std::string& text) {
  std::size_t used = 0;
  int value = 0;
  try {
    value = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) throw Error("expected an integer, got '" + text + "'");
  return value;
}

double parse_double(const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value))
    throw Error("expected a finite number, got '" + text + "'");
  return value;
}

bool parse_bool(const std::string& text) {
  if (text == "true" || text == "1" || text == "yes" || text == "on") return true;
  if (text == "false" || text == "0" || text == "no" || text == "off") return false;
  throw Error("expected true or false, got '" + text + "'");
}

std::string format(int v) { return std::to_string(v); }
std::string format(bool v) { return v ? "true" : "false"; }
std::string format(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

// --- binding parameter structs to names ---------------------------------------

template <typename P>
struct Field {
  std::string name;
  std::string help;
  std::function<void(P&, const std::string&)> set;
  std::function<std::string(const P&)> get;
};

template <typename P, typename T>
Field<P> field(std::string name, T P::*member, std::string help) {
  Field<P> f{std::move(name), std::move(help), {}, {}};
  f.set = [member](P& p, const std::string& text) {
    if constexpr (std::is_same_v<T, int>) p.*member = parse_int(text);
    else if constexpr (std::is_same_v<T, bool>) p.*member = parse_bool(text);
    else p.*member = parse_double(text);
  };
  f.get = [member](const P& p) { return format(p.*member); };
  return f;
}

template <typename P, typename E>
Field<P> choice(std::string name, E P::*member, std::string help, E (*parse)(const std::string&),
                std::string (*print)(E)) {
  Field<P> f{std::move(name), std::move(help), {}, {}};
  f.set = [member, parse](P& p, const std::string& text) { p.*member = parse(text); };
  f.get = [member, print](const P& p) { return print(p.*member); };
  return f;
}

template <typename P>
P apply(const std::string& method, const std::vector<Field<P>>& fields, P params, const ParameterValues& values) {
  for (const auto& [name, value] : values) {
    const Field<P>* found = nullptr;
    for (const Field<P>& f : fields)
      if (f.name == name) found = &f;
    if (!found) {
      std::string known;
      for (const Field<P>& f : fields) known += (known.empty() ? "" : ", ") + f.name;
      throw Error(method + ": unknown parameter '" + name + "' (known: " + known + ")");
    }
    try {
      found->set(params, value);
    } catch (const Error& e) {
      throw Error(method + ": parameter " + name + ": " + e.reason());
    }
  }
  return params;
}

template <typename P>
DenoiseMethod make_method(std::string name, std::string reference, std::string summary, P defaults,
                          std::vector<Field<P>> fields, ParameterSweep sweep, void (*check)(const P&),
                          std::function<DenoiseReport(std::vector<Vec3>&, const std::vector<Triangle>&, const P&)> run) {
  DenoiseMethod m;
  m.name = name;
  m.reference = std::move(reference);
  m.summary = std::move(summary);
  for (const Field<P>& f : fields) m.parameters.push_back({f.name, f.get(defaults), f.help});
  m.sweep = std::move(sweep);
  auto build = [name, fields, defaults, check](const ParameterValues& values) {
    const P p = apply(name, fields, defaults, values);
    try {
      check(p);
    } catch (const Error& e) {
      throw Error(name + ": " + e.reason());
    }
    return p;
  };
  m.check = [build](const ParameterValues& values) { build(values); };
  m.run = [build, run](std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                       const ParameterValues& values) { return run(positions, triangles, build(values)); };
  m.resolve = [build, fields](const ParameterValues& values) {
    const P p = build(values);
    ParameterValues out;
    for (const Field<P>& f : fields) out.emplace_back(f.name, f.get(p));
    return out;
  };
  return m;
}

// --- the methods ----------------------------------------------------------------

DenoiseReport from_filter_report(const FilterReport& r) {
  DenoiseReport d;
  d.faces = r.faces;
  d.vertices = r.vertices;
  d.threads = r.threads;
  d.iterations = r.normal_iterations_run;
  d.length_unit = r.mean_centroid_distance;
  d.setup_seconds = r.setup_seconds;
  d.total_seconds = r.total_seconds;
  return d;
}

std::vector<Field<GuidedFilterParams>> guided_fields(bool with_guidance) {
  using P = GuidedFilterParams;
  std::vector<Field<P>> f{
      field("normal_iterations", &P::normal_iterations, "k_iter, normal filtering iterations (>= 0)"),
      field("vertex_iterations", &P::vertex_iterations, "vertex update steps per iteration, Eq. 6 (>= 0)"),
      field("sigma_r", &P::sigma_r, "range kernel width, Eq. 2 (> 0)"),
      field("sigma_s", &P::sigma_s_scale, "spatial kernel width in mean adjacent-centroid distances (> 0)"),
      field("radius", &P::radius_scale, "geometric neighbourhood radius, same unit (> 0)"),
      choice("neighborhood", &P::neighborhood, "geometric or topological", &parse_neighborhood,
             static_cast<std::string (*)(Neighborhood)>(&to_string)),
  };
  if (with_guidance)
    f.push_back(choice("guidance", &P::guidance, "patch (the paper), self, none", &parse_guidance,
                       static_cast<std::string (*)(Guidance)>(&to_string)));
  f.push_back(field("fix_boundary", &P::fix_boundary, "keep boundary vertices in place"));
  f.push_back(field("limit_boundary_drift", &P::limit_boundary_drift,
                    "boundary vertices move no further than 90 % of the interior vertices do"));
  f.push_back(choice("scheme", &P::scheme, "local (Eq. 4) or global (one linear solve per iteration)", &parse_scheme,
                     static_cast<std::string (*)(Scheme)>(&to_string)));
  f.push_back(field("smoothness", &P::smoothness, "global scheme: lambda in (0, 1]"));
  f.push_back(choice("solver", &P::solver, "global scheme: cg or cholesky", &parse_global_solver,
                     static_cast<std::string (*)(GlobalSolver)>(&to_string)));
  f.push_back(choice("vertex_update", &P::vertex_update, "paper (Eq. 6), flip-safe or no-turnover", &parse_vertex_update,
                     static_cast<std::string (*)(VertexUpdate)>(&to_string)));
  f.push_back(field("threads", &P::threads, "OpenMP threads, 0: default"));
  return f;
}

DenoiseReport run_guided(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                         const GuidedFilterParams& p) {
  return from_filter_report(guided_filter(positions, triangles, p));
}

// DenoiseMethod::run_counts of a method that runs run_guided: nothing in an
// iteration depends on the total count, so iteration k of a longer run is the
// k-iteration result, which the observer sees in the caller's numbering.
void add_run_counts(DenoiseMethod& m) {
  const std::string name = m.name;
  m.run_counts = [name](const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                        const ParameterValues& values, const std::vector<int>& counts,
                        const std::function<void(int, const std::vector<Vec3>&)>& at) {
    const bool guidance = name == "guided";
    GuidedFilterParams defaults;
    if (!guidance) defaults.guidance = Guidance::Self;
    GuidedFilterParams p = apply(name, guided_fields(guidance), defaults, values);
    p.normal_iterations = counts.empty() ? 0 : *std::max_element(counts.begin(), counts.end());
    try {
      validate(p);
    } catch (const Error& e) {
      throw Error(name + ": " + e.reason());
    }
    if (std::find(counts.begin(), counts.end(), 0) != counts.end()) at(0, positions);
    if (p.normal_iterations == 0) return;
    std::vector<Vec3> work = positions;
    guided_filter(work, triangles, p, {}, [&](const IterationState& state) {
      if (std::find(counts.begin(), counts.end(), state.iteration) != counts.end())
        at(state.iteration, *state.positions);
    });
  };
}

// `guided` with the parameters chosen from the mesh (choose_parameters()):
// normal_iterations is the upper bound of the count and
// residual_white_threshold the whiteness test's threshold; sigma_r, the
// scheme and the vertex update are auto's, the rest as given.
std::vector<Field<GuidedFilterParams>> guided_auto_fields() {
  using P = GuidedFilterParams;
  return {field("normal_iterations", &P::normal_iterations, "at most this many normal iterations (>= 0)"),
          field("white_threshold", &P::residual_white_threshold,
                "where the whiteness test sets the count (no noise measured): stop once the residual's "
                "correlation between edge neighbours reaches this, in [-1, 1]"),
          field("vertex_iterations", &P::vertex_iterations, "vertex update steps per iteration, Eq. 6 (>= 0)"),
          field("sigma_s", &P::sigma_s_scale, "spatial kernel width in mean adjacent-centroid distances (> 0)"),
          field("radius", &P::radius_scale, "geometric neighbourhood radius, same unit (> 0)"),
          choice("neighborhood", &P::neighborhood, "geometric or topological", &parse_neighborhood,
                 static_cast<std::string (*)(Neighborhood)>(&to_string)),
          field("fix_boundary", &P::fix_boundary, "keep boundary vertices in place"),
          field("limit_boundary_drift", &P::limit_boundary_drift,
                "boundary vertices move no further than 90 % of the interior vertices do"),
          field("threads", &P::threads, "OpenMP threads, 0: default")};
}

GuidedFilterParams guided_auto_defaults() {
  const AutoRules rules;
  GuidedFilterParams p;
  p.normal_iterations = rules.max_normal_iterations;
  p.residual_white_threshold = rules.white_threshold;
  return p;
}

DenoiseReport run_guided_auto(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                              const GuidedFilterParams& p) {
  AutoRules rules;
  rules.max_normal_iterations = p.normal_iterations;
  rules.white_threshold = p.residual_white_threshold;
  return from_filter_report(guided_filter(positions, triangles, choose_parameters(positions, triangles, p, rules).params));
}

std::vector<DenoiseMethod> build_methods() {
  std::vector<DenoiseMethod> methods;
  methods.push_back(make_method<GuidedFilterParams>(
      "guided", "Zhang, Deng, Zhang, Bouaziz, Liu 2015", "guided mesh normal filtering, patch guidance",
      GuidedFilterParams{}, guided_fields(true),
      // The paper's own choices lie at both ends (Bunny: 4 iterations; CAD
      // models: 40 and more), so the grid spans 2 to 75 iterations, sigma_r
      // 0.2 to 0.6, and both schemes (48 runs).
      {{"normal_iterations", {"2", "5", "10", "20", "40", "75"}},
       {"sigma_r", {"0.2", "0.35", "0.5", "0.6"}},
       {"scheme", {"local", "global"}}},
      static_cast<void (*)(const GuidedFilterParams&)>(&validate), run_guided));
  add_run_counts(methods.back());

  methods.push_back(make_method<GuidedFilterParams>(
      "guided-auto", "Zhang, Deng, Zhang, Bouaziz, Liu 2015; gmnf's --auto",
      "guided filter, parameters chosen from the mesh (no ground truth; docs/auto_parameters.md)",
      guided_auto_defaults(), guided_auto_fields(), {},
      static_cast<void (*)(const GuidedFilterParams&)>(&validate), run_guided_auto));

  GuidedFilterParams bilateral;
  bilateral.guidance = Guidance::Self;
  methods.push_back(make_method<GuidedFilterParams>(
      "bilateral-normal", "Zheng, Fu, Au, Tai 2011 [ZFAT11]", "bilateral normal filtering, local scheme", bilateral,
      guided_fields(false), {{"normal_iterations", {"10", "20", "40"}}, {"sigma_r", {"0.25", "0.35", "0.5"}}},
      static_cast<void (*)(const GuidedFilterParams&)>(&validate), run_guided));
  add_run_counts(methods.back());

  {
    using P = BilateralNormalGlobalParams;
    methods.push_back(make_method<P>(
        "bilateral-normal-global", "Zheng, Fu, Au, Tai 2011 [ZFAT11]",
        "bilateral normal filtering, global scheme as the reference implementation has it (one solve)", P{},
        {field("smoothness", &P::smoothness, "lambda of the system, in (0, 1]"),
         field("sigma_c", &P::sigma_c_scale, "spatial sigma_c in mean adjacent-centroid distances (> 0)"),
         field("sigma_s", &P::sigma_s, "range sigma_s on differences of the input normals (> 0)"),
         choice("neighborhood", &P::neighborhood, "vertex (faces sharing a vertex) or edge", &parse_face_ring,
                static_cast<std::string (*)(FaceRing)>(&to_string)),
         field("vertex_iterations", &P::vertex_iterations, "vertex update steps after the solve (>= 0)"),
         field("fix_boundary", &P::fix_boundary, "keep boundary vertices in place"),
         choice("solver", &P::solver, "cg or cholesky", &parse_global_solver,
                static_cast<std::string (*)(GlobalSolver)>(&to_string)),
         field("threads", &P::threads, "OpenMP threads, 0: default")},
        {{"smoothness", {"0.001", "0.01", "0.1"}}, {"sigma_s", {"0.25", "0.35", "0.5"}}},
        static_cast<void (*)(const P&)>(&validate), bilateral_normal_global));
  }
  {
    using P = BilateralNormalZhengParams;
    methods.push_back(make_method<P>(
        "bilateral-normal-global-zheng", "after Zheng, Fu, Au, Tai 2011 [ZFAT11]",
        "gmnf's reading of ZFAT11's global energy, weights re-estimated over 20 solves", P{},
        {field("lambda", &P::lambda, "smoothness weight in (0, 1)"),
         field("sigma_c", &P::sigma_c_scale, "spatial sigma_c in mean adjacent-centroid distances (> 0)"),
         field("sigma_s", &P::sigma_s, "range sigma_s on normal differences (> 0)"),
         field("iterations", &P::iterations, "solves, weights re-estimated before each (>= 0)"),
         field("vertex_iterations", &P::vertex_iterations, "vertex update steps after each solve (>= 0)"),
         field("fix_boundary", &P::fix_boundary, "keep boundary vertices in place"),
         field("threads", &P::threads, "OpenMP threads, 0: default")},
        {{"lambda", {"0.4", "0.6", "0.8"}}, {"iterations", {"10", "20", "40"}}},
        static_cast<void (*)(const P&)>(&validate), bilateral_normal_global_zheng));
  }
  {
    using P = ThresholdedNormalParams;
    methods.push_back(make_method<P>(
        "sun07", "Sun, Rosin, Martin, Langbein 2007 [SRML07]", "thresholded normal filtering, then vertex update",
        P{},
        {field("threshold", &P::threshold, "T in [0, 1): neighbours with n_i.n_j <= T are ignored"),
         field("normal_iterations", &P::normal_iterations, "n1, normal filtering passes (>= 0)"),
         field("vertex_iterations", &P::vertex_iterations, "n2, vertex update steps (>= 0)"),
         choice("ring", &P::ring, "neighbours: vertex (sharing a vertex) or edge", &parse_face_ring,
                static_cast<std::string (*)(FaceRing)>(&to_string)),
         field("fix_boundary", &P::fix_boundary, "keep boundary vertices in place"),
         field("threads", &P::threads, "OpenMP threads, 0: default")},
        {{"threshold", {"0.3", "0.5", "0.7"}}, {"normal_iterations", {"10", "20", "40"}}},
        static_cast<void (*)(const P&)>(&validate), thresholded_normal_filter));
  }
  {
    using P = BilateralMeshParams;
    methods.push_back(make_method<P>(
        "fleishman03", "Fleishman, Drori, Cohen-Or 2003 [FDCO03]", "bilateral filtering of vertices along the normal",
        P{},
        {field("iterations", &P::iterations, "passes over all vertices (>= 0)"),
         field("sigma_c", &P::sigma_c_scale, "spatial sigma_c in mean edge lengths (> 0); radius 2 sigma_c"),
         field("sigma_s", &P::sigma_s_scale, "sigma_s as a multiple of the offsets' standard deviation (> 0)"),
         field("smooth_normal", &P::smooth_normal, "average the normal over the neighbourhood"),
         field("fix_boundary", &P::fix_boundary, "keep boundary vertices in place"),
         field("threads", &P::threads, "OpenMP threads, 0: default")},
        {{"iterations", {"1", "2", "3"}}, {"sigma_c", {"0.5", "0.75", "1"}}},
        static_cast<void (*)(const P&)>(&validate), bilateral_mesh_denoise));
  }
  {
    using P = RobustMollifiedParams;
    methods.push_back(make_method<P>(
        "jones03", "Jones, Durand, Desbrun 2003 [JDD03]", "robust estimation from mollified tangent planes", P{},
        {field("sigma_f", &P::sigma_f_scale, "spatial sigma_f in mean edge lengths (> 0); radius 2 sigma_f"),
         field("sigma_g", &P::sigma_g_scale, "influence sigma_g in mean edge lengths (> 0)"),
         field("mollify_ratio", &P::mollify_ratio, "sigma_m / sigma_f of the mollification (> 0)"),
         field("iterations", &P::iterations, "passes (>= 0), 1 in the paper"),
         field("fix_boundary", &P::fix_boundary, "keep boundary vertices in place"),
         field("threads", &P::threads, "OpenMP threads, 0: default")},
        {{"sigma_f", {"1.5", "2", "3"}}, {"sigma_g", {"0.5", "1", "2"}}},
        static_cast<void (*)(const P&)>(&validate), robust_mollified_smoothing));
  }
  {
    using P = L0DenoiseParams;
    methods.push_back(make_method<P>(
        "l0", "He, Schaefer 2013 [HS13]", "L0 minimization of the edge operator (sparse linear systems)", P{},
        {field("lambda", &P::lambda_scale, "lambda in units of 0.02 l^2 gamma (> 0)"),
         field("alpha", &P::alpha_scale, "alpha_0 in units of 0.1 gamma (>= 0)"),
         field("alpha_decay", &P::alpha_decay, "alpha's factor per step, in [0, 1]"),
         field("beta_0", &P::beta_0, "initial beta (> 0)"),
         field("beta_max", &P::beta_max, "final beta (>= beta_0)"),
         field("kappa", &P::kappa, "beta's growth per step (> 1)"),
         field("fix_boundary", &P::fix_boundary, "keep boundary vertices in place"),
         field("threads", &P::threads, "OpenMP threads, 0: default")},
        {{"lambda", {"8", "16", "32"}}}, static_cast<void (*)(const P&)>(&validate), l0_denoise));
  }
  return methods;
}

}  // namespace

const std::vector<DenoiseMethod>& denoise_methods() {
  static const std::vector<DenoiseMethod> methods = build_methods();
  return methods;
}

const DenoiseMethod& denoise_method(const std::string& name) {
  for (const DenoiseMethod& m : denoise_methods())
    if (m.name == name) return m;
  std::string known;
  for (const DenoiseMethod& m : denoise_methods()) known += (known.empty() ? "" : ", ") + m.name;
  throw Error("unknown denoising method '" + name + "' (known: " + known + ")");
}

std::vector<std::string> denoise_method_names() {
  std::vector<std::string> names;
  for (const DenoiseMethod& m : denoise_methods()) names.push_back(m.name);
  return names;
}

std::vector<ParameterValues> expand_sweep(const ParameterSweep& sweep) {
  std::vector<ParameterValues> sets{{}};
  for (const auto& [name, values] : sweep) {
    if (values.empty()) continue;
    std::vector<ParameterValues> next;
    for (const ParameterValues& set : sets)
      for (const std::string& value : values) {
        ParameterValues extended = set;
        extended.emplace_back(name, value);
        next.push_back(std::move(extended));
      }
    sets = std::move(next);
  }
  return sets;
}

std::pair<std::string, std::string> parse_parameter_assignment(const std::string& text) {
  const std::size_t equals = text.find('=');
  if (equals == std::string::npos || equals == 0)
    throw Error("expected NAME=VALUE, got '" + text + "'");
  return {text.substr(0, equals), text.substr(equals + 1)};
}

}  // namespace gmnf
