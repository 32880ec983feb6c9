// readers.mesh: a mesh file (OBJ, PLY, OFF, STL) -> mesh.
#include <memory>

#include "gmnf/io/mesh_io.hpp"
#include "stages/builtin.hpp"

namespace gmnf::stages {

void register_readers_mesh(StageRegistry& registry) {
  StageSpec s;
  s.type = "readers.mesh";
  s.description = "Read a triangle mesh (.obj .ply .off .stl)";
  s.options = {input_file_option("filename", "mesh file to read")};
  s.produces = kMesh;
  s.run = [](StageContext& ctx) {
    // Constructed in place (a Mesh "move" is a copy); the mesh artifact shares
    // it, so the soup as read is let go here.
    const std::shared_ptr<MeshReadResult> result(new MeshReadResult(read_mesh(ctx.path("filename"))));
    MeshReadResult& read = *result;
    ctx.read_file(ctx.path("filename"));
    ctx.parameter("vertices", read.mesh.n_vertices());
    ctx.parameter("faces", read.mesh.n_faces());
    if (read.faces.faces_lost() > 0)
      ctx.warning(std::to_string(read.faces.faces_lost()) + " faces not added (" +
                  std::to_string(read.faces.faces_refused) + " non-manifold, " +
                  std::to_string(read.faces.faces_degenerate) + " degenerate, " +
                  std::to_string(read.faces.faces_duplicate) + " duplicate)");
    Artifact out;
    if (!read.file.vertex_colors.empty() && read.file.vertex_colors.size() == read.mesh.n_vertices())
      out.vertex_colors = std::make_shared<const std::vector<Color>>(std::move(read.file.vertex_colors));
    read.file = MeshFileData{};
    out.mesh = std::shared_ptr<const Mesh>(result, &read.mesh);
    return out;
  };
  registry.add(std::move(s));
}

}  // namespace gmnf::stages
