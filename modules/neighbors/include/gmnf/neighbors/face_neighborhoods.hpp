#pragma once
/// The face neighbourhoods N_i of the joint bilateral filter (Zhang et al. 2015, Sec. 2).
#include <vector>

#include "gmnf/neighbors/csr.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"

namespace gmnf {

/// Topological neighbourhood (Eq. 5): the faces sharing a vertex with f_i,
/// and f_i itself. Each list ascending.
CsrLists topological_neighborhoods(const MeshAdjacency& adjacency);

/// Geometric neighbourhood: the faces whose centroid lies within `radius` of
/// c_i (inclusive) and that are connected to f_i through shared vertices among
/// such faces, f_i included: the set an exact k-d tree radius search over the
/// centroids followed by that connectivity filter gives, found directly by a
/// breadth-first search over the faces of the reached faces' corners
/// (`adjacency.vertex_faces`) that enters only faces within the radius (no
/// tree to build, and only the faces near f_i are looked at). Each list
/// ascending. `triangles` are those `adjacency` was built from.
CsrLists geometric_neighborhoods(const std::vector<Vec3>& centroids, const std::vector<Triangle>& triangles,
                                 const MeshAdjacency& adjacency, double radius);

}  // namespace gmnf
