// Reads a mesh shipped in the installed share/gmnf, adds nothing, runs two
// iterations of the guided filter and prints what it did.
#include <iostream>

#include "gmnf/core/error.hpp"
#include "gmnf/filter/guided_filter.hpp"
#include "gmnf/io/mesh_io.hpp"

int main(int argc, char** argv) {
  const std::string input = argc > 1 ? argv[1] : GMNF_INSTALLED_DATA "/samples/block.ply";
  try {
    gmnf::MeshReadResult mesh = gmnf::read_mesh(input);
    gmnf::GuidedFilterParams params;
    params.normal_iterations = 2;
    const gmnf::FilterReport report = gmnf::guided_filter(mesh.mesh, params);
    std::cout << "consumer: faces " << report.faces << ", iterations " << report.normal_iterations_run << "\n";
  } catch (const gmnf::Error& e) {
    std::cerr << "consumer: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
