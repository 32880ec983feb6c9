// Wavefront OBJ: "v x y z", "f a b c ..." with a, a/t, a//n, a/t/n and
// negative (relative) indices. Other statements are ignored.
#include "detail/text.hpp"

namespace gmnf::detail {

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
    } else if (keyword == "vn" || keyword == "vt" || keyword == "vp" || keyword == "g" || keyword == "o" ||
               keyword == "s" || keyword == "usemtl" || keyword == "mtllib" || keyword == "l" || keyword == "p") {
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
