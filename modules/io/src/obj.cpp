// Wavefront OBJ: "v x y z", "f a b c ..." with a, a/t, a//n, a/t/n and
// negative (relative) indices. Other statements are ignored.
#include <cstring>

#include "detail/text.hpp"

namespace gmnf::detail {
namespace {

// The statements read_obj accepts and ignores.
bool is_ignored_statement(std::string_view keyword) {
  return keyword == "vn" || keyword == "vt" || keyword == "vp" || keyword == "g" || keyword == "o" ||
         keyword == "s" || keyword == "usemtl" || keyword == "mtllib" || keyword == "l" || keyword == "p";
}

// The fast path of read_obj for well-formed files: parses "v" and "f" lines
// straight from the text (no tokens, no strings) and returns false at the
// first thing it does not handle exactly as the checked reader below would
// (a sign, an out-of-range number, a bad index, an unknown statement...);
// read_obj then reads the whole file again with the checked reader, whose
// errors name the line.
bool read_obj_fast(std::string_view text, MeshFileData& data, long long total_vertices) {
  const char* p = text.data() + text_start(text);
  const char* const end = text.data() + text.size();
  std::vector<int> corners;
  while (p < end) {
    const char* line_end = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (!line_end) line_end = end;
    const char* q = p;
    while (q < line_end && is_blank(*q)) ++q;
    if (q == line_end || *q == '#') {
      p = line_end + 1;
      continue;
    }
    const bool statement = q + 1 < line_end && is_blank(q[1]);
    if (statement && *q == 'v') {
      double xyz[3];
      q += 2;
      for (double& value : xyz) {
        while (q < line_end && is_blank(*q)) ++q;
        if (q == line_end || *q == '+') return false;
        const auto result = std::from_chars(q, line_end, value);
        if (result.ec != std::errc() || (result.ptr < line_end && !is_blank(*result.ptr))) return false;
        q = result.ptr;
      }
      data.soup.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (statement && *q == 'f') {
      corners.clear();
      q += 2;
      const long long current = static_cast<long long>(data.soup.positions.size());
      while (true) {
        while (q < line_end && is_blank(*q)) ++q;
        if (q == line_end) break;
        if (*q == '+') return false;
        long long index = 0;
        const auto result = std::from_chars(q, line_end, index);
        if (result.ec != std::errc()) return false;
        q = result.ptr;
        if (q < line_end && *q == '/') {
          while (q < line_end && !is_blank(*q)) ++q;  // texture and normal indices: not used
        } else if (q < line_end && !is_blank(*q)) {
          return false;
        }
        if (index < 0) index = current + index + 1;
        if (index < 1 || index > total_vertices) return false;
        corners.push_back(static_cast<int>(index - 1));
      }
      add_polygon(data, corners);
    } else {
      // Statements read_obj ignores; anything else goes to the checked reader.
      const char* word_end = q;
      while (word_end < line_end && !is_blank(*word_end)) ++word_end;
      if (!is_ignored_statement(std::string_view(q, static_cast<std::size_t>(word_end - q)))) return false;
    }
    p = line_end + 1;
  }
  return true;
}

}  // namespace

MeshFileData read_obj(const std::filesystem::path& path) {
  const std::string name = path.string();
  const FileBytes file(path);
  const std::string_view text = file.view();
  MeshFileData data;
  data.format = "obj";

  // A first pass counts vertices so that positive indices can be checked as
  // they are read (and faces, to reserve their array once).
  long long total_vertices = 0, total_faces = 0;
  {
    LineCursor cursor(text, text_start(text));
    std::string_view line;
    while (cursor.next(line)) {
      std::size_t i = 0;
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i + 1 < line.size() && (line[i + 1] == ' ' || line[i + 1] == '\t')) {
        total_vertices += line[i] == 'v';
        total_faces += line[i] == 'f';
      }
    }
  }
  data.soup.positions.reserve(static_cast<std::size_t>(total_vertices));
  data.soup.triangles.reserve(static_cast<std::size_t>(total_faces));
  if (read_obj_fast(text, data, total_vertices)) {
    check_finite_vertices(data, name);
    return data;
  }
  data.soup.positions.clear();
  data.soup.triangles.clear();
  data.polygons_in = data.polygons_triangulated = data.faces_too_small = 0;

  LineCursor cursor(text, text_start(text));
  std::string_view line;
  std::vector<std::string_view> tokens;
  std::vector<int> corners;
  bool any_statement = false;
  while (cursor.next(line)) {
    split_blanks(line, tokens);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    // "line N", made only for an error.
    const auto element = [&cursor] { return line_element(cursor.line_number()); };
    const std::string_view keyword = tokens[0];
    if (keyword == "v") {
      if (tokens.size() < 4) throw Error("a vertex needs three coordinates", name, element());
      data.soup.positions.emplace_back(parse_double(tokens[1], name, element), parse_double(tokens[2], name, element),
                                       parse_double(tokens[3], name, element));
      any_statement = true;
    } else if (keyword == "f") {
      corners.clear();
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        const std::string_view token = tokens[k];
        const std::string_view index_text = token.substr(0, token.find('/'));
        long long index = parse_integer(index_text, name, element);
        const long long current = static_cast<long long>(data.soup.positions.size());
        if (index < 0) index = current + index + 1;  // relative to the vertices read so far
        if (index < 1 || index > total_vertices)
          throw Error("face refers to vertex " + std::string(index_text) + ", but the file has " +
                          std::to_string(total_vertices) + " vertices",
                      name, element());
        corners.push_back(static_cast<int>(index - 1));
      }
      add_polygon(data, corners);
      any_statement = true;
    } else if (is_ignored_statement(keyword)) {
      any_statement = true;
    } else if (!any_statement && keyword.find('\0') != std::string_view::npos) {
      throw Error("not an OBJ text file (binary data)", name, element());
    } else {
      throw Error("unknown OBJ statement '" + printable(keyword) + "'", name, element());
    }
  }
  check_finite_vertices(data, name);
  return data;
}

}  // namespace gmnf::detail
