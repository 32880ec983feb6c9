// Validation before anything runs: stage types, options, inputs, cycles, files.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "pipeline_impl.hpp"

namespace fs = std::filesystem;

namespace gmnf {

std::string Diagnostic::to_string() const {
  std::string s = file.empty() ? std::string("<pipeline>") : file;
  if (line > 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
  s += ": ";
  if (!stage.empty()) s += stage + ": ";
  if (!option.empty() && message.find("'" + option + "'") == std::string::npos) s += "option '" + option + "': ";
  s += message;
  // One line: values quoted in messages may hold newlines or other control characters.
  std::string line;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') line += "\\n";
    else if (c == '\t') line += "\\t";
    else if (u < 0x20 || u == 0x7f) {
      static const char* hex = "0123456789abcdef";
      line += std::string("\\x") + hex[u >> 4] + hex[u & 15];
    } else line += c;
  }
  return line;
}

namespace {
std::string summarize(const std::vector<Diagnostic>& diagnostics) {
  std::string s = std::to_string(diagnostics.size()) + " problem" + (diagnostics.size() == 1 ? "" : "s") +
                  " in the pipeline";
  if (!diagnostics.empty()) s += "; first: " + diagnostics.front().to_string();
  return s;
}
}  // namespace

ValidationError::ValidationError(std::vector<Diagnostic> diagnostics)
    : Error(summarize(diagnostics)), diagnostics_(std::move(diagnostics)) {}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::string::npos;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  // Close enough: at most a third of the word wrong (two edits allowed, e.g. a transposition).
  const std::size_t allowed = std::max<std::size_t>(2, std::max(word.size(), best.size()) / 3);
  if (best.empty() || best_distance > allowed || best_distance >= word.size()) {
    // "guided" for "filters.guided": a candidate ending in the word.
    for (const std::string& c : candidates)
      if (c.size() > word.size() && c.compare(c.size() - word.size(), word.size(), word) == 0 &&
          c[c.size() - word.size() - 1] == '.')
        return c;
    return {};
  }
  return best;
}

namespace detail {
namespace {

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string near = nearest_name(word, candidates);
  return near.empty() ? std::string() : "; did you mean '" + near + "'?";
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Converts text to the option's type; empty `problem` on success.
OptionValue convert(const OptionSpec& spec, const std::string& text, std::string& problem) {
  switch (spec.type) {
    case OptionType::Bool: {
      const std::string t = lower(text);
      if (t == "true" || t == "yes" || t == "on") return true;
      if (t == "false" || t == "no" || t == "off") return false;
      problem = "expected true or false, got '" + text + "'";
      return false;
    }
    case OptionType::Int: {
      char* end = nullptr;
      errno = 0;
      const long long v = std::strtoll(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || errno != 0) {
        problem = "expected an integer, got '" + text + "'";
        return 0LL;
      }
      return v;
    }
    case OptionType::Double: {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(v)) {
        problem = "expected a number, got '" + text + "'";
        return 0.0;
      }
      return v;
    }
    case OptionType::Choice:
      if (std::find(spec.choices.begin(), spec.choices.end(), text) == spec.choices.end()) {
        problem = "expected " + spec.range_text() + ", got '" + text + "'" + did_you_mean(text, spec.choices);
      }
      return text;
    case OptionType::InputFile:
    case OptionType::OutputFile:
      if (text.empty()) problem = "expected a file name";
      return text;
    case OptionType::String: return text;
  }
  return text;
}

std::string check_range(const OptionSpec& spec, const OptionValue& value) {
  double v;
  if (const auto* i = std::get_if<long long>(&value)) v = static_cast<double>(*i);
  else if (const auto* d = std::get_if<double>(&value)) v = *d;
  else return {};
  const bool below = spec.min_exclusive ? !(v > spec.min) : v < spec.min;
  if (below || v > spec.max)
    return "out of range: " + format_option_value(value) + " is not " + spec.range_text();
  return {};
}

struct Entry {
  OptionValue value;
  std::string source;
  Location where;
};

struct Assignment {
  std::string selector;
  std::string option;
  RawValue value;
  Location key;
  std::string source;
};

bool split_key(const std::string& key, std::string& selector, std::string& option) {
  const std::size_t dot = key.rfind('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == key.size()) return false;
  selector = key.substr(0, dot);
  option = key.substr(dot + 1);
  return true;
}

std::string stage_name(std::size_t index, const RawStage& s) {
  std::string name = "stage " + std::to_string(index + 1);
  if (!s.type.empty()) name += " (" + s.type + (s.tag.empty() ? "" : ", tag '" + s.tag + "'") + ")";
  return name;
}

std::string canonical_key(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p).lexically_normal().string() : c.string();
}

fs::path sweep_output_name(const fs::path& path, std::size_t index, std::size_t count) {
  const std::size_t width = std::to_string(count).size();
  std::string number = std::to_string(index + 1);
  number.insert(0, width - number.size(), '0');
  return path.parent_path() / (path.stem().string() + "_sweep" + number + path.extension().string());
}

}  // namespace

std::string Combination::describe(const Document& doc) const {
  std::string s;
  for (std::size_t a = 0; a < doc.sweep.size() && a < choice.size(); ++a)
    s += (a ? ", " : "") + doc.sweep[a].key + "=" + doc.sweep[a].values[choice[a]].text;
  return s;
}

std::size_t combination_count(const Document& doc) {
  std::size_t count = 1;
  for (const SweepAxis& axis : doc.sweep) {
    const std::size_t n = std::max<std::size_t>(1, axis.values.size());
    if (count > std::numeric_limits<std::size_t>::max() / n) return std::numeric_limits<std::size_t>::max();
    count *= n;
  }
  return count;
}

std::vector<Combination> combinations(const Document& doc) {
  const std::size_t count = combination_count(doc);
  if (count > kMaxCombinations) throw Error("the sweep has more than " + std::to_string(kMaxCombinations) + " combinations", doc.file);
  std::vector<Combination> out(count);
  for (std::size_t k = 0; k < count; ++k) {
    out[k].index = k;
    out[k].choice.resize(doc.sweep.size());
    std::size_t rest = k;
    for (std::size_t a = doc.sweep.size(); a-- > 0;) {  // last axis varies fastest
      const std::size_t n = std::max<std::size_t>(1, doc.sweep[a].values.size());
      out[k].choice[a] = rest % n;
      rest /= n;
    }
  }
  return out;
}

fs::path sweep_table_stem(const Pipeline::Impl& impl) {
  if (!impl.doc.sweep_table.empty()) return impl.doc.sweep_table;
  return fs::path(impl.name).stem().string() + "_sweep";
}

Resolution resolve(const Pipeline::Impl& impl, const Combination& combination, std::size_t combination_count) {
  const Document& doc = impl.doc;
  const StageRegistry& registry = impl.registry();
  Resolution result;
  auto error = [&](const Location& where, const std::string& stage, const std::string& option, std::string message) {
    result.diagnostics.push_back(make_diagnostic(where, stage, option, std::move(message)));
  };
  const std::size_t n = doc.stages.size();
  if (n == 0 && !doc.unreadable) error({doc.file, 1, 1}, "", "pipeline", "the pipeline has no stages");

  // Stage types and tags.
  std::vector<const StageSpec*> specs(n, nullptr);
  std::map<std::string, std::size_t> tags;
  std::set<std::string> types_present;
  std::vector<std::string> all_tags;
  for (std::size_t i = 0; i < n; ++i) {
    const RawStage& s = doc.stages[i];
    if (!s.type.empty()) {
      specs[i] = registry.find(s.type);
      if (specs[i]) types_present.insert(s.type);
      else
        error(s.type_where, stage_name(i, s), "type",
              "unknown stage type '" + s.type + "'" + did_you_mean(s.type, registry.types()) +
                  " (`gmnf stages` lists them)");
    }
    if (!s.tag.empty()) {
      const bool valid_tag = std::all_of(s.tag.begin(), s.tag.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
      });
      if (!valid_tag) error(s.tag_where, stage_name(i, s), "tag", "a tag uses letters, digits, '_' and '-' only");
      if (const auto it = tags.find(s.tag); it != tags.end())
        error(s.tag_where, stage_name(i, s), "tag",
              "tag '" + s.tag + "' is already used by stage " + std::to_string(it->second + 1));
      else
        tags[s.tag] = i;
      all_tags.push_back(s.tag);
    }
  }

  // Option assignments, weakest first: presets (type, then tag), the stage's
  // own keys, --set (type, then tag), then the sweep combination.
  std::vector<Assignment> command_line;
  for (const auto& [key, value] : impl.options.overrides) {
    Assignment a;
    a.key = {"--set", 0, 0};
    a.value = {value, a.key};
    a.source = "--set";
    if (!split_key(key, a.selector, a.option)) {
      error(a.key, "", key, "--set " + key + "=...: expected TAG_OR_TYPE.option=value or NAME=value");
      continue;
    }
    if (!types_present.count(a.selector) && !tags.count(a.selector)) {
      std::vector<std::string> names(types_present.begin(), types_present.end());
      names.insert(names.end(), all_tags.begin(), all_tags.end());
      error(a.key, "", key,
            "--set " + key + ": no stage has the tag or type '" + a.selector + "'" + did_you_mean(a.selector, names));
      continue;
    }
    command_line.push_back(a);
  }
  std::vector<Assignment> sweep;
  for (std::size_t axis = 0; axis < doc.sweep.size() && axis < combination.choice.size(); ++axis) {
    const SweepAxis& ax = doc.sweep[axis];
    Assignment a;
    a.key = ax.where;
    a.source = "sweep";
    if (!split_key(ax.key, a.selector, a.option)) {
      error(ax.where, "", ax.key, "a sweep key is TAG_OR_TYPE.option (or 'table')");
      continue;
    }
    if (!types_present.count(a.selector) && !tags.count(a.selector)) {
      std::vector<std::string> names(types_present.begin(), types_present.end());
      names.insert(names.end(), all_tags.begin(), all_tags.end());
      error(ax.where, "", ax.key, "no stage has the tag or type '" + a.selector + "'" + did_you_mean(a.selector, names));
      continue;
    }
    if (ax.values.empty()) continue;
    a.value = ax.values[combination.choice[axis]];
    sweep.push_back(a);
  }

  // Presets for types that no stage uses are still checked against the type.
  for (const PresetOption& p : doc.presets) {
    const StageSpec* spec = registry.find(p.selector);
    if (!spec) {
      if (p.selector.find('.') != std::string::npos)
        error(p.selector_where, "", p.selector,
              "unknown stage type '" + p.selector + "'" + did_you_mean(p.selector, registry.types()));
      continue;
    }
    std::vector<std::string> names;
    for (const OptionSpec& o : spec->options) names.push_back(o.name);
    const OptionSpec* o = spec->find_option(p.option.name);
    if (!o) {
      error(p.option.key, p.selector, p.option.name,
            "unknown option '" + p.option.name + "'" + did_you_mean(p.option.name, names));
      continue;
    }
    std::string problem;
    const OptionValue v = convert(*o, p.option.value.text, problem);
    if (problem.empty()) problem = check_range(*o, v);
    if (!problem.empty()) error(p.option.value.where, p.selector, p.option.name, problem);
  }

  std::vector<std::map<std::string, Entry>> values(n);
  for (std::size_t i = 0; i < n; ++i) {
    const RawStage& s = doc.stages[i];
    const StageSpec* spec = specs[i];
    if (!spec) continue;
    const std::string name = stage_name(i, s);
    std::vector<std::string> option_names;
    for (const OptionSpec& o : spec->options) option_names.push_back(o.name);
    auto& v = values[i];
    std::set<std::string> given_without_value;
    for (const OptionSpec& o : spec->options)
      if (o.default_value) v[o.name] = {*o.default_value, "default", {}};
    auto assign = [&](const std::string& option, const RawValue& raw, const Location& key, const std::string& source,
                      bool report_unknown) {
      const OptionSpec* o = spec->find_option(option);
      if (!o) {
        if (report_unknown)
          error(key, name, option,
                "unknown option '" + option + "' for " + s.type + did_you_mean(option, option_names) +
                    " (`gmnf stages " + s.type + "` lists them)");
        return;
      }
      std::string problem;
      const OptionValue value = convert(*o, raw.text, problem);
      if (problem.empty()) problem = check_range(*o, value);
      if (!problem.empty()) {
        if (report_unknown) error(raw.where, name, option, problem);
        return;
      }
      v[option] = {value, source, raw.where};
    };
    for (int pass = 0; pass < 2; ++pass)
      for (const PresetOption& p : doc.presets)
        if (p.selector == (pass == 0 ? s.type : s.tag) && !p.selector.empty())
          assign(p.option.name, p.option.value, p.option.key, "preset " + p.preset, false);  // reported above
    for (const RawOption& o : s.options) {
      if (o.has_value) assign(o.name, o.value, o.key, "pipeline", true);
      else if (!spec->find_option(o.name)) assign(o.name, o.value, o.key, "pipeline", true);  // unknown too
      else given_without_value.insert(o.name);  // its problem was reported while reading
    }
    for (const std::vector<Assignment>* list : {&command_line, &sweep})
      for (int pass = 0; pass < 2; ++pass)
        for (const Assignment& a : *list)
          if (a.selector == (pass == 0 ? s.type : s.tag) && !a.selector.empty())
            assign(a.option, a.value, a.key, a.source, true);
    bool complete = true;
    for (const OptionSpec& o : spec->options)
      if (!v.count(o.name)) {
        complete = false;
        if (given_without_value.count(o.name)) continue;
        error(s.where, name, o.name, "option '" + o.name + "' is required (" + o.help + ")");
      }
    if (complete && spec->check) {
      std::map<std::string, OptionValue> resolved;
      for (const auto& [key, entry] : v) resolved[key] = entry.value;
      try {
        spec->check(StageContext(std::move(resolved)));
      } catch (const std::exception& e) {
        error(s.type_where.line ? s.type_where : s.where, name, "", e.what());
      }
    }
  }

  // Inputs: explicit tags, or the previous stage (implicit chaining).
  std::vector<std::vector<std::size_t>> inputs(n);
  std::vector<bool> inputs_ok(n, true);
  for (std::size_t i = 0; i < n; ++i) {
    const RawStage& s = doc.stages[i];
    const StageSpec* spec = specs[i];
    const std::string name = stage_name(i, s);
    const Location where = s.has_inputs ? s.inputs_where : s.where;
    if (s.has_inputs) {
      for (const RawValue& tag : s.inputs) {
        const auto it = tags.find(tag.text);
        if (it == tags.end()) {
          error(tag.where, name, "inputs",
                "no stage has the tag '" + tag.text + "'" + did_you_mean(tag.text, all_tags));
          inputs_ok[i] = false;
        } else if (it->second == i) {
          error(tag.where, name, "inputs", "cycle: the stage takes its own output '" + tag.text + "'");
          inputs_ok[i] = false;
        } else {
          inputs[i].push_back(it->second);
        }
      }
    }
    if (!spec) continue;
    const std::size_t wanted = spec->inputs.size();
    if (wanted == 0) {
      if (s.has_inputs && !s.inputs.empty()) error(where, name, "inputs", s.type + " takes no inputs");
      inputs[i].clear();
      continue;
    }
    std::string slot_names;
    for (std::size_t k = 0; k < wanted; ++k) slot_names += (k ? ", " : "") + spec->inputs[k].name;
    if (!s.has_inputs) {
      if (i == 0) {
        error(s.where, name, "inputs",
              s.type + " needs an input (" + slot_names + ") but is the first stage; start with a reader");
        inputs_ok[i] = false;
      } else if (wanted > 1) {
        error(s.where, name, "inputs",
              s.type + " needs " + std::to_string(wanted) + " inputs (" + slot_names + "); list their tags with inputs:");
        inputs_ok[i] = false;
      } else {
        inputs[i].push_back(i - 1);
      }
    } else if (inputs_ok[i]) {
      const std::size_t given = s.inputs.size();
      if (spec->variadic_inputs ? given < wanted : given != wanted) {
        error(where, name, "inputs",
              s.type + " takes " + (spec->variadic_inputs ? "at least " : "") + std::to_string(wanted) + " input" +
                  (wanted == 1 ? "" : "s") + " (" + slot_names + "), got " + std::to_string(given));
        inputs_ok[i] = false;
      }
    }
  }

  // Execution order (Kahn, earliest stage first); what remains is a cycle.
  std::vector<std::size_t> order;
  {
    std::vector<std::size_t> pending(n, 0);
    for (std::size_t i = 0; i < n; ++i) pending[i] = inputs[i].size();
    std::vector<bool> done(n, false);
    for (bool progress = true; progress;) {
      progress = false;
      for (std::size_t i = 0; i < n; ++i) {
        if (done[i]) continue;
        bool ready = true;
        for (std::size_t j : inputs[i]) ready = ready && done[j];
        if (!ready) continue;
        done[i] = true;
        order.push_back(i);
        progress = true;
        break;
      }
    }
    if (order.size() < n) {
      // Walk back along inputs from a stuck stage until a stage repeats.
      std::size_t start = 0;
      while (done[start]) ++start;
      std::vector<std::size_t> path;
      std::vector<int> seen(n, -1);
      std::size_t current = start;
      while (seen[current] < 0) {
        seen[current] = static_cast<int>(path.size());
        path.push_back(current);
        for (std::size_t j : inputs[current])
          if (!done[j]) {
            current = j;
            break;
          }
      }
      // Each stage of `cycle` takes the output of the next; start at the first in the file.
      std::vector<std::size_t> cycle(path.begin() + seen[current], path.end());
      std::rotate(cycle.begin(), std::min_element(cycle.begin(), cycle.end()), cycle.end());
      auto label = [&doc](std::size_t k) {
        const RawStage& s = doc.stages[k];
        return s.tag.empty() ? "stage " + std::to_string(k + 1) : "'" + s.tag + "'";
      };
      std::string text;
      for (std::size_t k : cycle) text += label(k) + " <- ";
      text += label(cycle.front());
      const RawStage& first = doc.stages[cycle.front()];
      error(first.has_inputs ? first.inputs_where : first.where, stage_name(cycle.front(), first), "inputs",
            "cycle between stages (each takes the output of the next): " + text);
    }
  }

  // Artifact kinds along the graph.
  std::vector<unsigned> kinds(n, kCloud | kMesh | kMetrics);  // unknown stages: anything, no cascades
  for (std::size_t i : order) {
    const StageSpec* spec = specs[i];
    if (!spec) continue;
    const RawStage& s = doc.stages[i];
    if (inputs_ok[i])
      for (std::size_t k = 0; k < inputs[i].size(); ++k) {
        const InputSpec& slot = spec->inputs[std::min(k, spec->inputs.size() - 1)];
        const std::size_t from = inputs[i][k];
        if ((kinds[from] & slot.kinds) == 0) {
          const RawStage& f = doc.stages[from];
          error(s.has_inputs ? s.inputs[k].where : s.where, stage_name(i, s), "inputs",
                "input '" + slot.name + "' must be a " + describe_kinds(slot.kinds) + ", but " +
                    stage_name(from, f) + " gives " + describe_kinds(kinds[from]));
        }
      }
    kinds[i] = spec->passes_input ? (inputs[i].empty() ? 0u : kinds[inputs[i][0]]) : spec->produces;
  }

  // Files: inputs exist; outputs go to existing folders, never over an input,
  // and replace an existing file only with --overwrite or `overwrite: true`.
  std::set<std::string> input_files;
  for (std::size_t i = 0; i < n; ++i) {
    if (!specs[i]) continue;
    for (const OptionSpec& o : specs[i]->options) {
      if (o.type != OptionType::InputFile || !values[i].count(o.name)) continue;
      const Entry& e = values[i][o.name];
      const fs::path path = std::get<std::string>(e.value);
      std::error_code ec;
      if (!fs::is_regular_file(path, ec))
        error(e.where.line ? e.where : doc.stages[i].where, stage_name(i, doc.stages[i]), o.name,
              "input file not found: '" + path.string() + "' (relative paths resolve against the current folder " +
                  fs::current_path(ec).string() + ")");
      else
        input_files.insert(canonical_key(path));
    }
  }
  std::map<std::string, std::size_t> outputs;
  for (std::size_t i = 0; i < n; ++i) {
    if (!specs[i]) continue;
    const bool overwrite = impl.options.overwrite ||
                           (values[i].count("overwrite") && std::get_if<bool>(&values[i]["overwrite"].value) &&
                            std::get<bool>(values[i]["overwrite"].value));
    for (const OptionSpec& o : specs[i]->options) {
      if (o.type != OptionType::OutputFile || !values[i].count(o.name)) continue;
      Entry& e = values[i][o.name];
      fs::path path = std::get<std::string>(e.value);
      if (combination_count > 1) {
        path = sweep_output_name(path, combination.index, combination_count);
        e.value = path.string();
      }
      const Location where = e.where.line ? e.where : doc.stages[i].where;
      const std::string name = stage_name(i, doc.stages[i]);
      const std::string key = canonical_key(path);
      std::error_code ec;
      const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
      if (input_files.count(key)) {
        error(where, name, o.name, "'" + path.string() + "' is an input of this pipeline and is never overwritten");
      } else if (!fs::is_directory(folder, ec)) {
        error(where, name, o.name, "output folder does not exist: '" + folder.string() + "'");
      } else if (fs::exists(path, ec) && !overwrite) {
        error(where, name, o.name,
              "output file exists: '" + path.string() + "' (use --overwrite or 'overwrite: true' to replace it)");
      }
      if (const auto it = outputs.find(key); it != outputs.end() && it->second != i)
        error(where, name, o.name, "'" + path.string() + "' is also written by stage " + std::to_string(it->second + 1));
      outputs[key] = i;
      result.outputs.push_back(path);
    }
  }

  // The plan, in execution order.
  for (std::size_t i : order) {
    const RawStage& s = doc.stages[i];
    PlannedStage p;
    p.index = i;
    p.type = s.type;
    p.tag = s.tag;
    p.label = s.tag.empty() ? s.type + "#" + std::to_string(i + 1) : s.tag;
    p.inputs = inputs[i];
    if (specs[i])
      for (const OptionSpec& o : specs[i]->options)
        if (values[i].count(o.name)) p.options.push_back({o.name, values[i][o.name].value, values[i][o.name].source});
    result.plan.stages.push_back(std::move(p));
  }
  return result;
}

}  // namespace detail

Pipeline::Pipeline(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Pipeline::Pipeline(Pipeline&&) noexcept = default;
Pipeline& Pipeline::operator=(Pipeline&&) noexcept = default;
Pipeline::~Pipeline() = default;

Pipeline Pipeline::from_file(const std::filesystem::path& path, PipelineOptions options) {
  auto impl = std::make_unique<Impl>();
  impl->options = std::move(options);
  impl->name = path.string();
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || fs::is_directory(path, ec)) {
    impl->doc.file = impl->name;
    impl->doc.unreadable = true;
    impl->doc.diagnostics.push_back(
        detail::make_diagnostic({impl->name, 0, 0}, "", "", "cannot read the pipeline file (does it exist?)"));
    return Pipeline(std::move(impl));
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  const fs::path directory = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  impl->doc = detail::parse_document(buffer.str(), impl->name, directory.string(), impl->options);
  return Pipeline(std::move(impl));
}

Pipeline Pipeline::from_string(const std::string& yaml, PipelineOptions options, std::string name) {
  auto impl = std::make_unique<Impl>();
  impl->options = std::move(options);
  impl->name = std::move(name);
  impl->doc = detail::parse_document(yaml, impl->name, ".", impl->options);
  return Pipeline(std::move(impl));
}

const std::string& Pipeline::name() const { return impl_->name; }

std::size_t Pipeline::combinations() const { return detail::combination_count(impl_->doc); }

std::vector<Diagnostic> Pipeline::validate() const {
  std::vector<Diagnostic> all = impl_->doc.diagnostics;
  if (impl_->doc.unreadable) return all;
  if (const std::size_t count = detail::combination_count(impl_->doc); count > detail::kMaxCombinations) {
    // Each combination is validated and run: refuse before allocating them.
    const detail::SweepAxis& first = impl_->doc.sweep.front();
    all.push_back(detail::make_diagnostic(
        first.where, "", "sweep",
        "the sweep has " +
            (count == std::numeric_limits<std::size_t>::max() ? std::string("too many") : std::to_string(count)) +
            " combinations (the product of its list lengths); at most " + std::to_string(detail::kMaxCombinations) +
            " runs per pipeline"));
    return all;
  }
  std::set<std::string> seen;
  for (const Diagnostic& d : all) seen.insert(d.to_string());
  const auto combos = detail::combinations(impl_->doc);
  for (const detail::Combination& c : combos) {
    detail::Resolution r = detail::resolve(*impl_, c, combos.size());
    for (Diagnostic& d : r.diagnostics)
      if (seen.insert(d.to_string()).second) all.push_back(std::move(d));
  }
  if (combos.size() > 1) {
    const fs::path stem = detail::sweep_table_stem(*impl_);
    for (const char* ext : {".csv", ".md"}) {
      const fs::path table = stem.string() + ext;
      std::error_code ec;
      if (fs::exists(table, ec) && !impl_->options.overwrite)
        all.push_back(detail::make_diagnostic(
            impl_->doc.sweep_table_where.line ? impl_->doc.sweep_table_where : detail::Location{impl_->doc.file, 0, 0},
            "", "sweep", "sweep table exists: '" + table.string() + "' (use --overwrite to replace it)"));
    }
  }
  // Order by file and position, so that messages read top to bottom.
  std::stable_sort(all.begin(), all.end(), [](const Diagnostic& a, const Diagnostic& b) {
    if (a.file != b.file) return false;
    return std::tie(a.line, a.column) < std::tie(b.line, b.column);
  });
  return all;
}

Plan Pipeline::plan() const {
  std::vector<Diagnostic> problems = validate();
  if (!problems.empty()) throw ValidationError(std::move(problems));
  const auto combos = detail::combinations(impl_->doc);
  return detail::resolve(*impl_, combos.front(), combos.size()).plan;
}

std::string Plan::describe() const {
  std::ostringstream out;
  std::map<std::size_t, std::string> labels;
  for (const PlannedStage& s : stages) labels[s.index] = s.label;
  for (const PlannedStage& s : stages) {
    out << s.index + 1 << ". " << s.type;
    if (!s.tag.empty()) out << "  [tag " << s.tag << "]";
    if (!s.inputs.empty()) {
      out << "  <- ";
      for (std::size_t k = 0; k < s.inputs.size(); ++k) out << (k ? ", " : "") << labels[s.inputs[k]];
    }
    out << "\n";
    std::size_t width = 0;
    for (const ResolvedOption& o : s.options) width = std::max(width, o.name.size());
    for (const ResolvedOption& o : s.options) {
      out << "     " << o.name << std::string(width - o.name.size(), ' ') << " = " << format_option_value(o.value)
          << "   (" << o.source << ")\n";
    }
  }
  return out.str();
}

nlohmann::json detail::option_json(const OptionValue& v) {
  if (const auto* b = std::get_if<bool>(&v)) return *b;
  if (const auto* i = std::get_if<long long>(&v)) return *i;
  if (const auto* d = std::get_if<double>(&v)) return *d;
  return std::get<std::string>(v);
}

nlohmann::json Plan::to_json() const {
  nlohmann::json out = nlohmann::json::array();
  std::map<std::size_t, std::string> labels;
  for (const PlannedStage& s : stages) labels[s.index] = s.label;
  for (const PlannedStage& s : stages) {
    nlohmann::json j;
    j["index"] = s.index + 1;
    j["type"] = s.type;
    j["label"] = s.label;
    if (!s.tag.empty()) j["tag"] = s.tag;
    j["inputs"] = nlohmann::json::array();
    for (std::size_t k : s.inputs) j["inputs"].push_back(labels[k]);
    j["options"] = nlohmann::json::object();
    j["option_sources"] = nlohmann::json::object();
    for (const ResolvedOption& o : s.options) {
      j["options"][o.name] = detail::option_json(o.value);
      j["option_sources"][o.name] = o.source;
    }
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace gmnf

namespace gmnf {

StageRunResult run_stage(const std::string& type, const std::vector<std::pair<std::string, std::string>>& options,
                         const std::vector<Artifact>& inputs, const Progress& progress,
                         const StageRegistry* registry) {
  const StageRegistry& stages = registry ? *registry : StageRegistry::global();
  const StageSpec* spec = stages.find(type);
  if (!spec) throw Error("unknown stage type '" + type + "'" + detail::did_you_mean(type, stages.types()));
  std::map<std::string, OptionValue> values;
  for (const auto& [name, text] : options) {
    const OptionSpec* option = spec->find_option(name);
    if (!option) {
      std::vector<std::string> names;
      for (const OptionSpec& o : spec->options) names.push_back(o.name);
      throw Error(type + ": unknown option '" + name + "'" + detail::did_you_mean(name, names));
    }
    std::string problem;
    OptionValue value = detail::convert(*option, text, problem);
    if (problem.empty()) problem = detail::check_range(*option, value);
    if (!problem.empty()) throw Error(type + ": option '" + name + "': " + problem);
    values[name] = std::move(value);
  }
  for (const OptionSpec& option : spec->options)
    if (!values.count(option.name)) {
      if (!option.default_value) throw Error(type + ": option '" + option.name + "' is required");
      values[option.name] = *option.default_value;
    }
  const std::size_t slots = spec->inputs.size();
  if (spec->variadic_inputs ? inputs.size() < slots : inputs.size() != slots)
    throw Error(type + ": takes " + std::to_string(slots) + (spec->variadic_inputs ? " or more" : "") +
                " inputs, got " + std::to_string(inputs.size()));
  StageContext ctx(std::move(values));
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const unsigned wanted = spec->inputs[std::min(i, slots - 1)].kinds;
    if ((inputs[i].kinds() & wanted) == 0)
      throw Error(type + ": input " + std::to_string(i + 1) + " (" + spec->inputs[std::min(i, slots - 1)].name +
                  ") is of the wrong kind");
    ctx.inputs_.push_back(&inputs[i]);
  }
  ctx.label_ = type;
  ctx.progress_ = progress;
  if (spec->check) spec->check(ctx);
  StageRunResult result;
  result.output = spec->run(ctx);
  result.parameters = std::move(ctx.parameters_);
  result.warnings = std::move(ctx.warnings_);
  return result;
}

}  // namespace gmnf
