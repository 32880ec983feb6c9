// STL, ascii ("solid ... facet normal ... vertex x y z ... endsolid") and
// binary (80-byte header, uint32 count, 50 bytes per triangle). STL stores
// corners, not vertices: identical corners are welded into one vertex.
#include <algorithm>
#include <cstdint>
#include <cstring>

#include "detail/text.hpp"

namespace gmnf::detail {
namespace {

std::uint64_t corner_hash(const std::array<double, 3>& p) {
  std::uint64_t h = 0x9E3779B97F4A7C15ULL;
  for (double c : p) {
    if (c == 0.0) c = 0.0;  // +0 and -0 are the same corner
    std::uint64_t bits;
    std::memcpy(&bits, &c, sizeof bits);
    h = (h ^ bits) * 0xBF58476D1CE4E5B9ULL;
    h ^= h >> 31;
  }
  return h;
}

// Identical corners (== on each coordinate, so -0 equals +0 and NaN equals
// nothing) become one vertex, numbered in order of first use. An open-
// addressing table of vertex indices (a std::unordered_map of corners cost
// about 100 ns per corner).
class Welder {
 public:
  explicit Welder(MeshFileData& data) : data_(data) { rehash(64); }
  int add(const std::array<double, 3>& p) {
    ++corners_;
    std::size_t slot = corner_hash(p) & mask_;
    while (true) {
      const int v = table_[slot];
      if (v < 0) break;
      const Vec3& q = data_.soup.positions[static_cast<std::size_t>(v)];
      if (q.x() == p[0] && q.y() == p[1] && q.z() == p[2]) return v;
      slot = (slot + 1) & mask_;
    }
    const int index = static_cast<int>(data_.soup.positions.size());
    data_.soup.positions.emplace_back(p[0], p[1], p[2]);
    table_[slot] = index;
    if (2 * data_.soup.positions.size() > table_.size()) rehash(table_.size() * 2);
    return index;
  }
  /// Starts fetching the table slot of `p` (a corner added soon).
  void prefetch(const std::array<double, 3>& p) const { __builtin_prefetch(&table_[corner_hash(p) & mask_]); }
  void reserve(std::size_t vertices) {
    if (2 * vertices > table_.size()) rehash(2 * vertices);
  }
  void finish() { data_.vertices_welded = corners_ - data_.soup.positions.size(); }

 private:
  void rehash(std::size_t size) {
    std::size_t capacity = 64;
    while (capacity < size) capacity *= 2;
    table_.assign(capacity, -1);
    mask_ = capacity - 1;
    const auto& positions = data_.soup.positions;
    for (std::size_t v = 0; v < positions.size(); ++v) {
      std::size_t slot = corner_hash({positions[v].x(), positions[v].y(), positions[v].z()}) & mask_;
      while (table_[slot] >= 0) slot = (slot + 1) & mask_;
      table_[slot] = static_cast<int>(v);
    }
  }
  MeshFileData& data_;
  std::vector<int> table_;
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
  Welder welder(data);
  std::vector<int> corners;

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
      data.soup.positions.reserve(count / 2 + 3);
      welder.reserve(count / 2 + 3);
      data.soup.triangles.reserve(count);
      constexpr std::uint32_t kAhead = 8;  // triangles whose table slots are fetched ahead
      for (std::uint32_t t = 0; t < count; ++t) {
        const char* record = bytes.data() + 84 + 50ULL * t + 12;  // skip the stored normal
        if (t + kAhead < count) {
          const char* ahead = record + 50ULL * kAhead;
          for (int k = 0; k < 3; ++k) {
            float xyz[3];
            std::memcpy(xyz, ahead + 12 * k, 12);
            welder.prefetch({xyz[0], xyz[1], xyz[2]});
          }
        }
        corners.clear();
        for (int k = 0; k < 3; ++k) {
          float xyz[3];
          std::memcpy(xyz, record + 12 * k, 12);
          corners.push_back(welder.add({xyz[0], xyz[1], xyz[2]}));
        }
        add_polygon(data, corners);
      }
      welder.finish();
      check_finite_vertices(data, name);
      return data;
    }
  }
  if (!looks_ascii(bytes)) throw Error("not an STL file (too short for binary, no 'solid' header)", name);

  data.format = "stl-ascii";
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
      corners.push_back(welder.add({parse_double(tokens[1], name, element), parse_double(tokens[2], name, element),
                                    parse_double(tokens[3], name, element)}));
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
