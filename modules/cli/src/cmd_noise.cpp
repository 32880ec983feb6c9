// gmnf noise INPUT OUTPUT: add seeded Gaussian or impulsive noise to a mesh.
#include <cstdio>
#include <iostream>
#include <map>

#include "command.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/io/atomic_file.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/noise/noise.hpp"

namespace gmnf::cli {
namespace {

struct NoiseOptions {
  std::string input, output;
  NoiseParams params;
  bool ascii = false;
};

const RegisterCommand registration(40, "noise", [](CLI::App& app) {
  auto o = std::make_shared<NoiseOptions>();
  CLI::App* sub = app.add_subcommand("noise", "Add seeded Gaussian or impulsive noise to a mesh (reproducible)");
  sub->add_option("INPUT", o->input, "mesh to displace (.obj .ply .off .stl)")->required();
  sub->add_option("OUTPUT", o->output, "noisy mesh to write (same vertex and face order)")->required();
  const std::map<std::string, NoiseKind> kinds{{"gaussian", NoiseKind::Gaussian}, {"impulsive", NoiseKind::Impulsive}};
  const std::map<std::string, NoiseDirection> directions{{"normal", NoiseDirection::Normal},
                                                         {"random", NoiseDirection::Random}};
  sub->add_option("--kind", o->params.kind, "gaussian (every vertex) or impulsive (a fraction)")
      ->transform(CLI::CheckedTransformer(kinds, CLI::ignore_case))
      ->default_str("gaussian");
  sub->add_option("--level", o->params.level, "sigma in units of the mean edge length (sigma_E)")
      ->default_val(o->params.level);
  sub->add_option("--fraction", o->params.fraction, "impulsive: share of the vertices that move, in [0, 1]")
      ->default_val(o->params.fraction);
  sub->add_option("--direction", o->params.direction, "normal (area-weighted vertex normal) or random (unit vector)")
      ->transform(CLI::CheckedTransformer(directions, CLI::ignore_case))
      ->default_str("normal");
  sub->add_option("--seed", o->params.seed, "64-bit seed; the same seed gives the same file")->default_val(0);
  sub->add_option("--spread", o->params.spread,
                  "average each offset with its edge neighbours' this many times, same RMS: noise a few edges wide")
      ->default_val(0)
      ->check(CLI::Range(0, 100000));
  sub->add_flag("--ascii", o->ascii, "text encoding for PLY");
  sub->callback([o] {
    MeshFileData data = read_oriented_mesh_file(o->input);
    register_input(o->input);
    NoiseReport report;
    try {
      report = add_noise(data.soup, o->params);
    } catch (const Error& e) {
      throw Error(e.reason(), o->input, e.element());
    }
    WriteOptions write;
    write.binary = !o->ascii;
    write_mesh(data.soup, o->output, write);
    std::printf("%s: moved %zu of %zu vertices, sigma %.6g (level %.6g x mean edge length %.6g), max offset %.6g\n",
                o->output.c_str(), report.vertices_moved, data.soup.positions.size(), report.sigma, o->params.level,
                report.mean_edge_length, report.max_displacement);
  });
});

}  // namespace
}  // namespace gmnf::cli
