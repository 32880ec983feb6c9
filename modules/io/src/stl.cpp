// STL, ascii ("solid ... facet normal ... vertex x y z ... endsolid") and
// binary (80-byte header, uint32 count, 50 bytes per triangle). STL stores
// corners, not vertices: identical corners are welded into one vertex.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "detail/text.hpp"

namespace gmnf::detail {
namespace {

// A corner's bits, with -0 as +0 (the same corner); Scalar is float for binary
// STL, double for ascii.
template <typename Scalar>
std::uint64_t corner_hash(const Scalar (&p)[3]) {
  using Bits = std::conditional_t<sizeof(Scalar) == 4, std::uint32_t, std::uint64_t>;
  std::uint64_t h = 0x9E3779B97F4A7C15ULL;
  for (Scalar c : p) {
    if (c == Scalar(0)) c = Scalar(0);
    Bits bits;
    std::memcpy(&bits, &c, sizeof bits);
    h = (h ^ bits) * 0xBF58476D1CE4E5B9ULL;
    h ^= h >> 31;
  }
  return h;
}

// Identical corners (== on each coordinate, so -0 equals +0 and NaN equals
// nothing) become one vertex, numbered in order of first use. An open-
// addressing table whose slots hold the corner itself beside its vertex index,
// so a lookup touches one slot and nothing else (a std::unordered_map of
// corners cost about 100 ns per corner; slots of indices alone, each probe
// also reading the vertex, about twice this table's time).
template <typename Scalar>
class Welder {
 public:
  using Corner = Scalar[3];
  explicit Welder(MeshFileData& data) : data_(data) { rehash(64); }
  int add(const Corner& p) {
    ++corners_;
    std::size_t slot = corner_hash(p) & mask_;
    while (true) {
      const Slot& s = table_[slot];
      if (s.index < 0) break;
      if (s.xyz[0] == p[0] && s.xyz[1] == p[1] && s.xyz[2] == p[2]) return s.index;
      slot = (slot + 1) & mask_;
    }
    const int index = static_cast<int>(data_.soup.positions.size());
    data_.soup.positions.emplace_back(p[0], p[1], p[2]);
    table_[slot] = Slot{{p[0], p[1], p[2]}, index};
    if (2 * data_.soup.positions.size() > table_.size()) rehash(table_.size() * 2);
    return index;
  }
  /// Starts fetching the table slot of `p` (a corner added soon).
  void prefetch(const Corner& p) const { __builtin_prefetch(&table_[corner_hash(p) & mask_]); }
  void reserve(std::size_t vertices) {
    if (2 * vertices > table_.size()) rehash(2 * vertices);
  }
  void finish() { data_.vertices_welded = corners_ - data_.soup.positions.size(); }

 private:
  struct Slot {
    Scalar xyz[3];
    int index;  // -1: empty
  };
  void rehash(std::size_t size) {
    std::size_t capacity = 64;
    while (capacity < size) capacity *= 2;
    std::vector<Slot> old(capacity, Slot{{0, 0, 0}, -1});
    old.swap(table_);
    mask_ = capacity - 1;
    for (const Slot& s : old) {
      if (s.index < 0) continue;
      std::size_t slot = corner_hash(s.xyz) & mask_;
      while (table_[slot].index >= 0) slot = (slot + 1) & mask_;
      table_[slot] = s;
    }
  }
  MeshFileData& data_;
  std::vector<Slot> table_;
  std::size_t mask_ = 0;
  std::size_t corners_ = 0;
};

bool looks_ascii(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\n' || bytes[i] == '\r')) ++i;
  if (bytes.compare(i, 5, "solid") != 0) return false;
  // Binary files may also start with "solid"; ascii ones contain "facet" or end at once.
  return bytes.find("facet", i) != std::string_view::npos || bytes.find("endsolid", i) != std::string_view::npos;
}

}  // namespace

MeshFileData read_stl(const std::filesystem::path& path) {
  const std::string name = path.string();
  const FileBytes file(path);
  const std::string_view bytes = file.view();
  MeshFileData data;

  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    const std::uint64_t expected = 84ULL + 50ULL * count;
    if (expected == bytes.size() || !looks_ascii(bytes)) {
      if (expected != bytes.size())
        throw Error("binary STL header claims " + std::to_string(count) + " triangles (" + std::to_string(expected) +
                        " bytes), but the file has " + std::to_string(bytes.size()) + " bytes",
                    name, "header");
      data.format = "stl-binary";
      Welder<float> welder(data);
      data.soup.positions.reserve(count / 2 + 3);
      welder.reserve(count / 2 + 3);
      data.soup.triangles.reserve(count);
      data.polygons_in = count;
      constexpr std::uint32_t kAhead = 8;  // triangles whose table slots are fetched ahead
      float corners[3][3];
      for (std::uint32_t t = 0; t < count; ++t) {
        const char* record = bytes.data() + 84 + 50ULL * t + 12;  // skip the stored normal
        if (t + kAhead < count) {
          std::memcpy(corners, record + 50ULL * kAhead, sizeof corners);
          for (const auto& corner : corners) welder.prefetch(corner);
        }
        std::memcpy(corners, record, sizeof corners);
        const int a = welder.add(corners[0]), b = welder.add(corners[1]);
        data.soup.triangles.push_back({a, b, welder.add(corners[2])});
      }
      welder.finish();
      check_finite_vertices(data, name);
      return data;
    }
  }
  if (!looks_ascii(bytes)) throw Error("not an STL file (too short for binary, no 'solid' header)", name);

  data.format = "stl-ascii";
  Welder<double> welder(data);
  std::vector<int> corners;
  LineCursor cursor(bytes);
  std::string_view line;
  std::vector<std::string_view> tokens;
  bool in_loop = false;
  while (cursor.next(line)) {
    split_blanks(line, tokens);
    if (tokens.empty()) continue;
    const auto element = [&cursor] { return line_element(cursor.line_number()); };
    if (tokens[0] == "outer") {
      in_loop = true;
      corners.clear();
    } else if (tokens[0] == "vertex") {
      if (!in_loop) throw Error("'vertex' outside 'outer loop'", name, element());
      if (tokens.size() < 4) throw Error("a vertex needs three coordinates", name, element());
      const double corner[3] = {parse_double(tokens[1], name, element), parse_double(tokens[2], name, element),
                                parse_double(tokens[3], name, element)};
      corners.push_back(welder.add(corner));
    } else if (tokens[0] == "endloop") {
      if (!in_loop) throw Error("'endloop' without 'outer loop'", name, element());
      in_loop = false;
      add_polygon(data, corners);
    }
  }
  if (in_loop) throw Error("file ends inside a facet", name, line_element(cursor.line_number()));
  welder.finish();
  check_finite_vertices(data, name);
  return data;
}

}  // namespace gmnf::detail
