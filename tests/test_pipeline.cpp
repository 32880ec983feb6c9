#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gmnf/core/geometry.hpp"
#include "gmnf/filter/denoise.hpp"
#include "gmnf/filter/auto_parameters.hpp"
#include "gmnf/filter/guided_filter.hpp"
#include "gmnf/generate/scan.hpp"
#include "gmnf/generate/shapes.hpp"
#include "gmnf/io/cloud_io.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/noise/noise.hpp"
#include "gmnf/pipeline/pipeline.hpp"
#include "gmnf/triangulate/normals.hpp"
#include "gmnf/triangulate/triangulate.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace gmnf;

namespace {

/// Changes the current folder for the scope (pipelines resolve paths against it).
class CurrentDir {
 public:
  explicit CurrentDir(const fs::path& dir) : previous_(fs::current_path()) { fs::current_path(dir); }
  ~CurrentDir() { fs::current_path(previous_); }

 private:
  fs::path previous_;
};

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A registry of small stages that need no algorithm module.
const StageRegistry& test_registry() {
  static StageRegistry registry = [] {
    StageRegistry r = StageRegistry::global();  // readers.*, writers.* and whatever is linked
    StageSpec grid;
    grid.type = "test.grid";
    grid.description = "a plane grid";
    grid.options = {int_option("cells", 4, 1, 100, "cells per side"),
                    double_option("spacing", 1.0, 0.0, 10.0, "cell size", true),
                    choice_option("mode", "plain", {"plain", "fancy"}, "a choice"),
                    bool_option("flag", false, "a flag")};
    grid.produces = kMesh;
    grid.run = [](StageContext& ctx) {
      Artifact a;
      a.mesh = std::make_shared<const Mesh>(
          make_mesh(test::grid(static_cast<int>(ctx.integer("cells")), ctx.number("spacing"))));
      ctx.parameter("cells_used", ctx.integer("cells"));
      ctx.parameter("consumers", ctx.consumers());
      return a;
    };
    r.add(grid);
    StageSpec measure;
    measure.type = "test.measure";
    measure.description = "metrics of a mesh";
    measure.options = {double_option("scale", 1.0, 0.0, 100.0, "multiplies the face count")};
    measure.inputs = {{"mesh", kMesh}};
    measure.produces = kMetrics | kMesh;
    measure.run = [](StageContext& ctx) {
      Artifact a;
      a.mesh = ctx.input(0).mesh;
      a.metrics = std::make_shared<const nlohmann::json>(nlohmann::json{
          {"faces", ctx.input_mesh().n_faces()}, {"scaled", ctx.number("scale") * ctx.input_mesh().n_faces()}});
      return a;
    };
    r.add(measure);
    StageSpec pair;
    pair.type = "test.pair";
    pair.description = "takes two meshes";
    pair.inputs = {{"result", kMesh}, {"truth", kMesh}};
    pair.produces = kMesh;
    pair.run = [](StageContext& ctx) { return ctx.input(0); };
    r.add(pair);
    StageSpec fail;
    fail.type = "test.fail";
    fail.description = "always throws";
    fail.inputs = {{"mesh", kMesh}};
    fail.produces = kMesh;
    fail.run = [](StageContext&) -> Artifact { throw Error("deliberate failure"); };
    r.add(fail);
    return r;
  }();
  return registry;
}

PipelineOptions test_options() {
  PipelineOptions o;
  o.registry = &test_registry();
  o.use_environment = false;
  return o;
}

std::vector<Diagnostic> problems_of(const std::string& yaml, PipelineOptions options = test_options()) {
  return Pipeline::from_string(yaml, options, "t.yaml").validate();
}

/// The only diagnostic must be at `line` and mention `text`.
void require_one(const std::vector<Diagnostic>& problems, int line, const std::string& text) {
  INFO([&] {
    std::string all;
    for (const auto& d : problems) all += d.to_string() + "\n";
    return all;
  }());
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].file == "t.yaml");
  CHECK(problems[0].line == line);
  CHECK(problems[0].to_string().find(text) != std::string::npos);
  CHECK(problems[0].to_string().find("t.yaml:" + std::to_string(line) + ":") == 0);
}

}  // namespace

TEST_CASE("edit distance and suggestions", "[pipeline]") {
  CHECK(edit_distance("kitten", "sitting") == 3);
  CHECK(edit_distance("", "abc") == 3);
  CHECK(nearest_name("sigma_rr", {"sigma_r", "sigma_s", "radius"}) == "sigma_r");
  CHECK(nearest_name("filters.guidd", {"filters.guided", "filters.noise"}) == "filters.guided");
  CHECK(nearest_name("guided", {"filters.guided", "filters.noise"}) == "filters.guided");
  CHECK(nearest_name("zzzzzz", {"filters.guided", "filters.noise"}).empty());
}

TEST_CASE("catalogue: built-in readers and writers declare documented options", "[pipeline]") {
  const StageRegistry& r = StageRegistry::global();
  for (const char* type : {"readers.mesh", "readers.cloud", "writers.mesh", "writers.cloud", "writers.report"})
    REQUIRE(r.find(type) != nullptr);
  for (const auto& [name, spec] : r.all()) {
    INFO(name);
    CHECK(!spec.description.empty());
    CHECK(spec.run);
    for (const OptionSpec& o : spec.options) {
      INFO(o.name);
      CHECK(!o.help.empty());
      if (o.default_value && (o.type == OptionType::Int || o.type == OptionType::Double)) {
        const double v = std::holds_alternative<long long>(*o.default_value)
                             ? static_cast<double>(std::get<long long>(*o.default_value))
                             : std::get<double>(*o.default_value);
        CHECK(v >= o.min);  // every default is inside its declared range
        CHECK(v <= o.max);
      }
    }
  }
}

TEST_CASE("plan: implicit chaining, tags, defaults and their sources", "[pipeline]") {
  const Pipeline p = Pipeline::from_string(R"(
pipeline:
  - type: test.grid
    tag: truth
    cells: 3
  - type: test.measure
  - type: test.pair
    inputs: [truth, truth]
)",
                                           test_options(), "t.yaml");
  REQUIRE(p.validate().empty());
  const Plan plan = p.plan();
  REQUIRE(plan.stages.size() == 3);
  CHECK(plan.stages[1].inputs == std::vector<std::size_t>{0});
  CHECK(plan.stages[2].inputs == std::vector<std::size_t>{0, 0});
  const std::string text = plan.describe();
  CHECK(text.find("cells   = 3   (pipeline)") != std::string::npos);
  CHECK(text.find("spacing = 1   (default)") != std::string::npos);
  CHECK(text.find("scale = 1   (default)") != std::string::npos);
  const RunResult r = p.run();
  CHECK(r.report["metrics"]["test.measure#2"]["faces"] == 18);  // 3 x 3 cells, two triangles each
  CHECK(r.report["stages"][0]["parameters"]["cells_used"] == 3);
  CHECK(r.report["versions"]["gmnf"] == GMNF_VERSION);
}

TEST_CASE("inputs may name later stages, and several endpoints are allowed", "[pipeline]") {
  const Pipeline p = Pipeline::from_string(R"(
pipeline:
  - type: test.measure
    inputs: [later]
  - type: test.grid
    tag: later
  - type: test.measure
    inputs: later
)",
                                           test_options(), "t.yaml");
  REQUIRE(p.validate().empty());
  const Plan plan = p.plan();
  CHECK(plan.stages[0].type == "test.grid");  // execution order follows the inputs
  CHECK(p.run().report["metrics"].size() == 2);
}

TEST_CASE("a stage learns which later stages take its output, through writers that pass it on", "[pipeline]") {
  test::TempDir dir;
  CurrentDir cd(dir.path());
  const Pipeline p = Pipeline::from_string(R"(
pipeline:
  - type: test.grid
    tag: first
  - type: writers.mesh
    filename: first.ply
  - type: test.measure
  - type: test.grid
    tag: second
  - type: test.pair
    inputs: [first, second]
)",
                                           test_options(), "t.yaml");
  REQUIRE(p.validate().empty());
  const RunResult r = p.run();
  using Types = std::vector<std::string>;
  CHECK(r.report["stages"][0]["parameters"]["consumers"].get<Types>() ==
        Types{"writers.mesh", "test.measure", "test.pair"});
  CHECK(r.report["stages"][3]["parameters"]["consumers"].get<Types>() == Types{"test.pair"});
  CHECK(StageContext().consumers().empty());
}

// --- every class of validation error names the right line --------------------

TEST_CASE("validation: YAML syntax error", "[pipeline]") {
  require_one(problems_of("pipeline:\n  - type: test.grid\n    cells: [1, 2\n"), 4, "syntax");
}

TEST_CASE("validation: tabs in indentation", "[pipeline]") {
  const auto problems = problems_of("pipeline:\n  - type: test.grid\n\tcells: 2\n");
  REQUIRE(!problems.empty());
  CHECK(problems[0].line == 3);
  CHECK(problems[0].column == 1);
  CHECK(problems[0].message.find("tab") != std::string::npos);
}

TEST_CASE("validation: duplicate key", "[pipeline]") {
  require_one(problems_of("pipeline:\n  - type: test.grid\n    cells: 2\n    cells: 3\n"), 4,
              "duplicate key 'cells' (first at line 3)");
}

TEST_CASE("validation: unknown stage type with a suggestion", "[pipeline]") {
  const auto problems = problems_of("pipeline:\n  - type: test.gird\n");
  require_one(problems, 2, "did you mean 'test.grid'?");
  CHECK(problems[0].column == 11);
  CHECK(problems[0].stage == "stage 1 (test.gird)");
}

TEST_CASE("validation: unknown option with a suggestion", "[pipeline]") {
  const auto problems = problems_of("pipeline:\n  - type: test.grid\n    spacng: 2\n");
  require_one(problems, 3, "did you mean 'spacing'?");
  CHECK(problems[0].option == "spacng");
  CHECK(problems[0].column == 5);
}

TEST_CASE("validation: wrong type", "[pipeline]") {
  require_one(problems_of("pipeline:\n  - type: test.grid\n    cells: 2.5\n"), 3, "expected an integer, got '2.5'");
  require_one(problems_of("pipeline:\n  - type: test.grid\n    flag: maybe\n"), 3, "expected true or false");
  require_one(problems_of("pipeline:\n  - type: test.grid\n    mode: fanzy\n"), 3, "did you mean 'fancy'?");
  require_one(problems_of("pipeline:\n  - type: test.grid\n    cells: [1, 2]\n"), 3, "single value");
}

TEST_CASE("validation: out of range", "[pipeline]") {
  require_one(problems_of("pipeline:\n  - type: test.grid\n    cells: 0\n"), 3, "0 is not [1, 100]");
  require_one(problems_of("pipeline:\n  - type: test.grid\n\n    spacing: 0\n"), 4, "0 is not (0, 10]");
}

TEST_CASE("validation: missing input tag, with a suggestion", "[pipeline]") {
  require_one(problems_of("pipeline:\n  - type: test.grid\n    tag: truth\n  - type: test.pair\n    inputs: [truth, "
                          "turth]\n"),
              5, "no stage has the tag 'turth'; did you mean 'truth'?");
}

TEST_CASE("validation: a stage needing two inputs gets none", "[pipeline]") {
  require_one(problems_of("pipeline:\n  - type: test.grid\n  - type: test.pair\n"), 3, "needs 2 inputs");
}

TEST_CASE("validation: cycle", "[pipeline]") {
  const auto problems = problems_of(
      "pipeline:\n  - type: test.measure\n    tag: a\n    inputs: b\n  - type: test.measure\n    tag: b\n"
      "    inputs: a\n");
  require_one(problems, 4, "cycle between stages (each takes the output of the next): 'a' <- 'b' <- 'a'");
}

TEST_CASE("validation: wrong artifact kind", "[pipeline]") {
  require_one(problems_of("pipeline:\n  - type: test.grid\n  - type: writers.cloud\n    filename: x.xyz\n  - type: "
                          "writers.report\n    filename: x.csv\n"),
              5, "must be a metrics");
}

TEST_CASE("validation: missing input file and missing required option", "[pipeline]") {
  require_one(problems_of("pipeline:\n  - type: readers.mesh\n    filename: /nonexistent/x.ply\n"), 3,
              "input file not found: '/nonexistent/x.ply'");
  require_one(problems_of("pipeline:\n  - type: readers.mesh\n"), 2, "option 'filename' is required");
}

TEST_CASE("validation: unset ${NAME}", "[pipeline]") {
  require_one(problems_of("pipeline:\n  - type: test.grid\n    cells: ${CELLS}\n"), 3, "${CELLS} is not set");
}

TEST_CASE("validation: include not found", "[pipeline]") {
  require_one(problems_of("include: no_such_preset_anywhere\npipeline:\n  - type: test.grid\n"), 1,
              "include file not found");
}

TEST_CASE("validation: unknown top-level key", "[pipeline]") {
  require_one(problems_of("pipline:\n  - type: test.grid\npipeline:\n  - type: test.grid\n"), 1,
              "did you mean 'pipeline'?");
}

TEST_CASE("validation collects every error, not just the first", "[pipeline]") {
  const auto problems = problems_of(
      "pipeline:\n  - type: test.grid\n    cells: 500\n    spacng: 1\n  - type: test.nope\n  - type: test.pair\n"
      "    inputs: [x, y]\n");
  REQUIRE(problems.size() == 5);  // range, unknown option, unknown type, two missing tags
  CHECK(problems[0].line == 3);
  CHECK(problems[1].line == 4);
  CHECK(problems[2].line == 5);
  CHECK(problems[3].line == 7);
  CHECK(problems[4].line == 7);
  CHECK_THROWS_AS(Pipeline::from_string("pipeline:\n  - type: test.nope\n", test_options()).run(), ValidationError);
}

// --- overrides and ${NAME} ---------------------------------------------------

TEST_CASE("overrides with --set: by type for every stage, by tag for one, and the tag wins", "[pipeline]") {
  const std::string yaml =
      "pipeline:\n  - type: test.grid\n    tag: a\n    cells: 2\n  - type: test.grid\n    tag: b\n    cells: 2\n";
  PipelineOptions o = test_options();
  o.overrides = {{"a.cells", "5"}, {"test.grid.cells", "3"}};
  const Plan plan = Pipeline::from_string(yaml, o, "t.yaml").plan();
  auto cells = [](const PlannedStage& s) {
    for (const auto& opt : s.options)
      if (opt.name == "cells") return std::make_pair(std::get<long long>(opt.value), opt.source);
    return std::make_pair(-1LL, std::string());
  };
  CHECK(cells(plan.stages[0]) == std::make_pair(5LL, std::string("--set")));
  CHECK(cells(plan.stages[1]) == std::make_pair(3LL, std::string("--set")));

  o.overrides = {{"c.cells", "5"}};
  const auto problems = Pipeline::from_string(yaml, o, "t.yaml").validate();
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].to_string().find("no stage has the tag or type 'c'") != std::string::npos);
  o.overrides = {{"a.cels", "5"}};
  CHECK(Pipeline::from_string(yaml, o, "t.yaml").validate()[0].to_string().find("did you mean 'cells'") !=
        std::string::npos);
  o.overrides = {{"a.cells", "1000"}};
  CHECK(Pipeline::from_string(yaml, o, "t.yaml").validate()[0].to_string().find("out of range") !=
        std::string::npos);
}

TEST_CASE("${NAME}: --set NAME=value, then the environment, then the inline default", "[pipeline]") {
  const std::string yaml = "pipeline:\n  - type: test.grid\n    cells: ${GMNF_TEST_CELLS:-7}\n";
  auto cells = [&](const PipelineOptions& o) {
    return std::get<long long>(Pipeline::from_string(yaml, o, "t.yaml").plan().stages[0].options[0].value);
  };
  PipelineOptions o = test_options();
  o.use_environment = true;
  ::unsetenv("GMNF_TEST_CELLS");
  CHECK(cells(o) == 7);
  ::setenv("GMNF_TEST_CELLS", "8", 1);
  CHECK(cells(o) == 8);
  o.variables["GMNF_TEST_CELLS"] = "9";
  CHECK(cells(o) == 9);
  o.variables.clear();
  o.use_environment = false;
  CHECK(cells(o) == 7);
  ::unsetenv("GMNF_TEST_CELLS");
}

// --- includes ------------------------------------------------------------------

TEST_CASE("include: presets by name from config/, pipeline keys win, cycles are errors", "[pipeline]") {
  test::TempDir dir;
  fs::create_directories(dir / "config");
  fs::create_directories(dir / "pipelines");
  write_text(dir / "config/small.yaml", "test.grid:\n  cells: 2\n  spacing: 0.5\n");
  write_text(dir / "pipelines/p.yaml", "include: small\npipeline:\n  - type: test.grid\n    cells: 3\n");
  const Plan plan = Pipeline::from_file(dir / "pipelines/p.yaml", test_options()).plan();
  std::map<std::string, std::pair<std::string, std::string>> got;
  for (const auto& o : plan.stages[0].options) got[o.name] = {format_option_value(o.value), o.source};
  CHECK(got["cells"].first == "3");
  CHECK(got["cells"].second == "pipeline");
  CHECK(got["spacing"].first == "0.5");
  CHECK(got["spacing"].second.find("preset") == 0);

  // A bad option in a preset is reported at its line in the preset file.
  write_text(dir / "config/bad.yaml", "# comment\ntest.grid:\n  spacng: 2\n");
  write_text(dir / "pipelines/q.yaml", "include: bad\npipeline:\n  - type: test.grid\n");
  auto problems = Pipeline::from_file(dir / "pipelines/q.yaml", test_options()).validate();
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].line == 3);
  CHECK(problems[0].file.find("bad.yaml") != std::string::npos);
  CHECK(problems[0].message.find("did you mean 'spacing'") != std::string::npos);

  write_text(dir / "config/a.yaml", "include: b\n");
  write_text(dir / "config/b.yaml", "include: a\n");
  write_text(dir / "pipelines/r.yaml", "include: a\npipeline:\n  - type: test.grid\n");
  problems = Pipeline::from_file(dir / "pipelines/r.yaml", test_options()).validate();
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].message.find("include cycle") != std::string::npos);
  CHECK(problems[0].line == 1);
}

// --- sweeps ----------------------------------------------------------------------

TEST_CASE("sweep: one run per combination, one CSV and one Markdown table", "[pipeline]") {
  test::TempDir dir;
  CurrentDir cd(dir.path());
  const std::string yaml = R"(
sweep:
  table: results
  test.grid.cells: [1, 2]
  m.scale: [1, 10, 100]
pipeline:
  - type: test.grid
  - type: test.measure
    tag: m
  - type: writers.mesh
    inputs: m
    filename: out.ply
)";
  const Pipeline p = Pipeline::from_string(yaml, test_options(), "sweep.yaml");
  REQUIRE(p.combinations() == 6);
  REQUIRE(p.validate().empty());
  const RunResult r = p.run();
  const std::string csv = read_text("results.csv");
  CHECK(csv.substr(0, csv.find('\n')) == "run,test.grid.cells,m.scale,faces,scaled");
  CHECK(csv.find("\n6,2,100,8,800\n") != std::string::npos);  // 2 x 2 cells: 8 faces
  CHECK(csv.find("\n1,1,1,2,2\n") != std::string::npos);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 7);
  CHECK(read_text("results.md").find("| run | test.grid.cells | m.scale | faces | scaled |") == 0);
  for (int k = 1; k <= 6; ++k) CHECK(fs::exists("out_sweep" + std::to_string(k) + ".ply"));
  CHECK(!fs::exists("out.ply"));
  CHECK(r.report["sweep"]["runs"].size() == 6);
  // A second run finds the tables and outputs and refuses to replace them.
  const auto problems = p.validate();
  CHECK(problems.size() == 8);  // six meshes, two tables
  CHECK_THROWS_AS(p.run(), ValidationError);

  // A bad sweep value is reported at its line.
  const auto bad = problems_of("sweep:\n  test.grid.cells: [1, 1000]\npipeline:\n  - type: test.grid\n");
  require_one(bad, 2, "1000 is not [1, 100]");
}

// --- outputs -----------------------------------------------------------------------

TEST_CASE("no-overwrite rule: existing outputs only with overwrite, inputs never", "[pipeline]") {
  test::TempDir dir;
  CurrentDir cd(dir.path());
  write_mesh(test::tetrahedron(), "in.ply");
  write_text("out.ply", "old");
  const std::string yaml = "pipeline:\n  - type: readers.mesh\n    filename: in.ply\n  - type: writers.mesh\n"
                           "    filename: out.ply\n";
  require_one(problems_of(yaml), 5, "output file exists: 'out.ply'");
  CHECK(read_text("out.ply") == "old");

  PipelineOptions o = test_options();
  o.overwrite = true;
  Pipeline::from_string(yaml, o, "t.yaml").run();
  CHECK(read_mesh_file("out.ply").soup.triangles.size() == 4);  // read_mesh would register it as an input

  write_text("out.ply", "old");
  Pipeline::from_string(yaml + "    overwrite: true\n", test_options(), "t.yaml").run();
  CHECK(read_mesh_file("out.ply").soup.triangles.size() == 4);  // read_mesh would register it as an input

  const std::string over_input =
      "pipeline:\n  - type: readers.mesh\n    filename: in.ply\n  - type: writers.mesh\n    filename: ./in.ply\n";
  require_one(problems_of(over_input, o), 5, "is an input of this pipeline and is never overwritten");
  require_one(problems_of("pipeline:\n  - type: test.grid\n  - type: writers.mesh\n    filename: nodir/x.ply\n"), 4,
              "output folder does not exist");
}

TEST_CASE("a failing stage names itself and leaves no partial output", "[pipeline]") {
  test::TempDir dir;
  CurrentDir cd(dir.path());
  const Pipeline p = Pipeline::from_string(
      "pipeline:\n  - type: test.grid\n  - type: test.fail\n  - type: writers.mesh\n    filename: out.ply\n",
      test_options(), "f.yaml");
  REQUIRE(p.validate().empty());
  try {
    p.run();
    FAIL("no exception");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "f.yaml: stage 2 (test.fail): deliberate failure");
  }
  CHECK(fs::is_empty(dir.path()));
}

TEST_CASE("writers.report: one row per metrics input", "[pipeline]") {
  test::TempDir dir;
  CurrentDir cd(dir.path());
  Pipeline::from_string(R"(
pipeline:
  - type: test.grid
    tag: g
  - type: test.measure
    tag: one
  - type: test.measure
    tag: two
    inputs: g
    scale: 3
  - type: writers.report
    inputs: [one, two]
    filename: table.csv
)",
                        test_options(), "t.yaml")
      .run();
  CHECK(read_text("table.csv") == "stage,faces,scaled\none,32,32\ntwo,32,96\n");
}

TEST_CASE("filters.normals: readers.cloud -> filters.normals -> writers.cloud writes oriented normals",
          "[pipeline]") {
  test::TempDir dir;
  CurrentDir cd(dir.path());
  PointCloud plane;
  for (int j = 0; j < 15; ++j)
    for (int i = 0; i < 15; ++i) plane.points.emplace_back(0.01 * i + 0.002 * ((i * 7 + j * 3) % 5), 0.01 * j, 0.0);
  plane.width = static_cast<std::uint32_t>(plane.points.size());
  plane.has_viewpoint = true;
  plane.viewpoint.origin = Vec3(0.07, 0.07, -1.0);
  write_cloud(plane, "plane_in.pcd");
  const std::string yaml = R"(
pipeline:
  - type: readers.cloud
    filename: plane_in.pcd
  - type: filters.normals
    normal_k: 12
    orientation: auto
  - type: writers.cloud
    filename: plane_normals.ply
)";
  const Pipeline p = Pipeline::from_string(yaml, test_options(), "t.yaml");
  const auto problems = p.validate();
  for (const auto& d : problems) INFO(d.to_string());
  REQUIRE(problems.empty());
  p.run();
  const PointCloud written = read_cloud("plane_normals.ply");
  REQUIRE(written.size() == plane.size());
  REQUIRE(written.normals.size() == plane.size());
  for (const Vec3& n : written.normals) REQUIRE(n.z() < -0.999);  // unit, towards the viewpoint below
  require_one(problems_of("pipeline:\n  - type: readers.cloud\n    filename: plane_in.pcd\n"
                          "  - type: filters.normals\n    orientation: outward\n"),
              5, "orientation");

  // A cloud on one line: no point gets a normal, and the stage says so (the
  // next one used to report an empty cloud).
  PointCloud line;
  for (int i = 0; i < 50; ++i) line.points.emplace_back(0.01 * i, 0.0, 0.0);
  line.width = static_cast<std::uint32_t>(line.points.size());
  write_cloud(line, "line.xyz");
  const Pipeline on_line = Pipeline::from_string(
      "pipeline:\n  - type: readers.cloud\n    filename: line.xyz\n  - type: filters.normals\n"
      "  - type: writers.cloud\n    filename: line_normals.ply\n",
      test_options(), "line.yaml");
  CHECK_THROWS_WITH(on_line.run(), Catch::Contains("stage 2 (filters.normals)") &&
                                       Catch::Contains("none of the 50 finite points got a normal"));
  CHECK_FALSE(fs::exists("line_normals.ply"));
}

// --- the shipped pipelines ------------------------------------------------------------

namespace {
std::vector<fs::path> shipped_pipelines() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(fs::path(GMNF_SOURCE_DIR) / "pipelines"))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

void require_valid(const fs::path& file, const fs::path& out) {
  PipelineOptions o;
  o.variables["OUT"] = out.string();
  const auto problems = Pipeline::from_file(fs::relative(file), o).validate();
  INFO(file.string());
  for (const auto& d : problems) INFO(d.to_string());
  std::string all;
  for (const auto& d : problems) all += d.to_string() + "\n";
  INFO(all);
  CHECK(problems.empty());
}
}  // namespace

TEST_CASE("every shipped pipeline validates", "[pipeline]") {
  test::TempDir out;
  CurrentDir cd(GMNF_SOURCE_DIR);
  const auto files = shipped_pipelines();
  for (const char* name : {"demo.yaml", "scan_denoise.yaml", "synthetic_eval.yaml", "reference_eval.yaml"})
    CHECK(std::find(files.begin(), files.end(), fs::path(GMNF_SOURCE_DIR) / "pipelines" / name) != files.end());
  // The two that read ../shared/data validate in the [shared] case below.
  for (const fs::path& file : files)
    if (file.filename() != "reference_eval.yaml" && file.filename() != "scan_benchmark.yaml")
      require_valid(file, out.path());
}

TEST_CASE("reference_eval.yaml and scan_benchmark.yaml validate against ../shared/data", "[pipeline][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  test::TempDir out;
  CurrentDir cd(GMNF_SOURCE_DIR);
  require_valid(fs::path(GMNF_SOURCE_DIR) / "pipelines/reference_eval.yaml", out.path());
  require_valid(fs::path(GMNF_SOURCE_DIR) / "pipelines/scan_benchmark.yaml", out.path());
}

TEST_CASE("demo.yaml runs end to end into a temporary folder", "[pipeline]") {
  test::TempDir out;
  CurrentDir cd(GMNF_SOURCE_DIR);
  PipelineOptions o;
  o.variables["OUT"] = out.path().string();
  const RunResult r = Pipeline::from_file("pipelines/demo.yaml", o).run();
  REQUIRE(!r.files_written.empty());
  for (const fs::path& f : r.files_written) {
    INFO(f.string());
    CHECK(fs::file_size(f) > 0);
    CHECK(f.parent_path() == out.path());
  }
  CHECK(!r.report["stages"].empty());
  for (const auto& s : r.report["stages"]) CHECK(s["seconds"].get<double>() >= 0);
  // The filter's derived parameters are in the report, and the filter helps.
  bool found_filter = false;
  for (const auto& s : r.report["stages"])
    if (s["type"] == "filters.guided") {
      found_filter = true;
      CHECK(s["parameters"]["radius"].get<double>() > 0);
      CHECK(s["parameters"]["sigma_s_first"].get<double>() > 0);
    }
  CHECK(found_filter);
  const auto& metrics = r.report["metrics"];
  REQUIRE(metrics.contains("noisy_error"));
  REQUIRE(metrics.contains("denoised_error"));
  // Measured 9.924 deg (10.261 before holes of up to 100 edges, not 30, were closed: the truth
  // and the scan have fewer holes; 11.537 before the fold angle followed the noise: the noise-free scan's
  // truth loses its folds at sharp edges below 90 degrees too; 11.077 before greedy projection
  // trusted the normal signs: 3 triangles fewer in the truth renumber the vertices, so the seeded
  // noise differs; 11.371 with ear-clip hole filling, 11.691 before folds were removed and holes
  // closed in the truth), the same with 1 and 2 threads; 1 % leaves room for round-off only.
  CHECK(metrics["denoised_error"]["mean_angle_deg"].get<double>() == Approx(9.924).epsilon(0.01));
  const nlohmann::json table = nlohmann::json::parse(read_text(out / "demo_metrics.json"));
  REQUIRE(table.size() == 2);
  CHECK(table[1]["stage"] == "denoised_error");
}

// --- the command line ---------------------------------------------------------------------

TEST_CASE("gmnf run and gmnf stages: exit codes, --validate, the catalogue", "[pipeline][cli]") {
  test::TempDir dir;
  const std::string gmnf = test::gmnf_binary();
  const fs::path bad = dir / "bad.yaml";
  write_text(bad, "pipeline:\n  - type: readers.mesh\n    filenam: x.ply\n");
  std::string output;
  CHECK(test::run_command(gmnf + " run " + bad.string(), &output) == 3);
  CHECK(output.find(bad.string() + ":3:5: stage 1 (readers.mesh): unknown option 'filenam'") != std::string::npos);
  CHECK(output.find("did you mean 'filename'?") != std::string::npos);

  write_mesh(test::tetrahedron(), dir / "in.ply");
  const fs::path good = dir / "good.yaml";
  write_text(good, "pipeline:\n  - type: readers.mesh\n    filename: ${IN}\n  - type: writers.mesh\n"
                   "    filename: ${OUT_FILE}\n");
  const std::string sets = " --set IN=" + (dir / "in.ply").string() + " --set OUT_FILE=" + (dir / "out.obj").string();
  CHECK(test::run_command(gmnf + " run --validate " + good.string() + sets, &output) == 0);
  CHECK(output.find("= true   (default)") != std::string::npos);
  CHECK(!fs::exists(dir / "out.obj"));
  CHECK(test::run_command(gmnf + " run --quiet " + good.string() + sets + " --report " + (dir / "r.json").string(),
                          &output) == 0);
  CHECK(fs::exists(dir / "out.obj"));
  const nlohmann::json report = nlohmann::json::parse(read_text(dir / "r.json"));
  CHECK(report["inputs"][0]["bytes"] == fs::file_size(dir / "in.ply"));
  CHECK(report["files_written"][0] == (dir / "out.obj").string());
  // Again: the output and the report exist now.
  CHECK(test::run_command(gmnf + " run --quiet " + good.string() + sets + " --report " + (dir / "r.json").string(),
                          &output) == 3);
  CHECK(output.find("output file exists") != std::string::npos);
  CHECK(output.find("report file exists") != std::string::npos);
  CHECK(test::run_command(gmnf + " run --quiet --overwrite " + good.string() + sets, &output) == 0);

  CHECK(test::run_command(gmnf + " stages", &output) == 0);
  for (const auto& [name, spec] : StageRegistry::global().all()) CHECK(output.find(name) != std::string::npos);
  CHECK(test::run_command(gmnf + " stages writers.mesh", &output) == 0);
  CHECK(output.find("overwrite") != std::string::npos);
  CHECK(test::run_command(gmnf + " stages writers.mesch", &output) == 2);
  CHECK(output.find("did you mean 'writers.mesh'?") != std::string::npos);
}

// --- every option of every stage reaches its algorithm -----------------------------

namespace {

/// Exact text of numbers (hex floats), so that equal digests mean equal results.
std::string digest(const std::vector<Vec3>& points) {
  std::string text;
  char buffer[64];
  for (const Vec3& p : points)
    for (int k = 0; k < 3; ++k) {
      std::snprintf(buffer, sizeof buffer, "%a ", p[k]);
      text += buffer;
    }
  return text;
}

/// Positions and triangles.
std::string digest(const TriangleSoup& s) {
  std::string text = "mesh " + digest(s.positions) + " faces";
  for (const Triangle& t : s.triangles)
    text += " " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]);
  return text;
}

std::string digest(const Artifact& a) {
  std::string text;
  if (a.mesh) text += digest(to_soup(*a.mesh));
  if (a.cloud) text += " cloud " + digest(a.cloud->points) + " normals " + digest(a.cloud->normals);
  if (a.metrics) text += " metrics " + a.metrics->dump();
  if (a.vertex_colors)
    for (const Color& c : *a.vertex_colors)
      text += std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + " ";
  return text;
}

/// An HTML report without its timings (<span class="time...">...</span>), which differ from run to run.
std::string without_times(std::string text) {
  for (std::size_t at = text.find("<span class=\"time"); at != std::string::npos;
       at = text.find("<span class=\"time", at)) {
    const std::size_t end = text.find("</span>", at);
    if (end == std::string::npos) break;
    text.erase(at, end + 7 - at);
  }
  return text;
}

/// The inputs every stage under test reads: a noisy open box (the cube
/// without its top, 160 faces, so that fix_boundary matters), its clean
/// truth, and a noisy scan of a fandisk with a viewpoint.
TriangleSoup options_truth() {
  TriangleSoup s = test::cube(4);
  std::vector<Triangle> kept;
  for (const Triangle& t : s.triangles)
    if (s.positions[t[0]].z() < 1.0 || s.positions[t[1]].z() < 1.0 || s.positions[t[2]].z() < 1.0) kept.push_back(t);
  s.triangles = kept;
  return s;
}
TriangleSoup options_noisy() {
  TriangleSoup s = options_truth();
  test::jitter(s, 0.02, 77);
  return s;
}
PointCloud options_cloud() {
  ScanParams p;
  p.points = 1500;
  p.kind = ScanKind::Viewpoint;
  p.noise = 0.001;
  p.seed = 3;
  return simulate_scan(make_shape(Shape::Fandisk, 2000), p);
}

const StageRegistry& options_registry() {
  static StageRegistry registry = [] {
    StageRegistry r = StageRegistry::global();
    auto mesh_stage = [](std::string type, TriangleSoup (*make)()) {
      StageSpec s;
      s.type = std::move(type);
      s.description = "a fixed mesh";
      s.produces = kMesh;
      s.run = [make](StageContext&) {
        Artifact a;
        a.mesh = std::make_shared<const Mesh>(make_mesh(make()));
        return a;
      };
      return s;
    };
    r.add(mesh_stage("test.noisy", &options_noisy));
    r.add(mesh_stage("test.truth", &options_truth));
    StageSpec cloud;
    cloud.type = "test.cloud";
    cloud.description = "a fixed point cloud";
    cloud.produces = kCloud;
    cloud.run = [](StageContext&) {
      Artifact a;
      a.cloud = std::make_shared<const PointCloud>(options_cloud());
      return a;
    };
    r.add(cloud);
    return r;
  }();
  return registry;
}

/// The resolved options of a stage: its defaults with `name` set to `value`
/// (YAML text), as the direct C++ calls below read them.
StageContext options_with(const StageSpec& spec, const std::string& name, const std::string& value) {
  std::map<std::string, OptionValue> options;
  for (const OptionSpec& o : spec.options)
    if (o.default_value) options[o.name] = *o.default_value;
  if (!name.empty()) {
    const OptionSpec& o = *spec.find_option(name);
    if (o.type == OptionType::Bool)
      options[name] = value == "true";
    else if (o.type == OptionType::Int)
      options[name] = std::stoll(value);
    else if (o.type == OptionType::Double)
      options[name] = std::stod(value);
    else
      options[name] = value;
  }
  return StageContext(options);
}

NormalOrientation orientation_of(const std::string& name) {
  return name == "viewpoint"   ? NormalOrientation::Viewpoint
         : name == "propagate" ? NormalOrientation::Propagate
                               : NormalOrientation::Auto;
}

using DirectCall = std::function<std::string(const StageContext&)>;

/// The library call each stage stands for, with its parameter struct filled
/// from the options by hand (not by the stage's own code).
std::map<std::string, DirectCall> direct_calls() {
  std::map<std::string, DirectCall> calls;
  calls["filters.guided"] = [](const StageContext& o) {
    GuidedFilterParams p;
    p.normal_iterations = static_cast<int>(o.integer("normal_iterations"));
    p.vertex_iterations = static_cast<int>(o.integer("vertex_iterations"));
    p.sigma_r = o.number("sigma_r");
    p.sigma_s_scale = o.number("sigma_s");
    p.radius_scale = o.number("radius");
    p.neighborhood = parse_neighborhood(o.text("neighborhood"));
    p.guidance = parse_guidance(o.text("guidance"));
    p.fix_boundary = o.flag("fix_boundary");
    p.limit_boundary_drift = o.flag("limit_boundary_drift");
    p.threads = static_cast<int>(o.integer("threads"));
    p.scheme = o.text("scheme") == "global" ? Scheme::Global : Scheme::Local;
    p.smoothness = o.number("smoothness");
    p.solver = o.text("solver") == "cholesky" ? GlobalSolver::Cholesky : GlobalSolver::ConjugateGradient;
    p.vertex_update = parse_vertex_update(o.text("vertex_update"));
    if (o.flag("stop_when_converged")) p.stop_change_deg = o.number("stop_change");
    const long long k = o.integer("normal_iterations");  // -1: 20 for the local scheme, 1 for the global one
    p.normal_iterations = k >= 0 ? static_cast<int>(k) : p.scheme == Scheme::Global ? 1 : 20;
    TriangleSoup s = to_soup(make_mesh(options_noisy()));
    if (o.flag("auto")) {  // the chooser's choice, an explicit iteration count as its bound
      AutoRules rules;
      rules.method = o.text("auto_method") == "whiteness" ? AutoMethod::Whiteness : AutoMethod::Recorrupted;  // by hand
      if (k >= 0) rules.max_normal_iterations = static_cast<int>(k);
      rules.probe_faces = static_cast<std::size_t>(o.integer("auto_probe_faces"));
      p = choose_parameters(s.positions, s.triangles, p, rules).params;
    }
    guided_filter(s.positions, s.triangles, p);
    return digest(s);
  };
  calls["filters.noise"] = [](const StageContext& o) {
    NoiseParams p;
    p.kind = o.text("kind") == "impulsive" ? NoiseKind::Impulsive : NoiseKind::Gaussian;
    p.level = o.number("level");
    p.fraction = o.number("fraction");
    p.direction = o.text("direction") == "random" ? NoiseDirection::Random : NoiseDirection::Normal;
    p.seed = static_cast<std::uint64_t>(o.integer("seed"));
    p.spread = static_cast<int>(o.integer("spread"));
    TriangleSoup s = to_soup(make_mesh(options_noisy()));
    add_noise(s, p);
    return digest(to_soup(make_mesh(s)));
  };
  calls["readers.generate"] = [](const StageContext& o) {
    const TriangleSoup s = make_shape(shape_from_name(o.text("shape")), static_cast<std::size_t>(o.integer("faces")));
    return digest(s);
  };
  calls["filters.scan"] = [](const StageContext& o) {
    ScanParams p;
    p.points = static_cast<std::size_t>(o.integer("points"));
    p.kind = o.text("kind") == "viewpoint" ? ScanKind::Viewpoint : ScanKind::Uniform;
    p.noise = o.number("noise");
    p.normals = o.flag("normals");
    p.seed = static_cast<std::uint64_t>(o.integer("seed"));
    const PointCloud c = simulate_scan(to_soup(make_mesh(options_noisy())), p);
    return " cloud " + digest(c.points) + " normals " + digest(c.normals);
  };
  calls["filters.triangulate"] = [](const StageContext& o) {
    TriangulateParams p;
    p.voxel_size = o.number("voxel_size");
    p.normal_k = static_cast<int>(o.integer("normal_k"));
    p.normal_radius = o.number("normal_radius");
    p.use_cloud_normals = o.flag("use_cloud_normals");
    p.orientation = orientation_of(o.text("orientation"));
    p.search_radius = o.number("search_radius");
    p.mu = o.number("mu");
    p.max_nearest_neighbors = static_cast<int>(o.integer("max_nearest_neighbors"));
    p.max_surface_angle = o.number("max_surface_angle");
    p.min_angle = o.number("min_angle");
    p.max_angle = o.number("max_angle");
    p.fold_angle = o.number("fold_angle");
    p.fold_angle_min = o.number("fold_angle_min");
    p.point_fold_angle = o.number("point_fold_angle");
    p.max_hole_edges = static_cast<std::size_t>(o.integer("max_hole_edges"));
    p.min_component_faces = static_cast<std::size_t>(o.integer("min_component_faces"));
    p.threads = static_cast<int>(o.integer("threads"));
    const TriangulateResult r = triangulate(options_cloud(), p);
    return digest(to_soup(r.mesh));
  };
  calls["filters.normals"] = [](const StageContext& o) {
    NormalParams p;
    p.normal_k = static_cast<int>(o.integer("normal_k"));
    p.normal_radius = o.number("normal_radius");
    p.orientation = orientation_of(o.text("orientation"));
    p.threads = static_cast<int>(o.integer("threads"));
    PointCloud c = options_cloud();
    estimate_normals(c, p);
    PointCloud kept = c;
    if (o.flag("drop_without_normal")) {  // finite points without a normal go
      kept.points.clear();
      kept.normals.clear();
      for (std::size_t i = 0; i < c.size(); ++i)
        if (!c.points[i].allFinite() || c.normals[i].allFinite()) {
          kept.points.push_back(c.points[i]);
          kept.normals.push_back(c.normals[i]);
        }
    }
    return " cloud " + digest(kept.points) + " normals " + digest(kept.normals);
  };
  // The comparison denoisers: the method registry's named-parameter call.
  for (const DenoiseMethod& m : denoise_methods()) {
    std::string type = "filters." + m.name;
    std::replace(type.begin(), type.end(), '-', '_');
    if (m.name == "guided" || m.name == "guided-auto") continue;  // filters.guided
    calls[type] = [name = m.name](const StageContext& o) {
      ParameterValues values;
      for (const auto& [key, value] : o.options()) values.emplace_back(key, format_option_value(value));
      TriangleSoup s = to_soup(make_mesh(options_noisy()));
      denoise_method(name).run(s.positions, s.triangles, values);
      return digest(s);
    };
  }
  return calls;
}

}  // namespace

TEST_CASE("every stage option reaches its algorithm: non-default values change the output as the direct call does",
          "[pipeline]") {
  // For every registered stage and every option that is not a file name: a
  // non-default value (every other choice, the flipped flag, a number nearby)
  // runs through a pipeline. The output must differ from the defaults' (so a
  // dropped option shows) and, where the stage stands for one library call,
  // equal that call with its parameter struct set by hand (so swapped options
  // show, e.g. sigma_r passed as sigma_s). A new stage or option needs no new
  // code here unless its generic value is invalid or changes nothing.
  const std::map<std::string, std::string> values = {
      // numbers whose generic neighbour (default x 1.25, or + 1) is invalid or does nothing here
      {"filters.guided.normal_iterations", "3"},
      {"filters.guided.stop_change", "1.5"},
      {"filters.noise.fraction", "0.5"},  // read only with kind impulsive: see `together`
      {"filters.scan.points", "300"},
      {"readers.generate.faces", "300"},
      {"filters.evaluate.color_max", "2.5"},
      {"filters.triangulate.voxel_size", "0.02"},
      {"filters.triangulate.normal_radius", "0.08"},
      {"filters.triangulate.search_radius", "0.08"},  // 0.05 leaves only components below min_component_faces: an error
      {"filters.triangulate.max_nearest_neighbors", "8"},
      {"filters.triangulate.max_surface_angle", "20"},
      {"filters.triangulate.min_angle", "25"},
      {"filters.triangulate.max_angle", "90"},
      {"filters.triangulate.min_component_faces", "40"},
      {"filters.triangulate.fold_angle", "30"},
      {"filters.triangulate.fold_angle_min", "20"},
      {"filters.triangulate.point_fold_angle", "30"},  // below the fold angle used on this cloud: more faces go
      {"filters.triangulate.max_hole_edges", "0"},
      {"filters.normals.normal_radius", "0.08"},
      {"filters.sun07.threshold", "0.9"},
      {"filters.bilateral_normal_global.lambda", "0.3"},
      {"filters.l0.alpha_decay", "0.9"},
      {"filters.l0.beta_max", "100"},
  };
  // Options read only together with another one.
  const std::map<std::string, std::string> together = {{"filters.noise.fraction", "kind: impulsive"},
                                                       {"filters.guided.smoothness", "scheme: global"},
                                                       {"filters.guided.solver", "scheme: global"},
                                                       {"filters.guided.stop_change", "stop_when_converged: true"},
                                                       {"filters.guided.auto_method", "auto: true"},
                                                       {"filters.bilateral_normal.smoothness", "scheme: global"},
                                                       {"filters.bilateral_normal.solver", "scheme: global"}};
  // Options (or "option=value") that cannot change the output here, and why.
  const std::map<std::string, std::string> no_effect = {
      {"threads", "the result is the same for every thread count (tested per algorithm)"},
      {"filters.guided.auto_probe_faces",
       "read only with auto, and this mesh is smaller than the smallest sample (2,500 faces; test_filter samples one)"},
      {"overwrite", "only decides whether an existing file may be replaced"},
      {"filters.guided.vertex_update=flip-safe",
       "no face folds on this mesh, where flip-safe equals the paper update exactly (test_filter builds one)"},
      {"filters.bilateral_normal.vertex_update=flip-safe",
       "no face folds on this mesh, where flip-safe equals the paper update exactly (test_filter builds one)"},
      {"filters.guided.vertex_update=no-turnover",
       "no face turns over on this mesh, where no-turnover equals the paper update exactly (test_filter builds one)"},
      {"filters.bilateral_normal.vertex_update=no-turnover",
       "no face turns over on this mesh, where no-turnover equals the paper update exactly (test_filter builds one)"},
      {"readers.cloud.drop_non_finite", "the scan has no non-finite points"},
      {"filters.normals.drop_without_normal", "every scan point gets a normal"},
      {"filters.triangulate.use_cloud_normals", "the scan carries no normals"},
      {"writers.mesh.colors", "the mesh carries no vertex colours"},
      {"filters.triangulate.orientation=viewpoint", "the scan has a viewpoint, which auto uses"},
      {"filters.normals.orientation=viewpoint", "the scan has a viewpoint, which auto uses"},
      {"filters.evaluate.correspondence=index", "automatic takes index for meshes with the same triangles"},
  };
  const std::map<std::string, DirectCall> calls = direct_calls();
  test::TempDir dir;
  CurrentDir cd(dir.path());
  write_mesh(options_noisy(), "in.ply");
  write_cloud(options_cloud(), "in.pcd");
  std::size_t compared = 0, direct = 0;
  for (const auto& [type, spec] : options_registry().all()) {
    if (type.rfind("test.", 0) == 0) continue;
    // The stage fed with its inputs and given its required file names.
    std::string head =
        "pipeline:\n  - type: test.noisy\n    tag: noisy\n  - type: test.truth\n    tag: truth\n"
        "  - type: test.cloud\n    tag: cloud\n";
    std::string inputs;
    if (type == "writers.report" || type == "writers.html") {  // writers.html: so that it has a histogram to draw
      head += "  - type: filters.evaluate\n    tag: metrics\n    inputs: [noisy, truth]\n";
      inputs = "metrics";
    } else if (spec.inputs.size() == 2) {
      inputs = "[noisy, truth]";
    } else if (spec.inputs.size() == 1) {
      inputs = spec.inputs[0].kinds & kMesh ? "noisy" : "cloud";
    }
    std::string stage = "  - type: " + type + "\n    tag: under_test\n";
    if (!inputs.empty()) stage += "    inputs: " + inputs + "\n";
    std::string output_file;
    for (const OptionSpec& o : spec.options) {
      if (o.type == OptionType::InputFile)
        stage += "    " + o.name + ": " + (type == "readers.cloud" ? "in.pcd" : "in.ply") + "\n";
      if (o.type == OptionType::OutputFile) {
        output_file = type == "writers.report" ? "out.json"
                      : type == "writers.cloud"  ? "out.pcd"
                      : type == "writers.html"   ? "out.html"
                                                 : "out.ply";
        stage += "    " + o.name + ": " + output_file + "\n    overwrite: true\n";
      }
    }
    auto run = [&](const std::string& extra) {
      const std::string yaml = head + stage + extra;
      const Pipeline p = Pipeline::from_string(
          yaml,
          [] {
            PipelineOptions o;
            o.registry = &options_registry();
            o.use_environment = false;
            return o;
          }(),
          "options.yaml");
      std::string problems;
      for (const Diagnostic& d : p.validate()) problems += d.to_string() + "\n";
      INFO(yaml << problems);
      REQUIRE(problems.empty());
      const RunResult r = p.run();
      std::string text = digest(r.artifacts.at("under_test"));
      if (!output_file.empty()) text += " file " + without_times(read_text(output_file));
      return text;
    };
    const std::string at_defaults = run("");
    for (const OptionSpec& o : spec.options) {
      if (o.type == OptionType::InputFile || o.type == OptionType::OutputFile || o.type == OptionType::String) continue;
      const std::string key = type + "." + o.name;
      if (no_effect.count(o.name) || no_effect.count(key)) continue;
      std::vector<std::string> tries;
      if (values.count(key)) {
        tries = {values.at(key)};
      } else if (o.type == OptionType::Bool) {
        tries = {std::get<bool>(*o.default_value) ? "false" : "true"};
      } else if (o.type == OptionType::Choice) {
        for (const std::string& c : o.choices)
          if (c != std::get<std::string>(*o.default_value)) tries.push_back(c);
      } else if (o.type == OptionType::Int) {
        tries = {std::to_string(std::get<long long>(*o.default_value) + 1)};
      } else {
        const double d = std::get<double>(*o.default_value);
        std::ostringstream text;
        // whole numbers + 1 (the comparison stages declare integer parameters as numbers)
        text << (d == 0.0 ? 0.5 : d == std::floor(d) ? d + 1.0 : 1.25 * d);
        tries = {text.str()};
      }
      for (const std::string& value : tries) {
        if (no_effect.count(key + "=" + value)) continue;
        const std::string extra = together.count(key) ? "    " + together.at(key) + "\n" : "";
        INFO(key << " = " << value);
        const std::string changed = run(extra + "    " + o.name + ": " + value + "\n");
        CHECK(changed != at_defaults);
        ++compared;
        if (calls.count(type)) {
          StageContext options = options_with(spec, o.name, value);
          if (!extra.empty()) {  // "name: value"
            const std::string other = together.at(key);
            const std::string other_name = other.substr(0, other.find(':'));
            std::map<std::string, OptionValue> all = options.options();
            const std::string other_value = other.substr(other.find(": ") + 2);
            if (spec.find_option(other_name)->type == OptionType::Bool) all[other_name] = other_value == "true";
            else all[other_name] = other_value;
            options = StageContext(all);
          }
          CHECK(changed == calls.at(type)(options));
          ++direct;
        }
      }
    }
  }
  INFO(compared << " option values, " << direct << " against the direct call");
  CHECK(compared > 60);
  CHECK(direct > 40);
}

TEST_CASE("filters.guided: scheme, smoothness, solver and vertex_update options reach the filter", "[pipeline]") {
  test::TempDir dir;
  CurrentDir cd(dir.path());
  const std::string head = "pipeline:\n  - type: test.grid\n    cells: 6\n  - type: filters.guided\n";
  const RunResult global =
      Pipeline::from_string(head + "    scheme: global\n    smoothness: 0.05\n    vertex_update: flip-safe\n",
                            test_options(), "t.yaml")
          .run();
  const nlohmann::json& g = global.report["stages"][1];
  INFO(g.dump(2));
  CHECK(g["parameters"]["normal_iterations_run"] == 1);  // -1: the global scheme's default
  CHECK(g["parameters"]["faces_folded_by_update"] == 0);
  CHECK(g["parameters"].contains("solver_iterations"));
  const RunResult local = Pipeline::from_string(head, test_options(), "t.yaml").run();
  CHECK(local.report["stages"][1]["parameters"]["normal_iterations_run"] == 20);
  CHECK_FALSE(local.report["stages"][1]["parameters"].contains("solver_iterations"));
  const RunResult three =
      Pipeline::from_string(head + "    scheme: global\n    normal_iterations: 3\n    solver: cholesky\n",
                            test_options(), "t.yaml")
          .run();
  CHECK(three.report["stages"][1]["parameters"]["normal_iterations_run"] == 3);
  require_one(problems_of(head + "    smoothness: 1.5\n"), 5, "smoothness");
  require_one(problems_of(head + "    vertex_update: safe\n"), 5, "vertex_update");
  const RunResult loose =
      Pipeline::from_string(head + "    vertex_update: no-turnover\n", test_options(), "t.yaml").run();
  CHECK(loose.report["stages"][1]["parameters"]["normal_iterations_run"] == 20);
  CHECK(loose.report["stages"][1]["parameters"].contains("faces_folded_by_update"));
  require_one(problems_of(head + "    scheme: globl\n"), 5, "scheme");
}

TEST_CASE("option ranges print their bounds, the largest long long included", "[pipeline]") {
  CHECK(int_option("seed", 0, 0, std::numeric_limits<long long>::max(), "").range_text() ==
        "[0, 9223372036854775807]");
  CHECK(int_option("n", 1, -5, 7, "").range_text() == "[-5, 7]");
  CHECK(double_option("x", 1.0, 0.0, std::numeric_limits<double>::infinity(), "", true).range_text() == "> 0");
}

TEST_CASE("filters.guided auto: true never reads the truth: other truths, the same denoised mesh", "[pipeline]") {
  // The stage knows the pipeline's truth (for its convergence curve); the
  // parameters it chooses must not depend on it.
  test::TempDir dir;
  CurrentDir cd(dir.path());
  TriangleSoup truth = make_shape(Shape::Fandisk, 3000);
  TriangleSoup noisy = truth;
  test::jitter(noisy, 0.3 * mean_edge_length(truth.positions, truth.triangles), 3);
  TriangleSoup other = truth;
  for (Vec3& p : other.positions) p *= 1.5;  // another truth, same triangles
  write_mesh(noisy, "noisy.ply");
  write_mesh(truth, "truth.ply");
  write_mesh(other, "other.ply");
  auto run = [](const std::string& truth_file, const std::string& out) {
    const std::string yaml = "pipeline:\n  - type: readers.mesh\n    filename: " + truth_file +
                             "\n    tag: truth\n  - type: readers.mesh\n    filename: noisy.ply\n    tag: noisy\n"
                             "  - type: filters.guided\n    inputs: noisy\n    auto: true\n    tag: denoised\n"
                             "  - type: filters.evaluate\n    inputs: [denoised, truth]\n"
                             "  - type: writers.mesh\n    inputs: denoised\n    filename: " + out + "\n";
    const RunResult r = Pipeline::from_string(yaml).run();
    (void)r;
    return read_text(out);
  };
  const std::string with_truth = run("truth.ply", "a.ply");
  CHECK(with_truth == run("other.ply", "b.ply"));
  // And it is the chooser's own result on the noisy mesh alone.
  TriangleSoup alone = to_soup(make_mesh(read_mesh_file("noisy.ply").soup));
  guided_filter(alone.positions, alone.triangles, choose_parameters(alone.positions, alone.triangles).params);
  write_mesh(alone, "c.ply");
  CHECK(with_truth == read_text("c.ply"));
}
