// The HTML run report: content, self-containment, images that decode, and a
// real browser (headless Chromium) that shows it.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "gmnf/pipeline/html_report.hpp"
#include "gmnf/pipeline/pipeline.hpp"
#include "gmnf/render/image.hpp"
#include "test_support.hpp"

using namespace gmnf;
namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}
std::string quoted(const fs::path& path) {
  return "'" + path.string() + "'";
}

/// generate -> noise -> guided (4 iterations) -> evaluate noisy and denoised -> writers.html.
std::string report_pipeline(const fs::path& out) {
  return "pipeline:\n"
         "  - type: readers.generate\n    shape: fandisk\n    faces: 3000\n    tag: truth\n"
         "  - type: filters.noise\n    level: 0.3\n    seed: 4\n    tag: noisy\n"
         "  - type: filters.guided\n    normal_iterations: 4\n    tag: denoised\n"
         "  - type: filters.evaluate\n    inputs: [noisy, truth]\n    tag: noisy_error\n"
         "  - type: filters.evaluate\n    inputs: [denoised, truth]\n    tag: denoised_error\n"
         "  - type: writers.html\n    filename: " +
         (out / "report.html").string() + "\n";
}

/// The base64 payloads of the page's <img> data URIs (std::regex overflows its stack on them).
std::vector<std::string> data_uris(const std::string& page) {
  std::vector<std::string> uris;
  const std::string marker = "src=\"data:image/png;base64,";
  for (std::size_t at = page.find("<img "); at != std::string::npos; at = page.find("<img ", at + 1)) {
    const std::size_t end = page.find('>', at), src = page.find(marker, at);
    if (src == std::string::npos || src > end) continue;
    const std::size_t begin = src + marker.size();
    uris.push_back(page.substr(begin, page.find('"', begin) - begin));
  }
  return uris;
}

std::vector<std::uint8_t> base64_decode(const std::string& text) {
  std::vector<std::uint8_t> out;
  unsigned buffer = 0;
  int bits = 0;
  for (char c : text) {
    int v = c >= 'A' && c <= 'Z'   ? c - 'A'
            : c >= 'a' && c <= 'z' ? c - 'a' + 26
            : c >= '0' && c <= '9' ? c - '0' + 52
            : c == '+'             ? 62
            : c == '/'             ? 63
                                   : -1;
    if (v < 0) break;
    buffer = (buffer << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((buffer >> bits) & 0xff));
    }
  }
  return out;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::string chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    std::string path;
    if (test::run_command(std::string("command -v ") + name, &path) == 0 && !path.empty()) {
      while (!path.empty() && (path.back() == '\n' || path.back() == '\r')) path.pop_back();
      return path;
    }
  }
  return {};
}

}  // namespace

TEST_CASE("writers.html: one self-contained page with renders, histograms, convergence, options and provenance",
          "[report][pipeline]") {
  test::TempDir dir;
  PipelineOptions o;
  o.use_environment = false;
  const RunResult r = Pipeline::from_string(report_pipeline(dir.path()), o, "report.yaml").run();
  const std::string page = read_text(dir / "report.html");
  // Every mesh the run made is rendered (truth, noisy, denoised, two error meshes), and each image decodes
  // to a PNG of the declared size.
  const std::vector<std::string> uris = data_uris(page);
  CHECK(uris.size() == 5);
  CHECK(count(page, "<img ") == uris.size());
  for (const std::string& uri : uris) {
    const Image image = decode_png(base64_decode(uri));
    CHECK(image.width == 384);
    CHECK(image.height == 288);
    std::size_t drawn = 0;
    for (std::size_t i = 0; i < image.rgb.size(); i += 3) drawn += image.rgb[i] != 255 || image.rgb[i + 2] != 255;
    CHECK(drawn > image.rgb.size() / 3 / 20);  // the mesh covers more than 5 % of it
  }
  // A histogram per evaluation, a convergence curve of the guided filter, as SVG.
  CHECK(count(page, "<figcaption>Histogram of the per-face normal errors") == 2);
  CHECK(count(page, "<figcaption>Convergence of <b>denoised</b>") == 1);
  CHECK(count(page, "<svg ") >= 5);  // 2 histograms, 1 curve, 2 colour bars
  // Options with their sources, metrics, timings, provenance.
  CHECK_THAT(page, Catch::Contains("normal_iterations = 4</code> <span class=\"set\">(pipeline)"));
  CHECK_THAT(page, Catch::Contains("sigma_r = 0.35</code> <span class=\"src\">(default)"));
  CHECK_THAT(page, Catch::Contains("<h2>Metrics</h2>"));
  CHECK_THAT(page, Catch::Contains("<h2>Timings</h2>"));
  CHECK_THAT(page, Catch::Contains("FNV-1a 64"));
  CHECK_THAT(page, Catch::Contains(r.report["versions"]["eigen"].get<std::string>()));
  // Self-contained: no script, no link, nothing fetched.
  CHECK(page.find("<script") == std::string::npos);
  CHECK(page.find("href=") == std::string::npos);
  CHECK(page.find("src=\"http") == std::string::npos);
  CHECK(page.find("url(http") == std::string::npos);
  // The convergence curve ends where filters.evaluate measures the result.
  const Convergence& c = *r.artifacts.at("denoised").convergence;
  REQUIRE(c.delta_deg.size() == 4);
  REQUIRE(c.mean_normal_change_deg.size() == 4);
  const double delta = r.report["metrics"]["denoised_error"]["mean_angle_deg"].get<double>();
  CHECK(c.delta_deg.back() == Approx(delta).epsilon(1e-6));
  CHECK(c.delta_deg.front() < r.report["metrics"]["noisy_error"]["mean_angle_deg"].get<double>());
  CHECK(c.mean_normal_change_deg.back() < c.mean_normal_change_deg.front());
}

TEST_CASE("writers.html: no truth known, no delta curve, and a bad view or extension is a validation error",
          "[report][pipeline]") {
  test::TempDir dir;
  PipelineOptions o;
  o.use_environment = false;
  const std::string yaml =
      "pipeline:\n  - type: readers.generate\n    faces: 2000\n  - type: filters.noise\n"
      "  - type: filters.guided\n    normal_iterations: 2\n    tag: denoised\n"
      "  - type: writers.html\n    filename: " +
      (dir / "r.html").string() + "\n";
  const RunResult r = Pipeline::from_string(yaml, o).run();
  CHECK(r.artifacts.at("denoised").convergence->delta_deg.empty());
  CHECK_THAT(read_text(dir / "r.html"), Catch::Contains("no ground truth with the same faces"));
  std::string bad = yaml + "    view: sideways\n";
  std::string problems;
  for (const Diagnostic& d : Pipeline::from_string(bad, o, "bad.yaml").validate()) problems += d.to_string() + "\n";
  CHECK_THAT(problems, Catch::Contains("bad.yaml") && Catch::Contains("view 'sideways'"));
  bad = yaml;
  bad.replace(bad.find("r.html"), 6, "r.htm");
  problems.clear();
  for (const Diagnostic& d : Pipeline::from_string(bad, o, "bad.yaml").validate()) problems += d.to_string() + "\n";
  CHECK_THAT(problems, Catch::Contains("written as .html"));
}

TEST_CASE("gmnf run --html writes the page, an existing page needs --overwrite", "[report][cli]") {
  test::TempDir dir;
  const std::string yaml =
      "pipeline:\n  - type: readers.generate\n    faces: 2000\n    tag: truth\n"
      "  - type: filters.noise\n  - type: filters.evaluate\n    inputs: [noisy, truth]\n";
  std::string y = yaml;
  y.replace(y.find("  - type: filters.noise\n"), 24, "  - type: filters.noise\n    tag: noisy\n");
  write_text(dir / "p.yaml", y);
  const std::string run = test::gmnf_binary() + " run --quiet " + quoted(dir / "p.yaml") + " --html ";
  std::string output;
  REQUIRE(test::run_command(run + quoted(dir / "page.html"), &output) == 0);
  CHECK_THAT(output, Catch::Contains("HTML report: "));
  const std::string page = read_text(dir / "page.html");
  CHECK(data_uris(page).size() == 3);
  CHECK(count(page, "<figcaption>Histogram of the per-face normal errors") == 1);
  CHECK(test::run_command(run + quoted(dir / "page.html"), &output) == 3);
  CHECK_THAT(output, Catch::Contains("--html: page file exists"));
  CHECK(test::run_command(run + quoted(dir / "page.html") + " --overwrite", &output) == 0);
  CHECK(test::run_command(run + quoted(dir / "page.txt"), &output) == 3);
  CHECK_THAT(output, Catch::Contains("the page is written as .html"));
}

TEST_CASE("gmnf compare --html: a thumbnail per model and method, each a decodable PNG", "[report][cli]") {
  test::TempDir dir;
  const std::string gmnf = test::gmnf_binary();
  for (const char* model : {"A", "B"}) {
    fs::create_directories(dir / model);
    REQUIRE(test::run_command(gmnf + " generate fandisk " + quoted(dir / model / "Original.obj") + " --faces 1500") ==
            0);
    REQUIRE(test::run_command(gmnf + " noise " + quoted(dir / model / "Original.obj") + " " +
                              quoted(dir / model / "Noisy.obj") + " --level 0.3 --seed " +
                              (model[0] == 'A' ? "1" : "2")) == 0);
  }
  std::string output;
  REQUIRE(test::run_command(gmnf + " compare --quiet --data " + quoted(dir.path()) +
                                " --methods guided,bilateral-normal --html " + quoted(dir / "cmp.html"),
                            &output) == 0);
  const std::string page = read_text(dir / "cmp.html");
  const std::vector<std::string> uris = data_uris(page);
  CHECK(uris.size() == 2 * 3);  // two models x (noisy input + two methods)
  for (const std::string& uri : uris) CHECK(decode_png(base64_decode(uri)).width == 240);
  CHECK_THAT(page, Catch::Contains("<th>guided</th>") && Catch::Contains("<th>bilateral-normal</th>"));
  CHECK(page.find("<script") == std::string::npos);
  CHECK(test::run_command(gmnf + " compare --quiet --data " + quoted(dir.path()) + " --methods guided --html " +
                              quoted(dir / "cmp.htm"),
                          &output) != 0);
  CHECK_THAT(output, Catch::Contains("cmp.htm: the page is written as .html"));
}

TEST_CASE("the HTML report in headless Chromium: not blank, every image decoded, every plot drawn",
          "[report][browser]") {
  const std::string browser = chromium();
  if (browser.empty()) {
    test::request_skip(
        "Chromium not found (GMNF_BROWSER_TESTS=1 scripts/setup installs it); the report was not opened");
    return;
  }
  test::TempDir dir;
  PipelineOptions o;
  o.use_environment = false;
  Pipeline::from_string(report_pipeline(dir.path()), o, "report.yaml").run();
  const std::string page = read_text(dir / "report.html");
  const std::size_t images = data_uris(page).size(), plots = count(page, "<svg ");
  REQUIRE(images == 5);
  // A copy of the page with a probe (the report itself has no script): after
  // load it writes how many images decoded and how many plots have a size.
  std::string probed = page;
  probed.insert(probed.rfind("</body>"),
                "<script>window.addEventListener('load',function(){var i=[].slice.call(document.images);"
                "var ok=i.filter(function(x){return x.complete&&x.naturalWidth>0;}).length;"
                "var s=[].slice.call(document.querySelectorAll('svg')).filter(function(x){"
                "var b=x.getBoundingClientRect();return b.width>0&&b.height>0;}).length;"
                "document.body.setAttribute('data-probe','images '+ok+'/'+i.length+' plots '+s);});</script>");
  write_text(dir / "probed.html", probed);
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run "
      "--user-data-dir=" +
      quoted(dir / "profile") + " ";
  std::string dom;
  REQUIRE(test::run_command(browser + flags + "--virtual-time-budget=5000 --dump-dom " +
                                quoted(fs::path("file://" + (dir / "probed.html").string())) + " 2>/dev/null",
                            &dom) == 0);
  CHECK_THAT(dom, Catch::Contains("data-probe=\"images " + std::to_string(images) + "/" + std::to_string(images) +
                                  " plots " + std::to_string(plots) + "\""));
  // The page as it is: a screenshot that is not blank.
  std::string output;
  REQUIRE(test::run_command(browser + flags + "--window-size=1280,1600 --screenshot=" + quoted(dir / "shot.png") + " " +
                                quoted(fs::path("file://" + (dir / "report.html").string())) + " 2>&1",
                            &output) == 0);
  INFO(output);
  const Image shot = read_png(dir / "shot.png");
  CHECK(shot.width == 1280);
  std::size_t inked = 0;
  std::set<std::array<std::uint8_t, 3>> colours;
  for (int y = 0; y < shot.height; ++y)
    for (int x = 0; x < shot.width; ++x) {
      const Rgb c = shot.at(x, y);
      inked += c != Rgb{255, 255, 255};
      colours.insert(c);
    }
  CHECK(inked > static_cast<std::size_t>(shot.width) * shot.height / 10);  // measured about 30 %
  CHECK(colours.size() > 500);  // shaded renders and error colours, not a blank or flat page
}
