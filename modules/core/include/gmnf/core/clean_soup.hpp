#pragma once
/// Triangle soups that need no halfedge mesh (issue 17: reading a mesh for
/// the filters without building an OpenMesh mesh they would not use).
#include "gmnf/core/mesh.hpp"

namespace gmnf {

/// True when make_mesh would add every triangle of `soup` unchanged: indices
/// in range, no repeated index, no two triangles on the same three vertices,
/// every edge in at most two triangles of opposite orientation, and the
/// triangles around each vertex one fan (a disk or a half-disk). A check in
/// O(faces), parallel over vertices; no halfedge mesh is built.
bool is_clean_oriented_manifold(const TriangleSoup& soup);

/// The same test without the fans: true when the indices are in range, no
/// triangle repeats an index, no two lie on the same three vertices and every
/// directed edge occurs in at most one triangle, so that the orderings agree
/// across every shared edge (repair_triangle_orientation() would turn none),
/// though several fans may meet at a vertex (as at the pinches of greedy
/// projection's meshes). O(faces), parallel over vertices.
bool orderings_agree(const TriangleSoup& soup);

/// to_soup(make_mesh(soup, report)) after make_orderings_consistent(soup)
/// (the faces it turned in report->faces_reoriented), but without either
/// when `soup` is a clean oriented manifold (the common case: then the result
/// is `soup` itself and the report the one make_mesh would give).
TriangleSoup make_clean_soup(TriangleSoup soup, FaceInsertionReport* report = nullptr);

}  // namespace gmnf
