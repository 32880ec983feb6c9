#pragma once
/// Reading and writing triangle meshes: OBJ, PLY (ascii, binary), OFF, STL (ascii, binary).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/io/atomic_file.hpp"

namespace gmnf {

using Color = std::array<std::uint8_t, 3>;

/// Everything a mesh file holds that gmnf uses, before it becomes a halfedge mesh.
struct MeshFileData {
  TriangleSoup soup;
  std::vector<Vec3> vertex_normals;  ///< empty, or one per vertex
  std::vector<Color> vertex_colors;  ///< empty, or one per vertex
  std::string format;                ///< "obj", "ply-ascii", "ply-binary", "off", "stl-ascii", "stl-binary"
  std::size_t polygons_in = 0;       ///< faces in the file (polygons before triangulation)
  std::size_t polygons_triangulated = 0;  ///< faces with more than three vertices, split into a fan
  std::size_t faces_too_small = 0;        ///< faces with fewer than three vertices, skipped
  std::size_t vertices_welded = 0;        ///< STL only: repeated corners merged into one vertex
  std::size_t faces_reoriented = 0;       ///< read_oriented_mesh_file only: faces turned to agree with their neighbours
};

/// Reads the polygon soup of a mesh file (format from the extension). Throws
/// gmnf::Error naming the file, the line or element, and the reason.
MeshFileData read_mesh_file(const std::filesystem::path& path);

/// read_mesh_file, then make_orderings_consistent() on the soup (faces that
/// run a shared edge the same way as their neighbour turned to agree; counted
/// in faces_reoriented): what every command reads a mesh with, so that a
/// result and its truth, or a mesh and its noisy copy, get the same orders.
MeshFileData read_oriented_mesh_file(const std::filesystem::path& path);

/// A mesh read from a file and what happened to its faces.
struct MeshReadResult {
  Mesh mesh;
  FaceInsertionReport faces;
  MeshFileData file;  ///< the soup as read_oriented_mesh_file gives it (every face offered)
};

/// Reads a mesh file into a halfedge mesh (read_oriented_mesh_file, then
/// make_mesh). Reoriented, non-manifold, degenerate and duplicate faces are
/// counted in `faces`, not silently dropped. Non-finite
/// coordinates, coordinates beyond +-1e38 and out-of-range indices are errors.
/// Registers `path` as an input.
MeshReadResult read_mesh(const std::filesystem::path& path);

/// Optional per-vertex attributes to write with a mesh.
struct MeshAttributes {
  const std::vector<Color>* vertex_colors = nullptr;  ///< PLY only
};

/// Writes a mesh atomically; the format comes from the extension (.ply
/// binary by default, .obj, .off, .stl). Throws gmnf::Error.
void write_mesh(const TriangleSoup& soup, const std::filesystem::path& path, const WriteOptions& options = {},
                const MeshAttributes& attributes = {});
void write_mesh(const Mesh& mesh, const std::filesystem::path& path, const WriteOptions& options = {},
                const MeshAttributes& attributes = {});

/// Lower-case extension without the dot ("ply" for "a/b.PLY").
std::string extension_of(const std::filesystem::path& path);

}  // namespace gmnf
