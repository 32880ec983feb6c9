#include "gmnf/pipeline/stage.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>

#include "gmnf/core/error.hpp"
#include "stages/builtin.hpp"

namespace gmnf {

std::string describe_kinds(unsigned kinds) {
  std::vector<std::string> names;
  if (kinds & kMesh) names.emplace_back("mesh");
  if (kinds & kCloud) names.emplace_back("point cloud");
  if (kinds & kMetrics) names.emplace_back("metrics");
  if (names.empty()) return "nothing";
  std::string text = names[0];
  for (std::size_t i = 1; i < names.size(); ++i) text += (i + 1 == names.size() ? " or " : ", ") + names[i];
  return text;
}

std::string format_option_value(const OptionValue& value) {
  if (const auto* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  if (const auto* i = std::get_if<long long>(&value)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&value)) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.10g", *d);
    return buffer;
  }
  return std::get<std::string>(value);
}

const char* to_string(OptionType type) {
  switch (type) {
    case OptionType::Bool: return "bool";
    case OptionType::Int: return "int";
    case OptionType::Double: return "number";
    case OptionType::String: return "string";
    case OptionType::Choice: return "choice";
    case OptionType::InputFile: return "input file";
    case OptionType::OutputFile: return "output file";
  }
  return "?";
}

std::string OptionSpec::range_text() const {
  if (type == OptionType::Choice) {
    std::string text = "one of ";
    for (std::size_t i = 0; i < choices.size(); ++i) text += (i ? "|" : "") + choices[i];
    return text;
  }
  if (type != OptionType::Int && type != OptionType::Double) return "";
  auto num = [this](double v) {
    if (type != OptionType::Int) return format_option_value(v);
    // The bounds are held as doubles: the largest long long rounds up to 2^63,
    // which a cast back would overflow.
    if (v >= 0x1p63) return std::to_string(std::numeric_limits<long long>::max());
    if (v <= -0x1p63) return std::to_string(std::numeric_limits<long long>::min());
    return std::to_string(static_cast<long long>(v));
  };
  const bool low = std::isfinite(min), high = std::isfinite(max);
  if (low && high) return (min_exclusive ? "(" : "[") + num(min) + ", " + num(max) + "]";
  if (low) return (min_exclusive ? "> " : ">= ") + num(min);
  if (high) return "<= " + num(max);
  return "";
}

OptionSpec bool_option(std::string name, bool value, std::string help) {
  OptionSpec o;
  o.name = std::move(name);
  o.type = OptionType::Bool;
  o.default_value = value;
  o.help = std::move(help);
  return o;
}

OptionSpec int_option(std::string name, long long value, long long min, long long max, std::string help) {
  OptionSpec o;
  o.name = std::move(name);
  o.type = OptionType::Int;
  o.default_value = value;
  o.min = static_cast<double>(min);
  o.max = static_cast<double>(max);
  o.help = std::move(help);
  return o;
}

OptionSpec double_option(std::string name, double value, double min, double max, std::string help,
                         bool min_exclusive) {
  OptionSpec o;
  o.name = std::move(name);
  o.type = OptionType::Double;
  o.default_value = value;
  o.min = min;
  o.max = max;
  o.min_exclusive = min_exclusive;
  o.help = std::move(help);
  return o;
}

OptionSpec string_option(std::string name, std::string value, std::string help) {
  OptionSpec o;
  o.name = std::move(name);
  o.type = OptionType::String;
  o.default_value = std::move(value);
  o.help = std::move(help);
  return o;
}

OptionSpec choice_option(std::string name, std::string value, std::vector<std::string> choices, std::string help) {
  OptionSpec o;
  o.name = std::move(name);
  o.type = OptionType::Choice;
  o.default_value = std::move(value);
  o.choices = std::move(choices);
  o.help = std::move(help);
  return o;
}

OptionSpec input_file_option(std::string name, std::string help) {
  OptionSpec o;
  o.name = std::move(name);
  o.type = OptionType::InputFile;
  o.help = std::move(help);
  return o;
}

OptionSpec output_file_option(std::string name, std::string help) {
  OptionSpec o;
  o.name = std::move(name);
  o.type = OptionType::OutputFile;
  o.help = std::move(help);
  return o;
}

const OptionSpec* StageSpec::find_option(const std::string& name) const {
  for (const OptionSpec& o : options)
    if (o.name == name) return &o;
  return nullptr;
}

StageRegistry& StageRegistry::global() {
  static StageRegistry* registry = [] {
    auto* r = new StageRegistry;
    stages::register_builtin_stages(*r);
    return r;
  }();
  return *registry;
}

void StageRegistry::add(StageSpec spec) {
  if (spec.type.empty()) throw Error("a stage needs a type name", "stage registry");
  if (!spec.run) throw Error("a stage needs a run function", "stage registry", spec.type);
  std::string name = spec.type;
  stages_[name] = std::move(spec);
}

const StageSpec* StageRegistry::find(const std::string& type) const {
  const auto it = stages_.find(type);
  return it == stages_.end() ? nullptr : &it->second;
}

std::vector<std::string> StageRegistry::types() const {
  std::vector<std::string> names;
  for (const auto& [name, spec] : stages_) names.push_back(name);
  return names;
}

const OptionValue& StageContext::value(const std::string& name) const {
  const auto it = options_.find(name);
  if (it == options_.end()) throw Error("stage asked for undeclared option '" + name + "'", label_);
  return it->second;
}

bool StageContext::flag(const std::string& name) const { return std::get<bool>(value(name)); }
long long StageContext::integer(const std::string& name) const { return std::get<long long>(value(name)); }
double StageContext::number(const std::string& name) const {
  const OptionValue& v = value(name);
  if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
  return std::get<double>(v);
}
const std::string& StageContext::text(const std::string& name) const { return std::get<std::string>(value(name)); }

const Artifact& StageContext::input(std::size_t i) const {
  if (i >= inputs_.size()) throw Error("missing input " + std::to_string(i + 1), label_);
  return *inputs_[i];
}

const Mesh& StageContext::input_mesh(std::size_t i) const {
  const Artifact& a = input(i);
  if (!a.mesh) throw Error("input '" + a.label + "' holds no mesh", label_);
  return *a.mesh;
}

const PointCloud& StageContext::input_cloud(std::size_t i) const {
  const Artifact& a = input(i);
  if (!a.cloud) throw Error("input '" + a.label + "' holds no point cloud", label_);
  return *a.cloud;
}

WriteOptions StageContext::write_options() const {
  WriteOptions w;
  const auto it = options_.find("overwrite");
  w.overwrite = overwrite_ || (it != options_.end() && std::get<bool>(it->second));
  return w;
}

}  // namespace gmnf
