// filters.noise: mesh -> mesh with synthetic noise (gmnf::add_noise).
#include "gmnf/noise/noise.hpp"
#include "stages/builtin.hpp"

namespace gmnf::stages {

void register_filters_noise(StageRegistry& registry) {
  StageSpec s;
  s.type = "filters.noise";
  s.description = "Add Gaussian or impulsive noise to the vertices (sigma in units of the mean edge length)";
  s.options = {choice_option("kind", "gaussian", {"gaussian", "impulsive"}, "noise distribution"),
               double_option("level", 0.3, 0.0, 100.0, "sigma_E: standard deviation / mean edge length"),
               double_option("fraction", 0.1, 0.0, 1.0, "impulsive only: share of the vertices that move"),
               choice_option("direction", "normal", {"normal", "random"}, "displacement direction"),
               int_option("seed", 0, 0, std::numeric_limits<long long>::max(), "random seed (same seed, same noise)"),
               int_option("spread", 0, 0, 100000,
                          "average each offset with its edge neighbours' this many times, same RMS (noise a few edges "
                          "wide); 0: independent per vertex")};
  s.inputs = {{"mesh", kMesh}};
  s.produces = kMesh;
  s.run = [](StageContext& ctx) {
    NoiseParams p;
    p.kind = ctx.text("kind") == "impulsive" ? NoiseKind::Impulsive : NoiseKind::Gaussian;
    p.level = ctx.number("level");
    p.fraction = ctx.number("fraction");
    p.direction = ctx.text("direction") == "random" ? NoiseDirection::Random : NoiseDirection::Normal;
    p.seed = static_cast<std::uint64_t>(ctx.integer("seed"));
    p.spread = static_cast<int>(ctx.integer("spread"));
    TriangleSoup soup = to_soup(ctx.input_mesh());
    const NoiseReport r = add_noise(soup, p);
    ctx.parameter("mean_edge_length", r.mean_edge_length);
    ctx.parameter("sigma", r.sigma);
    ctx.parameter("vertices_moved", r.vertices_moved);
    ctx.parameter("mean_displacement", r.mean_displacement);
    ctx.parameter("max_displacement", r.max_displacement);
    Artifact out;
    out.mesh = std::make_shared<const Mesh>(make_mesh(soup));
    return out;
  };
  registry.add(std::move(s));
}

}  // namespace gmnf::stages
