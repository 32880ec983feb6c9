// filters.normals: point cloud -> the same cloud with oriented normals (gmnf::estimate_normals).
#include "gmnf/core/error.hpp"
#include "gmnf/triangulate/normals.hpp"
#include "stages/builtin.hpp"

namespace gmnf::stages {

void register_filters_normals(StageRegistry& registry) {
  StageSpec s;
  s.type = "filters.normals";
  s.description = "Estimate point normals (PCA, PCL NormalEstimationOMP) and orient them (viewpoint or MST)";
  s.options = {
      int_option("normal_k", 20, 3, 100000, "neighbours per normal (when normal_radius is 0)"),
      double_option("normal_radius", 0.0, 0.0, 1e12, "> 0: neighbours within this radius instead of normal_k"),
      choice_option("orientation", "auto", {"auto", "viewpoint", "propagate"},
                    "normal signs: viewpoint (PCD VIEWPOINT), propagate (MST, Hoppe 1992), auto (viewpoint if stated)"),
      bool_option("drop_without_normal", true,
                  "remove finite points with too few neighbours for a normal (writers refuse NaN normals)"),
      int_option("threads", 0, 0, 4096, "OpenMP threads; 0: the default")};
  s.inputs = {{"cloud", kCloud}};
  s.produces = kCloud;
  s.run = [](StageContext& ctx) {
    NormalParams p;
    p.normal_k = static_cast<int>(ctx.integer("normal_k"));
    p.normal_radius = ctx.number("normal_radius");
    const std::string o = ctx.text("orientation");
    p.orientation = o == "viewpoint"   ? NormalOrientation::Viewpoint
                    : o == "propagate" ? NormalOrientation::Propagate
                                       : NormalOrientation::Auto;
    p.threads = static_cast<int>(ctx.integer("threads"));
    PointCloud cloud = ctx.input_cloud();
    const NormalsReport r = estimate_normals(cloud, p, ctx.progress());
    ctx.parameter("points_with_normal", r.points_with_normal);
    ctx.parameter("points_without_normal", r.points_without_normal);
    ctx.parameter("points_non_finite", r.points_non_finite);
    ctx.parameter("orientation", r.orientation);
    // Said here, not by the next stage as "the point cloud is empty".
    if (r.points_with_normal == 0 && r.points_without_normal > 0)
      throw Error("none of the " + std::to_string(r.points_without_normal) +
                      " finite points got a normal: their neighbours are too few, or all at one point or on one line",
                  "", "cloud");
    if (r.points_without_normal > 0) {
      if (ctx.flag("drop_without_normal")) {
        // Non-finite points stay (an organized cloud keeps its grid only if nothing else goes).
        std::vector<char> keep(cloud.size());
        for (std::size_t i = 0; i < cloud.size(); ++i)
          keep[i] = !cloud.points[i].allFinite() || cloud.normals[i].allFinite();
        PointCloud kept = select_points(cloud, keep);
        ctx.warning("dropped " + std::to_string(r.points_without_normal) +
                    " points with too few neighbours for a normal");
        cloud = std::move(kept);
      } else {
        ctx.warning(std::to_string(r.points_without_normal) +
                    " points have too few neighbours for a normal (NaN normals)");
      }
    }
    Artifact out;
    out.cloud = std::make_shared<const PointCloud>(std::move(cloud));
    return out;
  };
  registry.add(std::move(s));
}

}  // namespace gmnf::stages
