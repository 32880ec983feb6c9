#pragma once
#include <filesystem>
#include <string>

#include "gmnf/io/mesh_io.hpp"

namespace gmnf {

/// A mesh read from a file as plain arrays, and what happened to its faces.
struct MeshSoupReadResult {
  TriangleSoup soup;  ///< as to_soup(read_mesh(path).mesh)
  FaceInsertionReport faces;
  std::string format;  ///< as MeshFileData::format
};

/// read_mesh without the halfedge mesh: the same soup, report, errors and
/// input registration, but a clean oriented manifold (the usual case) is
/// checked in O(faces) and never converted to OpenMesh (make_clean_soup).
/// For code that works on flat arrays (the filters), faster and smaller.
MeshSoupReadResult read_mesh_soup(const std::filesystem::path& path);

}  // namespace gmnf
