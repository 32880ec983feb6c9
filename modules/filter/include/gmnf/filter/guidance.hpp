#pragma once
/// Patch-based guidance normals (Zhang et al. 2015, Sec. 3, Eq. 7-11, Algorithm 2).
#include <cstdint>
#include <vector>

#include "gmnf/core/lanes.hpp"
#include "gmnf/core/mesh.hpp"
#include "gmnf/neighbors/csr.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"

namespace gmnf {

/// The candidate patches, built once. Patch P_k is face f_k and every face
/// sharing a vertex with it. The interior edges of P_k (both faces in P_k)
/// are the interior edges at f_k's corners (their "spokes"), whose phi sums
/// and maxima are computed once per vertex; the exceptions, whose patches
/// keep an explicit list, are folds (an edge whose two faces are in P_k
/// without touching f_k's corners), faces with a repeated corner, and faces
/// whose corners share more interior edges than f_k's own (a repeated-corner
/// neighbour doubling an edge). Which patch is which is decided at setup:
/// folds by the edge of each ring face opposite its one corner, the doubled
/// edges by counting the corners' spokes.
struct GuidancePatches {
  /// The interior edges at each vertex (indices into MeshAdjacency::interior_edges).
  CsrLists vertex_spokes;
  /// How R(P_k) (Eq. 9) is summed over the interior edges of each patch:
  /// kSpokes, from its corners' spoke sums (less its own edges, which two
  /// corners share); kSpokesAndExtra, the same plus the edges in
  /// `listed_edges` (those with no corner end, as at a fold or around a
  /// vertex of valence 3 or 4); kListed, over `listed_edges`, which holds
  /// them all (where a face repeats a corner and the spoke sums do not apply).
  static constexpr std::uint8_t kSpokes = 0, kListed = 1, kSpokesAndExtra = 2;
  std::vector<std::uint8_t> listed;
  CsrLists listed_edges;
};
GuidancePatches guidance_patches(const std::vector<Triangle>& triangles, const MeshAdjacency& adjacency);

/// Buffers reused across iterations.
struct GuidanceWorkspace {
  std::vector<double> edge_saliency;  ///< phi(e) = |n_e1 - n_e2| per interior edge, -1 when left out
  std::vector<double> spoke_sum;      ///< per vertex: the sum of phi(e) over its spokes
  std::vector<double> spoke_max;      ///< per vertex: the largest phi(e) over its spokes
  /// Per patch P_k: its area-weighted mean normal, normalized (lanes 0-2),
  /// and H(P_k) (lane 3), in single precision: Algorithm 2 reads the H of
  /// every patch around a face and then the mean of the one it chose, which
  /// is then in the same record.
  std::vector<Lanes4> patch;
  /// Per face, as a patch member: its normal (lanes 0-2) and its area times
  /// the power of two that brings the largest area to [1/2, 1) (lane 3; -1
  /// for a face of zero area or normal, which no patch takes), in single precision.
  std::vector<Lanes4> face;
  std::vector<float> vertex_max_squared_distance;  ///< per vertex of many faces: max |n_a - n_b|^2 over its faces' pairs
  /// Patches of more members than this take Phi(P) from their corners' face
  /// lists: the maximum over each list's pairs and each two lists' pairs is
  /// the maximum over the patch's pairs, bit for bit, but a vertex of valence
  /// V costs O(V^2) in all instead of O(V^3) when no face has two such
  /// corners (a cone of 5,000 faces around each of two apexes took 17 s an
  /// iteration). 0 takes that path for every patch (tests).
  std::size_t large_patch = 256;
};

/// Regularity measure of the patches and the guidance normal of every face:
///   Phi(P) = max_{f_j, f_k in P} |n_j - n_k|,
///   R(P)   = max_{e in E_P} phi(e) / (eps + sum_{e in E_P} phi(e)),  eps = 1e-9,
///   H(P)   = Phi(P) R(P);
/// g_i is the mean normal of the patch with the smallest H among those that
/// contain f_i (the patches P_k with k = i or k in the ring of i; on a tie the
/// first in ascending order of k, then P_i). Faces with a zero normal
/// (zero area) are left out of Phi, R and the means. `chosen_patch`, when
/// given, receives k for every face. `patches` must come from the same
/// triangles and adjacency.
void patch_guidance_normals(const std::vector<Vec3>& normals, const std::vector<double>& areas,
                            const std::vector<Triangle>& triangles, const MeshAdjacency& adjacency,
                            const GuidancePatches& patches, std::vector<Vec3>& guidance,
                            GuidanceWorkspace& workspace, int threads = 0, std::vector<int>* chosen_patch = nullptr);

}  // namespace gmnf
