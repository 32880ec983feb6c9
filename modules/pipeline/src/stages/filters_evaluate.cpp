// filters.evaluate: (result mesh, ground-truth mesh) -> metrics and the
// result mesh coloured by its error (gmnf::evaluate, Zhang et al. 2015 Sec. 4.2).
#include <algorithm>
#include <cmath>

#include "gmnf/metrics/evaluate.hpp"
#include "stages/builtin.hpp"

namespace gmnf::stages {

void register_filters_evaluate(StageRegistry& registry) {
  StageSpec s;
  s.type = "filters.evaluate";
  s.description = "Compare a result with its ground truth: normal error delta, D_mean, D_max, flips; colours by error";
  s.options = {choice_option("correspondence", "automatic", {"automatic", "index", "closest"},
                             "how result faces find their ground-truth face"),
               choice_option("color_by", "angle", {"angle", "distance"},
                             "vertex colours: mean normal angle of its faces, or distance to the truth surface"),
               double_option("color_max", 0.0, 0.0, 1e9,
                             "error shown red (degrees, or the mesh unit); 0: the 95th percentile of the mesh's errors")};
  s.inputs = {{"result", kMesh}, {"truth", kMesh}};
  s.produces = kMesh | kMetrics;
  s.run = [](StageContext& ctx) {
    EvaluationParams p;
    const std::string c = ctx.text("correspondence");
    p.correspondence = c == "index" ? Correspondence::Index
                       : c == "closest" ? Correspondence::Closest
                                        : Correspondence::Automatic;
    const Mesh& result = ctx.input_mesh(0);
    const EvaluationReport r = evaluate(to_soup(result), to_soup(ctx.input_mesh(1)), p);
    nlohmann::json metrics = nlohmann::json::object();
    for (const auto& [key, value] : summary_fields(r))
      std::visit([&metrics, &key = key](const auto& v) { metrics[key] = v; }, value);
    const std::vector<double>& values = ctx.text("color_by") == "distance" ? r.vertex_distance : r.vertex_angle_deg;
    double max_value = ctx.number("color_max");
    if (max_value <= 0) {  // a percentile, so that a few flipped faces do not paint everything blue
      std::vector<double> finite;
      for (double v : values)
        if (std::isfinite(v)) finite.push_back(v);
      if (!finite.empty()) {
        const auto k = finite.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(finite.size() - 1));
        std::nth_element(finite.begin(), k, finite.end());
        max_value = *k;
      }
    }
    ctx.parameter("color_max", max_value);
    std::vector<Color> colors;
    for (const auto& rgb : error_colors(values, max_value)) colors.push_back(rgb);
    Artifact out;
    out.mesh = std::make_shared<const Mesh>(result);
    out.vertex_colors = std::make_shared<const std::vector<Color>>(std::move(colors));
    out.metrics = std::make_shared<const nlohmann::json>(std::move(metrics));
    out.face_angle_deg = std::make_shared<const std::vector<double>>(r.face_angle_deg);
    return out;
  };
  registry.add(std::move(s));
}

}  // namespace gmnf::stages
