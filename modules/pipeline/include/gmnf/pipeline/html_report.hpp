#pragma once
/// One self-contained HTML page per pipeline run: the pipeline with every
/// option and its source, the metrics, renders of every mesh and point cloud
/// from one camera, per-evaluation histograms of the face-normal errors,
/// convergence curves of iterative filters, timings, warnings and provenance.
/// Images are PNG data URIs, plots inline SVG; no JavaScript, no network.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gmnf/io/atomic_file.hpp"
#include "gmnf/pipeline/stage.hpp"
#include "gmnf/render/image.hpp"
#include "gmnf/render/rasterizer.hpp"

namespace gmnf {

struct HtmlReportParams {
  int image_width = 384;  ///< pixels of each render (three side by side in the page)
  int image_height = 288;
  ViewDirection view = {30.0, 20.0};  ///< one camera for every render
  Shading shading = Shading::Flat;
  bool wireframe = false;
  int histogram_bins = 30;  ///< bins of the error histograms, over [0, a range common to all of them]
  std::string title;        ///< default: "gmnf run: " and the pipeline's name
};

/// The page for a run report (as Pipeline::run returns it, or the run so far)
/// and the artifacts by stage label. Stages that pass their input through
/// (writers) are listed but not rendered again. A sweep report shows its
/// table of runs and the artifacts of its last run.
std::string html_report(const nlohmann::json& report, const std::map<std::string, Artifact>& artifacts,
                        const HtmlReportParams& params = {});
/// Writes html_report(...) atomically.
void write_html_report(const nlohmann::json& report, const std::map<std::string, Artifact>& artifacts,
                       const std::filesystem::path& path, const HtmlReportParams& params = {},
                       const WriteOptions& options = {});

// Pieces shared with other pages (gmnf compare --html).
std::string html_escape(const std::string& text);
/// "data:image/png;base64,..." of the image.
std::string png_data_uri(const Image& image);
/// <head> with the report's style sheet, and <body> opened.
std::string html_page_start(const std::string& title);
/// A number as a table cell text: %.6g, "n/a" for null or NaN.
std::string html_number(const nlohmann::json& value);

}  // namespace gmnf
