#pragma once
/// Guided mesh normal filtering (Zhang, Deng, Zhang, Bouaziz, Liu,
/// Pacific Graphics 2015): the local scheme of Algorithm 1 and the global
/// scheme of Sec. 4, with the paper's vertex update (Eq. 6), a flip-safe one
/// or a no-turnover one.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/core/progress.hpp"
#include "gmnf/filter/global_normals.hpp"
#include "gmnf/filter/vertex_update.hpp"

namespace gmnf {

/// Which faces enter the bilateral sum of face f_i.
enum class Neighborhood {
  Geometric,    ///< centroid within `radius` of c_i and connected to f_i through such faces
  Topological,  ///< faces sharing a vertex with f_i (Eq. 5)
};

/// What the range kernel compares.
enum class Guidance {
  Patch,  ///< guidance normals of the most consistent patch (the paper, Sec. 3)
  Self,   ///< the current normals: bilateral normal filter of Zheng et al. 2011 (local)
  None,   ///< no range kernel: spatial Gaussian only
};

/// How the filtered normals are computed from the guidance.
enum class Scheme {
  Local,   ///< the joint bilateral filter, Eq. 4, face by face (Algorithm 1)
  Global,  ///< one linear system over all faces per iteration (Sec. 4; the reference's
           ///< updateFilteredNormalsGlobalScheme, see global_normals.hpp), weights
           ///< w_ij = A_j K_s(|c_i - c_j|) K_r(|g_i - g_j|) over the same N_i
};

/// Parameters of guided mesh normal filtering. Defaults are those of the
/// authors' reference implementation, so results can be compared.
struct GuidedFilterParams {
  int normal_iterations = 20;      ///< k_iter of Algorithm 1 (>= 0)
  int vertex_iterations = 10;      ///< v_iter: steps of Eq. 6 per normal iteration (>= 0)
  double sigma_r = 0.35;           ///< range kernel width of Eq. 2 (> 0)
  double sigma_s_scale = 1.0;      ///< sigma_s in units of the mean distance between centroids
                                   ///< of edge-adjacent faces, recomputed every iteration (> 0)
  double radius_scale = 2.0;       ///< geometric neighbourhood radius in the same unit, measured
                                   ///< once on the input mesh (> 0)
  Neighborhood neighborhood = Neighborhood::Geometric;
  Guidance guidance = Guidance::Patch;
  bool fix_boundary = false;       ///< keep boundary vertices in place during Eq. 6
  /// Open meshes (scans): in each vertex update, no boundary vertex may end
  /// further from its input position than 90 % of the interior vertices are
  /// from theirs (limit_boundary_drift()). Off by default, as in the paper
  /// (the reference meshes' results stay the reference's: Bunny0.2 has holes);
  /// the scan preset turns it on. No effect on closed meshes.
  bool limit_boundary_drift = false;
  int threads = 0;                 ///< OpenMP threads; 0: OpenMP's default
  Scheme scheme = Scheme::Local;
  double smoothness = 0.01;                               ///< global scheme: lambda of the system, in (0, 1]
  GlobalSolver solver = GlobalSolver::ConjugateGradient;  ///< global scheme: how the system is solved
  VertexUpdate vertex_update = VertexUpdate::Paper;       ///< Eq. 6 as published, flip-safe or no-turnover
  /// Stop before normal_iterations when an iteration changes the filtered
  /// normals by less than this area-weighted mean angle, in degrees
  /// (FilterReport::normal_change_deg); 0: always run normal_iterations.
  /// kConvergedChangeDeg is the tolerance of `--stop-when-converged`.
  double stop_change_deg = 0.0;
  /// Stop after the first iteration whose residual against the input is no
  /// longer anti-correlated between edge neighbours: residual_correlation()
  /// by sign >= residual_white_threshold and by value >=
  /// residual_white_value_threshold (the whiteness test of `auto`, see
  /// residual_whiteness.hpp). normal_iterations is then the upper bound.
  bool stop_when_residual_white = false;
  double residual_white_threshold = 0.0;        ///< of the sign correlation, in [-1, 1]
  double residual_white_value_threshold = 0.0;  ///< of the value correlation, in [-1, 1]
};

/// The tolerance of `--stop-when-converged`, degrees of mean normal change per iteration.
inline constexpr double kConvergedChangeDeg = 0.05;

/// The reference implementation's normal iterations for a scheme: 20 local, 1 global.
int default_normal_iterations(Scheme scheme);

/// Throws gmnf::Error naming the first invalid parameter.
void validate(const GuidedFilterParams& params);

/// Seconds spent in each phase of one normal iteration.
struct IterationTiming {
  double normals = 0.0;        ///< face normals, areas, centroids, sigma_s
  double guidance = 0.0;       ///< Sec. 3
  double filtering = 0.0;      ///< Eq. 4, or the global solve
  double vertex_update = 0.0;  ///< Eq. 6
};

/// What the filter did and with which values.
struct FilterReport {
  GuidedFilterParams params;          ///< as given
  int threads = 0;                    ///< threads actually used
  std::size_t faces = 0;
  std::size_t vertices = 0;
  double mean_centroid_distance = 0;  ///< of the input mesh
  double radius = 0;                  ///< absolute geometric radius used (0 for topological)
  double sigma_s_first = 0;           ///< absolute sigma_s of the first iteration
  double sigma_s_last = 0;            ///< ... and of the last
  double mean_neighborhood_size = 0;  ///< faces per N_i, f_i included
  int normal_iterations_run = 0;
  std::size_t boundary_vertices_limited = 0;  ///< by limit_boundary_drift, summed over iterations
  std::size_t faces_folded_by_update = 0;  ///< see count_folded_faces, summed over iterations
  std::size_t vertex_moves_shortened = 0;  ///< flip-safe, no-turnover: halvings of vertex moves, summed over iterations
  int solver_iterations = 0;               ///< global scheme: CG iterations, summed over iterations
  double solver_residual = 0;              ///< global scheme: largest relative residual of a solve
  double setup_seconds = 0;           ///< all of the following:
  double order_seconds = 0;           ///<   renumbering for memory locality
  double adjacency_seconds = 0;       ///<   mesh adjacency and the input's centroid spacing
  double neighborhood_seconds = 0;    ///<   N_i (breadth-first search within the radius, or rings)
  double patch_seconds = 0;           ///<   guidance patches and their interior edges
  double total_seconds = 0;
  std::vector<IterationTiming> iterations;
  /// Per iteration: area-weighted mean angle in degrees between the filtered
  /// normals and those of the iteration before (the input's face normals for
  /// the first), the convergence measure of stop_change_deg.
  std::vector<double> normal_change_deg;
  bool converged = false;  ///< stopped by stop_change_deg before normal_iterations
  /// With stop_when_residual_white: residual_correlation() after each
  /// iteration, by sign and by value.
  std::vector<double> residual_correlation;
  std::vector<double> residual_value_correlation;
  bool residual_white = false;  ///< stopped by stop_when_residual_white before normal_iterations
  /// An IterationObserver set IterationState::stop before normal_iterations
  /// (that iteration's whiteness test is then not run).
  bool stopped_by_observer = false;
  /// With stop_when_residual_white: seconds spent on the test (its vertex
  /// pairs, built once, and every residual_correlation()); inside total_seconds.
  double residual_test_seconds = 0;
  IterationTiming sum() const;
};

/// Passed to an IterationObserver after each normal iteration.
struct IterationState {
  int iteration = 0;                         ///< 1-based
  const std::vector<Vec3>* positions = nullptr;       ///< vertex positions after the vertex update
  const std::vector<Triangle>* triangles = nullptr;
  const std::vector<Vec3>* filtered_normals = nullptr;  ///< nbar of Eq. 4
  /// Set *stop = true to end the filter after this iteration (the vertex
  /// update has run; FilterReport::stopped_by_observer says so).
  bool* stop = nullptr;
};
using IterationObserver = std::function<void(const IterationState&)>;

/// Denoises the mesh given by `positions` and `triangles` in place (the
/// triangles stay as they are). Throws gmnf::Error for invalid parameters,
/// a mesh with no faces, no edge-adjacent faces, or non-finite positions;
/// `positions` are then as they were before the call (with an observer: as
/// the observer last saw them). The filter works on a copy renumbered for
/// memory locality; observers see the caller's numbering.
FilterReport guided_filter(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                           const GuidedFilterParams& params = {}, const Progress& progress = {},
                           const IterationObserver& observer = {});

/// The same on an OpenMesh mesh (positions written back).
FilterReport guided_filter(Mesh& mesh, const GuidedFilterParams& params = {}, const Progress& progress = {},
                           const IterationObserver& observer = {});

/// What guided_filter builds from the input before its first iteration
/// (Algorithm 1 keeps the connectivity): the renumbering for memory locality,
/// the adjacency, the neighbourhoods N_i and the guidance patches. Prepared
/// once, it serves several runs on the same input with parameters that differ
/// only in what it does not depend on (sigma_r, sigma_s, the iteration
/// counts, the vertex update, the scheme, the stopping rules): `--auto`'s
/// probes filter one copy of a mesh with up to four sigma_r. Each run gives
/// what guided_filter without a setup gives, bit for bit. Copies share it;
/// runs may use it from several threads at once. It keeps a copy of the
/// positions and triangles it was prepared from, to check every run's.
class GuidedFilterSetup {
 public:
  struct Data;
  /// The seconds that preparing took (0 for an empty setup).
  double seconds() const;

 private:
  std::shared_ptr<Data> data_;
  friend GuidedFilterSetup prepare_guided_filter(const std::vector<Vec3>&, const std::vector<Triangle>&,
                                                 const GuidedFilterParams&);
  friend FilterReport guided_filter(std::vector<Vec3>&, const std::vector<Triangle>&, const GuidedFilterParams&,
                                    const GuidedFilterSetup&, const Progress&, const IterationObserver&);
};

/// Prepares the setup of guided_filter for `positions` and `triangles` with
/// the neighbourhood, radius and guidance of `params`. Throws gmnf::Error as
/// guided_filter does.
GuidedFilterSetup prepare_guided_filter(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                        const GuidedFilterParams& params = {});

/// guided_filter with a prepared setup. Throws gmnf::Error when `positions`
/// or `triangles` differ from those it was prepared from, or `params` from
/// its neighbourhood, radius_scale or guidance. The report's setup_seconds
/// then counts only this run's part (its copy, face geometry and buffers);
/// order_, adjacency_ and neighborhood_seconds are 0.
FilterReport guided_filter(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                           const GuidedFilterParams& params, const GuidedFilterSetup& setup,
                           const Progress& progress = {}, const IterationObserver& observer = {});

/// Names used by the CLI and pipelines: "geometric"/"topological", "patch"/"self"/"none", "local"/"global".
std::string to_string(Neighborhood neighborhood);
std::string to_string(Guidance guidance);
std::string to_string(Scheme scheme);
Neighborhood parse_neighborhood(const std::string& name);  ///< throws gmnf::Error
Guidance parse_guidance(const std::string& name);          ///< throws gmnf::Error
Scheme parse_scheme(const std::string& name);              ///< throws gmnf::Error

}  // namespace gmnf
