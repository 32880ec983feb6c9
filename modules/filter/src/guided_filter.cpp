#include "gmnf/filter/guided_filter.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

#include <omp.h>

#include "denoise_common.hpp"
#include "gmnf/core/batch_math.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/core/huge_pages.hpp"
#include "gmnf/core/lanes.hpp"
#include "gmnf/core/ordered_sums.hpp"
#include "gmnf/core/prefetch.hpp"
#include "gmnf/core/threads.hpp"
#include "gmnf/filter/guidance.hpp"
#include "gmnf/filter/residual_whiteness.hpp"
#include "gmnf/filter/vertex_update.hpp"
#include "gmnf/neighbors/face_neighborhoods.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"
#include "gmnf/neighbors/spatial_order.hpp"

namespace gmnf {
using detail::Clock;
using detail::face_geometry;
using detail::seconds_since;

IterationTiming FilterReport::sum() const {
  IterationTiming total;
  for (const IterationTiming& t : iterations) {
    total.normals += t.normals;
    total.guidance += t.guidance;
    total.filtering += t.filtering;
    total.vertex_update += t.vertex_update;
  }
  return total;
}

void validate(const GuidedFilterParams& p) {
  detail::require_non_negative("normal_iterations", p.normal_iterations);
  detail::require_non_negative("vertex_iterations", p.vertex_iterations);
  detail::require_positive("sigma_r", p.sigma_r);
  detail::require_positive("sigma_s", p.sigma_s_scale);
  detail::require_positive("radius", p.radius_scale);
  detail::require_non_negative("threads", p.threads);
  detail::require_non_negative("stop_change_deg", p.stop_change_deg);
  if (!(p.residual_white_threshold >= -1.0 && p.residual_white_threshold <= 1.0))
    throw Error("residual_white_threshold must lie in [-1, 1], got " + std::to_string(p.residual_white_threshold));
  if (!(p.residual_white_value_threshold >= -1.0 && p.residual_white_value_threshold <= 1.0))
    throw Error("residual_white_value_threshold must lie in [-1, 1], got " +
                std::to_string(p.residual_white_value_threshold));
  if (!(p.smoothness > 0.0 && p.smoothness <= 1.0))
    throw Error("smoothness must lie in (0, 1], got " + std::to_string(p.smoothness));
}

int default_normal_iterations(Scheme scheme) {
  return scheme == Scheme::Global ? 1 : 20;
}

namespace {

// face_geometry of the next iteration fused with count_folded_faces of the
// update that just ran: `normals` hold the normals before that update on
// entry (n0) and the new ones on return; `targets` the normals it followed.
std::size_t face_geometry_counting_folds(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                         std::vector<Vec3>& normals, std::vector<double>& areas,
                                         std::vector<Vec3>& centroids, const std::vector<Vec3>& targets) {
  const long long face_count = static_cast<long long>(triangles.size());
  long long folded = 0;
#pragma omp parallel for schedule(static) reduction(+ : folded)
  for (long long f = 0; f < face_count; ++f) {
    const std::size_t fs = static_cast<std::size_t>(f);
    const Triangle& t = triangles[fs];
    const Vec3 cross = triangle_area_vector(positions[t[0]], positions[t[1]], positions[t[2]]);
    const Vec3& n0 = normals[fs];
    folded += n0.dot(targets[fs]) >= 0.0 &&
              ((n0.squaredNorm() > 0.0 && !(cross.dot(n0) > 0.0)) || cross.dot(targets[fs]) < 0.0);
    const double length = cross.norm();
    normals[fs] = length > 0.0 ? Vec3(cross / length) : Vec3::Zero();
    areas[fs] = 0.5 * length;
    centroids[fs] = (positions[t[0]] + positions[t[1]] + positions[t[2]]) / 3.0;
  }
  return static_cast<std::size_t>(folded);
}

}  // namespace

// What Algorithm 1 builds once from the input (it keeps the connectivity),
// in the renumbered order the filter runs in.
struct GuidedFilterSetup::Data {
  LocalityOrder order;  // order.triangles: the renumbered faces
  MeshAdjacency adjacency;
  double mean_centroid_distance = 0;  // of the input
  double radius = 0;                  // geometric N_i only
  CsrLists neighborhoods;
  GuidancePatches patches;            // patch guidance only
  Neighborhood neighborhood = Neighborhood::Geometric;
  double radius_scale = 0;
  Guidance guidance = Guidance::Patch;
  double order_seconds = 0, adjacency_seconds = 0, neighborhood_seconds = 0, patch_seconds = 0;
  // prepare_guided_filter only: the input it was built from, to check each run's.
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;
};

namespace {

// The renumbering for memory locality (faces in Morton order, vertices by
// first use), timed from `start`.
void build_order(GuidedFilterSetup::Data& s, const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                 Clock::time_point start) {
  s.order = locality_order(triangles, positions.size(), face_centroids(positions, triangles));
  s.order_seconds = seconds_since(start);
}

// `local`: the positions renumbered; `centroids` their face centroids.
// Adjacency, N_i and the patches, each timed; `adjacency_start` is when the
// caller began the face geometry (counted with the adjacency).
void build_connectivity(GuidedFilterSetup::Data& s, const std::vector<Vec3>& local, const std::vector<Vec3>& centroids,
                        const GuidedFilterParams& params, Clock::time_point adjacency_start) {
  const std::vector<Triangle>& triangles = s.order.triangles;
  s.adjacency = mesh_adjacency(triangles, local.size());
  if (s.adjacency.interior_edges.empty())
    throw Error("the mesh has no edge-adjacent faces, so sigma_s and the radius are undefined");
  s.mean_centroid_distance = mean_adjacent_centroid_distance(centroids, s.adjacency);
  if (!(s.mean_centroid_distance > 0.0))
    throw Error("all edge-adjacent faces have the same centroid (the mesh is collapsed)");
  s.adjacency_seconds = seconds_since(adjacency_start);
  Clock::time_point phase = Clock::now();
  s.neighborhood = params.neighborhood;
  s.radius_scale = params.radius_scale;
  s.guidance = params.guidance;
  if (params.neighborhood == Neighborhood::Geometric) {
    s.radius = params.radius_scale * s.mean_centroid_distance;
    s.neighborhoods = geometric_neighborhoods(centroids, triangles, s.adjacency, s.radius);
  } else {
    s.neighborhoods = topological_neighborhoods(s.adjacency);
  }
  s.neighborhood_seconds = seconds_since(phase);
  phase = Clock::now();
  if (params.guidance == Guidance::Patch) s.patches = guidance_patches(triangles, s.adjacency);
  s.patch_seconds = seconds_since(phase);
}

// Algorithm 1 on a mesh already checked and renumbered (`positions` in the
// order of `s`); builds the connectivity into `s` first when `build`, and
// fills `report` from the adjacency on. `start` is when the call began
// (setup time counts from it).
void filter_in_place(std::vector<Vec3>& positions, GuidedFilterSetup::Data& s, bool build,
                     const GuidedFilterParams& params, const Progress& progress,
                     const IterationObserver& observer, Clock::time_point start, FilterReport& report) {
  const std::vector<Triangle>& triangles = s.order.triangles;
  const std::size_t face_count = triangles.size();
  const Clock::time_point geometry_start = Clock::now();
  std::vector<Vec3> normals, centroids, guidance;
  std::vector<double> areas;
  face_geometry(positions, triangles, normals, areas, centroids);
  if (build) build_connectivity(s, positions, centroids, params, geometry_start);
  const MeshAdjacency& adjacency = s.adjacency;
  const CsrLists& neighborhoods = s.neighborhoods;
  const GuidancePatches& patches = s.patches;
  report.mean_centroid_distance = s.mean_centroid_distance;
  report.radius = s.neighborhood == Neighborhood::Geometric ? s.radius : 0.0;
  report.mean_neighborhood_size = neighborhoods.mean_count();
  const std::size_t largest_neighborhood = neighborhoods.max_count();
  if (build) {
    report.order_seconds = s.order_seconds;
    report.adjacency_seconds = s.adjacency_seconds;
    report.neighborhood_seconds = s.neighborhood_seconds;
  }
  Clock::time_point phase = Clock::now();
  GuidanceWorkspace guidance_workspace;
  VertexUpdateWorkspace vertex_workspace;
  VertexUpdateParams vertex_params{params.vertex_iterations, params.fix_boundary, 0, params.vertex_update};
  GlobalNormalParams global_params;
  global_params.smoothness = params.smoothness;
  global_params.solver = params.solver;
  std::vector<double> global_weights;  // w_ij of the global scheme, one per entry of N_i
  if (params.scheme == Scheme::Global) resize_huge(global_weights, neighborhoods.indices.size());
  std::vector<Vec3> filtered, previous_filtered;  // previous_filtered: the global scheme only
  resize_huge(filtered, face_count);
  // What a neighbour j contributes to Eq. 4 in the local scheme, in single
  // precision and scaled so that the exponent of the two Gaussians is minus
  // the squared distance of two 6-vectors:
  //   position = (c_j - o) / (sqrt(2) sigma_s),  range = g_j / (sqrt(2) sigma_r)
  // (o the centre of the input's bounding box), and A_j n_j times a power of
  // two (the sum is normalized, so any positive factor may scale it). Fourth lanes 0.
  struct KernelPoint {
    Lanes4 position, range, weighted_normal;
  };
  std::vector<KernelPoint> kernel_points;
  // The local scheme's origin o, and its factor for A_j (from the input's largest area).
  Vec3 kernel_origin = Vec3::Zero();
  double kernel_area_scale = 1.0;
  if (params.scheme == Scheme::Local) {
    resize_huge(kernel_points, face_count);
    const BoundingBox box = bounding_box(positions);
    kernel_origin = 0.5 * (box.min + box.max);
    kernel_area_scale = single_precision_scale(areas.empty() ? 0.0 : *std::max_element(areas.begin(), areas.end()));
  }
  report.patch_seconds = (build ? s.patch_seconds : 0.0) + seconds_since(phase);
  report.setup_seconds = seconds_since(start);

  // Open meshes only: the boundary's drift is measured from the input.
  const bool limit_drift =
      params.limit_boundary_drift && !params.fix_boundary && params.vertex_iterations > 0 &&
      std::any_of(adjacency.boundary_vertex.begin(), adjacency.boundary_vertex.end(), [](std::uint8_t b) { return b; });
  // The input positions, kept for the drift limit and the whiteness test.
  const bool keep_input = limit_drift || params.stop_when_residual_white;
  const std::vector<Vec3> input_positions = keep_input ? positions : std::vector<Vec3>();
  if (limit_drift) vertex_params.drift_origin = &input_positions;

  // The whiteness test's edges (vertex pairs).
  Clock::time_point test_start = Clock::now();
  const CsrLists white_neighbors = params.stop_when_residual_white ? vertex_neighbors(triangles, adjacency) : CsrLists();
  ResidualWorkspace white_workspace;
  if (params.stop_when_residual_white) report.residual_test_seconds += seconds_since(test_start);

  const long long faces = static_cast<long long>(face_count);
  FreeCoreFollower free_cores(omp_get_max_threads());
  for (int iteration = 1; iteration <= params.normal_iterations; ++iteration) {
    // Load that comes or goes during the run: the team follows the free
    // cores between iterations (one reading each, about 0.1 ms, confirmed
    // by the next; the result does not depend on it).
    if (iteration > 1) omp_set_num_threads(free_cores.next(threads_for_free_cores(params.threads, 1)));
    IterationTiming timing;
    phase = Clock::now();
    if (iteration > 1)
      report.faces_folded_by_update +=
          face_geometry_counting_folds(positions, triangles, normals, areas, centroids, filtered);
    const double sigma_s = params.sigma_s_scale * mean_adjacent_centroid_distance(centroids, adjacency);
    if (!(sigma_s > 0.0)) throw Error("the mesh collapsed during filtering (sigma_s became 0)");
    if (iteration == 1) report.sigma_s_first = sigma_s;
    report.sigma_s_last = sigma_s;
    timing.normals = seconds_since(phase);

    phase = Clock::now();
    const std::vector<Vec3>* range_normals = nullptr;
    if (params.guidance == Guidance::Patch) {
      patch_guidance_normals(normals, areas, triangles, adjacency, patches, guidance, guidance_workspace);
      range_normals = &guidance;
    } else if (params.guidance == Guidance::Self) {
      range_normals = &normals;
    }
    timing.guidance = seconds_since(phase);

    // Joint bilateral filter (Eq. 4 with the kernels of Eq. 2):
    //   nbar_i = normalize( sum_{j in N_i} A_j K_s(c_i, c_j) K_r(g_i, g_j) n_j ).
    // The two Gaussians share one exp(); the exponents of the neighbourhoods
    // of a few consecutive faces are collected first and exponentiated
    // together (glibc's vector exp), then summed. Zero-area faces weigh nothing.
    phase = Clock::now();
    // Clamped to a finite value: a sigma whose square underflows would make
    // the factor -inf and the exponent of a zero distance NaN (-inf * 0).
    const double spatial_factor = std::max(-0.5 / (sigma_s * sigma_s), std::numeric_limits<double>::lowest());
    const double range_factor = std::max(-0.5 / (params.sigma_r * params.sigma_r), std::numeric_limits<double>::lowest());
    // The convergence measure: the area-weighted mean angle between this
    // iteration's filtered normals and the previous iteration's (the input's
    // face normals for the first). The local scheme adds it up as it
    // overwrites `filtered`, which holds the previous iteration's normals.
    double weighted_angle = 0.0, area_sum = 0.0;
    if (iteration == 1) {
#pragma omp parallel for schedule(static)
      for (long long f = 0; f < faces; ++f) filtered[static_cast<std::size_t>(f)] = normals[static_cast<std::size_t>(f)];
    }
    if (params.scheme == Scheme::Global) {
      // The weights of Eq. 4 without the sum: w_ij = A_j K_s K_r, then the
      // system of global_normals.hpp with N the current normals.
#pragma omp parallel
      {
        std::vector<double> exponent(largest_neighborhood + kExpPadding);
#pragma omp for schedule(static)
        for (long long f = 0; f < faces; ++f) {
          const std::size_t i = static_cast<std::size_t>(f);
          const int* first = neighborhoods.begin(i);
          const std::size_t count = neighborhoods.count(i);
          for (std::size_t k = 0; k < count; ++k) {
            const std::size_t j = static_cast<std::size_t>(first[k]);
            const double range = range_normals ? ((*range_normals)[i] - (*range_normals)[j]).squaredNorm() : 0.0;
            exponent[k] = spatial_factor * (centroids[i] - centroids[j]).squaredNorm() + range_factor * range;
          }
          exp_in_place(exponent.data(), count);
          double* w = global_weights.data() + neighborhoods.offsets[i];
          for (std::size_t k = 0; k < count; ++k) w[k] = areas[static_cast<std::size_t>(first[k])] * exponent[k];
        }
      }
      previous_filtered = filtered;
      const GlobalNormalReport solve =
          solve_global_normals(neighborhoods, global_weights, normals, global_params, filtered);
      OrderedSums<2> change(faces);
#pragma omp parallel
      {
        OrderedSums<2>::Accumulator turned(change);
#pragma omp for schedule(static, change.group)
        for (long long f = 0; f < faces; ++f) {
          const std::size_t i = static_cast<std::size_t>(f);
          turned.add(f, {areas[i] * angle_between(previous_filtered[i], filtered[i]), areas[i]});
        }
      }
      const std::array<double, 2> total = change.total();
      weighted_angle = total[0];
      area_sum = total[1];
      report.solver_iterations += solve.iterations;
      report.solver_residual = std::max(report.solver_residual, solve.relative_residual);
    } else {
      // The exponents of faces_per_exp consecutive faces, whose neighbour
      // lists are consecutive in the CSR array, go through one exp_in_place
      // call: up to 16 faces, fewer when the neighbourhoods are so large that
      // one face alone fills the vectors.
      const long long faces_per_exp =
          std::clamp(static_cast<long long>(1024 / std::max<std::size_t>(largest_neighborhood, 1)), 1LL, 16LL);
      const long long blocks = (faces + faces_per_exp - 1) / faces_per_exp;
      OrderedSums<2> change(blocks, std::max(1LL, 4096 / faces_per_exp));  // by block: groups of about 4096 faces
#pragma omp parallel
      {
        OrderedSums<2>::Accumulator turned(change);
        // What a neighbour j contributes, packed per face so that each loop
        // below reads one record per j. Each scale is held to 1e18: a range
        // difference (unit normals) then stays finite in single precision
        // whatever sigma_r; a position stays finite while the mesh's extent
        // is below 3e38 sigma_s (a sigma_s under 1e-18 units widens the
        // spatial kernel instead). The positions' rounding makes each
        // weight's relative error about 1e-7 times the mesh's extent over
        // sigma_s.
        const double position_scale = std::min(std::sqrt(-spatial_factor), 1e18);
        const double range_scale = std::min(std::sqrt(-range_factor), 1e18);
#pragma omp for schedule(static)
        for (long long j = 0; j < faces; ++j) {
          const std::size_t js = static_cast<std::size_t>(j);
          kernel_points[js] = {to_lanes(position_scale * (centroids[js] - kernel_origin)),
                               range_normals ? to_lanes(range_scale * (*range_normals)[js]) : Lanes4{},
                               to_lanes((areas[js] * kernel_area_scale) * normals[js])};
        }
        std::vector<float> weight(static_cast<std::size_t>(faces_per_exp) * largest_neighborhood + kExpFloatPadding);
        // |n_old x n_new| and n_old . n_new of the block's faces, then their angle.
        std::vector<double> turn_sin(static_cast<std::size_t>(faces_per_exp) + kExpPadding);
        std::vector<double> turn_cos(static_cast<std::size_t>(faces_per_exp) + kExpPadding);
        const int* const neighbor_end = neighborhoods.indices.data() + neighborhoods.indices.size();
#pragma omp for schedule(static, change.group)
        for (long long b = 0; b < blocks; ++b) {
          const std::size_t block_begin = static_cast<std::size_t>(b * faces_per_exp);
          const std::size_t block_end = static_cast<std::size_t>(std::min(faces, (b + 1) * faces_per_exp));
          const int* entries = neighborhoods.begin(block_begin);
          for (std::size_t i = block_begin; i < block_end; ++i) {
            const KernelPoint& pi = kernel_points[i];
            for (const int* j = neighborhoods.begin(i); j != neighborhoods.end(i); ++j) {
              prefetch_ahead(kernel_points.data(), j, neighbor_end);
              const KernelPoint& pj = kernel_points[static_cast<std::size_t>(*j)];
              const Lanes4 dp = pi.position - pj.position, dr = pi.range - pj.range;
              const Lanes4 squared = dp * dp + dr * dr;
              weight[static_cast<std::size_t>(j - entries)] = -(squared[0] + squared[1] + squared[2]);
            }
          }
          exp_in_place(weight.data(), static_cast<std::size_t>(neighborhoods.end(block_end - 1) - entries));
          for (std::size_t i = block_begin; i < block_end; ++i) {
            Lanes4 sum{};
            for (const int* j = neighborhoods.begin(i); j != neighborhoods.end(i); ++j)
              sum += weight[static_cast<std::size_t>(j - entries)] * kernel_points[static_cast<std::size_t>(*j)].weighted_normal;
            const Vec3 total(sum[0], sum[1], sum[2]);
            const double length = total.norm();
            const Vec3 next = length > 0.0 ? Vec3(total / length) : normals[i];
            turn_sin[i - block_begin] = filtered[i].cross(next).norm();  // angle_between, in a batch
            turn_cos[i - block_begin] = filtered[i].dot(next);
            filtered[i] = next;
          }
          atan2_in_place(turn_sin.data(), turn_cos.data(), block_end - block_begin);
          for (std::size_t i = block_begin; i < block_end; ++i) turned.add(b, {areas[i] * turn_sin[i - block_begin], areas[i]});
        }
      }
      const std::array<double, 2> total = change.total();
      weighted_angle = total[0];
      area_sum = total[1];
    }
    timing.filtering = seconds_since(phase);
    const double change_deg = area_sum > 0.0 ? weighted_angle / area_sum * (180.0 / 3.14159265358979323846) : 0.0;
    report.normal_change_deg.push_back(change_deg);

    phase = Clock::now();
    const VertexUpdateReport moved =
        update_vertices(positions, triangles, adjacency, filtered, vertex_params, &vertex_workspace);
    report.vertex_moves_shortened += moved.moves_shortened;
    report.boundary_vertices_limited += moved.boundary_vertices_limited;
    timing.vertex_update = seconds_since(phase);

    report.iterations.push_back(timing);
    report.normal_iterations_run = iteration;
    bool observer_stop = false;
    if (observer) observer(IterationState{iteration, &positions, &triangles, &filtered, &observer_stop});
    progress(static_cast<double>(iteration) / params.normal_iterations, "guided filter");
    if (observer_stop) {
      report.stopped_by_observer = iteration < params.normal_iterations;
      break;
    }
    if (params.stop_change_deg > 0.0 && change_deg < params.stop_change_deg) {
      report.converged = true;
      break;
    }
    if (params.stop_when_residual_white) {
      test_start = Clock::now();
      const ResidualCorrelation c = residual_correlation(input_positions, positions, triangles, adjacency.vertex_faces, white_neighbors, &white_workspace);
      report.residual_test_seconds += seconds_since(test_start);
      report.residual_correlation.push_back(c.by_sign);
      report.residual_value_correlation.push_back(c.by_value);
      if (c.by_sign >= params.residual_white_threshold && c.by_value >= params.residual_white_value_threshold &&
          iteration < params.normal_iterations) {
        report.residual_white = true;
        break;
      }
    }
  }
  // The folds of the last update (the others were counted with the next iteration's normals).
  if (params.normal_iterations > 0)
    report.faces_folded_by_update += count_folded_faces(positions, triangles, normals, filtered);
}

}  // namespace

namespace {

// The run both entry points share: `s` holds the order (and, unless
// `build`, everything else); `start` is when the call began.
FilterReport run_guided_filter(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                               const GuidedFilterParams& team, const GuidedFilterParams& params,
                               GuidedFilterSetup::Data& s, bool build, const Progress& progress,
                               const IterationObserver& observer, Clock::time_point start) {
  FilterReport report;
  report.params = params;
  report.threads = omp_get_max_threads();
  report.faces = triangles.size();
  report.vertices = positions.size();
  // The filter runs on a copy renumbered for memory locality (faces in Morton
  // order, vertices by first use): every loop below walks neighbourhoods, and
  // meshes from scanners or subdivision often list neighbouring faces far apart.
  // The result is the same up to round-off (sums run in another order), except
  // where two patches tie exactly in H: Algorithm 2 then takes the lower face
  // index, which is now the new one (deterministic, independent of threads).
  const LocalityOrder& order = s.order;
  const long long vertex_count = static_cast<long long>(positions.size());
  std::vector<Vec3> local;
  resize_huge(local, positions.size());
#pragma omp parallel for schedule(static)
  for (long long v = 0; v < vertex_count; ++v)
    local[static_cast<std::size_t>(v)] = positions[static_cast<std::size_t>(order.vertex_of[static_cast<std::size_t>(v)])];

  // Observers see the caller's numbering.
  IterationObserver local_observer;
  std::vector<Vec3> observed_normals;
  if (observer)
    local_observer = [&](const IterationState& state) {
      for (std::size_t v = 0; v < local.size(); ++v) positions[static_cast<std::size_t>(order.vertex_of[v])] = local[v];
      observed_normals.resize(triangles.size());
      for (std::size_t f = 0; f < triangles.size(); ++f)
        observed_normals[static_cast<std::size_t>(order.face_of[f])] = (*state.filtered_normals)[f];
      observer(IterationState{state.iteration, &positions, &triangles, &observed_normals, state.stop});
    };
  filter_in_place(local, s, build, team, progress, local_observer, start, report);
#pragma omp parallel for schedule(static)
  for (long long v = 0; v < vertex_count; ++v)
    positions[static_cast<std::size_t>(order.vertex_of[static_cast<std::size_t>(v)])] = local[static_cast<std::size_t>(v)];
  report.total_seconds = seconds_since(start);
  return report;
}

// `params` with the thread count asked for made explicit (OpenMP's default
// for 0): the iterations may come back to it when other load ends.
GuidedFilterParams with_team(const GuidedFilterParams& params) {
  GuidedFilterParams team = params;
  team.threads = params.threads > 0 ? params.threads : omp_get_max_threads();
  return team;
}

}  // namespace

FilterReport guided_filter(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                           const GuidedFilterParams& params, const Progress& progress,
                           const IterationObserver& observer) {
  validate(params);
  detail::check_mesh(positions, triangles);
  const Clock::time_point start = Clock::now();
  // No more threads than free cores: on a shared machine a descheduled
  // thread would stall every barrier (gmnf/core/threads.hpp).
  const GuidedFilterParams team = with_team(params);
  detail::ScopedThreads scoped_threads(threads_for_free_cores(team.threads));
  GuidedFilterSetup::Data s;
  build_order(s, positions, triangles, start);
  return run_guided_filter(positions, triangles, team, params, s, /*build=*/true, progress, observer, start);
}

GuidedFilterSetup prepare_guided_filter(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                        const GuidedFilterParams& params) {
  validate(params);
  detail::check_mesh(positions, triangles);
  const Clock::time_point start = Clock::now();
  detail::ScopedThreads scoped_threads(threads_for_free_cores(with_team(params).threads));
  auto s = std::make_shared<GuidedFilterSetup::Data>();
  build_order(*s, positions, triangles, start);
  std::vector<Vec3> local(positions.size()), normals, centroids;
  std::vector<double> areas;
  for (std::size_t v = 0; v < local.size(); ++v) local[v] = positions[static_cast<std::size_t>(s->order.vertex_of[v])];
  const Clock::time_point geometry_start = Clock::now();
  face_geometry(local, s->order.triangles, normals, areas, centroids);
  build_connectivity(*s, local, centroids, params, geometry_start);
  s->positions = positions;
  s->triangles = triangles;
  GuidedFilterSetup setup;
  setup.data_ = std::move(s);
  return setup;
}

double GuidedFilterSetup::seconds() const {
  return data_ ? data_->order_seconds + data_->adjacency_seconds + data_->neighborhood_seconds + data_->patch_seconds
               : 0.0;
}

FilterReport guided_filter(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                           const GuidedFilterParams& params, const GuidedFilterSetup& setup,
                           const Progress& progress, const IterationObserver& observer) {
  validate(params);
  if (!setup.data_) throw Error("guided_filter: the setup is empty (use prepare_guided_filter)");
  GuidedFilterSetup::Data& s = *setup.data_;
  if (positions != s.positions || triangles != s.triangles)
    throw Error("guided_filter: the mesh is not the one the setup was prepared from");
  if (params.neighborhood != s.neighborhood || params.guidance != s.guidance ||
      (params.neighborhood == Neighborhood::Geometric && params.radius_scale != s.radius_scale))
    throw Error("guided_filter: the setup was prepared with another neighborhood, radius or guidance");
  const Clock::time_point start = Clock::now();
  const GuidedFilterParams team = with_team(params);
  detail::ScopedThreads scoped_threads(threads_for_free_cores(team.threads));
  return run_guided_filter(positions, triangles, team, params, s, /*build=*/false, progress, observer, start);
}

FilterReport guided_filter(Mesh& mesh, const GuidedFilterParams& params, const Progress& progress,
                           const IterationObserver& observer) {
  TriangleSoup soup = to_soup(mesh);
  FilterReport report = guided_filter(soup.positions, soup.triangles, params, progress, observer);
  set_positions(mesh, soup.positions);
  return report;
}

std::string to_string(Neighborhood neighborhood) {
  return neighborhood == Neighborhood::Geometric ? "geometric" : "topological";
}

std::string to_string(Guidance guidance) {
  switch (guidance) {
    case Guidance::Patch: return "patch";
    case Guidance::Self: return "self";
    case Guidance::None: return "none";
  }
  return "patch";
}

std::string to_string(Scheme scheme) {
  return scheme == Scheme::Global ? "global" : "local";
}

Scheme parse_scheme(const std::string& name) {
  if (name == "local") return Scheme::Local;
  if (name == "global") return Scheme::Global;
  throw Error("unknown scheme '" + name + "' (expected local or global)");
}

Neighborhood parse_neighborhood(const std::string& name) {
  if (name == "geometric") return Neighborhood::Geometric;
  if (name == "topological") return Neighborhood::Topological;
  throw Error("unknown neighborhood '" + name + "' (expected geometric or topological)");
}

Guidance parse_guidance(const std::string& name) {
  if (name == "patch") return Guidance::Patch;
  if (name == "self") return Guidance::Self;
  if (name == "none") return Guidance::None;
  throw Error("unknown guidance '" + name + "' (expected patch, self or none)");
}

}  // namespace gmnf
