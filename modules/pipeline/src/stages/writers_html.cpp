// writers.html: the run so far -> one self-contained HTML page (gmnf/pipeline/html_report.hpp).
#include "gmnf/core/error.hpp"
#include "gmnf/pipeline/html_report.hpp"
#include "stages/builtin.hpp"

namespace gmnf::stages {
namespace {

HtmlReportParams html_params(const StageContext& ctx) {
  HtmlReportParams p;
  p.image_width = static_cast<int>(ctx.integer("width"));
  p.image_height = static_cast<int>(ctx.integer("height"));
  p.view = parse_view(ctx.text("view"));
  p.shading = parse_shading(ctx.text("shading"));
  p.wireframe = ctx.flag("wireframe");
  p.histogram_bins = static_cast<int>(ctx.integer("histogram_bins"));
  return p;
}

}  // namespace

void register_writers_html(StageRegistry& registry) {
  const HtmlReportParams d;
  StageSpec s;
  s.type = "writers.html";
  s.description =
      "Write one self-contained HTML page on every stage before it: options, metrics, renders, histograms, "
      "convergence, timings, provenance";
  s.options = {output_file_option("filename", "page to write (.html)"),
               bool_option("overwrite", false, "replace an existing file (never an input)"),
               int_option("width", d.image_width, 16, 4096, "pixels of each render"),
               int_option("height", d.image_height, 16, 4096, "pixels of each render"),
               string_option("view", "30,20",
                             "camera of every render: front, back, left, right, top, bottom or AZIMUTH,ELEVATION"),
               choice_option("shading", "flat", {"flat", "smooth"}, "flat (facets and sharp edges show) or smooth"),
               bool_option("wireframe", d.wireframe, "draw the triangle edges"),
               int_option("histogram_bins", d.histogram_bins, 1, 1000, "bins of each error histogram")};
  s.inputs = {{"any", kMesh | kCloud | kMetrics}};
  s.variadic_inputs = true;
  s.passes_input = true;
  s.check = [](const StageContext& ctx) {
    html_params(ctx);  // the view text
    if (extension_of(ctx.path("filename")) != "html")
      throw Error("the page is written as .html, not '" + ctx.text("filename") + "'");
  };
  s.run = [](StageContext& ctx) {
    const RunSoFar& run = ctx.run_so_far();
    if (!run.report || !run.artifacts) throw Error("writers.html runs inside a pipeline run only", ctx.label());
    nlohmann::json report = run.provenance ? *run.provenance : nlohmann::json::object();
    for (const auto& [key, value] : run.report->items()) report[key] = value;
    write_html_report(report, *run.artifacts, ctx.path("filename"), html_params(ctx), ctx.write_options());
    ctx.wrote_file(ctx.path("filename"));
    return ctx.input(0);
  };
  registry.add(std::move(s));
}

}  // namespace gmnf::stages
