// One stage per comparison denoiser of gmnf/filter/denoise.hpp
// (filters.bilateral_normal, filters.sun07, ...): options come from the
// method's own parameter list, values are checked by the method itself.
#include <cmath>
#include <cstdlib>

#include "gmnf/filter/denoise.hpp"
#include "stages/builtin.hpp"

namespace gmnf::stages {
namespace {

/// Numbers are declared as numbers (an integer parameter rejects 1.5 through the method's check).
OptionSpec option_for(const MethodParameter& p) {
  if (p.default_value == "true" || p.default_value == "false")
    return bool_option(p.name, p.default_value == "true", p.help);
  char* end = nullptr;
  const double v = std::strtod(p.default_value.c_str(), &end);
  if (!p.default_value.empty() && *end == '\0' && std::isfinite(v))
    return double_option(p.name, v, -std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::infinity(), p.help);
  return string_option(p.name, p.default_value, p.help);
}

ParameterValues values_of(const StageContext& ctx, const DenoiseMethod& method) {
  ParameterValues values;
  for (const MethodParameter& p : method.parameters)
    if (ctx.has(p.name)) values.emplace_back(p.name, format_option_value(ctx.options().at(p.name)));
  return values;
}

std::string stage_type(const std::string& method) {
  std::string name = method;
  for (char& c : name)
    if (c == '-') c = '_';
  return "filters." + name;
}

}  // namespace

void register_comparison_filters(StageRegistry& registry) {
  for (const DenoiseMethod& method : denoise_methods()) {
    if (method.name == "guided" || method.name == "guided-auto") continue;  // filters.guided (auto: true)
    StageSpec s;
    s.type = stage_type(method.name);
    s.description = method.summary + " (" + method.reference + ")";
    for (const MethodParameter& p : method.parameters) s.options.push_back(option_for(p));
    s.inputs = {{"mesh", kMesh}};
    s.produces = kMesh;
    const std::string name = method.name;
    s.check = [name](const StageContext& ctx) {
      const DenoiseMethod& m = denoise_method(name);
      m.check(values_of(ctx, m));
    };
    s.run = [name](StageContext& ctx) {
      const DenoiseMethod& m = denoise_method(name);
      const ParameterValues values = values_of(ctx, m);
      TriangleSoup soup = to_soup(ctx.input_mesh());
      const DenoiseReport r = m.run(soup.positions, soup.triangles, values);
      ctx.parameter("iterations", r.iterations);
      ctx.parameter("length_unit", r.length_unit);
      ctx.parameter("threads", r.threads);
      ctx.parameter("setup_seconds", r.setup_seconds);
      auto mesh = std::make_shared<Mesh>(ctx.input_mesh());
      set_positions(*mesh, soup.positions);
      Artifact out;
      out.mesh = std::move(mesh);
      return out;
    };
    registry.add(std::move(s));
  }
}

}  // namespace gmnf::stages
