// The HTML run report: renders (gmnf/render), histograms and curves as inline SVG.
#include "gmnf/pipeline/html_report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "gmnf/core/error.hpp"
#include "gmnf/metrics/evaluate.hpp"

namespace gmnf {
namespace {

const char* kStyle = R"(
body{font-family:-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;margin:24px auto;max-width:1280px;color:#222;padding:0 16px;line-height:1.4}
h1{font-size:24px;margin-bottom:4px} h2{font-size:19px;border-bottom:1px solid #ccd;padding-bottom:3px;margin-top:30px}
.sub{color:#667;margin-top:0}
table{border-collapse:collapse;margin:8px 0;font-size:14px}
th,td{border:1px solid #d4d7de;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#eef0f4;overflow-wrap:anywhere} td.num{text-align:right;font-variant-numeric:tabular-nums}
.opt{white-space:nowrap} .src{color:#889;font-size:12px} .set{color:#a04000;font-size:12px;font-weight:bold}
.figs{display:flex;flex-wrap:wrap;gap:14px} figure{margin:0;border:1px solid #d4d7de;padding:6px;background:#fff}
figure img{display:block} figcaption{font-size:13px;color:#333;max-width:560px;margin-top:4px}
.bar{display:inline-block;height:10px;background:#5a7bd6;vertical-align:middle}
.warn{color:#a04000} code{font-size:13px}
)";

std::string fmt(double v, const char* format = "%.6g") {
  if (!std::isfinite(v)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

/// j[key], or an empty object (array when asked) when j has no such member; never a temporary.
const nlohmann::json& member(const nlohmann::json& j, const char* key, bool array = false) {
  static const nlohmann::json empty_object = nlohmann::json::object(), empty_array = nlohmann::json::array();
  if (j.is_object() && j.contains(key)) return j[key];
  return array ? empty_array : empty_object;
}

std::string text_of(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number() || v.is_null()) return html_number(v);
  return v.dump();
}

/// What is rendered: one picture per artifact made by a stage (not passed through).
struct Picture {
  std::string label, type;
  const Artifact* artifact = nullptr;
  const nlohmann::json* stage = nullptr;
};

/// A vertical colour bar of the error map (error_color's five stops, linear between them), max at the top.
std::string color_bar_svg(double max_value, const std::string& label, int height, std::string id) {
  for (char& c : id)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '-';
  const std::vector<Rgb> stops = error_color_ramp(5);
  const double top = 28, bottom = height - 14, x = 8, w = 16;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"92\" height=\"" << height << "\" font-size=\"12\">";
  s << "<defs><linearGradient id=\"" << id << "\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">";
  for (std::size_t i = 0; i < stops.size(); ++i) {
    char color[8];
    std::snprintf(color, sizeof color, "#%02x%02x%02x", stops[i][0], stops[i][1], stops[i][2]);
    s << "<stop offset=\"" << fmt(double(i) / (stops.size() - 1)) << "\" stop-color=\"" << color << "\"/>";
  }
  s << "</linearGradient></defs>";
  s << "<text x=\"2\" y=\"12\">" << html_escape(label) << "</text>";
  s << "<rect x=\"" << x << "\" y=\"" << top << "\" width=\"" << w << "\" height=\"" << bottom - top
    << "\" fill=\"url(#" << id << ")\" stroke=\"#333\"/>";
  for (int k = 0; k <= 4; ++k) {
    const double y = bottom - k * (bottom - top) / 4;
    s << "<line x1=\"" << x + w << "\" y1=\"" << y << "\" x2=\"" << x + w + 4 << "\" y2=\"" << y
      << "\" stroke=\"#333\"/><text x=\"" << x + w + 7 << "\" y=\"" << y + 4 << "\">" << fmt(max_value * k / 4, "%.3g")
      << (k == 4 ? "+" : "") << "</text>";
  }
  s << "</svg>";
  return s.str();
}

std::string render_picture(const Picture& p, const HtmlReportParams& params, const Bounds& bounds) {
  RenderParams r;
  r.width = params.image_width;
  r.height = params.image_height;
  r.view = params.view;
  r.shading = params.shading;
  r.wireframe = params.wireframe;
  r.bounds = bounds;
  r.margin = 0.06;
  const Artifact& a = *p.artifact;
  Image image;
  std::string note, legend;
  if (a.mesh) {
    const TriangleSoup soup = to_soup(*a.mesh);
    std::vector<Rgb> face_colors;
    if (a.vertex_colors && p.type == "filters.evaluate") {  // the error colours of filters.evaluate, with their bar
      const nlohmann::json& options = (*p.stage)["options"];
      const bool by_angle = options.value("color_by", "angle") == "angle";
      const double max_value = (*p.stage)["parameters"].value("color_max", 0.0);
      // The bar beside the image, as SVG: its text stays legible at any image size.
      legend = color_bar_svg(max_value, by_angle ? "degrees" : "distance", r.height, "ramp-" + p.label);
      if (by_angle && a.face_angle_deg && a.face_angle_deg->size() == soup.triangles.size())
        face_colors = error_colors(*a.face_angle_deg, max_value);
      note = by_angle ? "faces coloured by their normal error, red from " + fmt(max_value, "%.3g") + " degrees"
                      : "vertices coloured by their distance to the truth, red from " + fmt(max_value, "%.3g");
    }
    image = render_mesh(soup.positions, soup.triangles, r, face_colors.empty() ? nullptr : &face_colors,
                        face_colors.empty() ? a.vertex_colors.get() : nullptr);
    note = std::to_string(soup.triangles.size()) + " faces" + (note.empty() ? "" : "; " + note);
  } else {
    image = render_points(a.cloud->points, r, a.cloud->has_normals() ? &a.cloud->normals : nullptr);
    note = std::to_string(a.cloud->size()) + " points";
  }
  return "<figure><div style=\"display:flex\"><img alt=\"render of " + html_escape(p.label) + "\" width=\"" +
         std::to_string(image.width) + "\" height=\"" + std::to_string(image.height) + "\" src=\"" +
         png_data_uri(image) + "\">" + legend + "</div><figcaption><b>" + html_escape(p.label) + "</b> (" +
         html_escape(p.type) + "): " + html_escape(note) + "</figcaption></figure>\n";
}

/// Bars of the fraction of compared faces per error bin (as the paper's Fig. 3), values above the range in the last
/// bin.
std::string histogram_svg(const std::vector<double>& errors, double range, int bins, std::size_t* compared) {
  std::vector<std::size_t> count(bins, 0);
  std::size_t n = 0;
  for (double e : errors) {
    if (std::isnan(e)) continue;
    const int b = std::min(bins - 1, std::max(0, static_cast<int>(e / range * bins)));
    ++count[b];
    ++n;
  }
  *compared = n;
  double top = 0;
  for (std::size_t c : count) top = std::max(top, n ? double(c) / n : 0.0);
  top = top > 0 ? std::ceil(top * 20.0) / 20.0 : 0.05;  // a multiple of 5 %
  const double W = 460, H = 250, left = 52, right = 12, upper = 12, lower = 40;
  const double pw = W - left - right, ph = H - upper - lower;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" font-size=\"12\">";
  s << "<rect x=\"" << left << "\" y=\"" << upper << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"#fafbfc\" stroke=\"#999\"/>";
  for (int b = 0; b < bins; ++b) {
    const double f = n ? double(count[b]) / n : 0.0, h = f / top * ph;
    s << "<rect x=\"" << fmt(left + b * pw / bins + 0.5, "%.2f") << "\" y=\"" << fmt(upper + ph - h, "%.2f")
      << "\" width=\"" << fmt(pw / bins - 1, "%.2f") << "\" height=\"" << fmt(h, "%.2f") << "\" fill=\"#5a7bd6\"/>";
  }
  for (int k = 0; k <= 5; ++k) {
    const double x = left + k * pw / 5;
    s << "<line x1=\"" << x << "\" y1=\"" << upper + ph << "\" x2=\"" << x << "\" y2=\"" << upper + ph + 4
      << "\" stroke=\"#333\"/><text x=\"" << x << "\" y=\"" << upper + ph + 17 << "\" text-anchor=\"middle\">"
      << fmt(range * k / 5, "%.3g") << (k == 5 ? "+" : "") << "</text>";
    const double y = upper + ph - k * ph / 5;
    s << "<line x1=\"" << left - 4 << "\" y1=\"" << y << "\" x2=\"" << left << "\" y2=\"" << y
      << "\" stroke=\"#333\"/><text x=\"" << left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">"
      << fmt(100 * top * k / 5, "%.3g") << "%</text>";
  }
  s << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 6
    << "\" text-anchor=\"middle\">face normal error (degrees)</text>";
  s << "<text transform=\"translate(12," << upper + ph / 2
    << ") rotate(-90)\" text-anchor=\"middle\">share of faces</text>";
  s << "</svg>";
  return s.str();
}

std::string convergence_svg(const Convergence& c) {
  const std::size_t n = std::max(c.mean_normal_change_deg.size(), c.delta_deg.size());
  double top = 0;
  for (double v : c.mean_normal_change_deg) top = std::max(top, v);
  for (double v : c.delta_deg) top = std::max(top, v);
  top = top > 0 ? top * 1.08 : 1.0;
  const double W = 460, H = 250, left = 48, right = 12, upper = 12, lower = 40;
  const double pw = W - left - right, ph = H - upper - lower;
  auto x_of = [&](std::size_t i) { return left + (n > 1 ? double(i) / (n - 1) : 0.5) * pw; };
  auto y_of = [&](double v) { return upper + ph - v / top * ph; };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" font-size=\"12\">";
  s << "<rect x=\"" << left << "\" y=\"" << upper << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"#fafbfc\" stroke=\"#999\"/>";
  for (int k = 0; k <= 4; ++k) {
    const double y = upper + ph - k * ph / 4;
    s << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << left + pw << "\" y2=\"" << y
      << "\" stroke=\"#e2e4e8\"/><text x=\"" << left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">"
      << fmt(top * k / 4, "%.3g") << "</text>";
  }
  const std::size_t step = std::max<std::size_t>(1, (n + 9) / 10);
  for (std::size_t i = 0; i < n; i += step)
    s << "<text x=\"" << x_of(i) << "\" y=\"" << upper + ph + 16 << "\" text-anchor=\"middle\">" << i + 1 << "</text>";
  auto line = [&](const std::vector<double>& v, const char* color, const char* name, int row) {
    if (v.empty()) return;
    s << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"2\" points=\"";
    for (std::size_t i = 0; i < v.size(); ++i) s << fmt(x_of(i), "%.2f") << "," << fmt(y_of(v[i]), "%.2f") << " ";
    s << "\"/>";
    for (std::size_t i = 0; i < v.size(); ++i)
      s << "<circle cx=\"" << fmt(x_of(i), "%.2f") << "\" cy=\"" << fmt(y_of(v[i]), "%.2f") << "\" r=\"2.5\" fill=\""
        << color << "\"/>";
    const double ly = upper + 14 + 16 * row;
    s << "<line x1=\"" << left + pw - 230 << "\" y1=\"" << ly - 4 << "\" x2=\"" << left + pw - 210 << "\" y2=\""
      << ly - 4 << "\" stroke=\"" << color << "\" stroke-width=\"2\"/><text x=\"" << left + pw - 205 << "\" y=\"" << ly
      << "\">" << name << "</text>";
  };
  line(c.delta_deg, "#1f5fbf", "delta against the truth", 0);
  line(c.mean_normal_change_deg, "#d9730d", "mean change of the normals", c.delta_deg.empty() ? 0 : 1);
  s << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 6 << "\" text-anchor=\"middle\">normal iteration</text>";
  s << "<text transform=\"translate(12," << upper + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">degrees</text>";
  s << "</svg>";
  return s.str();
}

std::string options_cell(const nlohmann::json& stage) {
  std::string out;
  const nlohmann::json& sources = stage["option_sources"];
  for (const auto& [name, value] : stage["options"].items()) {
    const std::string source = sources.value(name, "");
    out += "<span class=\"opt\"><code>" + html_escape(name) + " = " + html_escape(text_of(value)) +
           "</code> <span class=\"" + (source == "default" ? "src" : "set") + "\">(" + html_escape(source) +
           ")</span></span><br>";
  }
  return out;
}

void section_pipeline(std::ostringstream& h, const nlohmann::json& stages) {
  h << "<h2>Pipeline</h2>\n<table><tr><th>#</th><th>stage</th><th>type</th><th>inputs</th><th>options (source)</th>"
       "<th>computed</th></tr>\n";
  for (const auto& s : stages) {
    std::string inputs;
    for (const auto& i : s["inputs"]) inputs += (inputs.empty() ? "" : ", ") + i.get<std::string>();
    std::string computed;
    for (const auto& [k, v] : member(s, "parameters").items())
      if (k.find("seconds") == std::string::npos)  // times are in the timings table
        computed += "<code>" + html_escape(k) + " = " + html_escape(text_of(v)) + "</code><br>";
    h << "<tr><td>" << s.value("index", 0) << "</td><td>" << html_escape(s.value("label", "")) << "</td><td>"
      << html_escape(s.value("type", "")) << "</td><td>" << html_escape(inputs) << "</td><td>" << options_cell(s)
      << "</td><td>" << computed << "</td></tr>\n";
  }
  h << "</table>\n";
}

void section_metrics(std::ostringstream& h, const nlohmann::json& metrics) {
  if (metrics.empty()) return;
  std::vector<std::string> keys;
  for (const auto& [label, m] : metrics.items())
    for (const auto& [k, v] : m.items())
      if (!v.is_object() && !v.is_array() && std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  h << "<h2>Metrics</h2>\n<table><tr><th>stage</th>";
  for (const std::string& k : keys) h << "<th>" << html_escape(k) << "</th>";
  h << "</tr>\n";
  for (const auto& [label, m] : metrics.items()) {
    h << "<tr><td>" << html_escape(label) << "</td>";
    for (const std::string& k : keys) {
      const bool has = m.contains(k);
      h << "<td class=\"num\">" << (has ? html_escape(text_of(m[k])) : "") << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n<p class=\"sub\">mean_angle_deg is delta (mean face-normal angle against the truth, degrees); "
       "d_mean and d_max are vertex-to-surface distances in the mesh unit (*_rel: over the truth's bounding-box "
       "diagonal).</p>\n";
}

void section_timings(std::ostringstream& h, const nlohmann::json& stages) {
  double total = 0, longest = 0;
  for (const auto& s : stages) {
    total += s.value("seconds", 0.0);
    longest = std::max(longest, s.value("seconds", 0.0));
  }
  h << "<h2>Timings</h2>\n<table><tr><th>stage</th><th>type</th><th>seconds</th><th></th></tr>\n";
  for (const auto& s : stages) {
    const double t = s.value("seconds", 0.0);
    h << "<tr><td>" << html_escape(s.value("label", "")) << "</td><td>" << html_escape(s.value("type", ""))
      << "</td><td class=\"num\"><span class=\"time\">" << fmt(t, "%.3f") << "</span></td><td><span class=\"time bar\" "
      << "style=\"width:" << fmt(longest > 0 ? 240 * t / longest : 0, "%.0f") << "px\"></span></td></tr>\n";
  }
  h << "<tr><th colspan=\"2\">total</th><th class=\"num\"><span class=\"time\">" << fmt(total, "%.3f")
    << "</span></th><th></th></tr></table>\n";
}

void section_provenance(std::ostringstream& h, const nlohmann::json& report, const nlohmann::json& run) {
  h << "<h2>Provenance</h2>\n<table>";
  h << "<tr><th>pipeline</th><td><code>" << html_escape(report.value("pipeline", "")) << "</code></td></tr>";
  std::string versions;
  for (const auto& [k, v] : member(report, "versions").items())
    versions += html_escape(k) + " " + html_escape(text_of(v)) + "; ";
  h << "<tr><th>versions</th><td>" << versions << "</td></tr>";
  std::string variables;
  for (const auto& [k, v] : member(report, "variables").items())
    variables += "<code>" + html_escape(k) + "=" + html_escape(text_of(v)) + "</code> ";
  h << "<tr><th>variables</th><td>" << (variables.empty() ? "none" : variables) << "</td></tr>";
  std::string overrides;
  for (const auto& o : member(report, "overrides", true))
    overrides += "<code>--set " + html_escape(text_of(o)) + "</code> ";
  h << "<tr><th>overrides</th><td>" << (overrides.empty() ? "none" : overrides) << "</td></tr>";
  std::string seeds;
  for (const auto& [k, v] : member(run, "seeds").items())
    seeds += html_escape(k) + ": " + html_escape(text_of(v)) + "; ";
  h << "<tr><th>seeds</th><td>" << (seeds.empty() ? "none" : seeds) << "</td></tr></table>\n";
  h << "<table><tr><th>input file</th><th>bytes</th><th>FNV-1a 64</th><th>read by</th></tr>";
  for (const auto& f : member(run, "inputs", true))
    h << "<tr><td><code>" << html_escape(f.value("path", "")) << "</code></td><td class=\"num\">"
      << text_of(f.value("bytes", nlohmann::json())) << "</td><td><code>" << html_escape(f.value("fnv1a64", ""))
      << "</code></td><td>" << html_escape(f.value("stage", "")) << "</td></tr>";
  h << "</table>\n";
  const auto& written = member(run, "files_written", true);
  if (!written.empty()) {
    h << "<p>Files written:</p><ul>";
    for (const auto& f : written) h << "<li><code>" << html_escape(text_of(f)) << "</code></li>";
    h << "</ul>\n";
  }
}

double percentile(std::vector<double> values, double q) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }), values.end());
  if (values.empty()) return 0.0;
  const auto k = values.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), k, values.end());
  return *k;
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string png_data_uri(const Image& image) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const std::vector<std::uint8_t> bytes = encode_png(image);
  std::string out = "data:image/png;base64,";
  out.reserve(out.size() + 4 * (bytes.size() + 2) / 3);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t a = bytes[i], b = i + 1 < bytes.size() ? bytes[i + 1] : 0,
                        c = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t triple = (a << 16) | (b << 8) | c;
    out += digits[(triple >> 18) & 63];
    out += digits[(triple >> 12) & 63];
    out += i + 1 < bytes.size() ? digits[(triple >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? digits[triple & 63] : '=';
  }
  return out;
}

std::string html_page_start(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + html_escape(title) +
         "</title><style>" + kStyle + "</style></head><body>\n";
}

std::string html_number(const nlohmann::json& value) {
  if (value.is_null()) return "n/a";
  if (value.is_number_integer()) return value.dump();
  if (value.is_number()) return fmt(value.get<double>());
  return text_of(value);
}

std::string html_report(const nlohmann::json& report, const std::map<std::string, Artifact>& artifacts,
                        const HtmlReportParams& params) {
  const bool sweep = report.contains("sweep") && !report["sweep"]["runs"].empty();
  const nlohmann::json& run = sweep ? report["sweep"]["runs"].back() : report;
  const nlohmann::json stages = member(run, "stages", true);
  const std::string title = params.title.empty()
                                ? "gmnf run: " + std::filesystem::path(report.value("pipeline", "")).filename().string()
                                : params.title;
  std::ostringstream h;
  h << html_page_start(title) << "<h1>" << html_escape(title) << "</h1>\n<p class=\"sub\">" << stages.size()
    << " stages; gmnf " << html_escape(member(report, "versions").value("gmnf", "")) << "</p>\n";

  // Renders: every mesh or cloud a stage made, from one camera fitted to all of them.
  std::vector<Picture> pictures;
  Bounds bounds;
  bool any = false;
  for (const auto& s : stages) {
    const std::string label = s.value("label", "");
    const auto it = artifacts.find(label);
    if (it == artifacts.end() || it->second.label != label) continue;  // passed through (a writer)
    const Artifact& a = it->second;
    if (!a.mesh && !a.cloud) continue;
    Bounds b = a.mesh ? bounds_of(positions(*a.mesh)) : bounds_of(a.cloud->points);
    bounds = any ? merge(bounds, b) : b;
    any = true;
    pictures.push_back({label, s.value("type", ""), &a, &s});
  }
  section_metrics(h, member(run, "metrics"));
  if (!pictures.empty()) {
    h << "<h2>Renders</h2>\n<p class=\"sub\">Every mesh and point cloud of the run from the same camera (azimuth "
      << fmt(params.view.azimuth_deg) << ", elevation " << fmt(params.view.elevation_deg)
      << " degrees), flat shading unless stated.</p>\n<div class=\"figs\">\n";
    for (const Picture& p : pictures) h << render_picture(p, params, bounds);
    h << "</div>\n";
  }

  // Histograms of every evaluation, over one range so that they compare.
  std::vector<const Picture*> evaluations;
  double range = 0;
  for (const Picture& p : pictures)
    if (p.artifact->face_angle_deg) {
      evaluations.push_back(&p);
      range = std::max(range, 1.25 * percentile(*p.artifact->face_angle_deg, 0.95));
    }
  if (!evaluations.empty()) {
    range = std::max(5.0, std::ceil(range / 5.0) * 5.0);
    h << "<h2>Error histograms</h2>\n<div class=\"figs\">\n";
    for (const Picture* p : evaluations) {
      std::size_t compared = 0;
      const std::string svg =
          histogram_svg(*p->artifact->face_angle_deg, range, std::max(1, params.histogram_bins), &compared);
      const nlohmann::json& m = p->artifact->metrics ? *p->artifact->metrics : nlohmann::json::object();
      h << "<figure>" << svg << "<figcaption>Histogram of the per-face normal errors of <b>" << html_escape(p->label)
        << "</b>: " << compared << " faces compared, delta "
        << html_escape(html_number(m.value("mean_angle_deg", nlohmann::json()))) << " degrees; "
        << std::max(1, params.histogram_bins) << " bins over 0 to " << fmt(range)
        << " degrees, the last one holds everything above.</figcaption></figure>\n";
    }
    h << "</div>\n";
  }

  // Convergence of iterative filters.
  bool convergence_header = false;
  for (const auto& s : stages) {
    const std::string label = s.value("label", "");
    const auto it = artifacts.find(label);
    if (it == artifacts.end() || it->second.label != label || !it->second.convergence) continue;
    const Convergence& c = *it->second.convergence;
    if (c.mean_normal_change_deg.empty()) continue;
    if (!convergence_header) h << "<h2>Convergence</h2>\n<div class=\"figs\">\n";
    convergence_header = true;
    h << "<figure>" << convergence_svg(c) << "<figcaption>Convergence of <b>" << html_escape(label) << "</b> ("
      << html_escape(s.value("type", "")) << "), per normal iteration: the mean change of the face normals"
      << (c.delta_deg.empty() ? " (no ground truth with the same faces is known to the pipeline, so no delta)"
                              : " and delta against the truth (last: " + fmt(c.delta_deg.back(), "%.4g") + " degrees)")
      << ".</figcaption></figure>\n";
  }
  if (convergence_header) h << "</div>\n";

  if (sweep) {
    h << "<h2>Sweep</h2>\n<table><tr><th>run</th><th>values</th><th>metrics</th></tr>\n";
    for (const auto& r : report["sweep"]["runs"]) {
      std::string values, metrics;
      for (const auto& [k, v] : member(r, "values").items())
        values += "<code>" + html_escape(k) + "=" + html_escape(text_of(v)) + "</code> ";
      for (const auto& [label, m] : member(r, "metrics").items())
        metrics += html_escape(label) + ": delta " +
                   html_escape(html_number(m.value("mean_angle_deg", nlohmann::json()))) + "; ";
      h << "<tr><td>" << r.value("combination", 0) << "</td><td>" << values << "</td><td>" << metrics << "</td></tr>\n";
    }
    h << "</table>\n<p class=\"sub\">Renders, histograms and curves above are of the last run.</p>\n";
  }
  section_pipeline(h, stages);
  section_timings(h, stages);
  h << "<h2>Warnings</h2>\n";
  const auto& warnings = member(run, "warnings", true);
  if (warnings.empty())
    h << "<p>none</p>\n";
  else {
    h << "<ul>";
    for (const auto& w : warnings) h << "<li class=\"warn\">" << html_escape(text_of(w)) << "</li>";
    h << "</ul>\n";
  }
  section_provenance(h, report, run);
  h << "</body></html>\n";
  return h.str();
}

void write_html_report(const nlohmann::json& report, const std::map<std::string, Artifact>& artifacts,
                       const std::filesystem::path& path, const HtmlReportParams& params, const WriteOptions& options) {
  const std::string page = html_report(report, artifacts, params);
  AtomicFile file(path, options, false);
  file.stream() << page;
  file.commit();
}

}  // namespace gmnf
