// The gmnf executable: `gmnf info` on good and bad files.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "gmnf/core/geometry.hpp"
#include "gmnf/filter/auto_parameters.hpp"
#include "gmnf/filter/guided_filter.hpp"
#include "gmnf/generate/shapes.hpp"
#include "gmnf/io/cloud_io.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace gmnf;
namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

/// Lines of `text` that are not empty.
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

nlohmann::json info_json(const fs::path& file) {
  std::string output;
  const int status = test::run_command(test::gmnf_binary() + " info --json " + quoted(file), &output);
  INFO(output);
  REQUIRE(status == 0);
  return nlohmann::json::parse(output);
}

}  // namespace

TEST_CASE("gmnf --version and --help succeed", "[cli]") {
  std::string output;
  CHECK(test::run_command(test::gmnf_binary() + " --version", &output) == 0);
  CHECK_THAT(output, Catch::Contains("gmnf"));
  CHECK(test::run_command(test::gmnf_binary() + " --help", &output) == 0);
  CHECK_THAT(output, Catch::Contains("info"));
}

TEST_CASE("gmnf info on a bad file exits non-zero with one line naming the file and the reason", "[cli]") {
  test::TempDir dir;
  std::ofstream(dir / "empty.ply").close();
  {
    std::mt19937 random(2024);
    std::ofstream out(dir / "random.ply", std::ios::binary);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>(random() & 0xff));
  }
  struct Case {
    std::string file;
    std::string reason;
  };
  for (const Case& c : {Case{"missing.ply", "no such file"}, Case{"empty.ply", "empty file"},
                        Case{"random.ply", "not a PLY file"}}) {
    SECTION(c.file) {
      std::string output;
      const int status = test::run_command(test::gmnf_binary() + " info " + quoted(dir / c.file), &output);
      INFO(output);
      CHECK(status != 0);
      CHECK(status < 128);  // an exit code, not a signal
      const std::vector<std::string> lines = lines_of(output);
      REQUIRE(lines.size() == 1);
      CHECK_THAT(lines[0], Catch::Contains((dir / c.file).string()));
      CHECK_THAT(lines[0], Catch::Contains(c.reason));
    }
  }
}

TEST_CASE("gmnf info reports the counts of a mesh it read", "[cli]") {
  test::TempDir dir;
  TriangleSoup soup = test::grid(4);
  soup.positions.emplace_back(9, 9, 9);  // an isolated vertex
  write_mesh(soup, dir / "g.obj");
  const nlohmann::json j = info_json(dir / "g.obj");
  CHECK(j["kind"] == "mesh");
  CHECK(j["vertices"] == 26);
  CHECK(j["faces"] == 32);
  CHECK(j["isolated_vertices"] == 1);
  CHECK(j["boundary_edges"] == 16);
  CHECK(j["components"] == 1);
  CHECK(j["faces_refused"] == 0);
}

TEST_CASE("gmnf info reports refused faces", "[cli]") {
  test::TempDir dir;
  {
    std::ofstream out(dir / "fin.obj");
    out << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
  }
  const nlohmann::json j = info_json(dir / "fin.obj");
  CHECK(j["faces"] == 2);
  CHECK(j["faces_in_file"] == 3);
  CHECK(j["faces_refused"] == 1);
}

TEST_CASE("gmnf info on the Bunny reports its vertex and face counts", "[cli][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  const nlohmann::json j = info_json(test::shared_data() / "meshes" / "Bunny0.2" / "Original.obj");
  CHECK(j["vertices"] == 34834);
  CHECK(j["faces"] == 69451);
  CHECK(j["faces_refused"] == 0);
}

TEST_CASE("gmnf info on the organized table scan reports points, non-finite points and the grid", "[cli][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  const fs::path path = test::shared_data() / "scans" / "table_scene_mug_stereo_textured.pcd";
  // Count non-finite points here, directly on the coordinates read.
  const PointCloud cloud = read_cloud(path);
  std::size_t non_finite = 0;
  for (const Vec3& p : cloud.points)
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) ++non_finite;
  REQUIRE(non_finite > 0);

  const nlohmann::json j = info_json(path);
  CHECK(j["kind"] == "cloud");
  CHECK(j["points"] == 307200);
  CHECK(j["non_finite_points"] == non_finite);
  CHECK(j["organized"] == true);
  CHECK(j["width"] == 640);
  CHECK(j["height"] == 480);

  std::string text;
  REQUIRE(test::run_command(test::gmnf_binary() + " info " + quoted(path), &text) == 0);
  CHECK_THAT(text, Catch::Contains("640x480"));
  CHECK_THAT(text, Catch::Contains(std::to_string(non_finite)));
}

namespace {

bool command_exists(const std::string& name) {
  return test::run_command(test::gmnf_binary() + " " + name + " --help") == 0;
}

/// Writes `soup` as OBJ text directly (write_mesh refuses non-finite data).
void write_obj_text(const fs::path& path, const TriangleSoup& soup) {
  std::ofstream out(path);
  for (const Vec3& p : soup.positions) out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
  for (const Triangle& t : soup.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << "\n";
}

}  // namespace

TEST_CASE("every command refuses a bad input with one line per problem and writes nothing", "[cli][robustness]") {
  test::TempDir dir;
  TriangleSoup bad = test::grid(3);
  bad.positions[5].z() = std::numeric_limits<double>::quiet_NaN();
  write_obj_text(dir / "nan.obj", bad);
  write_mesh(test::grid(3), dir / "good.obj");
  {
    std::ofstream(dir / "junk.pcd") << "VERSION 0.7\nFIELDS x y z\nDATA ascii\n";
    std::ofstream(dir / "tab.yaml") << "pipeline:\n\t- type: readers.mesh\n";
  }
  struct Case {
    std::string command;
    std::string arguments;
    std::string names;  // what the output must mention
    std::size_t lines;  // one per problem; `run` adds a summary line
  };
  const std::vector<Case> cases = {
      {"denoise", "nan.obj out.ply", "vertex 5", 1},
      {"noise", "nan.obj out.ply", "vertex 5", 1},
      {"evaluate", "nan.obj --truth good.obj", "vertex 5", 1},
      {"evaluate", "good.obj --truth nan.obj", "vertex 5", 1},
      {"triangulate", "junk.pcd out.ply", "junk.pcd", 1},
      {"run", "tab.yaml", "tab", 3},  // the tab and the missing filename, then "2 problems; nothing was run"
  };
  for (const Case& c : cases) {
    if (!command_exists(c.command)) continue;  // commands land with their issues
    INFO("gmnf " << c.command << " " << c.arguments);
    std::string output;
    const int status =
        test::run_command("cd '" + dir.path().string() + "' && " + test::gmnf_binary() + " " + c.command + " " +
                              c.arguments,
                          &output);
    INFO(output);
    CHECK(status != 0);
    CHECK(status < 128);
    CHECK(lines_of(output).size() == c.lines);
    CHECK_THAT(output, Catch::Contains(c.names));
    CHECK_FALSE(fs::exists(dir / "out.ply"));
  }
}

TEST_CASE("commands never replace their input file", "[cli][robustness]") {
  test::TempDir dir;
  write_mesh(test::grid(3), dir / "in.ply");
  const auto size = fs::file_size(dir / "in.ply");
  for (const std::string command : {"denoise", "noise"}) {
    if (!command_exists(command)) continue;
    INFO(command);
    std::string output;
    const int status = test::run_command(test::gmnf_binary() + " " + command + " '" + (dir / "in.ply").string() +
                                             "' '" + (dir / "in.ply").string() + "'",
                                         &output);
    INFO(output);
    CHECK(status != 0);
    CHECK(status < 128);
    CHECK_THAT(output, Catch::Contains("input file"));
    CHECK(fs::file_size(dir / "in.ply") == size);
  }
}

TEST_CASE("denoise and noise on degenerate meshes write finite meshes or fail cleanly", "[cli][robustness]") {
  test::TempDir dir;
  TriangleSoup single;
  single.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  single.triangles = {{0, 1, 2}};
  write_mesh(single, dir / "single.obj");
  TriangleSoup flat = test::grid(2);
  for (Vec3& p : flat.positions) p.y() = 0;  // every face has zero area
  write_mesh(flat, dir / "flat.obj");
  TriangleSoup huge = test::grid(3, 1e30);
  write_mesh(huge, dir / "huge.obj");
  for (const std::string command : {"denoise", "noise"}) {
    if (!command_exists(command)) continue;
    for (const std::string input : {"single.obj", "flat.obj", "huge.obj"}) {
      INFO(command << " " << input);
      const fs::path out = dir / ("out_" + command + "_" + input);
      std::string output;
      const int status = test::run_command(
          test::gmnf_binary() + " " + command + " '" + (dir / input).string() + "' '" + out.string() + "'", &output);
      INFO(output);
      CHECK(status < 128);  // never a crash
      if (status == 0) {
        REQUIRE(fs::exists(out));
        for (const Vec3& p : read_mesh_file(out).soup.positions) CHECK(p.allFinite());
      } else {
        CHECK_FALSE(fs::exists(out));
      }
    }
  }
}

TEST_CASE("every flag of gmnf denoise reaches the guided filter: the output equals the direct C++ call", "[cli]") {
  // Each flag with a non-default value; the mesh written is read back and
  // compared with guided_filter called with the same value set by hand. The
  // file may round coordinates (1e-6 of the unit cube allowed), far below what
  // a dropped or swapped flag changes (the second CHECK).
  test::TempDir dir;
  TriangleSoup noisy = test::cube(4);
  test::jitter(noisy, 0.02, 5);
  write_mesh(noisy, dir / "in.obj");
  const TriangleSoup input = read_mesh_file(dir / "in.obj").soup;  // as the CLI reads it
  auto max_difference = [](const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double d = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
    return d;
  };
  const GuidedFilterParams defaults;
  std::vector<Vec3> at_defaults = input.positions;
  guided_filter(at_defaults, input.triangles, defaults);
  struct Flag {
    const char* text;
    std::function<void(GuidedFilterParams&)> set;
  };
  const Flag flags[] = {
      {"--normal-iterations 4", [](GuidedFilterParams& p) { p.normal_iterations = 4; }},
      {"--vertex-iterations 3", [](GuidedFilterParams& p) { p.vertex_iterations = 3; }},
      {"--sigma-r 0.6", [](GuidedFilterParams& p) { p.sigma_r = 0.6; }},
      {"--sigma-s 1.7", [](GuidedFilterParams& p) { p.sigma_s_scale = 1.7; }},
      {"--radius 1.3", [](GuidedFilterParams& p) { p.radius_scale = 1.3; }},
      {"--neighborhood topological", [](GuidedFilterParams& p) { p.neighborhood = Neighborhood::Topological; }},
      {"--guidance self", [](GuidedFilterParams& p) { p.guidance = Guidance::Self; }},
      {"--guidance none", [](GuidedFilterParams& p) { p.guidance = Guidance::None; }},
      {"--fix-boundary --radius 1.5",
       [](GuidedFilterParams& p) {  // the cube has no boundary: with a radius change
         p.fix_boundary = true;
         p.radius_scale = 1.5;
       }},
      {"--method bilateral-normal", [](GuidedFilterParams& p) { p.guidance = Guidance::Self; }},
      {"--stop-when-converged --stop-change 0.8", [](GuidedFilterParams& p) { p.stop_change_deg = 0.8; }},
  };
  for (const Flag& flag : flags) {
    INFO(flag.text);
    const fs::path out = dir / "out.ply";
    fs::remove(out);
    std::string output;
    REQUIRE(test::run_command(test::gmnf_binary() + " denoise --quiet " + quoted(dir / "in.obj") + " " + quoted(out) +
                                  " " + flag.text,
                              &output) == 0);
    const TriangleSoup written = read_mesh_file(out).soup;
    GuidedFilterParams p;
    flag.set(p);
    std::vector<Vec3> expected = input.positions;
    guided_filter(expected, input.triangles, p);
    REQUIRE(written.positions.size() == expected.size());
    CHECK(max_difference(written.positions, expected) < 1e-6);
    CHECK(max_difference(written.positions, at_defaults) > 1e-4);  // the flag changed the result
  }
}

TEST_CASE("gmnf denoise: --scheme, --smoothness and --vertex-update reach the filter and its JSON report", "[cli]") {
  test::TempDir dir;
  TriangleSoup noisy = test::cube(5);
  test::jitter(noisy, 0.02, 3);
  write_mesh(noisy, dir / "noisy.obj");
  const std::string base =
      test::gmnf_binary() + " denoise " + quoted(dir / "noisy.obj") + " " + quoted(dir / "out.ply");
  auto report = [&](const std::string& options) {
    std::string output;
    const int status = test::run_command(base + " --json --threads 1 " + options + " 2>/dev/null", &output);
    INFO(options << "\n" << output);
    REQUIRE(status == 0);
    return nlohmann::json::parse(output);
  };
  const nlohmann::json plain = report("");
  CHECK(plain["scheme"] == "local");
  CHECK(plain["normal_iterations"] == 20);
  CHECK(plain["vertex_update"] == "paper");
  CHECK(plain["faces_folded_by_update"].is_number_unsigned());
  const nlohmann::json global = report("--scheme global --smoothness 0.05 --vertex-update flip-safe");
  CHECK(global["scheme"] == "global");
  CHECK(global["normal_iterations"] == 1);  // the global scheme's default
  CHECK(global["smoothness"] == 0.05);
  CHECK(global["solver"] == "cg");
  CHECK(global["solver_iterations"].get<int>() > 0);
  CHECK(global["vertex_update"] == "flip-safe");
  CHECK(global["faces_folded_by_update"] == 0);
  CHECK(report("--scheme global --normal-iterations 3 --solver cholesky")["normal_iterations"] == 3);

  std::string output;
  CHECK(test::run_command(base + " --scheme global --smoothness 0", &output) != 0);
  CHECK(output.find("smoothness") != std::string::npos);
  CHECK(test::run_command(base + " --vertex-update safe", &output) != 0);
  CHECK(output.find("--vertex-update") != std::string::npos);
  CHECK(test::run_command(base + " --method sun07 --scheme global", &output) != 0);
  CHECK(output.find("--scheme is an option of the guided filter") != std::string::npos);
}

TEST_CASE("gmnf denoise --auto: the chooser's parameters, its measurements and the count run in --json", "[cli]") {
  test::TempDir dir;
  TriangleSoup noisy = make_shape(Shape::Fandisk, 3000);
  test::jitter(noisy, 0.3 * mean_edge_length(noisy.positions, noisy.triangles), 9);
  write_mesh(noisy, dir / "in.ply");
  std::string output;
  REQUIRE(test::run_command(test::gmnf_binary() + " denoise --auto --json " + quoted(dir / "in.ply") + " " +
                                quoted(dir / "out.ply"),
                            &output) == 0);
  const nlohmann::json j = nlohmann::json::parse(output.substr(output.find('{')));
  REQUIRE(j.contains("auto"));
  CHECK(j["auto"]["noise_estimate"].get<double>() > 0.0);
  CHECK(j["auto"]["noise_rms"].get<double>() > 0.0);
  CHECK(j["auto"]["method"] == "recorrupted");
  REQUIRE_FALSE(j["auto"]["probes"].empty());
  CHECK(j["auto"]["probes"][0]["sigma_r"] == 0.2);
  CHECK(j["auto"]["probes"][0]["scores"].size() >= j["auto"]["probes"][0]["best_iterations"].get<std::size_t>());
  CHECK(j["auto"]["probe_faces"] == noisy.triangles.size());  // below the sample's size
  CHECK(j["auto"]["choose_seconds"].get<double>() > 0.0);
  // The count the report gives is the one run: the most (75) when the narrow
  // kernel won among several or its probe was still falling, else the best
  // probe's; no whiteness test either way.
  CHECK(j["vertex_update"] == "no-turnover");
  CHECK_FALSE(j["auto"]["count_by_whiteness"].get<bool>());
  const nlohmann::json* chosen = nullptr;
  for (const nlohmann::json& probe : j["auto"]["probes"])
    if (probe["sigma_r"] == j["sigma_r"]) chosen = &probe;
  REQUIRE(chosen != nullptr);
  const bool narrow_won = j["sigma_r"] == 0.2 && j["auto"]["probes"].size() > 1;
  const int count =
      narrow_won || (*chosen)["still_falling"].get<bool>() ? 75 : (*chosen)["best_iterations"].get<int>();
  CHECK(j["auto"]["normal_iterations"] == count);
  CHECK(j["normal_iterations_run"] == count);
  CHECK(j["residual_correlation"].empty());
  // The same as the C++ call.
  const TriangleSoup input = read_mesh_file(dir / "in.ply").soup;
  std::vector<Vec3> expected = input.positions;
  guided_filter(expected, input.triangles, choose_parameters(input.positions, input.triangles).params);
  const TriangleSoup written = read_mesh_file(dir / "out.ply").soup;
  double worst = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) worst = std::max(worst, (written.positions[i] - expected[i]).norm());
  CHECK(worst < 1e-9);
  // Options given with --auto override its choice.
  REQUIRE(test::run_command(test::gmnf_binary() + " denoise --auto --json --normal-iterations 3 --sigma-r 0.5 " +
                                quoted(dir / "in.ply") + " " + quoted(dir / "out2.ply"),
                            &output) == 0);
  const nlohmann::json k = nlohmann::json::parse(output.substr(output.find('{')));
  CHECK(k["sigma_r"] == 0.5);
  CHECK(k["normal_iterations_run"].get<int>() <= 3);
  // ... and the auto report says which were given rather than chosen.
  CHECK(k["auto"]["sigma_r"] == 0.5);
  CHECK(k["auto"]["given"] == nlohmann::json::array({"--normal-iterations", "--sigma-r"}));
  // The cheaper method: no probes.
  REQUIRE(test::run_command(test::gmnf_binary() + " denoise --auto --auto-method whiteness --json " +
                                quoted(dir / "in.ply") + " " + quoted(dir / "out3.ply"),
                            &output) == 0);
  const nlohmann::json w = nlohmann::json::parse(output.substr(output.find('{')));
  CHECK(w["auto"]["method"] == "whiteness");
  CHECK(w["auto"]["probes"].empty());
  CHECK(w["auto"]["count_by_whiteness"] == true);
  CHECK(k["auto"]["reason"].get<std::string>().find(
            "given on the command line: --normal-iterations (the most the count may be) --sigma-r (the only sigma_r "
            "probed)") != std::string::npos);
  REQUIRE(k["auto"]["probes"].size() == 1);  // the given sigma_r alone
  CHECK(k["auto"]["probes"][0]["sigma_r"] == 0.5);
  CHECK(k["auto"]["count_by_whiteness"] == false);
  CHECK(k["auto"]["probes"][0]["scores"].size() <= 3);
}
