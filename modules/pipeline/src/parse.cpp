// Reading pipeline files: tabs, syntax, duplicate keys, ${NAME}, include:, sweep:.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include "document.hpp"

namespace fs = std::filesystem;

namespace gmnf::detail {

Diagnostic make_diagnostic(const Location& where, std::string stage, std::string option, std::string message) {
  Diagnostic d;
  d.file = where.file;
  d.line = where.line;
  d.column = where.column;
  d.stage = std::move(stage);
  d.option = std::move(option);
  d.message = std::move(message);
  return d;
}

namespace {

Location at(const std::string& file, const YAML::Mark& mark) {
  Location l;
  l.file = file;
  if (mark.line >= 0) {  // yaml-cpp marks are 0-based; -1 is "no mark"
    l.line = mark.line + 1;
    l.column = mark.column + 1;
  }
  return l;
}

/// Sees what a YAML document holds without building it: its first and last
/// node marks, and whether it is empty (a lone null, as after a trailing '---').
struct DocumentProbe : YAML::EventHandler {
  int events = 0;
  bool only_null = true;
  YAML::Mark first, last;
  bool empty() const { return events == 0 || (events == 1 && only_null); }
  void node(const YAML::Mark& mark, bool is_null) {
    if (events++ == 0) first = mark;
    last = mark;
    only_null = only_null && is_null;
  }
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node(mark, true); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { node(mark, false); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string&) override {
    node(mark, false);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(mark, false);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(mark, false);
  }
  void OnMapEnd() override {}
};

struct Reader {
  const PipelineOptions& options;
  std::vector<Diagnostic>& diagnostics;
  std::vector<std::string> include_stack;  ///< canonical paths being read, for include cycles

  void error(const Location& where, std::string message, std::string option = {}, std::string stage = {}) {
    diagnostics.push_back(make_diagnostic(where, std::move(stage), std::move(option), std::move(message)));
  }

  /// Tabs in indentation are not YAML; report each line and read on with spaces
  /// in their place (one for one, so columns stay right).
  std::string check_tabs(std::string text, const std::string& file) {
    int line = 1;
    bool at_line_start = true;
    int column = 1;
    bool reported_line = false;
    for (char& c : text) {
      if (c == '\n') {
        ++line;
        column = 1;
        at_line_start = true;
        reported_line = false;
        continue;
      }
      if (at_line_start && c == '\t') {
        if (!reported_line) error({file, line, column}, "tab character in indentation (YAML indents with spaces only)");
        reported_line = true;
        c = ' ';
      } else if (c != ' ' && c != '-') {
        at_line_start = false;
      }
      ++column;
    }
    return text;
  }

  bool load(const std::string& text, const std::string& file, YAML::Node& root) {
    if (const std::size_t nul = text.find('\0'); nul != std::string::npos) {
      // yaml-cpp reads on past a NUL with confusing messages: a pipeline is text.
      const std::size_t line_start = text.rfind('\n', nul);
      const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n'));
      const int column = static_cast<int>(nul - (line_start == std::string::npos ? 0 : line_start + 1)) + 1;
      error({file, line, column}, "NUL byte: a pipeline file is YAML text");
      return false;
    }
    try {
      const std::string yaml = check_tabs(text, file);
      root = YAML::Load(yaml);
      // YAML::Load reads the first document only and ignores the rest. Not
      // YAML::LoadAll: after text it cannot read (e.g. "{a: b}, c") yaml-cpp
      // 0.7 returns empty documents forever (found by fuzz_pipeline).
      std::istringstream stream(yaml);
      YAML::Parser parser(stream);
      DocumentProbe first;
      parser.HandleNextDocument(first);
      for (int k = 0; k < 16; ++k) {
        DocumentProbe next;
        if (!parser.HandleNextDocument(next)) return check_duplicates_of(root, file);
        if (!next.empty()) {
          error(next.events ? at(file, next.first) : Location{file, 1, 1},
                "a second YAML document ('---'): a pipeline file holds one");
          return false;
        }
      }
      error(first.events ? at(file, first.last) : Location{file, 1, 1},
            "text after the end of the YAML document that yaml-cpp cannot read (a stray ',', ']' or '}'?)");
      return false;
    } catch (const YAML::DeepRecursion& e) {
      // yaml-cpp (0.7 and later) stops at a parser depth of 2000 (about 500
      // nested lists or maps) instead of overflowing the stack, and calls it a "bad file".
      error(at(file, e.mark), "lists or maps nested too deeply (yaml-cpp's limit is about 500 levels)");
      return false;
    } catch (const YAML::ParserException& e) {
      error(at(file, e.mark), "YAML syntax error: " + e.msg);
      return false;
    } catch (const YAML::Exception& e) {
      error(at(file, e.mark), "YAML error: " + e.msg);
      return false;
    }
    return check_duplicates_of(root, file);
  }

  bool check_duplicates_of(const YAML::Node& root, const std::string& file) {
    std::set<int> visited;
    check_duplicates(root, file, visited);
    return true;
  }

  /// yaml-cpp keeps every pair of a map with a repeated key and lookups see
  /// only one: report the repetition instead. An alias is the node it refers
  /// to (the same mark), so each map or list is looked at once: otherwise
  /// aliases of aliases ("billion laughs") take exponential time.
  void check_duplicates(const YAML::Node& node, const std::string& file, std::set<int>& visited) {
    if ((node.IsMap() || node.IsSequence()) && node.Mark().pos >= 0 && !visited.insert(node.Mark().pos).second)
      return;
    if (node.IsMap()) {
      std::vector<std::pair<std::string, Location>> seen;
      for (auto it = node.begin(); it != node.end(); ++it) {
        const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
        const Location where = at(file, it->first.Mark());
        for (const auto& [name, first] : seen)
          if (name == key) {
            error(where,
                  "duplicate key '" + key + "' (first at line " + std::to_string(first.line) +
                      "); YAML would silently keep only one",
                  key);
            break;
          }
        seen.emplace_back(key, where);
        check_duplicates(it->second, file, visited);
      }
    } else if (node.IsSequence()) {
      for (const auto& item : node) check_duplicates(item, file, visited);
    }
  }

  /// ${NAME} and ${NAME:-default}: --set NAME=value, then the environment, then the default.
  std::string substitute(const std::string& text, const Location& where, const std::string& option, bool& ok) {
    std::string out;
    std::size_t i = 0;
    while (i < text.size()) {
      const std::size_t start = text.find("${", i);
      if (start == std::string::npos) {
        out += text.substr(i);
        break;
      }
      out += text.substr(i, start - i);
      const std::size_t end = text.find('}', start);
      if (end == std::string::npos) {
        error(where, "unterminated ${ in '" + text + "'", option);
        ok = false;
        return text;
      }
      std::string name = text.substr(start + 2, end - start - 2);
      std::string fallback;
      bool has_fallback = false;
      if (const std::size_t dash = name.find(":-"); dash != std::string::npos) {
        fallback = name.substr(dash + 2);
        name = name.substr(0, dash);
        has_fallback = true;
      }
      if (const auto it = options.variables.find(name); it != options.variables.end()) {
        out += it->second;
      } else if (const char* env = options.use_environment ? std::getenv(name.c_str()) : nullptr) {
        out += env;
      } else if (has_fallback) {
        out += fallback;
      } else {
        error(where, "${" + name + "} is not set (use --set " + name + "=VALUE or the environment variable " + name +
                         ", or write ${" + name + ":-DEFAULT})",
              option);
        ok = false;
      }
      i = end + 1;
    }
    return out;
  }

  bool scalar(const YAML::Node& node, const Location& where, const std::string& what, RawValue& out) {
    if (!node || node.IsNull()) {
      error(where, what + " has no value", what);
      return false;
    }
    if (!node.IsScalar()) {
      error(where, what + " must be a single value, not a " + (node.IsMap() ? "map" : "list"), what);
      return false;
    }
    out.where = at(where.file, node.Mark());
    if (out.where.line == 0) out.where = where;
    bool ok = true;
    out.text = substitute(node.Scalar(), out.where, what, ok);
    return ok;
  }

  std::vector<fs::path> include_candidates(const std::string& name, const fs::path& directory) {
    std::vector<fs::path> candidates;
    const fs::path p(name);
    if (p.is_absolute()) return {p};
    if (name.find('/') == std::string::npos && !p.has_extension()) {
      // A preset name: config/NAME.yaml beside the pipeline, one folder up, in the current
      // folder, then in PipelineOptions::preset_directories (an installation's share/gmnf).
      for (const fs::path& base : {directory, directory / "..", fs::path(".")})
        candidates.push_back(base / "config" / (name + ".yaml"));
      for (const fs::path& base : options.preset_directories) candidates.push_back(base / "config" / (name + ".yaml"));
      return candidates;
    }
    candidates.push_back(directory / p);
    candidates.push_back(p);
    return candidates;
  }

  void include(const RawValue& name, const fs::path& directory, Document& doc) {
    std::error_code ec;
    fs::path found;
    for (const fs::path& candidate : include_candidates(name.text, directory))
      if (fs::is_regular_file(candidate, ec)) {
        found = candidate.lexically_normal();
        break;
      }
    if (found.empty()) {
      error(name.where, "include file not found: '" + name.text + "' (a preset name looks for config/" + name.text +
                            ".yaml; a path resolves against the including file's folder, then the current folder)",
            "include");
      return;
    }
    const std::string key = fs::weakly_canonical(found, ec).string();
    for (const std::string& open : include_stack)
      if (open == key) {
        error(name.where, "include cycle: '" + found.string() + "' includes itself", "include");
        return;
      }
    constexpr std::uintmax_t kMaxIncludeBytes = 1 << 20;
    if (const std::uintmax_t bytes = fs::file_size(found, ec); ec || bytes > kMaxIncludeBytes) {
      error(name.where, "include file '" + found.string() + "' is " + (ec ? "unreadable" : "larger than 1 MiB") +
                            " (a preset is a short map of stage options)",
            "include");
      return;
    }
    std::ifstream in(found);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string file = found.string();
    YAML::Node root;
    if (!load(buffer.str(), file, root)) return;
    if (root.IsNull()) return;
    if (!root.IsMap()) {
      error(at(file, root.Mark()), "a preset is a map from stage type (or tag) to options");
      return;
    }
    include_stack.push_back(key);
    for (auto it = root.begin(); it != root.end(); ++it) {
      const std::string selector = it->first.Scalar();
      const Location where = at(file, it->first.Mark());
      if (selector == "include") {
        includes(it->second, where, found.parent_path(), doc);
        continue;
      }
      if (!it->second.IsMap()) {
        error(where, "'" + selector + "' in a preset must map option names to values", selector);
        continue;
      }
      for (auto o = it->second.begin(); o != it->second.end(); ++o) {
        PresetOption p;
        p.selector = selector;
        p.selector_where = where;
        p.preset = file;
        p.option.name = o->first.Scalar();
        p.option.key = at(file, o->first.Mark());
        if (scalar(o->second, p.option.key, p.option.name, p.option.value)) doc.presets.push_back(std::move(p));
      }
    }
    include_stack.pop_back();
  }

  void includes(const YAML::Node& node, const Location& where, const fs::path& directory, Document& doc) {
    if (node.IsSequence()) {
      for (const auto& item : node) {
        RawValue name;
        if (scalar(item, at(where.file, item.Mark()), "include", name)) include(name, directory, doc);
      }
    } else {
      RawValue name;
      if (scalar(node, where, "include", name)) include(name, directory, doc);
    }
  }

  void stage(const YAML::Node& node, std::size_t index, const std::string& file, Document& doc) {
    RawStage s;
    s.where = at(file, node.Mark());
    const std::string label = "stage " + std::to_string(index + 1);
    if (!node.IsMap()) {
      error(s.where, "a stage is a map with at least 'type:'", {}, label);
      doc.stages.push_back(std::move(s));
      return;
    }
    bool has_type = false;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
      const Location where = at(file, it->first.Mark());
      RawValue value;
      if (key == "type") {
        if (scalar(it->second, where, "type", value)) {
          s.type = value.text;
          s.type_where = value.where;
          has_type = true;
        }
      } else if (key == "tag") {
        if (scalar(it->second, where, "tag", value)) {
          s.tag = value.text;
          s.tag_where = value.where;
        }
      } else if (key == "inputs") {
        s.has_inputs = true;
        s.inputs_where = where;
        if (it->second.IsSequence()) {
          // Bind the node first: `it->second` lives in a temporary proxy that a
          // range-for would outlive (AddressSanitizer: stack-use-after-scope).
          const YAML::Node list = it->second;
          for (const auto& item : list)
            if (scalar(item, at(file, item.Mark()), "inputs", value)) s.inputs.push_back(value);
        } else if (scalar(it->second, where, "inputs", value)) {
          s.inputs.push_back(value);
        }
      } else {
        RawOption o;
        o.name = key;
        o.key = where;
        o.has_value = scalar(it->second, where, key, o.value);
        s.options.push_back(std::move(o));  // without a value, still checked for being a known option
      }
    }
    if (!has_type) error(s.where, "stage has no 'type:' (see `gmnf stages`)", "type", label);
    doc.stages.push_back(std::move(s));
  }

  void sweep(const YAML::Node& node, const Location& where, Document& doc) {
    if (!node.IsMap()) {
      error(where, "sweep: maps TAG_OR_TYPE.option to a list of values", "sweep");
      return;
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.Scalar();
      const Location key_where = at(where.file, it->first.Mark());
      if (key == "table") {
        RawValue value;
        if (scalar(it->second, key_where, "table", value)) {
          doc.sweep_table = value.text;
          doc.sweep_table_where = value.where;
        }
        continue;
      }
      SweepAxis axis;
      axis.key = key;
      axis.where = key_where;
      if (!it->second.IsSequence() || it->second.size() == 0) {
        error(key_where, "a sweep entry needs a non-empty list of values, e.g. [0.2, 0.35, 0.5]", key);
        continue;
      }
      const YAML::Node values = it->second;  // not it->second in the range-for: see stage inputs
      for (const auto& item : values) {
        RawValue value;
        if (scalar(item, at(where.file, item.Mark()), key, value)) axis.values.push_back(value);
      }
      doc.sweep.push_back(std::move(axis));
    }
  }
};

const std::vector<std::string> kTopLevelKeys = {"pipeline", "include", "sweep", "description"};

}  // namespace

Document parse_document(const std::string& text, const std::string& file, const std::string& directory,
                        const PipelineOptions& options) {
  Document doc;
  doc.file = file;
  Reader reader{options, doc.diagnostics, {}};
  if (fs::exists(file)) {
    std::error_code ec;
    reader.include_stack.push_back(fs::weakly_canonical(file, ec).string());
  }
  YAML::Node root;
  if (!reader.load(text, file, root)) {
    doc.unreadable = true;
    return doc;
  }
  if (!root.IsMap()) {
    reader.error(at(file, root.Mark()).line ? at(file, root.Mark()) : Location{file, 1, 1},
                 "a pipeline file is a map with a 'pipeline:' list of stages");
    doc.unreadable = true;
    return doc;
  }
  bool has_pipeline = false;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.Scalar();
    const Location where = at(file, it->first.Mark());
    if (key == "pipeline") {
      has_pipeline = true;
      if (!it->second.IsSequence()) {
        reader.error(where, "'pipeline:' must be a list of stages (each item starts with '- type:')", "pipeline");
        continue;
      }
      std::size_t index = 0;
      const YAML::Node stages = it->second;  // not it->second in the range-for: see stage inputs
      for (const auto& item : stages) reader.stage(item, index++, file, doc);
    } else if (key == "include") {
      reader.includes(it->second, where, directory, doc);
    } else if (key == "sweep") {
      reader.sweep(it->second, where, doc);
    } else if (key == "description") {
      // free text
    } else {
      const std::string near = nearest_name(key, kTopLevelKeys);
      reader.error(where,
                   "unknown top-level key '" + key + "'" +
                       (near.empty() ? " (expected pipeline, include, sweep or description)"
                                     : "; did you mean '" + near + "'?"),
                   key);
    }
  }
  if (!has_pipeline) {
    reader.error({file, 1, 1}, "no 'pipeline:' list of stages", "pipeline");
    doc.unreadable = true;
  }
  return doc;
}

}  // namespace gmnf::detail
