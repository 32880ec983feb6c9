#pragma once
/// The mesh type of gmnf (an OpenMesh triangle mesh in double precision) and
/// the plain arrays that hot loops work on.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace gmnf {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
};

/// Halfedge mesh with double-precision points and normals.
using Mesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

using Vec3 = Eigen::Vector3d;
using Triangle = std::array<int, 3>;

/// Plain data: vertex positions and triangles as vertex indices (libigl style).
struct TriangleSoup {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;
};

/// What happened when a triangle soup became a halfedge mesh. No face is lost
/// without being counted here.
struct FaceInsertionReport {
  std::size_t faces_in = 0;          ///< triangles offered
  std::size_t faces_added = 0;       ///< triangles in the mesh
  std::size_t faces_refused = 0;     ///< would make an edge or vertex non-manifold
  std::size_t faces_degenerate = 0;  ///< a vertex index repeated within the face
  std::size_t faces_duplicate = 0;   ///< same three vertices as an earlier face
  std::size_t faces_zero_area = 0;   ///< added, but with zero area
  std::size_t faces_reoriented = 0;  ///< turned to agree with their edge neighbours before insertion (readers)
  std::vector<std::size_t> refused_examples;  ///< indices (in the soup) of the first refused faces

  std::size_t faces_lost() const { return faces_refused + faces_degenerate + faces_duplicate; }
};

/// Builds a halfedge mesh holding every vertex of `soup` in the same order and
/// every triangle that can be added, in the same order. Out-of-range indices
/// throw gmnf::Error naming the face.
Mesh make_mesh(const TriangleSoup& soup, FaceInsertionReport* report = nullptr);

/// make_mesh() into `mesh` (cleared first). OpenMesh's meshes have no move
/// constructor or assignment: `a = std::move(b)`, `a = make_mesh(...)` and
/// std::make_shared<Mesh>(std::move(b)) copy every element, into fresh
/// memory (0.06 s for a 400,000-face scan), so a mesh that lives in a
/// struct or behind a pointer is built where it lives.
void make_mesh_into(const TriangleSoup& soup, Mesh& mesh, FaceInsertionReport* report = nullptr);

/// Keeps the faces of `mesh` whose `keep_face` flag is set, with their
/// vertices, edges, halfedges and every property, in their order, in place,
/// without inserting them again. The kept faces must be whole components (no
/// vertex has both a kept and a dropped face; gmnf::Error names the vertex
/// otherwise), so their connectivity carries over unchanged: to_soup() of
/// the result is the kept faces' soup, and in a mesh built by make_mesh()
/// alone the halfedge structure is the one make_mesh() gives on that soup
/// (after deletions and garbage collection it is the mesh's own).
/// Vertices without a kept face go; `kept_vertices`, if given, receives the
/// former index of each vertex left. `mesh` must hold no deleted elements
/// (garbage-collected).
void keep_whole_components(Mesh& mesh, const std::vector<char>& keep_face, std::vector<int>* kept_vertices = nullptr);

/// Copies the vertices and faces of `mesh` into plain arrays (face order and
/// vertex order preserved).
TriangleSoup to_soup(const Mesh& mesh);

/// Vertex positions of `mesh` as plain vectors, and back.
std::vector<Vec3> positions(const Mesh& mesh);
void set_positions(Mesh& mesh, const std::vector<Vec3>& positions);

inline Vec3 to_eigen(const OpenMesh::Vec3d& p) { return {p[0], p[1], p[2]}; }
inline OpenMesh::Vec3d to_openmesh(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

/// Summary numbers for `gmnf info` and reports.
struct MeshStatistics {
  std::size_t vertices = 0;
  std::size_t faces = 0;
  std::size_t edges = 0;
  std::size_t boundary_edges = 0;
  std::size_t isolated_vertices = 0;
  std::size_t components = 0;  ///< connected components of faces (isolated vertices not counted)
  std::size_t zero_area_faces = 0;
  Vec3 bbox_min = Vec3::Zero();
  Vec3 bbox_max = Vec3::Zero();
  double bbox_diagonal = 0.0;
  double mean_edge_length = 0.0;
};
MeshStatistics mesh_statistics(const Mesh& mesh);

}  // namespace gmnf
