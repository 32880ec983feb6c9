// filters.guided: mesh -> denoised mesh (gmnf::guided_filter, Zhang et al. 2015, Algorithm 1).
#include "gmnf/filter/guided_filter.hpp"
#include "stages/builtin.hpp"

namespace gmnf::stages {
namespace {

constexpr double kNoLimit = std::numeric_limits<double>::infinity();

GuidedFilterParams guided_params(const StageContext& ctx) {
  GuidedFilterParams p;
  p.normal_iterations = static_cast<int>(ctx.integer("normal_iterations"));
  p.vertex_iterations = static_cast<int>(ctx.integer("vertex_iterations"));
  p.sigma_r = ctx.number("sigma_r");
  p.sigma_s_scale = ctx.number("sigma_s");
  p.radius_scale = ctx.number("radius");
  p.neighborhood = parse_neighborhood(ctx.text("neighborhood"));
  p.guidance = parse_guidance(ctx.text("guidance"));
  p.fix_boundary = ctx.flag("fix_boundary");
  p.limit_boundary_drift = ctx.flag("limit_boundary_drift");
  p.threads = static_cast<int>(ctx.integer("threads"));
  return p;
}

}  // namespace

void register_filters_guided(StageRegistry& registry) {
  const GuidedFilterParams d;
  StageSpec s;
  s.type = "filters.guided";
  s.description = "Guided mesh normal filtering (Zhang et al. 2015): denoise, keeping sharp features";
  s.options = {
      int_option("normal_iterations", d.normal_iterations, 0, 100000, "k_iter of Algorithm 1"),
      int_option("vertex_iterations", d.vertex_iterations, 0, 100000, "v_iter: vertex updates (Eq. 6) per iteration"),
      double_option("sigma_r", d.sigma_r, 0.0, kNoLimit, "range kernel width (Eq. 2)", true),
      double_option("sigma_s", d.sigma_s_scale, 0.0, 1e6,
                    "spatial kernel width / mean distance of adjacent face centroids", true),
      double_option("radius", d.radius_scale, 0.0, kNoLimit, "geometric neighbourhood radius, same unit", true),
      choice_option("neighborhood", to_string(d.neighborhood), {"geometric", "topological"},
                    "faces in the bilateral sum: within radius, or sharing a vertex (Eq. 5)"),
      choice_option("guidance", to_string(d.guidance), {"patch", "self", "none"},
                    "range kernel input: patch guidance (Sec. 3), current normals, or none"),
      bool_option("fix_boundary", d.fix_boundary, "keep boundary vertices in place"),
      bool_option("limit_boundary_drift", d.limit_boundary_drift,
                  "boundary vertices move no further than 90 % of the interior vertices do"),
      int_option("threads", d.threads, 0, 4096, "OpenMP threads; 0: the default")};
  s.inputs = {{"mesh", kMesh}};
  s.produces = kMesh;
  s.check = [](const StageContext& ctx) { validate(guided_params(ctx)); };
  s.run = [](StageContext& ctx) {
    auto mesh = std::make_shared<Mesh>(ctx.input_mesh());
    const FilterReport r = guided_filter(*mesh, guided_params(ctx), ctx.progress());
    ctx.parameter("radius", r.radius);
    ctx.parameter("sigma_s_first", r.sigma_s_first);
    ctx.parameter("sigma_s_last", r.sigma_s_last);
    ctx.parameter("mean_centroid_distance", r.mean_centroid_distance);
    ctx.parameter("mean_neighborhood_size", r.mean_neighborhood_size);
    ctx.parameter("normal_iterations_run", r.normal_iterations_run);
    ctx.parameter("boundary_vertices_limited", r.boundary_vertices_limited);
    ctx.parameter("threads", r.threads);
    ctx.parameter("setup_seconds", r.setup_seconds);
    Artifact out;
    out.mesh = std::move(mesh);
    return out;
  };
  registry.add(std::move(s));
}

}  // namespace gmnf::stages
