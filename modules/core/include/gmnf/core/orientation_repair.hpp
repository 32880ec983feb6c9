#pragma once
/// Consistent triangle orderings for a triangle soup: used on the meshes the
/// readers and the commands read from files (gmnf/io/mesh_io.hpp; gmnf
/// evaluate, compare, noise, render) and on greedy projection's triangles
/// (gmnf/triangulate/triangulate.hpp).
#include <cstddef>
#include <vector>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

/// What repair_triangle_orientation() did.
struct OrientationRepairReport {
  std::size_t faces_flipped = 0;
  std::size_t conflicts = 0;  ///< edges shared by two faces using it in the same direction after repair
  std::size_t components = 0; ///< components over edges shared by exactly two faces
  std::size_t nonmanifold_edges = 0;  ///< edges used by more than two faces (not propagated across)
};

/// Makes triangle orderings consistent within each component connected over
/// edges shared by exactly two triangles: propagation that flips a neighbour
/// using the shared edge in the same direction, along a maximum spanning tree
/// of the neighbours' agreement (+-n_f . n_g once consistent), so that where
/// no ordering is consistent (a fold closing an odd cycle) the edge left in
/// conflict is the one whose faces agree least. When `normals`
/// (one per point) is given, each component is then reversed as a whole if its
/// area-weighted face normals disagree with the point normals; without them,
/// if more than half of its faces were flipped (the majority's ordering stays;
/// on a tie, that of the component's first face).
/// `component_of_face`, when given, gets each face's component (0-based).
OrientationRepairReport repair_triangle_orientation(const std::vector<Vec3>& positions,
                                                    std::vector<Triangle>& triangles,
                                                    const std::vector<Vec3>* normals = nullptr,
                                                    std::vector<int>* component_of_face = nullptr);

/// For meshes read from files, whose exporter may have written each
/// triangle's corners in either order: unless the orderings agree already
/// (orderings_agree(), the common case, scan meshes with pinched vertices
/// included), repair_triangle_orientation() without point normals (each part keeps the
/// order most of its faces had), so that make_mesh does not refuse the faces
/// that run a shared edge the same way as a neighbour. Returns the faces
/// turned; does nothing (returns 0) when an index is out of range, which
/// make_mesh then reports.
std::size_t make_orderings_consistent(TriangleSoup& soup);

/// make_orderings_consistent() without the test (for a soup already known to fail it).
std::size_t repair_soup_orderings(TriangleSoup& soup);

}  // namespace gmnf
