#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <new>
#include <numeric>
#include <random>
#include <vector>

#include "gmnf/core/address_table.hpp"
#include "gmnf/core/batch_math.hpp"
#include "gmnf/core/clean_soup.hpp"
#include "gmnf/core/edge_use_sort.hpp"
#include "gmnf/core/orientation_repair.hpp"
#include "gmnf/core/threads.hpp"
#include "gmnf/core/max_pairwise_distance.hpp"
#include "gmnf/core/huge_pages.hpp"
#include "gmnf/core/mapping_cache.hpp"
#include "gmnf/core/sort_distinct.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/core/mesh.hpp"
#include "test_meshes.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

using namespace gmnf;

TEST_CASE("a closed tetrahedron has the expected statistics", "[core]") {
  FaceInsertionReport report;
  const Mesh mesh = make_mesh(test::tetrahedron(), &report);
  CHECK(report.faces_added == 4);
  CHECK(report.faces_lost() == 0);
  const MeshStatistics s = mesh_statistics(mesh);
  CHECK(s.vertices == 4);
  CHECK(s.faces == 4);
  CHECK(s.edges == 6);
  CHECK(s.boundary_edges == 0);
  CHECK(s.components == 1);
  CHECK(s.mean_edge_length == Approx(std::sqrt(8.0)));
  CHECK(s.bbox_diagonal == Approx(std::sqrt(12.0)));
}

TEST_CASE("a third face on one edge is refused and counted, not dropped silently", "[core]") {
  TriangleSoup soup;
  soup.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  soup.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};  // edge 0-1 shared by three faces
  FaceInsertionReport report;
  const Mesh mesh = make_mesh(soup, &report);
  CHECK(report.faces_in == 3);
  CHECK(report.faces_added == 2);
  CHECK(report.faces_refused == 1);
  REQUIRE(report.refused_examples.size() == 1);
  CHECK(report.refused_examples[0] == 2);
  CHECK(mesh.n_vertices() == 5);  // no vertex duplicated to sneak the face in
  CHECK(mesh.n_faces() == 2);
}

TEST_CASE("degenerate and duplicate faces are counted", "[core]") {
  TriangleSoup soup = test::grid(1);
  soup.triangles.push_back({0, 0, 1});
  soup.triangles.push_back({1, 3, 0});  // same vertices as face 0, other order
  FaceInsertionReport report;
  make_mesh(soup, &report);
  CHECK(report.faces_degenerate == 1);
  CHECK(report.faces_duplicate == 1);
  CHECK(report.faces_added == 2);
}

TEST_CASE("duplicate faces are found among many, whatever their vertex order", "[core]") {
  // Every third face of a 40 x 40 grid again, its corners rotated or reversed;
  // the first occurrence is kept and every face after it is a duplicate. Every
  // fifth face also gets a near twin: its two lowest corners with a new vertex,
  // not a duplicate (OpenMesh refuses or adds it; either way it is not counted
  // as one).
  TriangleSoup soup = test::grid(40);
  const std::size_t original = soup.triangles.size();
  std::size_t repeated = 0, twins = 0;
  for (std::size_t f = 0; f < original; f += 3, ++repeated) {
    const Triangle t = soup.triangles[f];
    soup.triangles.push_back(f % 2 ? Triangle{t[1], t[2], t[0]} : Triangle{t[2], t[1], t[0]});
  }
  for (std::size_t f = 0; f < original; f += 5, ++twins) {
    Triangle t = soup.triangles[f];
    std::sort(t.begin(), t.end());
    soup.positions.push_back(soup.positions[static_cast<std::size_t>(t[2])] + Vec3(0.1, 0.2, 1.0));
    soup.triangles.push_back({t[0], t[1], static_cast<int>(soup.positions.size() - 1)});
  }
  FaceInsertionReport report;
  const Mesh mesh = make_mesh(soup, &report);
  CHECK(report.faces_duplicate == repeated);
  CHECK(report.faces_added + report.faces_refused == original + twins);
  CHECK(mesh.n_faces() == report.faces_added);
}

TEST_CASE("an out-of-range vertex index names the face", "[core]") {
  TriangleSoup soup = test::grid(1);
  soup.triangles.push_back({0, 1, 9});
  try {
    make_mesh(soup);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(e.element() == "face 2");
    CHECK(std::string(e.what()).find("out of range") != std::string::npos);
  }
}

TEST_CASE("face geometry on plain arrays", "[core]") {
  const TriangleSoup soup = test::grid(3, 0.5);
  const auto normals = face_normals(soup.positions, soup.triangles);
  const auto areas = face_areas(soup.positions, soup.triangles);
  const auto centroids = face_centroids(soup.positions, soup.triangles);
  REQUIRE(normals.size() == soup.triangles.size());
  for (std::size_t f = 0; f < normals.size(); ++f) {
    CHECK(normals[f].z() == Approx(1.0));
    CHECK(areas[f] == Approx(0.125));
    CHECK(centroids[f].z() == 0.0);
  }
  const auto vn = vertex_normals(soup.positions, soup.triangles);
  for (const Vec3& n : vn) CHECK(n.norm() == Approx(1.0));
  CHECK(triangle_normal(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)) == Vec3::Zero());
}

TEST_CASE("sort_edge_uses gives std::sort's order by key and face", "[core]") {
  // The edges of random triangles over few vertices (many shared edges,
  // repeated keys within a face too), appended in face order as the callers do.
  std::mt19937 random(7);
  for (int vertices : {1, 2, 5, 40}) {
    std::uniform_int_distribution<int> corner(0, vertices - 1);
    std::vector<std::pair<std::uint64_t, int>> uses;
    for (int f = 0; f < 500; ++f) {
      const int t[3] = {corner(random), corner(random), corner(random)};
      for (int c = 0; c < 3; ++c) {
        const auto a = static_cast<std::uint32_t>(t[c]), b = static_cast<std::uint32_t>(t[(c + 1) % 3]);
        uses.emplace_back((std::uint64_t{std::min(a, b)} << 32) | std::max(a, b), f);
      }
    }
    std::vector<std::pair<std::uint64_t, int>> expected = uses;
    std::sort(expected.begin(), expected.end());
    sort_edge_uses(uses, [](const auto& u) { return u.first; });
    CHECK(uses == expected);
  }
  // A fan: one vertex in 3,000 faces (its uses past the insertion sort's run).
  std::vector<std::pair<std::uint64_t, int>> fan;
  std::uniform_int_distribution<std::uint32_t> rim(1, 400);
  for (int f = 0; f < 3000; ++f) {
    const std::uint32_t a = rim(random), b = rim(random);
    fan.emplace_back(std::uint64_t{a}, f);  // (0, a)
    fan.emplace_back((std::uint64_t{std::min(a, b)} << 32) | std::max(a, b), f);
    fan.emplace_back(std::uint64_t{b}, f);  // (0, b)
  }
  std::vector<std::pair<std::uint64_t, int>> fan_expected = fan;
  std::sort(fan_expected.begin(), fan_expected.end());
  sort_edge_uses(fan, [](const auto& u) { return u.first; });
  CHECK(fan == fan_expected);
  // A negative index (cast to unsigned: a key past every vertex) takes the
  // sort by key alone, with the same order.
  std::vector<std::pair<std::uint64_t, int>> wrapped{
      {(std::uint64_t{5} << 32) | 9, 0}, {(std::uint64_t{0xFFFFFFFFu} << 32) | 0xFFFFFFFFu, 0},
      {(std::uint64_t{5} << 32) | 9, 1}, {(std::uint64_t{1} << 32) | 5, 1}, {(std::uint64_t{1} << 32) | 5, 2}};
  std::vector<std::pair<std::uint64_t, int>> wrapped_expected = wrapped;
  std::sort(wrapped_expected.begin(), wrapped_expected.end());
  sort_edge_uses(wrapped, [](const auto& u) { return u.first; });
  CHECK(wrapped == wrapped_expected);
  std::vector<std::pair<std::uint64_t, int>> none;
  sort_edge_uses(none, [](const auto& u) { return u.first; });
  CHECK(none.empty());
}

TEST_CASE("keep_whole_components: the halfedge structure of inserting the kept faces alone", "[core]") {
  // Three components whose faces interleave (a 3 x 3 grid, a closed
  // tetrahedron, a 2 x 2 grid) and an isolated vertex; the grids are kept.
  const TriangleSoup parts[3] = {test::grid(3), test::tetrahedron(), test::grid(2, 0.5)};
  TriangleSoup soup;
  std::vector<int> offset;
  for (const TriangleSoup& part : parts) {
    offset.push_back(static_cast<int>(soup.positions.size()));
    for (const Vec3& p : part.positions) soup.positions.push_back(p + Vec3(0, 0, double(offset.size())));
  }
  soup.positions.push_back(Vec3(9, 9, 9));  // no face
  std::vector<int> part_of_face;
  for (std::size_t k = 0; k < 18; ++k)
    for (int part = 0; part < 3; ++part)
      if (k < parts[part].triangles.size()) {
        Triangle t = parts[part].triangles[k];
        for (int& v : t) v += offset[static_cast<std::size_t>(part)];
        soup.triangles.push_back(t);
        part_of_face.push_back(part);
      }
  Mesh mesh = make_mesh(soup);
  REQUIRE(mesh.n_faces() == soup.triangles.size());
  std::vector<char> keep(mesh.n_faces());
  for (std::size_t f = 0; f < keep.size(); ++f) keep[f] = part_of_face[f] != 1;

  // Expected: make_mesh on the kept faces, vertices renumbered in order.
  TriangleSoup kept_soup;
  std::vector<int> index(soup.positions.size(), -1), expected_vertices;
  for (std::size_t f = 0; f < keep.size(); ++f)
    if (keep[f])
      for (int v : soup.triangles[f]) index[static_cast<std::size_t>(v)] = 0;
  for (std::size_t v = 0; v < index.size(); ++v)
    if (index[v] == 0) {
      index[v] = static_cast<int>(kept_soup.positions.size());
      kept_soup.positions.push_back(soup.positions[v]);
      expected_vertices.push_back(static_cast<int>(v));
    }
  for (std::size_t f = 0; f < keep.size(); ++f)
    if (keep[f]) {
      Triangle t = soup.triangles[f];
      for (int& v : t) v = index[static_cast<std::size_t>(v)];
      kept_soup.triangles.push_back(t);
    }
  const Mesh expected = make_mesh(kept_soup);

  // A property of the caller's follows its vertex.
  OpenMesh::VPropHandleT<int> former;
  mesh.add_property(former);
  for (const auto vh : mesh.vertices()) mesh.property(former, vh) = vh.idx() * 10;
  std::vector<int> kept_vertices;
  keep_whole_components(mesh, keep, &kept_vertices);
  CHECK(kept_vertices == expected_vertices);
  REQUIRE(mesh.n_vertices() == expected.n_vertices());
  REQUIRE(mesh.n_edges() == expected.n_edges());
  REQUIRE(mesh.n_faces() == expected.n_faces());
  for (const auto vh : mesh.vertices()) {
    CHECK(mesh.point(vh) == expected.point(vh));
    CHECK(mesh.halfedge_handle(vh) == expected.halfedge_handle(vh));
    CHECK(mesh.property(former, vh) == kept_vertices[static_cast<std::size_t>(vh.idx())] * 10);
  }
  for (const auto hh : mesh.halfedges()) {
    CHECK(mesh.to_vertex_handle(hh) == expected.to_vertex_handle(hh));
    CHECK(mesh.next_halfedge_handle(hh) == expected.next_halfedge_handle(hh));
    CHECK(mesh.prev_halfedge_handle(hh) == expected.prev_halfedge_handle(hh));
    CHECK(mesh.face_handle(hh) == expected.face_handle(hh));
  }
  for (const auto fh : mesh.faces()) CHECK(mesh.halfedge_handle(fh) == expected.halfedge_handle(fh));
  const TriangleSoup back = to_soup(mesh);
  CHECK(back.triangles == to_soup(expected).triangles);

  // After deletions and garbage collection (which reorders), as fill_holes
  // leaves a mesh: the soup of the kept faces, and a consistent structure.
  Mesh collected = make_mesh(soup);
  OpenMesh::VPropHandleT<int> part;  // follows its vertex through the garbage collection
  collected.add_property(part);
  for (const auto vh : collected.vertices())
    collected.property(part, vh) = vh.idx() >= offset[2] ? 2 : vh.idx() >= offset[1] ? 1 : 0;
  collected.delete_face(Mesh::FaceHandle(3), false);  // faces 0 and 3: the first grid
  collected.delete_face(Mesh::FaceHandle(0), false);
  collected.garbage_collection();
  const TriangleSoup before = to_soup(collected);
  std::vector<char> keep_collected(collected.n_faces());
  std::size_t dropped = 0;
  for (const auto fh : collected.faces()) {
    keep_collected[static_cast<std::size_t>(fh.idx())] = collected.property(part, *collected.fv_range(fh).begin()) != 1;
    dropped += !keep_collected[static_cast<std::size_t>(fh.idx())];
  }
  CHECK(dropped == parts[1].triangles.size());
  std::vector<int> kept_collected;
  keep_whole_components(collected, keep_collected, &kept_collected);
  const TriangleSoup after = to_soup(collected);
  std::vector<int> renumber(before.positions.size(), -1);
  for (std::size_t v = 0; v < kept_collected.size(); ++v) {
    renumber[static_cast<std::size_t>(kept_collected[v])] = static_cast<int>(v);
    CHECK(after.positions[v] == before.positions[static_cast<std::size_t>(kept_collected[v])]);
  }
  std::vector<Triangle> expected_faces;
  for (std::size_t f = 0; f < keep_collected.size(); ++f)
    if (keep_collected[f]) {
      Triangle t = before.triangles[f];
      for (int& v : t) v = renumber[static_cast<std::size_t>(v)];
      expected_faces.push_back(t);
    }
  CHECK(after.triangles == expected_faces);
  for (const auto hh : collected.halfedges()) {
    CHECK(collected.prev_halfedge_handle(collected.next_halfedge_handle(hh)) == hh);
    CHECK(collected.to_vertex_handle(hh) == collected.from_vertex_handle(collected.next_halfedge_handle(hh)));
    CHECK(collected.face_handle(hh) == collected.face_handle(collected.next_halfedge_handle(hh)));
  }
  for (const auto vh : collected.vertices()) CHECK(collected.from_vertex_handle(collected.halfedge_handle(vh)) == vh);

  // Faces of one component split between kept and dropped: refused, naming the vertex.
  Mesh again = make_mesh(soup);
  std::vector<char> half(again.n_faces(), 1);
  half[0] = 0;
  CHECK_THROWS_WITH(keep_whole_components(again, half), Catch::Contains("has kept and dropped faces"));
}

TEST_CASE("soup round trip through the halfedge mesh keeps order", "[core]") {
  const TriangleSoup soup = test::grid(4);
  const TriangleSoup back = to_soup(make_mesh(soup));
  REQUIRE(back.positions.size() == soup.positions.size());
  REQUIRE(back.triangles.size() == soup.triangles.size());
  for (std::size_t v = 0; v < soup.positions.size(); ++v) CHECK(back.positions[v] == soup.positions[v]);
  for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
    // OpenMesh may start a face at another corner; the cyclic order is kept.
    const Triangle& a = soup.triangles[f];
    const Triangle& b = back.triangles[f];
    const bool same = (a == b) || (a == Triangle{b[1], b[2], b[0]}) || (a == Triangle{b[2], b[0], b[1]});
    CHECK(same);
  }
}

TEST_CASE("Error composes file, element and reason on one line", "[core]") {
  const Error e("bad thing", "a.ply", "line 3");
  CHECK(std::string(e.what()) == "a.ply: line 3: bad thing");
  CHECK(std::string(Error("only reason").what()) == "only reason");
  // What a user reads of an exception: its what(), but a plain word for std::bad_alloc.
  CHECK(std::string(exception_reason(e)) == "a.ply: line 3: bad thing");
  CHECK(std::string(exception_reason(std::runtime_error("x"))) == "x");
  CHECK_THAT(std::string(exception_reason(std::bad_alloc())), Catch::StartsWith("out of memory: "));
  CHECK_THAT(std::string(exception_reason(std::bad_array_new_length())), !Catch::StartsWith("out of memory"));
}

TEST_CASE("huge-page reservations keep the contents and only grow", "[core]") {
  std::vector<int> v{1, 2, 3};
  reserve_huge(v, 3u << 20);  // 12 MiB: spans whole 2 MiB pages, so madvise is really called
  CHECK(v == std::vector<int>{1, 2, 3});
  CHECK(v.capacity() >= (3u << 20));
  const int* storage = v.data();
  reserve_huge(v, 10);  // already large enough: no reallocation
  CHECK(v.data() == storage);
  resize_huge(v, 5);
  CHECK(v == std::vector<int>{1, 2, 3, 0, 0});
  assign_huge(v, 4, 7);
  CHECK(v == std::vector<int>{7, 7, 7, 7});
  advise_huge_pages(nullptr, 1u << 30);  // a hint: never fails
}

TEST_CASE("the executables' operator new puts large blocks on 2 MiB boundaries", "[core]") {
#if defined(GMNF_HUGE_PAGE_NEW) && defined(__linux__)
  const std::vector<char> large(3u << 20, 'x');
  CHECK(reinterpret_cast<std::uintptr_t>(large.data()) % (std::uintptr_t{2} << 20) == 0);
  CHECK(large.back() == 'x');
  const std::vector<char> small(100, 'y');  // an ordinary malloc block
  CHECK(small.front() == 'y');
  // Blocks released in a scrambled order and reallocated keep their contents.
  std::vector<std::vector<int>> blocks;
  for (int k = 0; k < 24; ++k) blocks.emplace_back((std::size_t{1} << 18) + static_cast<std::size_t>(k) * 1000, k);
  for (std::size_t k = 0; k < blocks.size(); k += 3) std::vector<int>().swap(blocks[(k * 7) % blocks.size()]);
  for (std::size_t k = 0; k < blocks.size(); ++k)
    if (blocks[k].empty()) blocks[k].assign((std::size_t{1} << 18) + k * 1000, static_cast<int>(k));
  bool intact = true;
  for (std::size_t k = 0; k < blocks.size(); ++k)
    intact = intact && blocks[k].size() == (std::size_t{1} << 18) + k * 1000 && blocks[k].front() == static_cast<int>(k) &&
             blocks[k].back() == static_cast<int>(k) &&
             reinterpret_cast<std::uintptr_t>(blocks[k].data()) % (std::uintptr_t{2} << 20) == 0;
  CHECK(intact);
  // Sizes no allocator can serve (volatile: known only at run time).
  volatile std::size_t beyond_any = std::numeric_limits<std::size_t>::max() - 16;
  CHECK_THROWS_AS(::operator new(beyond_any), std::bad_alloc);
  beyond_any = std::numeric_limits<std::size_t>::max() / 2;
  CHECK_THROWS_AS(::operator new(beyond_any), std::bad_alloc);
#else
  WARN("this build does not map large blocks itself (sanitizer or fuzz build, or not Linux); not tested");
#endif
}

TEST_CASE("the address table of the huge-page allocator agrees with std::map", "[core]") {
  // 16 slots, at most 8 entries: long probe runs, wrap-around and backward-shift removals.
  AddressTable<16> table;
  std::map<std::uintptr_t, std::size_t> expected;
  std::mt19937_64 engine(3);
  std::uniform_int_distribution<std::uintptr_t> page(1, 40);
  for (int step = 0; step < 20000; ++step) {
    const std::uintptr_t address = page(engine) << 21;
    if (engine() % 2 == 0) {
      const bool room = expected.size() < 8;
      if (expected.count(address)) continue;  // the allocator never inserts a live address twice
      const std::size_t size = static_cast<std::size_t>(engine() % 1000 + 1);
      REQUIRE(table.insert(address, size) == room);
      if (room) expected[address] = size;
    } else {
      const auto it = expected.find(address);
      REQUIRE(table.remove(address) == (it == expected.end() ? 0 : it->second));
      if (it != expected.end()) expected.erase(it);
    }
    REQUIRE(table.size() == expected.size());
  }
  for (const auto& [address, size] : expected) CHECK(table.remove(address) == size);
  CHECK(table.size() == 0);
  CHECK(table.remove(std::uintptr_t{1} << 21) == 0);
  for (std::uintptr_t page = 1; page <= 8; ++page) {
    CHECK(!table.full());
    CHECK(table.insert(page << 21, 1));
  }
  CHECK(table.full());
  CHECK(!table.insert(std::uintptr_t{9} << 21, 1));
  CHECK(!table.insert(0, 5));  // key 0 marks empty slots
}

TEST_CASE("the mapping cache takes the best fit or the largest and drains everything", "[core]") {
  CHECK(MappingCache<3>().take_largest().address == 0);  // empty
  MappingCache<3> cache;
  CHECK(cache.take(1).address == 0);  // empty
  REQUIRE(cache.put({0x600000, 8}));
  REQUIRE(cache.put({0x200000, 4}));
  REQUIRE(cache.put({0x400000, 4}));
  CHECK(!cache.put({0x800000, 2}));  // full
  CHECK(!cache.put({0, 2}));
  CHECK(cache.size() == 3);
  CHECK(cache.bytes() == 16);
  CHECK(cache.take(9).address == 0);  // nothing large enough; nothing removed
  MappedBlock b = cache.take(3);      // two blocks of 4 fit: the lower address
  CHECK(b.address == 0x200000);
  CHECK(b.bytes == 4);
  b = cache.take(4);
  CHECK(b.address == 0x400000);
  REQUIRE(cache.put({0x200000, 2}));
  b = cache.take(5);  // only the 8 fits
  CHECK(b.address == 0x600000);
  CHECK(b.bytes == 8);
  REQUIRE(cache.put(b));
  REQUIRE(cache.put({0x100000, 8}));
  b = cache.take_largest();  // two blocks of 8: the lower address
  CHECK(b.address == 0x100000);
  CHECK(b.bytes == 8);
  std::vector<std::uintptr_t> released;
  cache.drain([&](const MappedBlock& block) { released.push_back(block.address); });
  std::sort(released.begin(), released.end());
  CHECK(released == std::vector<std::uintptr_t>{0x200000, 0x600000});
  CHECK(cache.size() == 0);
  CHECK(cache.take(1).address == 0);
}

TEST_CASE("the executables' operator new reuses a released large block unless fresh pages are asked for", "[core]") {
#if defined(GMNF_HUGE_PAGE_NEW) && defined(__linux__)
  const std::size_t size = 3u << 20;  // rounds up to two 2 MiB pages
  auto is_all = [&](const void* block, unsigned char value) {
    const unsigned char* bytes = static_cast<const unsigned char*>(block);
    for (std::size_t k = 0; k < size; k += 4093)
      if (bytes[k] != value) return false;
    return bytes[size - 1] == value;
  };
  // A fresh-pages request returns every kept block to the kernel: holding
  // its block, nothing is kept.
  auto forget_kept = [] {
    const FreshPagesScope fresh;
    return ::operator new(2u << 20);
  };
  void* hold = forget_kept();
  void* first = ::operator new(size);  // fresh: nothing is kept
  std::memset(first, 0x5a, size);
  ::operator delete(first);
  void* again = ::operator new(size);  // the released block, as it was left
  CHECK(again == first);
  CHECK(is_all(again, 0x5a));
  ::operator delete(again);
  {
    const FreshPagesScope fresh;  // never a kept block: zeroed pages from the kernel
    void* zeroed = ::operator new(size);
    CHECK(is_all(zeroed, 0));
    std::memset(zeroed, 0x77, size);
    ::operator delete(zeroed);
  }
  CHECK(!fresh_pages_requested());
  ::operator delete(hold);
  {
    // A request larger than every kept block takes their pages at its front
    // (as they were left), and the rest is fresh.
    hold = forget_kept();
    const std::size_t larger = 7u << 20;
    unsigned char* small = static_cast<unsigned char*>(::operator new(size));
    std::memset(small, 0x3c, size);
    ::operator delete(small);
    unsigned char* grown = static_cast<unsigned char*>(::operator new(larger));
    CHECK(is_all(grown, 0x3c));
    std::memset(grown, 0x11, larger);
    CHECK((grown[0] == 0x11 && grown[larger - 1] == 0x11));
    CHECK(reinterpret_cast<std::uintptr_t>(grown) % (std::uintptr_t{2} << 20) == 0);
    ::operator delete(grown);
    // `grown` is two mappings now (moved pages and fresh ones), which a
    // larger request moves 2 MiB at a time.
    unsigned char* again_larger = static_cast<unsigned char*>(::operator new(larger + (4u << 20)));
    bool head_kept = true;
    for (std::size_t k = 0; k < larger; k += 4093) head_kept = head_kept && again_larger[k] == 0x11;
    CHECK(head_kept);
    std::memset(again_larger, 0x22, larger + (4u << 20));
    ::operator delete(again_larger);
    ::operator delete(hold);
  }
  {
    // Kept: 16 MiB of 0x44 and 4 MiB of 0x66. 18 MiB takes all of the first
    // and the head of the second, whose tail stays kept.
    hold = forget_kept();
    unsigned char* big = static_cast<unsigned char*>(::operator new(16u << 20));
    unsigned char* four = static_cast<unsigned char*>(::operator new(4u << 20));
    std::memset(big, 0x44, 16u << 20);
    std::memset(four, 0x66, 4u << 20);
    ::operator delete(big);
    ::operator delete(four);
    unsigned char* both = static_cast<unsigned char*>(::operator new(18u << 20));
    CHECK((both[0] == 0x44 && both[(16u << 20) - 1] == 0x44));
    CHECK((both[16u << 20] == 0x66 && both[(18u << 20) - 1] == 0x66));
    unsigned char* tail = static_cast<unsigned char*>(::operator new(2u << 20));  // the second block's tail
    CHECK((tail[0] == 0x66 && tail[(2u << 20) - 1] == 0x66));
    ::operator delete(tail);
    ::operator delete(both);
    ::operator delete(hold);
  }
  {
    // A kept block reused for a smaller request keeps its tail, as it was
    // left, for the next request it fits.
    hold = forget_kept();
    unsigned char* eight = static_cast<unsigned char*>(::operator new(8u << 20));
    std::memset(eight, 0x55, 8u << 20);
    ::operator delete(eight);
    unsigned char* head = static_cast<unsigned char*>(::operator new(2u << 20));
    unsigned char* rest = static_cast<unsigned char*>(::operator new(6u << 20));
    CHECK(head == eight);
    CHECK(rest == eight + (2u << 20));
    CHECK((rest[0] == 0x55 && rest[(6u << 20) - 1] == 0x55));
    ::operator delete(head);
    ::operator delete(rest);
    ::operator delete(hold);
  }
  // A block reused for a smaller request keeps its head; a larger request still succeeds.
  std::vector<char> large(9u << 20, 'a');
  std::vector<char>().swap(large);
  std::vector<char> smaller(size, 'b');
  CHECK((smaller.front() == 'b' && smaller.back() == 'b'));
  std::vector<char> larger(17u << 20, 'c');
  CHECK((larger.front() == 'c' && larger.back() == 'c'));
#else
  WARN("this build does not map large blocks itself (sanitizer or fuzz build, or not Linux); not tested");
#endif
}

TEST_CASE("PageWarmer leaves resident pages for the next large request", "[core]") {
#if defined(GMNF_HUGE_PAGE_NEW) && defined(__linux__)
  REQUIRE(released_blocks_kept());
  const std::size_t size = 6u << 20;  // three 2 MiB pages
  // The pages of [block, block + size) the kernel holds (mincore), of size / 4 KiB.
  auto resident_pages = [&](void* block) {
    std::vector<unsigned char> in_core(size / 4096);
    REQUIRE(mincore(block, size, in_core.data()) == 0);
    return static_cast<std::size_t>(std::count_if(in_core.begin(), in_core.end(), [](unsigned char c) { return c & 1; }));
  };
  auto forget_kept = [] {  // a fresh-pages request returns every kept block to the kernel
    const FreshPagesScope fresh;
    return ::operator new(2u << 20);
  };
  void* hold = forget_kept();
  void* cold = ::operator new(size);  // nothing kept: no page of it is there yet
  CHECK(resident_pages(cold) == 0);
  ::operator delete(cold);
  ::operator delete(hold);
  hold = forget_kept();
  { const PageWarmer none(0); }
  cold = ::operator new(size);
  CHECK(resident_pages(cold) == 0);
  ::operator delete(cold);
  ::operator delete(hold);
  hold = forget_kept();
  { const PageWarmer warmer(size); }  // joined: the block is kept, its pages written
  void* warm = ::operator new(size);
  CHECK(resident_pages(warm) == size / 4096);
  ::operator delete(warm);
  ::operator delete(hold);
#else
  WARN("this build does not map large blocks itself (sanitizer or fuzz build, or not Linux); not tested");
#endif
}

TEST_CASE("exp_in_place agrees with std::exp, at any length and position, with every kernel", "[core]") {
  // Values across the whole range: underflow to 0 (and subnormal results),
  // 0, tiny magnitudes, the Gaussian kernels' usual [-50, 0], and large results.
  std::vector<double> values{-1000.0, -745.0, -720.0, -708.0, -50.0, -1.0, -1e-300, 0.0, 1e-300, 0.5, 1.0, 700.0};
  for (int k = 0; k <= 400; ++k) values.push_back(-40.0 + 0.1 * k);
  // kernel(x, n) runs one implementation; false when this CPU lacks it.
  auto check = [&](const std::function<bool(double*, std::size_t)>& kernel, const char* name) {
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{7}, std::size_t{8}, std::size_t{9},
                          values.size()}) {
      for (std::size_t offset : {std::size_t{0}, std::size_t{5}}) {
        if (offset + n > values.size()) continue;
        std::vector<double> x(values.begin() + static_cast<std::ptrdiff_t>(offset),
                              values.begin() + static_cast<std::ptrdiff_t>(offset + n));
        x.resize(n + kExpPadding, std::numeric_limits<double>::quiet_NaN());  // scratch tail
        if (!kernel(x.data(), n)) {
          WARN(name << " is not available on this CPU; not tested");
          return;
        }
        for (std::size_t k = 0; k < n; ++k) {
          const double expected = std::exp(values[offset + k]);
          INFO(name << ": exp(" << values[offset + k] << ") at " << k << " of " << n);
          if (expected < std::numeric_limits<double>::min())
            CHECK(std::abs(x[k]) <= std::numeric_limits<double>::min());  // 0 or subnormal
          else
            CHECK(std::abs(x[k] - expected) <= 4.0 * std::numeric_limits<double>::epsilon() * expected);
        }
      }
    }
    // The same value gives the same result wherever it sits in the buffer.
    std::vector<double> a(16 + kExpPadding, -3.25), b(3 + kExpPadding, -3.25);
    kernel(a.data(), 16);
    kernel(b.data(), 3);
    for (std::size_t k = 0; k < 16; ++k) CHECK(a[k] == b[0]);
  };
  check([](double* x, std::size_t n) { exp_in_place(x, n); return true; }, "exp_in_place");
  for (int lanes : {2, 4, 8})
    check([lanes](double* x, std::size_t n) { return detail::exp_in_place_lanes(x, n, lanes); },
          lanes == 2 ? "SSE2 kernel" : lanes == 4 ? "AVX2 kernel" : "AVX-512 kernel");
}

TEST_CASE("exp_in_place in single precision agrees with std::exp, with every kernel", "[core]") {
  std::vector<float> values;
  for (float v = -110.0f; v <= 0.0f; v += 0.37f) values.push_back(v);
  values.push_back(0.0f);
  values.push_back(-1e-6f);
  auto check = [&](const std::function<bool(float*, std::size_t)>& kernel, const char* name) {
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{16}, std::size_t{17}, values.size()}) {
      std::vector<float> x(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n));
      x.resize(n + kExpFloatPadding, std::numeric_limits<float>::quiet_NaN());  // scratch tail
      if (!kernel(x.data(), n)) {
        WARN(name << " is not available on this CPU; not tested");
        return;
      }
      for (std::size_t k = 0; k < n; ++k) {
        const double expected = std::exp(static_cast<double>(values[k]));
        INFO(name << ": exp(" << values[k] << ") at " << k << " of " << n);
        if (expected < std::numeric_limits<float>::min())
          CHECK(std::abs(x[k]) <= std::numeric_limits<float>::min());  // 0 or subnormal
        else
          CHECK(std::abs(x[k] - expected) <= 4.0 * std::numeric_limits<float>::epsilon() * expected);
      }
    }
    // The same value gives the same result wherever it sits in the buffer.
    std::vector<float> a(32 + kExpFloatPadding, -3.25f), b(3 + kExpFloatPadding, -3.25f);
    kernel(a.data(), 32);
    kernel(b.data(), 3);
    for (std::size_t k = 0; k < 32; ++k) CHECK(a[k] == b[0]);
  };
  check([](float* x, std::size_t n) { exp_in_place(x, n); return true; }, "exp_in_place");
  for (int lanes : {2, 4, 8})
    check([lanes](float* x, std::size_t n) { return detail::exp_in_place_lanes(x, n, lanes); },
          lanes == 2 ? "SSE2 kernel" : lanes == 4 ? "AVX2 kernel" : "AVX-512 kernel");
}

TEST_CASE("atan2_in_place agrees with std::atan2 in every quadrant, with every kernel", "[core]") {
  std::vector<double> ys, xs;
  for (double y : {0.0, -0.0, 1e-300, 1e-12, 0.3, 1.0, -0.7, 5.0, -1e10})
    for (double x : {0.0, 1.0, -1.0, 1e-9, 0.999999, -3.0, 1e12}) {
      ys.push_back(y);
      xs.push_back(x);
    }
  auto check = [&](const std::function<bool(double*, double*, std::size_t)>& kernel, const char* name) {
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{5}, std::size_t{8}, std::size_t{9}, ys.size()}) {
      std::vector<double> y(ys.begin(), ys.begin() + static_cast<std::ptrdiff_t>(n));
      std::vector<double> x(xs.begin(), xs.begin() + static_cast<std::ptrdiff_t>(n));
      y.resize(n + kExpPadding, std::numeric_limits<double>::quiet_NaN());  // scratch tails
      x.resize(n + kExpPadding, std::numeric_limits<double>::quiet_NaN());
      if (!kernel(y.data(), x.data(), n)) {
        WARN(name << " is not available on this CPU; not tested");
        return;
      }
      for (std::size_t k = 0; k < n; ++k) {
        const double expected = std::atan2(ys[k], xs[k]);
        INFO(name << ": atan2(" << ys[k] << ", " << xs[k] << ") at " << k << " of " << n);
        CHECK(std::abs(y[k] - expected) <= 4.0 * std::numeric_limits<double>::epsilon() * std::abs(expected) +
                                               std::numeric_limits<double>::min());
      }
    }
  };
  check([](double* y, double* x, std::size_t n) { atan2_in_place(y, x, n); return true; }, "atan2_in_place");
  for (int lanes : {2, 4, 8})
    check([lanes](double* y, double* x, std::size_t n) { return detail::atan2_in_place_lanes(y, x, n, lanes); },
          lanes == 2 ? "SSE2 kernel" : lanes == 4 ? "AVX2 kernel" : "AVX-512 kernel");
}

TEST_CASE("sort_distinct equals std::sort, with every kernel", "[core]") {
  std::mt19937_64 engine(5);
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{15}, std::size_t{16},
                        std::size_t{17}, std::size_t{31}, std::size_t{32}, std::size_t{33}, std::size_t{100}}) {
    for (int trial = 0; trial < 10; ++trial) {
      // Distinct values, negative ones and the extremes among them.
      std::vector<int> values;
      std::uniform_int_distribution<int> any(std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
      while (values.size() < n) {
        int v = any(engine);
        if (trial == 0 && values.size() == 0) v = std::numeric_limits<int>::max();  // as large as the padding
        if (trial == 1 && values.size() == 0) v = std::numeric_limits<int>::min();
        if (std::find(values.begin(), values.end(), v) == values.end()) values.push_back(v);
      }
      std::vector<int> expected = values;
      std::sort(expected.begin(), expected.end());
      INFO("n = " << n << ", trial " << trial);
      std::vector<int> got = values;
      sort_distinct(got.data(), got.size());
      CHECK(got == expected);
      for (int lanes : {1, 16}) {
        got = values;
        if (!detail::sort_distinct_lanes(got.data(), got.size(), lanes)) {
          if (n <= 32) WARN(lanes << "-lane kernel is not available on this CPU; not tested");
          continue;
        }
        INFO(lanes << " lanes");
        CHECK(got == expected);
      }
    }
  }
}

TEST_CASE("max_pairwise_squared_distance equals the double loop over pairs, with every kernel", "[core]") {
  std::mt19937_64 engine(21);
  std::normal_distribution<double> gauss;
  std::vector<std::size_t> sizes(41);  // every size to 40 (each kernel's special cases), and
  std::iota(sizes.begin(), sizes.end(), std::size_t{0});
  sizes.push_back(301);  // a patch around a high-valence vertex
  for (std::size_t m : sizes) {
    for (int trial = 0; trial < (m > 100 ? 4 : 20); ++trial) {
      // Unit vectors, some in a narrow cone (as in a smooth patch), some repeated.
      std::vector<float> x(m + kPairwisePadding), y(m + kPairwisePadding), z(m + kPairwisePadding);
      const double spread = trial % 2 ? 1.0 : 0.05;
      for (std::size_t i = 0; i < m; ++i) {
        Vec3 n = Vec3(spread * gauss(engine), spread * gauss(engine), 1.0 + spread * gauss(engine)).normalized();
        if (i > 2 && trial % 5 == 0) n = Vec3(x[i - 3], y[i - 3], z[i - 3]);
        x[i] = static_cast<float>(n.x());
        y[i] = static_cast<float>(n.y());
        z[i] = static_cast<float>(n.z());
      }
      // Past m: values that would win if a kernel read them.
      for (std::size_t i = m; i < m + kPairwisePadding; ++i) x[i] = y[i] = z[i] = 1e18f;
      float expected = 0.0f;
      for (std::size_t a = 0; a < m; ++a)
        for (std::size_t b = a + 1; b < m; ++b) {
          const float dx = x[a] - x[b], dy = y[a] - y[b], dz = z[a] - z[b];
          expected = std::max(expected, dx * dx + dy * dy + dz * dz);
        }
      INFO("m = " << m << ", trial " << trial);
      CHECK(max_pairwise_squared_distance(x.data(), y.data(), z.data(), m) == expected);
      if (m > 1 && trial % 5 != 0) CHECK(expected > 0.0f);
      for (int lanes : {1, 8, 16}) {
        float got = -1.0f;
        if (!detail::max_pairwise_squared_distance_lanes(x.data(), y.data(), z.data(), m, lanes, got)) {
          WARN(lanes << "-lane kernel is not available on this CPU; not tested");
          continue;
        }
        INFO(lanes << " lanes");
        CHECK(got == expected);
      }
      // Split into two lists (a fan and the rest): the cross pairs and the
      // lists' own pairs give the same maximum.
      if (m >= 2) {
        const std::size_t half = m / 2;
        std::vector<int> ids(m);
        std::iota(ids.begin(), ids.end(), 0);
        const float across = max_cross_squared_distance(x.data(), y.data(), z.data(), ids.data(), half, x.data() + half,
                                                        y.data() + half, z.data() + half, ids.data() + half, m - half);
        const float own = std::max(max_pairwise_squared_distance(x.data(), y.data(), z.data(), half),
                                   max_pairwise_squared_distance(x.data() + half, y.data() + half, z.data() + half,
                                                                 m - half));
        CHECK(std::max(across, own) == expected);
      }
    }
  }
}

namespace {
// make_clean_soup must give what to_soup(make_mesh(...)) gives after
// make_orderings_consistent (not needed on a clean soup), with the same report.
void check_clean_soup_matches_openmesh(const TriangleSoup& soup, bool expect_clean) {
  CHECK(is_clean_oriented_manifold(soup) == expect_clean);
  FaceInsertionReport via_openmesh, via_check;
  TriangleSoup consistent = soup;
  const std::size_t reoriented = expect_clean ? 0 : make_orderings_consistent(consistent);
  const TriangleSoup expected = to_soup(make_mesh(consistent, &via_openmesh));
  const TriangleSoup got = make_clean_soup(soup, &via_check);
  CHECK(got.positions == expected.positions);
  CHECK(got.triangles == expected.triangles);
  CHECK(via_check.faces_added == via_openmesh.faces_added);
  CHECK(via_check.faces_lost() == via_openmesh.faces_lost());
  CHECK(via_check.faces_zero_area == via_openmesh.faces_zero_area);
  CHECK(via_check.faces_reoriented == reoriented);
}
}  // namespace

TEST_CASE("make_clean_soup skips OpenMesh only where OpenMesh would add every face", "[core]") {
  SECTION("closed and open meshes, faces in any order") {
    TriangleSoup cube = test::cube(5);
    std::mt19937 random(3);
    std::shuffle(cube.triangles.begin(), cube.triangles.end(), random);
    check_clean_soup_matches_openmesh(cube, true);
    TriangleSoup grid = test::grid(6);
    std::shuffle(grid.triangles.begin(), grid.triangles.end(), random);
    check_clean_soup_matches_openmesh(grid, true);
    grid.positions.emplace_back(9, 9, 9);  // an isolated vertex stays
    check_clean_soup_matches_openmesh(grid, true);
  }
  SECTION("soups OpenMesh changes go through OpenMesh") {
    TriangleSoup base = test::grid(4);
    TriangleSoup duplicate = base;
    duplicate.triangles.push_back(base.triangles[3]);
    check_clean_soup_matches_openmesh(duplicate, false);
    TriangleSoup reversed = base;  // same three vertices, other orientation
    reversed.triangles.push_back({base.triangles[3][0], base.triangles[3][2], base.triangles[3][1]});
    check_clean_soup_matches_openmesh(reversed, false);
    TriangleSoup flipped = base;  // one face against its neighbours: turned back, none lost
    std::swap(flipped.triangles[5][1], flipped.triangles[5][2]);
    check_clean_soup_matches_openmesh(flipped, false);
    FaceInsertionReport flipped_report;
    CHECK(make_clean_soup(flipped, &flipped_report).triangles == base.triangles);
    CHECK(flipped_report.faces_reoriented == 1);
    CHECK(flipped_report.faces_lost() == 0);
    TriangleSoup degenerate = base;
    degenerate.triangles.push_back({0, 0, 1});
    check_clean_soup_matches_openmesh(degenerate, false);
    // Three faces on one edge, and two fans meeting at one vertex (a bowtie).
    TriangleSoup fin;
    fin.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    check_clean_soup_matches_openmesh(fin, false);
    TriangleSoup bowtie;
    bowtie.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    bowtie.triangles = {{0, 1, 2}, {0, 3, 4}};
    check_clean_soup_matches_openmesh(bowtie, false);
  }
  SECTION("fans of many faces around one vertex (tested by sorting)") {
    // Vertex 0 at the centre of `rings` rings of n vertices each, every ring
    // a closed fan of n faces around it, or an open one without its last face.
    auto fans = [](int n, int rings, bool closed) {
      TriangleSoup soup;
      soup.positions.emplace_back(0, 0, 0);
      for (int r = 0; r < rings; ++r) {
        const int first = static_cast<int>(soup.positions.size());
        for (int i = 0; i < n; ++i) {
          const double angle = 2.0 * 3.14159265358979 * i / n;
          soup.positions.emplace_back(std::cos(angle), std::sin(angle), r);
        }
        for (int i = 0; i < (closed ? n : n - 1); ++i) soup.triangles.push_back({0, first + i, first + (i + 1) % n});
      }
      return soup;
    };
    for (const bool closed : {true, false}) {
      INFO((closed ? "closed" : "open") << " fan");
      check_clean_soup_matches_openmesh(fans(2000, 1, closed), true);
      check_clean_soup_matches_openmesh(fans(20, 2, closed), false);  // two fans at one vertex, 40 faces
      check_clean_soup_matches_openmesh(fans(1000, 2, closed), false);
      TriangleSoup two_turned = fans(20, 2, closed);  // two fans, one face against its fan: repaired
      std::swap(two_turned.triangles[5][1], two_turned.triangles[5][2]);
      check_clean_soup_matches_openmesh(two_turned, false);
      FaceInsertionReport two_turned_report;
      CHECK(make_clean_soup(two_turned, &two_turned_report).triangles == make_clean_soup(fans(20, 2, closed)).triangles);
      CHECK(two_turned_report.faces_reoriented == 1);
      TriangleSoup turned = fans(2000, 1, closed);  // one face against the others
      std::swap(turned.triangles[700][1], turned.triangles[700][2]);
      check_clean_soup_matches_openmesh(turned, false);
      TriangleSoup twice = fans(2000, 1, closed);  // one face twice
      twice.triangles.push_back(twice.triangles[1500]);
      check_clean_soup_matches_openmesh(twice, false);
    }
    TriangleSoup shuffled = fans(5000, 1, true);  // the fan's faces in any order
    std::mt19937 random(5);
    std::shuffle(shuffled.triangles.begin(), shuffled.triangles.end(), random);
    check_clean_soup_matches_openmesh(shuffled, true);
  }
  SECTION("out-of-range indices are OpenMesh's error") {
    TriangleSoup bad = test::grid(2);
    bad.triangles.push_back({0, 1, 99});
    CHECK_FALSE(is_clean_oriented_manifold(bad));
    CHECK_THROWS_AS(make_clean_soup(bad), Error);
  }
}

TEST_CASE("threads_for_free_cores stays within 1 and the request", "[core]") {
  CHECK(threads_for_free_cores(1) == 1);
  const int two = threads_for_free_cores(2);
  CHECK(two >= 1);
  CHECK(two <= 2);
}

TEST_CASE("the thread count between iterations falls only on two readings in a row", "[core]") {
  FreeCoreFollower follower(2);
  CHECK(follower.next(1) == 2);  // one busy reading: a transient
  CHECK(follower.next(2) == 2);
  CHECK(follower.next(1) == 2);
  CHECK(follower.next(1) == 1);  // confirmed
  CHECK(follower.next(1) == 1);
  CHECK(follower.next(2) == 2);  // free again: at once
  FreeCoreFollower from_one(1);  // started on a loaded machine
  CHECK(from_one.next(2) == 2);
  CHECK(from_one.next(1) == 2);
}
