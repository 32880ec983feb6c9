// filters.guided: mesh -> denoised mesh (gmnf::guided_filter, Zhang et al. 2015, Algorithm 1).
#include <algorithm>
#include <cmath>

#include "gmnf/core/batch_math.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/core/ordered_sums.hpp"
#include "gmnf/filter/auto_parameters.hpp"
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
  p.scheme = parse_scheme(ctx.text("scheme"));
  p.smoothness = ctx.number("smoothness");
  p.solver = parse_global_solver(ctx.text("solver"));
  p.vertex_update = parse_vertex_update(ctx.text("vertex_update"));
  // -1: the scheme's own default (20 local, 1 global, as the reference implementation).
  const long long iterations = ctx.integer("normal_iterations");
  p.normal_iterations = iterations < 0 ? default_normal_iterations(p.scheme) : static_cast<int>(iterations);
  if (ctx.flag("stop_when_converged")) p.stop_change_deg = ctx.number("stop_change");
  return p;
}

/// Mean angle in degrees between normals a[i] and b[i], over the pairs where both are non-zero.
// atan2(|a x b|, a . b) in blocks through the vector atan2 (the curve is
// taken after every iteration: with std::atan2 one face at a time it cost
// about a tenth of the filter's own time on the mug scan's mesh), on all
// threads; the blocks' sums are added in block order, so the value is the
// same on any number of threads. Faces with a zero normal on either side are
// left out.
double mean_angle_deg(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  constexpr std::size_t kBlock = 4096;
  const std::size_t count = a.size();
  const long long blocks = static_cast<long long>((count + kBlock - 1) / kBlock);
  OrderedSums<2> angles(blocks, 1);  // per block: the angles' sum and how many
#pragma omp parallel if (count >= 65536)
  {
    std::vector<double> sine(kBlock + kExpPadding), cosine(kBlock + kExpPadding);
    OrderedSums<2>::Accumulator block_sums(angles);
#pragma omp for schedule(static, angles.group)
    for (long long k = 0; k < blocks; ++k) {
      const std::size_t first = static_cast<std::size_t>(k) * kBlock;
      const std::size_t last = std::min(count, first + kBlock);
      std::size_t m = 0;
      for (std::size_t i = first; i < last; ++i) {
        if (!(a[i].squaredNorm() > 0.0 && b[i].squaredNorm() > 0.0)) continue;
        sine[m] = a[i].cross(b[i]).norm();
        cosine[m] = a[i].dot(b[i]);
        ++m;
      }
      atan2_in_place(sine.data(), cosine.data(), m);
      double sum = 0.0;
      for (std::size_t j = 0; j < m; ++j) sum += sine[j];
      block_sums.add(k, {sum, static_cast<double>(m)});
    }
  }
  const std::array<double, 2> total = angles.total();
  return total[1] > 0.0 ? total[0] / total[1] * 180.0 / M_PI : 0.0;
}

}  // namespace

void register_filters_guided(StageRegistry& registry) {
  const GuidedFilterParams d;
  StageSpec s;
  s.type = "filters.guided";
  s.description = "Guided mesh normal filtering (Zhang et al. 2015): denoise, keeping sharp features";
  s.options = {
      int_option("normal_iterations", -1, -1, 100000,
                 "k_iter of Algorithm 1; -1: the scheme's default (20 local, 1 global)"),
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
      choice_option("scheme", to_string(d.scheme), {"local", "global"},
                    "local (Eq. 4 face by face) or global (one linear solve per iteration, Sec. 4)"),
      double_option("smoothness", d.smoothness, 0.0, 1.0, "global scheme: lambda of the linear system, in (0, 1]",
                    true),
      choice_option("solver", to_string(d.solver), {"cg", "cholesky"},
                    "global scheme: preconditioned conjugate gradient or sparse Cholesky (LDLT)"),
      choice_option("vertex_update", to_string(d.vertex_update), {"paper", "flip-safe", "no-turnover"},
                    "paper (Eq. 6), flip-safe (moves shortened where they would fold a face) or no-turnover "
                    "(where they would turn a face over; auto's)"),
      bool_option("stop_when_converged", false,
                  "stop before normal_iterations once an iteration changes the normals by less than stop_change"),
      double_option("stop_change", kConvergedChangeDeg, 0.0, 180.0,
                    "with stop_when_converged: area-weighted mean change of the normals per iteration, degrees",
                    true),
      bool_option("auto", false,
                  "choose sigma_r and the iteration count from the mesh (no ground truth; docs/auto_parameters.md), "
                  "at most normal_iterations if given, else 75"),
      choice_option("auto_method", "recorrupted", {"recorrupted", "whiteness"},
                    "with auto: recorrupted (probe runs on the input with extra noise pick sigma_r and the count) or "
                    "whiteness (sigma_r 0.2, iterate until the residual is white; cheaper)"),
      int_option("auto_probe_faces", static_cast<long long>(AutoRules{}.probe_faces), 0, 2000000000,
                 "with auto (recorrupted): larger meshes are probed on a sample of this many faces, at least 2500 "
                 "(0: the whole mesh)"),
      int_option("threads", d.threads, 0, 4096, "OpenMP threads; 0: the default")};
  s.inputs = {{"mesh", kMesh}};
  s.produces = kMesh;
  s.check = [](const StageContext& ctx) { validate(guided_params(ctx)); };
  s.run = [](StageContext& ctx) {
    auto mesh = std::make_shared<Mesh>(ctx.input_mesh());
    // Convergence curves from the iteration observer: the mean change of the
    // face normals, and delta against the truth when the pipeline knows one
    // with the same triangles (face i against face i, as filters.evaluate).
    auto curve = std::make_shared<Convergence>();
    TriangleSoup input = to_soup(*mesh);  // filtered in place, then back into the output mesh
    std::vector<Vec3> previous = face_normals(input.positions, input.triangles), truth_normals;
    if (const Mesh* truth = ctx.known_truth()) {
      const TriangleSoup t = to_soup(*truth);
      if (t.triangles == input.triangles && t.positions.size() == input.positions.size())
        truth_normals = face_normals(t.positions, t.triangles);
    }
    const IterationObserver observer = [&](const IterationState& state) {
      std::vector<Vec3> normals = face_normals(*state.positions, *state.triangles);
      curve->mean_normal_change_deg.push_back(mean_angle_deg(normals, previous));
      if (!truth_normals.empty()) curve->delta_deg.push_back(mean_angle_deg(normals, truth_normals));
      previous.swap(normals);
    };
    GuidedFilterParams params = guided_params(ctx);
    if (ctx.flag("auto")) {
      // The choice sees the input mesh only (never the truth the curve above uses).
      AutoRules rules;
      rules.method = parse_auto_method(ctx.text("auto_method"));
      const long long given_iterations = ctx.integer("normal_iterations");
      if (given_iterations >= 0) rules.max_normal_iterations = static_cast<int>(given_iterations);
      rules.probe_faces = static_cast<std::size_t>(ctx.integer("auto_probe_faces"));
      const AutoParameters chosen = choose_parameters(input.positions, input.triangles, params, rules);
      params = chosen.params;
      ctx.parameter("auto_method", to_string(chosen.method));
      ctx.parameter("auto_noise_estimate", chosen.noise_estimate);
      ctx.parameter("auto_noise_rms", chosen.noise_rms);
      ctx.parameter("auto_count_by_whiteness", chosen.count_by_whiteness);
      ctx.parameter("auto_choose_seconds", chosen.choose_seconds);
      if (!chosen.probes.empty()) {
        ctx.parameter("auto_probes", probes_text(chosen.probes));
        ctx.parameter("auto_probe_faces", chosen.probe_faces);
      }
      ctx.parameter("auto_boundary_vertex_fraction", chosen.boundary_vertex_fraction);
      ctx.parameter("auto_residual_correlation", chosen.residual_correlation);
      ctx.parameter("auto_recorruption_passes", chosen.recorruption_passes);
      ctx.parameter("auto_sigma_r", params.sigma_r);
      ctx.parameter("auto_normal_iterations", params.normal_iterations);  // with auto_count_by_whiteness: the most
      ctx.parameter("auto_reason", chosen.reason);
    }
    const FilterReport r = guided_filter(input.positions, input.triangles, params, ctx.progress(), observer);
    set_positions(*mesh, input.positions);
    if (params.stop_when_residual_white) {
      ctx.parameter("residual_white", r.residual_white);
      if (!r.residual_correlation.empty()) {
        ctx.parameter("last_residual_correlation", r.residual_correlation.back());
        ctx.parameter("last_residual_value_correlation", r.residual_value_correlation.back());
      }
    }
    ctx.parameter("radius", r.radius);
    ctx.parameter("sigma_s_first", r.sigma_s_first);
    ctx.parameter("sigma_s_last", r.sigma_s_last);
    ctx.parameter("mean_centroid_distance", r.mean_centroid_distance);
    ctx.parameter("mean_neighborhood_size", r.mean_neighborhood_size);
    ctx.parameter("normal_iterations_run", r.normal_iterations_run);
    if (r.params.stop_change_deg > 0.0) ctx.parameter("converged", r.converged);
    if (!r.normal_change_deg.empty()) ctx.parameter("last_normal_change_deg", r.normal_change_deg.back());
    ctx.parameter("boundary_vertices_limited", r.boundary_vertices_limited);
    ctx.parameter("faces_folded_by_update", r.faces_folded_by_update);
    ctx.parameter("vertex_moves_shortened", r.vertex_moves_shortened);
    if (r.params.scheme == Scheme::Global) {
      ctx.parameter("solver_iterations", r.solver_iterations);
      ctx.parameter("solver_residual", r.solver_residual);
    }
    ctx.parameter("threads", r.threads);
    ctx.parameter("setup_seconds", r.setup_seconds);
    Artifact out;
    out.mesh = std::move(mesh);
    out.convergence = std::move(curve);
    return out;
  };
  registry.add(std::move(s));
}

}  // namespace gmnf::stages
