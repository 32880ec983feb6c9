// readers.cloud: a point cloud file (PCD, PLY, XYZ) -> point cloud.
#include "gmnf/io/cloud_io.hpp"
#include "stages/builtin.hpp"

namespace gmnf::stages {

void register_readers_cloud(StageRegistry& registry) {
  StageSpec s;
  s.type = "readers.cloud";
  s.description = "Read a point cloud (.pcd .ply .xyz)";
  s.options = {input_file_option("filename", "point cloud file to read"),
               bool_option("drop_non_finite", true, "remove points with a NaN or infinite coordinate")};
  s.produces = kCloud;
  s.run = [](StageContext& ctx) {
    PointCloud cloud = read_cloud(ctx.path("filename"));
    ctx.read_file(ctx.path("filename"));
    const std::size_t non_finite = count_non_finite(cloud.points);
    ctx.parameter("points", cloud.size());
    ctx.parameter("non_finite_points", non_finite);
    if (non_finite > 0 && ctx.flag("drop_non_finite")) {
      std::vector<char> finite(cloud.size());
      for (std::size_t i = 0; i < cloud.size(); ++i) finite[i] = cloud.points[i].allFinite();
      PointCloud kept = select_points(cloud, finite);
      ctx.warning("dropped " + std::to_string(non_finite) + " non-finite points");
      cloud = std::move(kept);
    }
    Artifact out;
    out.cloud = std::make_shared<const PointCloud>(std::move(cloud));
    return out;
  };
  registry.add(std::move(s));
}

}  // namespace gmnf::stages
