// Object File Format: "OFF" (or COFF, NOFF, CNOFF), "nv nf ne", vertex lines,
// then face lines "n i1 ... in [color]". '#' starts a comment.
#include "detail/text.hpp"

namespace gmnf::detail {

MeshFileData read_off(const std::filesystem::path& path) {
  const std::string name = path.string();
  const FileBytes file(path);
  const std::string_view text = file.view();
  MeshFileData data;
  data.format = "off";

  LineCursor cursor(text, text_start(text));
  std::string_view line;
  std::vector<std::string_view> tokens;
  // Next line with content, comments stripped.
  auto next_tokens = [&]() -> bool {
    while (cursor.next(line)) {
      const std::size_t hash = line.find('#');
      if (hash != std::string_view::npos) line = line.substr(0, hash);
      split_blanks(line, tokens);
      if (!tokens.empty()) return true;
    }
    return false;
  };

  if (!next_tokens()) throw Error("no OFF header", name, "line 1");
  const std::string_view magic = tokens[0];
  if (magic.size() < 3 || magic.substr(magic.size() - 3) != "OFF")
    throw Error("not an OFF file (first line must be OFF)", name, "line " + std::to_string(cursor.line_number()));
  // The counts may follow the keyword on the same line.
  tokens.erase(tokens.begin());
  if (tokens.empty() && !next_tokens()) throw Error("missing vertex and face counts", name, "header");
  std::string element = line_element(cursor.line_number());
  if (tokens.size() < 2) throw Error("expected 'vertices faces [edges]'", name, element);
  const long long vertex_count = parse_integer(tokens[0], name, element);
  const long long face_count = parse_integer(tokens[1], name, element);
  if (vertex_count < 0 || face_count < 0) throw Error("negative count", name, element);
  // Each vertex takes at least 6 bytes ("0 0 0\n"), each face at least 8: no allocation beyond the file.
  if (vertex_count > static_cast<long long>(text.size() / 6) || face_count > static_cast<long long>(text.size() / 8))
    throw Error("header claims " + std::to_string(vertex_count) + " vertices and " + std::to_string(face_count) +
                    " faces, more than the file can hold",
                name, element);
  data.soup.positions.reserve(static_cast<std::size_t>(vertex_count));

  for (long long v = 0; v < vertex_count; ++v) {
    if (!next_tokens())
      throw Error("file ends after " + std::to_string(v) + " of " + std::to_string(vertex_count) + " vertices", name,
                  "vertex " + std::to_string(v));
    element = line_element(cursor.line_number());
    if (tokens.size() < 3) throw Error("a vertex needs three coordinates", name, element);
    data.soup.positions.emplace_back(parse_double(tokens[0], name, element), parse_double(tokens[1], name, element),
                                     parse_double(tokens[2], name, element));
  }
  std::vector<int> corners;
  for (long long f = 0; f < face_count; ++f) {
    if (!next_tokens())
      throw Error("file ends after " + std::to_string(f) + " of " + std::to_string(face_count) + " faces", name,
                  "face " + std::to_string(f));
    element = line_element(cursor.line_number());
    const long long n = parse_integer(tokens[0], name, element);
    if (n < 0 || static_cast<std::size_t>(n) + 1 > tokens.size())
      throw Error("face declares " + std::to_string(n) + " vertices but lists " + std::to_string(tokens.size() - 1),
                  name, element);
    corners.clear();
    for (long long k = 1; k <= n; ++k) {
      const long long index = parse_integer(tokens[static_cast<std::size_t>(k)], name, element);
      if (index < 0 || index >= vertex_count)
        throw Error("vertex index " + std::to_string(index) + " out of range [0, " + std::to_string(vertex_count) + ")",
                    name, element);
      corners.push_back(static_cast<int>(index));
    }
    add_polygon(data, corners);
  }
  check_finite_vertices(data, name);
  return data;
}

}  // namespace gmnf::detail
