// triangulate(): the steps from a scan to a halfedge mesh, each timed and counted.
#include "gmnf/triangulate/triangulate.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include <OpenMesh/Core/System/omstream.hh>

#include "gmnf/core/error.hpp"
#include "gmnf/core/huge_pages.hpp"
#include "gmnf/core/threads.hpp"
#include "gmnf/neighbors/point_index.hpp"
#include "gmnf/triangulate/mesh_repair.hpp"
#include "normal_steps.hpp"
#include "pcl_steps.hpp"

namespace gmnf {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

class StepClock {
 public:
  explicit StepClock(TriangulateReport& report) : report_(report), start_(Clock::now()), step_(start_) {}
  void lap(const char* step) {
    const auto now = Clock::now();
    report_.timings.push_back({step, std::chrono::duration<double>(now - step_).count()});
    step_ = now;
  }
  void finish() { report_.total_seconds = std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  using Clock = std::chrono::steady_clock;
  TriangulateReport& report_;
  Clock::time_point start_;
  Clock::time_point step_;
};

void validate(const TriangulateParams& p) {
  auto fail = [](const std::string& what) { throw Error(what, "", "triangulate parameters"); };
  if (!(p.voxel_size >= 0.0) || !std::isfinite(p.voxel_size)) fail("voxel_size must be >= 0");
  validate_normal_params(p.normal_params(), "triangulate parameters");
  if (!(p.search_radius >= 0.0) || !std::isfinite(p.search_radius)) fail("search_radius must be >= 0 (0: auto)");
  if (!(p.auto_radius_factor > 0.0) || !std::isfinite(p.auto_radius_factor)) fail("auto_radius_factor must be > 0");
  if (!(p.mu > 0.0) || !std::isfinite(p.mu)) fail("mu must be > 0");
  if (p.max_nearest_neighbors < 3) fail("max_nearest_neighbors must be at least 3");
  if (!(p.max_surface_angle > 0.0 && p.max_surface_angle <= 180.0)) fail("max_surface_angle must be in (0, 180]");
  if (!(p.min_angle >= 0.0 && p.min_angle < 60.0)) fail("min_angle must be in [0, 60)");
  if (!(p.max_angle > 60.0 && p.max_angle <= 180.0)) fail("max_angle must be in (60, 180]");
  if (!(p.fold_angle >= 0.0 && p.fold_angle <= 180.0)) fail("fold_angle must be in [0, 180]");
  if (!(p.fold_angle_min >= 0.0 && p.fold_angle_min <= 180.0)) fail("fold_angle_min must be in [0, 180]");
  if (!(p.point_fold_angle >= 0.0 && p.point_fold_angle <= 180.0)) fail("point_fold_angle must be in [0, 180]");
  if (p.max_hole_edges > kMaxHoleEdges)
    fail("max_hole_edges must be at most " + std::to_string(kMaxHoleEdges) +
         " (hole filling's time grows as the third power of a loop's edges)");
}

/// Keeps the entries of `values` whose `keep` flag is set, in order.
template <typename T>
void compact(std::vector<T>& values, const std::vector<char>& keep) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (keep[i]) values[out++] = values[i];
  values.resize(out);
}

/// Voxel grid: one point per occupied voxel of edge `leaf`, at the centroid of
/// its points (as PCL's VoxelGrid). Done here rather than with pcl::VoxelGrid
/// because that loses the link to the input points and silently returns its
/// input when the grid has more than 2^31 cells. `source` maps each output
/// point to the input point nearest to its centroid; output order follows the
/// first input point of each voxel.
void voxel_downsample(std::vector<Vec3>& points, std::vector<std::size_t>& source, double leaf) {
  const std::size_t n = points.size();
  std::vector<std::array<std::int64_t, 3>> keys(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) keys[i][c] = static_cast<std::int64_t>(std::floor(points[i][c] / leaf));
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return keys[a] != keys[b] ? keys[a] < keys[b] : a < b;
  });
  struct Voxel {
    std::size_t first;  // smallest position in `points` (sort key of the output order)
    Vec3 centroid;
    std::size_t representative;
  };
  std::vector<Voxel> voxels;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    Vec3 sum = Vec3::Zero();
    while (j < n && keys[order[j]] == keys[order[i]]) sum += points[order[j++]];
    const Vec3 centroid = sum / static_cast<double>(j - i);
    std::size_t best = order[i];
    double best_distance = (points[best] - centroid).squaredNorm();
    for (std::size_t m = i + 1; m < j; ++m) {
      const double d = (points[order[m]] - centroid).squaredNorm();
      if (d < best_distance) best_distance = d, best = order[m];
    }
    voxels.push_back({order[i], centroid, best});
    i = j;
  }
  std::sort(voxels.begin(), voxels.end(), [](const Voxel& a, const Voxel& b) { return a.first < b.first; });
  std::vector<Vec3> out_points(voxels.size());
  std::vector<std::size_t> out_source(voxels.size());
  for (std::size_t v = 0; v < voxels.size(); ++v) {
    out_points[v] = voxels[v].centroid;
    out_source[v] = source[voxels[v].representative];
  }
  points.swap(out_points);
  source.swap(out_source);
}

/// Marks exact duplicates (same three coordinates as an earlier point) for removal.
std::vector<char> first_of_each_position(const std::vector<Vec3>& points, std::size_t& duplicates) {
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](std::size_t a, std::size_t b) {
    const Vec3& p = points[a];
    const Vec3& q = points[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<char> keep(points.size(), 1);
  duplicates = 0;
  for (std::size_t i = 1; i < order.size(); ++i)
    if (points[order[i]] == points[order[i - 1]]) {
      keep[order[i]] = 0;
      ++duplicates;
    }
  return keep;
}

/// Union-find over vertices; faces sharing a vertex end up in one component.
struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

/// Removes the vertices no triangle uses (keeping the order of the others) and
/// renumbers the triangles; `source` follows. Returns whether any was removed.
bool drop_unreferenced_vertices(TriangleSoup& soup, std::vector<std::size_t>& source) {
  std::vector<int> new_index(soup.positions.size(), -1);
  for (const Triangle& t : soup.triangles)
    for (int v : t) new_index[v] = 0;
  int next = 0;
  for (std::size_t v = 0; v < soup.positions.size(); ++v)
    if (new_index[v] == 0) {
      new_index[v] = next;
      soup.positions[next] = soup.positions[v];
      source[next] = source[v];
      ++next;
    }
  if (static_cast<std::size_t>(next) == soup.positions.size()) return false;
  soup.positions.resize(next);
  source.resize(next);
  for (Triangle& t : soup.triangles)
    for (int& v : t) v = new_index[v];
  return true;
}

}  // namespace

TriangulateResult triangulate(const PointCloud& cloud, const TriangulateParams& params, const Progress& progress) {
  validate(params);
  TriangulateResult result;
  TriangulateReport& r = result.report;
  StepClock clock(r);
  const int threads = params.threads > 0 ? params.threads : omp_get_max_threads();

  // 1. Finite points, remembering where each came from.
  r.points_in = cloud.size();
  if (cloud.size() == 0) throw Error("the point cloud is empty", "", "triangulate");
  const bool cloud_normals_usable = params.use_cloud_normals && cloud.normals.size() == cloud.size();
  std::vector<Vec3> points;
  std::vector<Vec3> normals;
  std::vector<std::size_t> source;
  points.reserve(cloud.size());
  source.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    points.push_back(cloud.points[i]);
    source.push_back(i);
  }
  r.points_finite = points.size();
  if (points.empty())
    throw Error("none of the " + std::to_string(cloud.size()) + " points is finite", "", "triangulate");
  clock.lap("finite_points");
  progress(0.05, "finite points");

  // 2. Voxel grid (it averages positions, so the cloud's normals no longer apply).
  bool have_normals = cloud_normals_usable && params.voxel_size == 0.0;
  if (params.voxel_size > 0.0) voxel_downsample(points, source, params.voxel_size);
  r.points_after_voxel = points.size();
  clock.lap("voxel_grid");

  // 3. Exact duplicates: zero-length edges that make the triangulator fail.
  if (params.remove_duplicates) {
    const std::vector<char> keep = first_of_each_position(points, r.points_duplicate);
    if (r.points_duplicate > 0) {
      compact(points, keep);
      compact(source, keep);
    }
  }
  clock.lap("duplicates");
  progress(0.1, "clean-up");

  // 4. Normals: the cloud's own where finite (a point without one is dropped
  // below, as after estimation) unless none is, else PCA estimation.
  if (have_normals) {
    normals.resize(points.size());
    bool any_finite = false;
    for (std::size_t i = 0; i < points.size(); ++i) {
      normals[i] = cloud.normals[source[i]];
      const double length = normals[i].norm();
      if (!std::isfinite(length) || length == 0.0) {
        normals[i].setConstant(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      // Unit normals (from estimate_normals()) stay bit-exact, so that the
      // mesh is the same as with the estimation below.
      if (std::abs(length - 1.0) > 1e-12) normals[i] /= length;
      any_finite = true;
    }
    have_normals = any_finite;
  }
  if (have_normals) {
    r.normals = "cloud";
  } else {
    if (points.size() < 3)
      throw Error("only " + std::to_string(points.size()) + " distinct finite points; 3 needed", "", "triangulate");
    normals = detail::estimate_normals_pcl(points, params.normal_k, params.normal_radius, threads);
    r.normals = "estimated";
  }
  {
    std::vector<char> keep(points.size(), 1);
    for (std::size_t i = 0; i < points.size(); ++i)
      if (!normals[i].allFinite()) keep[i] = 0, ++r.points_without_normal;
    if (r.points_without_normal > 0) {
      compact(points, keep);
      compact(normals, keep);
      compact(source, keep);
    }
  }
  r.points_used = points.size();
  if (points.size() < 3)
    throw Error("only " + std::to_string(points.size()) + " points have a normal; 3 needed", "", "triangulate");
  clock.lap("normals");
  progress(0.3, "normals");

  // 5. Orientation of the normals.
  std::vector<int> point_group;  // component of the propagation graph
  r.orientation =
      detail::orient_point_normals(points, normals, params.normal_params(), cloud, threads, nullptr, &point_group);
  clock.lap("orientation");
  progress(0.4, "orientation");

  // 6. Search radius. Auto: auto_radius_factor * mu * mean NN spacing, so that
  // PCL's per-point radius mu * d_nn is capped only where the spacing is more
  // than auto_radius_factor times the mean (isolated points, depth jumps).
  r.mean_spacing = mean_nearest_neighbor_spacing(points);
  r.search_radius = params.search_radius > 0.0 ? params.search_radius
                                                : params.auto_radius_factor * params.mu * r.mean_spacing;
  if (!(r.search_radius > 0.0))
    throw Error("search radius is 0 (mean nearest-neighbour spacing is 0); set search_radius", "", "triangulate");
  clock.lap("spacing");

  // 7. Greedy projection triangulation.
  detail::GreedyProjectionOptions gp;
  gp.search_radius = r.search_radius;
  gp.mu = params.mu;
  gp.max_nearest_neighbors = params.max_nearest_neighbors;
  gp.max_surface_angle_rad = params.max_surface_angle * kDegree;
  gp.min_angle_rad = params.min_angle * kDegree;
  gp.max_angle_rad = params.max_angle * kDegree;
  gp.normal_consistency = params.normal_consistency;
  gp.consistent_vertex_ordering = params.consistent_vertex_ordering;
  TriangleSoup soup;
  {
    // PCL's greedy projection runs on one core; another, when one is free
    // and the threads asked for allow it, makes pages ready for what follows.
    const bool core_to_spare = params.warm_bytes_per_point > 0 && threads_for_free_cores(params.threads) >= 2;
    const PageWarmer warmer(core_to_spare ? params.warm_bytes_per_point * points.size() : 0);
    soup.triangles = detail::greedy_projection_pcl(points, normals, gp);
  }
  soup.positions = std::move(points);
  r.triangles = soup.triangles.size();
  if (soup.triangles.empty())
    throw Error("greedy projection made no triangle from " + std::to_string(soup.positions.size()) +
                    " points (search radius " + number_text(r.search_radius) + ", mu " + number_text(params.mu) +
                    ", max_surface_angle " + number_text(params.max_surface_angle) +
                    "): the points are too far apart for the radius, lie on a line, or their normals disagree; "
                    "raise search_radius (or mu, when the radius is chosen from the spacing)",
                "", "triangulate");
  clock.lap("greedy_projection");
  progress(0.85, "greedy projection");

  // 8. Orientation repair: PCL's greedy projection mixes triangle orderings,
  // and OpenMesh refuses a face that runs an edge in the same direction as its neighbour.
  std::vector<int> component_of_face;
  const OrientationRepairReport repair =
      repair_triangle_orientation(soup.positions, soup.triangles, &normals, &component_of_face);
  r.faces_flipped = repair.faces_flipped;
  r.orientation_conflicts = repair.conflicts;
  r.nonmanifold_edges = repair.nonmanifold_edges;
  // Without a sensor position, each component's sign comes from the surface
  // itself (closed: volume; enclosed: ray parity; open patch: centroid).
  if (r.orientation == "outward") {
    const OutwardOrientationReport outward =
        orient_components_outward(soup.positions, soup.triangles, component_of_face, &point_group);
    r.components_by_signed_volume = outward.by_signed_volume;
    r.components_by_ray_parity = outward.by_ray_parity;
    r.components_by_centroid = outward.by_centroid;
    r.components_by_group = outward.by_group;
    r.components_by_point_normals = outward.as_given;
    r.components_reversed = outward.components_reversed;
    r.faces_flipped += outward.faces_reversed;
  } else {
    r.components_by_point_normals = repair.components;
  }
  clock.lap("orientation_repair");

  // 8b. Folded faces out (their holes are closed below with the others); fold
  // partners ride at the end of the list through the renumbering, to be put
  // back where their hole could not be closed.
  std::size_t kept_faces = soup.triangles.size();
  r.fold_angle_used = params.fold_angle;  // 180: no fold removal, nothing measured
  r.point_fold_angle_used = params.fold_angle;
  r.face_deviation_p90 = std::numeric_limits<double>::quiet_NaN();
  if (params.fold_angle < 180.0) {
    FoldAngleRule rule;
    rule.fold_angle = params.fold_angle;
    rule.fold_angle_min = params.fold_angle_min;
    rule.point_fold_angle = params.point_fold_angle;
    FoldAngleChoice fold;
    const std::vector<char> folded =
        find_folded_faces(soup.positions, soup.triangles, normals, component_of_face, rule, &fold);
    r.fold_angle_used = fold.fold_angle_used;
    r.point_fold_angle_used = fold.point_fold_angle_used;
    r.face_deviation_p90 = fold.face_deviation_p90;
    // A folded face stays out; a fold partner (the face a folded one lies
    // turned over against, itself in line with its surroundings) may go back
    // in below.
    std::vector<Triangle> folded_faces;
    std::vector<char> keep(folded.size());
    for (std::size_t f = 0; f < folded.size(); ++f) {
      keep[f] = !folded[f];
      if (folded[f] == kFoldPartner) folded_faces.push_back(soup.triangles[f]);
      else if (folded[f]) ++r.faces_folded;
    }
    compact(soup.triangles, keep);
    kept_faces = soup.triangles.size();
    soup.triangles.insert(soup.triangles.end(), folded_faces.begin(), folded_faces.end());
  }
  clock.lap("fold_removal");

  // 9. Into the halfedge mesh, in PCL's order; every face that cannot go in is
  // counted. (Breadth-first insertion order was tried: 215 refusals instead of
  // 200 on the mug scan, so it was dropped.)
  // point_of: each kept vertex's index in `points` (and in `normals`).
  std::vector<std::size_t> point_of(soup.positions.size());
  std::iota(point_of.begin(), point_of.end(), std::size_t{0});
  drop_unreferenced_vertices(soup, point_of);
  std::vector<Vec3> vertex_normals(point_of.size());  // for fill_holes (every point has one by now)
  for (std::size_t v = 0; v < point_of.size(); ++v) {
    vertex_normals[v] = normals[point_of[v]];
    point_of[v] = source[point_of[v]];
  }
  source.swap(point_of);
  const std::vector<Triangle> folded_faces(soup.triangles.begin() + static_cast<std::ptrdiff_t>(kept_faces),
                                           soup.triangles.end());
  soup.triangles.resize(kept_faces);
  FaceInsertionReport insertion;
  Mesh& mesh = result.mesh;  // built where it is returned (a Mesh "move" is a copy)
  make_mesh_into(soup, mesh, &insertion);
  r.faces_refused = insertion.faces_refused;
  r.faces_degenerate = insertion.faces_degenerate;
  r.faces_duplicate = insertion.faces_duplicate;
  clock.lap("mesh_insertion");

  // 9b. Small holes closed; then the fold partners whose hole stayed open go
  // back in (they lie in line with their surroundings).
  const HoleFillReport holes = fill_holes(mesh, params.max_hole_edges, vertex_normals);
  r.boundary_loops_before = holes.boundary_loops;
  r.holes_filled = holes.holes_filled;
  r.hole_faces = holes.faces_added;
  r.holes_too_large = holes.holes_too_large;
  r.holes_refused = holes.holes_refused;
  r.holes_widened = holes.holes_widened;
  r.hole_faces_replaced = holes.faces_replaced;
  if (!folded_faces.empty()) {
    omerr().disable();  // a face that no longer fits is left out, not printed
    for (const Triangle& t : folded_faces)  // make_mesh keeps the vertex order: handle i is vertex i
      if (mesh.add_face(Mesh::VertexHandle(t[0]), Mesh::VertexHandle(t[1]), Mesh::VertexHandle(t[2])).is_valid())
        ++r.folds_kept;
    omerr().enable();
    r.faces_folded += folded_faces.size() - r.folds_kept;
  }
  clock.lap("hole_filling");

  // 10. Components (faces sharing a vertex); small ones removed, vertices left
  // without a face (all their faces refused or removed) dropped.
  TriangleSoup accepted = to_soup(mesh);
  DisjointSets sets(accepted.positions.size());
  for (const Triangle& t : accepted.triangles) sets.unite(t[0], t[1]), sets.unite(t[0], t[2]);
  std::vector<std::size_t> faces_per_root(accepted.positions.size(), 0);
  for (const Triangle& t : accepted.triangles) ++faces_per_root[sets.find(t[0])];
  std::size_t largest_component = 0;
  for (std::size_t v = 0; v < faces_per_root.size(); ++v) {
    if (faces_per_root[v] == 0) continue;
    largest_component = std::max(largest_component, faces_per_root[v]);
    if (faces_per_root[v] < params.min_component_faces) {
      ++r.components_removed;
      r.faces_removed += faces_per_root[v];
    } else {
      ++r.components;
    }
  }
  // Whole vertex-disjoint components go, and the vertices whose faces were all
  // refused: the rest keeps its connectivity and order, compacted in place
  // (inserting the kept faces again, into fresh memory, took 0.29 s of this
  // step's 0.36 s on the mug scan).
  {
    std::vector<char> keep_face(accepted.triangles.size(), 1);
    if (r.components_removed > 0)
      for (std::size_t f = 0; f < accepted.triangles.size(); ++f)
        if (faces_per_root[sets.find(accepted.triangles[f][0])] < params.min_component_faces) keep_face[f] = 0;
    std::vector<int> kept_vertices;
    keep_whole_components(mesh, keep_face, &kept_vertices);
    std::vector<std::size_t> kept_source(kept_vertices.size());
    for (std::size_t v = 0; v < kept_vertices.size(); ++v) kept_source[v] = source[static_cast<std::size_t>(kept_vertices[v])];
    source.swap(kept_source);
  }
  result.source_indices = std::move(source);
  r.faces = result.mesh.n_faces();
  // None left: say where the triangles went (the counts of the report).
  auto made = [&] {
    return "of the " + std::to_string(r.triangles) + " triangles greedy projection made, " +
           std::to_string(r.faces_refused) + " were refused as non-manifold, " + std::to_string(r.faces_degenerate) +
           " degenerate, " + std::to_string(r.faces_duplicate) + " duplicate, " + std::to_string(r.faces_folded) +
           " removed as folded";
  };
  if (r.faces == 0 && r.faces_removed > 0)
    throw Error("no face is left: " +
                    (r.faces_removed == 1 ? std::string("the one face lies in a component")
                                          : "all " + std::to_string(r.faces_removed) +
                                                " faces lie in components (the largest of " +
                                                std::to_string(largest_component) + ")") +
                    " of fewer than " + std::to_string(params.min_component_faces) +
                    " faces; lower min_component_faces (--min-component-faces; 0 keeps every face); " + made(),
                "", "triangulate");
  if (r.faces == 0) throw Error("no face is left: " + made(), "", "triangulate");
  r.vertices = result.mesh.n_vertices();
  r.boundary_loops = count_boundary_loops(result.mesh);
  r.euler_characteristic = static_cast<long>(result.mesh.n_vertices()) - static_cast<long>(result.mesh.n_edges()) +
                           static_cast<long>(result.mesh.n_faces());
  clock.lap("components");
  clock.finish();
  progress(1.0, "done");
  return result;
}

}  // namespace gmnf
