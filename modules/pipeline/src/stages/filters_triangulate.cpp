// filters.triangulate: point cloud -> mesh (normals, greedy projection, repair; gmnf::triangulate).
#include "gmnf/triangulate/triangulate.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "stages/builtin.hpp"

namespace gmnf::stages {

void register_filters_triangulate(StageRegistry& registry) {
  StageSpec s;
  s.type = "filters.triangulate";
  s.description = "Triangulate a point cloud: normals, greedy projection (Marton et al. 2009), orientation repair";
  s.options = {
      double_option("voxel_size", 0.0, 0.0, 1e12, "voxel-grid leaf size; 0: no downsampling"),
      int_option("normal_k", 20, 3, 100000, "neighbours per normal (when normal_radius is 0)"),
      double_option("normal_radius", 0.0, 0.0, 1e12, "> 0: neighbours within this radius instead of normal_k"),
      bool_option("use_cloud_normals", true, "use the cloud's own normals where finite (e.g. from filters.normals)"),
      choice_option("orientation", "auto", {"auto", "viewpoint", "propagate"}, "how normals get a consistent sign"),
      double_option("search_radius", 0.0, 0.0, 1e12, "longest edge; 0: from the mean point spacing"),
      double_option("mu", 2.5, 0.0, 1e6, "neighbourhood radius / nearest-neighbour distance", true),
      int_option("max_nearest_neighbors", 100, 3, 100000, "neighbours considered per fringe point"),
      double_option("max_surface_angle", 45.0, 0.0, 180.0, "ignore neighbours whose normal deviates more (deg)"),
      double_option("min_angle", 10.0, 0.0, 180.0, "smallest triangle angle aimed for (deg)"),
      double_option("max_angle", 120.0, 0.0, 180.0, "largest triangle angle allowed (deg)"),
      double_option("fold_angle", 90.0, 0.0, 180.0,
                    "remove faces more than the fold angle, at most this, from their neighbours' normals (deg); "
                    "180: no repair at all"),
      double_option("fold_angle_min", 60.0, 0.0, 180.0,
                    "with little noise the fold angle drops towards this (deg); >= fold_angle: fixed"),
      double_option("point_fold_angle", TriangulateParams{}.point_fold_angle, 0.0, 180.0,
                    "remove faces more than this (or the fold angle when lower) from their points' normals (deg)"),
      int_option("max_hole_edges", 100, 0, static_cast<long long>(kMaxHoleEdges), "close boundary loops of at most this many edges; 0: none"),
      int_option("min_component_faces", 20, 0, 1000000000, "remove components with fewer faces; 0 keeps all"),
      int_option("threads", 0, 0, 4096, "OpenMP threads; 0: the default")};
  s.inputs = {{"cloud", kCloud}};
  s.produces = kMesh;
  s.run = [](StageContext& ctx) {
    TriangulateParams p;
    p.voxel_size = ctx.number("voxel_size");
    p.normal_k = static_cast<int>(ctx.integer("normal_k"));
    p.normal_radius = ctx.number("normal_radius");
    p.use_cloud_normals = ctx.flag("use_cloud_normals");
    const std::string o = ctx.text("orientation");
    p.orientation = o == "viewpoint"   ? NormalOrientation::Viewpoint
                    : o == "propagate" ? NormalOrientation::Propagate
                                       : NormalOrientation::Auto;
    p.search_radius = ctx.number("search_radius");
    p.mu = ctx.number("mu");
    p.max_nearest_neighbors = static_cast<int>(ctx.integer("max_nearest_neighbors"));
    p.max_surface_angle = ctx.number("max_surface_angle");
    p.min_angle = ctx.number("min_angle");
    p.max_angle = ctx.number("max_angle");
    p.fold_angle = ctx.number("fold_angle");
    p.fold_angle_min = ctx.number("fold_angle_min");
    p.point_fold_angle = ctx.number("point_fold_angle");
    p.max_hole_edges = static_cast<std::size_t>(ctx.integer("max_hole_edges"));
    p.min_component_faces = static_cast<std::size_t>(ctx.integer("min_component_faces"));
    p.threads = static_cast<int>(ctx.integer("threads"));
    // A guided filter of the mesh later on: its memory is made ready while
    // greedy projection leaves a core idle (TriangulateParams::warm_bytes_per_point).
    const std::vector<std::string>& next = ctx.consumers();
    if (std::find(next.begin(), next.end(), "filters.guided") != next.end())
      p.warm_bytes_per_point = kWarmBytesPerPointForGuidedFilter;
    // Constructed in place from the returned value (a Mesh "move" is a copy),
    // the mesh artifact then shares it.
    const std::shared_ptr<TriangulateResult> result(new TriangulateResult(triangulate(ctx.input_cloud(), p, ctx.progress())));
    const TriangulateReport& r = result->report;
    ctx.parameter("search_radius", r.search_radius);
    ctx.parameter("mean_spacing", r.mean_spacing);
    ctx.parameter("points_used", r.points_used);
    ctx.parameter("faces", r.faces);
    ctx.parameter("vertices", r.vertices);
    ctx.parameter("components", r.components);
    ctx.parameter("boundary_loops_before", r.boundary_loops_before);
    ctx.parameter("boundary_loops", r.boundary_loops);
    ctx.parameter("faces_folded", r.faces_folded);
    ctx.parameter("fold_angle_used", r.fold_angle_used);
    ctx.parameter("point_fold_angle_used", r.point_fold_angle_used);
    if (std::isfinite(r.face_deviation_p90)) ctx.parameter("face_deviation_p90", r.face_deviation_p90);
    ctx.parameter("holes_filled", r.holes_filled);
    ctx.parameter("components_reversed", r.components_reversed);
    ctx.parameter("normals", r.normals);
    ctx.parameter("orientation", r.orientation);
    // PCL's share of the stage (scripts/bench --process reports the rest).
    for (const StepTiming& t : r.timings)
      if (t.step == "greedy_projection") ctx.parameter("greedy_projection_seconds", t.seconds);
    if (r.faces_refused + r.faces_degenerate + r.faces_duplicate > 0)
      ctx.warning(std::to_string(r.faces_refused) + " faces refused (non-manifold), " +
                  std::to_string(r.faces_degenerate) + " degenerate, " + std::to_string(r.faces_duplicate) +
                  " duplicate");
    Artifact out;
    std::vector<std::size_t>().swap(result->source_indices);  // held with the mesh otherwise
    out.mesh = std::shared_ptr<const Mesh>(result, &result->mesh);
    return out;
  };
  registry.add(std::move(s));
}

}  // namespace gmnf::stages
