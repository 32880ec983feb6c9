#include "gmnf/core/mesh.hpp"

#include "gmnf/core/clean_soup.hpp"
#include "gmnf/core/orientation_repair.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <array>
#include <cstdint>

#include <OpenMesh/Core/System/omstream.hh>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"

namespace gmnf {
namespace {

// The faces seen so far, by their sorted vertex triple: open addressing with
// linear probing, the triple stored in the slot (a std::unordered_set of
// triples cost one allocation per face, a third of make_mesh on large meshes).
// Sized for `most` insertions at a load of at most one half.
class TriangleSet {
 public:
  explicit TriangleSet(std::size_t most) {
    std::size_t capacity = 16;
    while (capacity < 2 * most) capacity *= 2;
    slots_.assign(capacity, {-1, -1, -1});
    mask_ = capacity - 1;
  }
  /// False when `key` (sorted, non-negative) was inserted before.
  bool insert(const std::array<int, 3>& key) {
    std::uint64_t h = static_cast<std::uint64_t>(key[0]) * 0x9E3779B97F4A7C15ULL;
    h = (h ^ static_cast<std::uint64_t>(key[1])) * 0xBF58476D1CE4E5B9ULL;
    h = (h ^ static_cast<std::uint64_t>(key[2])) * 0x94D049BB133111EBULL;
    std::size_t slot = static_cast<std::size_t>(h ^ (h >> 31)) & mask_;
    while (slots_[slot][0] >= 0) {
      if (slots_[slot] == key) return false;
      slot = (slot + 1) & mask_;
    }
    slots_[slot] = key;
    return true;
  }

 private:
  std::vector<std::array<int, 3>> slots_;
  std::size_t mask_ = 0;
};

}  // namespace

Mesh make_mesh(const TriangleSoup& soup, FaceInsertionReport* report) {
  Mesh mesh;
  make_mesh_into(soup, mesh, report);
  return mesh;  // named return value: not copied
}

void make_mesh_into(const TriangleSoup& soup, Mesh& mesh, FaceInsertionReport* report) {
  // OpenMesh prints "complex edge" warnings for refused faces; we count them instead.
  omerr().disable();
  FaceInsertionReport local;
  FaceInsertionReport& r = report ? *report : local;
  r = FaceInsertionReport{};
  r.faces_in = soup.triangles.size();

  // A closed mesh has 3F/2 edges, an open one (3F + B)/2 with B boundary
  // edges; a scan's thousands of holes push it past 3F/2, and a vector that
  // outgrows its reserve doubles: a fresh copy of every edge and its status,
  // whose page zeroing cost more than the insertion itself (mug scan). The
  // slack is address space only until it is used (unless the block comes
  // from memory already resident). Faces get slack for the hole filling that
  // may follow.
  const std::size_t faces = soup.triangles.size();
  mesh.clear();
  mesh.reserve(soup.positions.size(), faces * 3 / 2 + faces / 4 + 3, faces + faces / 16 + 1);
  std::vector<Mesh::VertexHandle> handles;
  handles.reserve(soup.positions.size());
  for (const Vec3& p : soup.positions) handles.push_back(mesh.add_vertex(to_openmesh(p)));

  const int vertex_count = static_cast<int>(soup.positions.size());
  TriangleSet seen(soup.triangles.size());
  for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
    const Triangle& t = soup.triangles[f];
    for (int index : t) {
      if (index < 0 || index >= vertex_count) {
        throw Error("vertex index " + std::to_string(index) + " out of range [0, " +
                        std::to_string(vertex_count) + ")",
                    "", "face " + std::to_string(f));
      }
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++r.faces_degenerate;
      continue;
    }
    std::array<int, 3> key = t;
    std::sort(key.begin(), key.end());
    if (!seen.insert(key)) {
      ++r.faces_duplicate;
      continue;
    }
    const auto fh = mesh.add_face(handles[t[0]], handles[t[1]], handles[t[2]]);
    if (!fh.is_valid()) {
      ++r.faces_refused;
      if (r.refused_examples.size() < 10) r.refused_examples.push_back(f);
      continue;
    }
    ++r.faces_added;
    if (triangle_area_vector(soup.positions[t[0]], soup.positions[t[1]], soup.positions[t[2]]).squaredNorm() == 0.0)
      ++r.faces_zero_area;
  }
  omerr().enable();
}

namespace {

// Fans up to this many faces are tested pairwise, on the stack.
constexpr int kPairwiseFan = 32;

// How the faces around one vertex v meet there: kOneFan when each outgoing
// and each incoming edge occurs once (edge-manifold and oriented), no two
// faces lie on the same three vertices, and the faces form one fan (walking
// from its boundary start, or from any face of a closed fan, across shared
// edges visits every face); kSeveralFans when only the last fails (v joins
// two or more fans, as at a pinch of a scan's mesh); kBad otherwise.
enum class FanCheck { kOneFan, kSeveralFans, kBad };

// The test given per face around v by the vertex after v (next) and before
// it (prev). Pairwise: for the usual valences.
FanCheck check_small_fan(const int* next, const int* prev, int count) {
  int starts = 0, start = 0;
  for (int i = 0; i < count; ++i) {
    bool prev_is_a_next = false;
    for (int j = 0; j < count; ++j) {
      if (j == i) continue;
      if (next[j] == next[i] || prev[j] == prev[i] || (next[j] == prev[i] && prev[j] == next[i])) return FanCheck::kBad;
      if (next[j] == prev[i]) prev_is_a_next = true;
    }
    if (!prev_is_a_next) {
      ++starts;
      start = i;
    }
  }
  if (starts > 1) return FanCheck::kSeveralFans;
  int visited = 1;
  for (int i = start; visited <= count;) {
    int following = -1;
    for (int j = 0; j < count; ++j)
      if (prev[j] == next[i]) following = j;
    if (following < 0 || following == start) break;
    i = following;
    ++visited;
  }
  return visited == count ? FanCheck::kOneFan : FanCheck::kSeveralFans;
}

// The same test by sorting, in O(count log count): a fan of 100,000 faces
// around one vertex took the pairwise test about a minute.
FanCheck check_large_fan(const int* next, const int* prev, int count) {
  using Entry = std::pair<int, int>;  // (vertex, face of the fan)
  std::vector<Entry> by_next(static_cast<std::size_t>(count)), by_prev(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    by_next[static_cast<std::size_t>(i)] = {next[i], i};
    by_prev[static_cast<std::size_t>(i)] = {prev[i], i};
  }
  std::sort(by_next.begin(), by_next.end());
  std::sort(by_prev.begin(), by_prev.end());
  for (int i = 1; i < count; ++i)
    if (by_next[static_cast<std::size_t>(i)].first == by_next[static_cast<std::size_t>(i) - 1].first ||
        by_prev[static_cast<std::size_t>(i)].first == by_prev[static_cast<std::size_t>(i) - 1].first)
      return FanCheck::kBad;
  // The fan's face whose `next` (or `prev`) is u; -1 if none (each is unique now).
  auto find = [](const std::vector<Entry>& sorted, int u) {
    const auto it = std::lower_bound(sorted.begin(), sorted.end(), Entry{u, std::numeric_limits<int>::min()});
    return it != sorted.end() && it->first == u ? it->second : -1;
  };
  int starts = 0, start = 0;
  for (int i = 0; i < count; ++i) {
    const int before = find(by_next, prev[i]);  // the face across the edge (v, prev[i])
    if (before >= 0 && prev[before] == next[i]) return FanCheck::kBad;  // the same three vertices as face i
    if (before < 0) {
      ++starts;
      start = i;
    }
  }
  if (starts > 1) return FanCheck::kSeveralFans;
  int visited = 1;
  for (int i = start; visited <= count;) {
    const int following = find(by_prev, next[i]);
    if (following < 0 || following == start) break;
    i = following;
    ++visited;
  }
  return visited == count ? FanCheck::kOneFan : FanCheck::kSeveralFans;
}

// The worst FanCheck over the vertices, and kBad for an index out of range, a
// repeated index or more faces than int indices can count.
FanCheck check_soup_fans(const TriangleSoup& soup) {
  const std::size_t vertex_count = soup.positions.size();
  const std::size_t face_count = soup.triangles.size();
  if (face_count >= static_cast<std::size_t>(std::numeric_limits<int>::max() / 3)) return FanCheck::kBad;
  // Faces around each vertex (CSR, counting sort).
  std::vector<int> offsets(vertex_count + 1, 0);
  for (const Triangle& t : soup.triangles) {
    for (int v : t)
      if (v < 0 || static_cast<std::size_t>(v) >= vertex_count) return FanCheck::kBad;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return FanCheck::kBad;
    for (int v : t) ++offsets[static_cast<std::size_t>(v) + 1];
  }
  for (std::size_t v = 0; v < vertex_count; ++v) offsets[v + 1] += offsets[v];
  std::vector<int> corners(static_cast<std::size_t>(offsets[vertex_count]));  // face * 3 + corner
  {
    std::vector<int> fill(offsets.begin(), offsets.end() - 1);
    for (std::size_t f = 0; f < face_count; ++f)
      for (int k = 0; k < 3; ++k)
        corners[static_cast<std::size_t>(fill[static_cast<std::size_t>(soup.triangles[f][k])]++)] =
            static_cast<int>(f * 3) + k;
  }
  const long long vertices = static_cast<long long>(vertex_count);
  int bad = 0, several = 0;  // any vertex kBad; any kSeveralFans
#pragma omp parallel for schedule(static) reduction(| : bad, several)
  for (long long vl = 0; vl < vertices; ++vl) {
    if (bad) continue;
    const std::size_t v = static_cast<std::size_t>(vl);
    const int begin = offsets[v], end = offsets[v + 1];
    const int count = end - begin;
    if (count == 0) continue;
    // Per face around v: the vertex after v (next) and before it (prev).
    // Small fans (a few faces) on the stack; a large one is rare.
    int next_small[kPairwiseFan], prev_small[kPairwiseFan];
    std::vector<int> next_large, prev_large;
    int* next = next_small;
    int* prev = prev_small;
    if (count > kPairwiseFan) {
      next_large.resize(static_cast<std::size_t>(count));
      prev_large.resize(static_cast<std::size_t>(count));
      next = next_large.data();
      prev = prev_large.data();
    }
    for (int i = 0; i < count; ++i) {
      const int c = corners[static_cast<std::size_t>(begin + i)];
      const Triangle& t = soup.triangles[static_cast<std::size_t>(c / 3)];
      next[i] = t[static_cast<std::size_t>((c % 3 + 1) % 3)];
      prev[i] = t[static_cast<std::size_t>((c % 3 + 2) % 3)];
    }
    const FanCheck fans = count <= kPairwiseFan ? check_small_fan(next, prev, count) : check_large_fan(next, prev, count);
    bad |= fans == FanCheck::kBad;
    several |= fans == FanCheck::kSeveralFans;
  }
  return bad ? FanCheck::kBad : several ? FanCheck::kSeveralFans : FanCheck::kOneFan;
}

}  // namespace

bool is_clean_oriented_manifold(const TriangleSoup& soup) { return check_soup_fans(soup) == FanCheck::kOneFan; }

bool orderings_agree(const TriangleSoup& soup) { return check_soup_fans(soup) != FanCheck::kBad; }

TriangleSoup make_clean_soup(TriangleSoup soup, FaceInsertionReport* report) {
  const FanCheck fans = check_soup_fans(soup);
  if (fans != FanCheck::kOneFan) {
    // Every directed edge once (kSeveralFans): the orderings agree across
    // every shared edge already, and the repair would turn no face. Whether
    // OpenMesh takes every face where fans meet is make_mesh's to say.
    const std::size_t reoriented = fans == FanCheck::kBad ? repair_soup_orderings(soup) : 0;
    TriangleSoup result = to_soup(make_mesh(soup, report));
    if (report) report->faces_reoriented = reoriented;
    return result;
  }
  if (report) {
    *report = FaceInsertionReport{};
    report->faces_in = report->faces_added = soup.triangles.size();
    for (const Triangle& t : soup.triangles)
      if (triangle_area_vector(soup.positions[t[0]], soup.positions[t[1]], soup.positions[t[2]]).squaredNorm() == 0.0)
        ++report->faces_zero_area;
  }
  return soup;
}

namespace {

/// Moves the elements whose new index is >= 0 to that index in every property
/// container of [begin, end), keeping their order (new index <= old index, so
/// a forward pass of swaps is a stable compaction).
template <typename PropertyIterator>
void compact_properties(PropertyIterator begin, PropertyIterator end, const std::vector<int>& new_index) {
  for (auto it = begin; it != end; ++it) {
    if (!*it) continue;
    for (std::size_t i = 0; i < new_index.size(); ++i)
      if (new_index[i] >= 0 && static_cast<std::size_t>(new_index[i]) != i)
        (*it)->swap(static_cast<std::size_t>(new_index[i]), i);
  }
}

}  // namespace

void keep_whole_components(Mesh& mesh, const std::vector<char>& keep_face, std::vector<int>* kept_vertices) {
  if (keep_face.size() != mesh.n_faces())
    throw Error("keep_whole_components: " + std::to_string(keep_face.size()) + " flags for " +
                std::to_string(mesh.n_faces()) + " faces");
  // Each vertex: 0 no face, 1 kept faces only, 2 dropped faces only.
  std::vector<char> state(mesh.n_vertices(), 0);
  for (const auto fh : mesh.all_faces()) {
    if (mesh.status(fh).deleted()) throw Error("keep_whole_components: the mesh holds deleted faces");
    const char s = keep_face[static_cast<std::size_t>(fh.idx())] ? 1 : 2;
    for (const auto vh : mesh.fv_range(fh)) {
      char& v = state[static_cast<std::size_t>(vh.idx())];
      if (v != 0 && v != s)
        throw Error("keep_whole_components: vertex " + std::to_string(vh.idx()) +
                    " has kept and dropped faces (the kept faces must be whole components)");
      v = s;
    }
  }
  for (const auto vh : mesh.all_vertices())
    if (mesh.status(vh).deleted()) throw Error("keep_whole_components: the mesh holds deleted vertices");
  // New indices, in the old order; -1 for what goes. An edge goes with its faces.
  std::vector<int> new_vertex(mesh.n_vertices(), -1), new_edge(mesh.n_edges(), -1), new_face(mesh.n_faces(), -1);
  std::vector<int> new_halfedge(mesh.n_halfedges(), -1);
  int vertices = 0, edges = 0, faces = 0;
  if (kept_vertices) kept_vertices->clear();
  for (std::size_t v = 0; v < state.size(); ++v)
    if (state[v] == 1) {
      new_vertex[v] = vertices++;
      if (kept_vertices) kept_vertices->push_back(static_cast<int>(v));
    }
  for (const auto eh : mesh.all_edges()) {
    if (mesh.status(eh).deleted()) throw Error("keep_whole_components: the mesh holds deleted edges");
    const auto f0 = mesh.face_handle(mesh.halfedge_handle(eh, 0)), f1 = mesh.face_handle(mesh.halfedge_handle(eh, 1));
    if ((f0.is_valid() && keep_face[static_cast<std::size_t>(f0.idx())]) ||
        (f1.is_valid() && keep_face[static_cast<std::size_t>(f1.idx())])) {
      const std::size_t e = static_cast<std::size_t>(eh.idx());
      new_edge[e] = edges;
      new_halfedge[2 * e] = 2 * edges, new_halfedge[2 * e + 1] = 2 * edges + 1;
      ++edges;
    }
  }
  for (std::size_t f = 0; f < keep_face.size(); ++f)
    if (keep_face[f]) new_face[f] = faces++;

  // Connectivity, in place: element i moves to new index k <= i, and each
  // step reads only element i (slots below it are written, slots above it
  // not yet read) and the tables above. set_next_halfedge_handle also writes
  // the target's prev, which nothing here reads.
  using VH = Mesh::VertexHandle;
  using HH = Mesh::HalfedgeHandle;
  using FH = Mesh::FaceHandle;
  auto halfedge_of = [&](HH h) { return HH(new_halfedge[static_cast<std::size_t>(h.idx())]); };
  for (std::size_t v = 0; v < state.size(); ++v)
    if (new_vertex[v] >= 0) mesh.set_halfedge_handle(VH(new_vertex[v]), halfedge_of(mesh.halfedge_handle(VH(static_cast<int>(v)))));
  for (std::size_t h = 0; h < new_halfedge.size(); ++h) {
    if (new_halfedge[h] < 0) continue;
    const HH old(static_cast<int>(h)), mine(new_halfedge[h]);
    const VH to(new_vertex[static_cast<std::size_t>(mesh.to_vertex_handle(old).idx())]);
    const HH next = halfedge_of(mesh.next_halfedge_handle(old));
    const FH face = mesh.face_handle(old);
    mesh.set_vertex_handle(mine, to);
    mesh.set_next_halfedge_handle(mine, next);
    if (face.is_valid()) mesh.set_face_handle(mine, FH(new_face[static_cast<std::size_t>(face.idx())]));
    else mesh.set_boundary(mine);
  }
  for (std::size_t f = 0; f < new_face.size(); ++f)
    if (new_face[f] >= 0) mesh.set_halfedge_handle(FH(new_face[f]), halfedge_of(mesh.halfedge_handle(FH(static_cast<int>(f)))));
  // Every property (points, status and any other) follows its element.
  compact_properties(mesh.vprops_begin(), mesh.vprops_end(), new_vertex);
  compact_properties(mesh.hprops_begin(), mesh.hprops_end(), new_halfedge);
  compact_properties(mesh.eprops_begin(), mesh.eprops_end(), new_edge);
  compact_properties(mesh.fprops_begin(), mesh.fprops_end(), new_face);
  mesh.resize(static_cast<std::size_t>(vertices), static_cast<std::size_t>(edges), static_cast<std::size_t>(faces));
}

TriangleSoup to_soup(const Mesh& mesh) {
  TriangleSoup soup;
  soup.positions = positions(mesh);
  soup.triangles.reserve(mesh.n_faces());
  for (const auto fh : mesh.faces()) {
    Triangle t{};
    int k = 0;
    for (const auto vh : mesh.fv_range(fh)) {
      if (k < 3) t[k] = vh.idx();
      ++k;
    }
    soup.triangles.push_back(t);
  }
  return soup;
}

std::vector<Vec3> positions(const Mesh& mesh) {
  std::vector<Vec3> result(mesh.n_vertices());
  for (std::size_t i = 0; i < mesh.n_vertices(); ++i)
    result[i] = to_eigen(mesh.point(Mesh::VertexHandle(static_cast<int>(i))));
  return result;
}

void set_positions(Mesh& mesh, const std::vector<Vec3>& positions) {
  if (positions.size() != mesh.n_vertices())
    throw Error("set_positions: " + std::to_string(positions.size()) + " positions for " +
                std::to_string(mesh.n_vertices()) + " vertices");
  for (std::size_t i = 0; i < positions.size(); ++i)
    mesh.set_point(Mesh::VertexHandle(static_cast<int>(i)), to_openmesh(positions[i]));
}

MeshStatistics mesh_statistics(const Mesh& mesh) {
  MeshStatistics s;
  s.vertices = mesh.n_vertices();
  s.faces = mesh.n_faces();
  s.edges = mesh.n_edges();
  for (const auto eh : mesh.edges())
    if (mesh.is_boundary(eh)) ++s.boundary_edges;
  for (const auto vh : mesh.vertices())
    if (mesh.is_isolated(vh)) ++s.isolated_vertices;

  // Connected components of faces by a flood fill over shared vertices; each
  // vertex's faces are walked once (a fan of 100,000 faces around one vertex
  // made a walk per face take half a minute).
  std::vector<int> component(mesh.n_faces(), -1);
  std::vector<std::uint8_t> vertex_done(mesh.n_vertices(), 0);
  std::vector<int> stack;
  for (const auto seed : mesh.faces()) {
    if (component[seed.idx()] >= 0) continue;
    const int id = static_cast<int>(s.components++);
    component[seed.idx()] = id;
    stack.assign(1, seed.idx());
    while (!stack.empty()) {
      const Mesh::FaceHandle fh(stack.back());
      stack.pop_back();
      for (const auto vh : mesh.fv_range(fh)) {
        if (vertex_done[static_cast<std::size_t>(vh.idx())]) continue;
        vertex_done[static_cast<std::size_t>(vh.idx())] = 1;
        for (const auto nh : mesh.vf_range(vh))
          if (component[nh.idx()] < 0) {
            component[nh.idx()] = id;
            stack.push_back(nh.idx());
          }
      }
    }
  }

  const TriangleSoup soup = to_soup(mesh);
  const BoundingBox box = bounding_box(soup.positions);
  s.bbox_min = box.min;
  s.bbox_max = box.max;
  s.bbox_diagonal = box.diagonal();
  s.mean_edge_length = mean_edge_length(soup.positions, soup.triangles);
  for (const auto& t : soup.triangles)
    if (triangle_area_vector(soup.positions[t[0]], soup.positions[t[1]], soup.positions[t[2]]).squaredNorm() == 0.0)
      ++s.zero_area_faces;
  return s;
}

}  // namespace gmnf
