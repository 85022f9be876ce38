#include "shoal/study/study.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "shoal/config/config.hpp"
#include "shoal/options/toml.hpp"
#include "sweep_internal.hpp"

namespace shoal::study {

namespace fs = std::filesystem;
using detail::KeyInfo;
using detail::Section;
using options::Kind;

namespace detail {

namespace {

template <class O>
void add_keys(std::vector<KeyInfo>& keys, const std::vector<options::Option<O>>& list,
              Section section) {
  const O defaults{};
  for (const options::Option<O>& o : list)
    if (o.spec.in_config && !managed_key(o.spec.key) && o.spec.key != "seed")
      keys.push_back({o.spec.key, section, o.spec.kind, o.get(defaults), o.spec.aliases});
}

toml::table to_table(const Options& options) {
  toml::table t;
  for (const auto& [key, value] : options)
    std::visit([&, k = key](const auto& v) { t.insert(k, v); }, value);
  return t;
}

}  // namespace

const std::vector<KeyInfo>& study_keys() {
  static const std::vector<KeyInfo> keys = [] {
    std::vector<KeyInfo> k;
    add_keys(k, run_options(), Section::run);
    add_keys(k, analyze_options(), Section::analyze);
    k.push_back({"seed", Section::run, Kind::integer, Value(std::int64_t(RunOptions{}.seed))});
    return k;
  }();
  return keys;
}

const KeyInfo* find_key(const std::string& key) {
  for (const KeyInfo& k : study_keys())
    if (k.key == key || std::find(k.aliases.begin(), k.aliases.end(), key) != k.aliases.end())
      return &k;
  return nullptr;
}

bool managed_key(const std::string& key) {
  for (const char* k : {"out", "overwrite", "quiet", "restart", "init", "config", "input", "json"})
    if (key == k) return true;
  return false;
}

std::pair<RunOptions, analysis::AnalyzeOptions> resolve(const Run& run) {
  RunOptions r = run_options_from(to_table(run.run), "this run");
  r.out = "run.h5";
  return {r, analyze_options_from(to_table(run.analyze), "this run")};
}

std::string config_text(const Run& run) {
  const auto [r, a] = resolve(run);
  return config_toml(r, a);
}

Options baseline(const Study& study, Section section) {
  Options o;
  for (const KeyInfo& k : study_keys())
    if (k.section == section && k.default_value) o[k.key] = *k.default_value;
  for (const auto& [key, value] : (section == Section::run ? study.run : study.analyze))
    o[key] = value;
  return o;
}

}  // namespace detail

namespace {

using options::display;

/// "; did you mean 'save-every'?" for a misspelt key: the suggestion of the options model, which
/// config files get too (options::nearest); "" if no candidate is close.
std::string suggestion(const std::string& key, const std::vector<std::string>& candidates) {
  const std::string guess = options::nearest(key, candidates);
  return guess.empty() ? "" : "; did you mean '" + guess + "'?";
}

/// The study keys of one section, or of both (a grid's keys), and any extra names.
std::vector<std::string> key_names(std::optional<Section> section,
                                   std::initializer_list<const char*> extra = {}) {
  std::vector<std::string> names;
  for (const KeyInfo& k : detail::study_keys())
    if (!section || k.section == *section) names.push_back(k.key);
  names.insert(names.end(), extra.begin(), extra.end());
  return names;
}

/// The first of the table's names for the key k (its own or an alias), in the table's order.
std::string first_name(const toml::table& table, const KeyInfo& k) {
  for (const auto& [name, node] : table)
    if (detail::find_key(std::string(name.str())) == &k) return std::string(name.str());
  return k.key;
}

std::string where(const fs::path& file, const toml::source_region& at) {
  return file.string() + ":" + std::to_string(at.begin.line);
}

/// The node's value as the key's kind wants it (an integer is a valid float). Throws StudyError.
Value typed(const toml::node& node, const KeyInfo& k, const std::string& context) {
  try {
    return options::from_toml(options::Spec{k.key, k.kind}, node, context + ": key '" + k.key + "'");
  } catch (const UsageError& e) {
    throw StudyError(e.what());
  }
}

/// A decimal number's text: its digits after the point, or -1 if written with an exponent.
int decimals(const std::string& text) {
  if (text.find_first_of("eE") != std::string::npos) return -1;
  const std::size_t point = text.find('.');
  return point == std::string::npos ? 0 : int(text.size() - point - 1);
}

bool parse_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

/// The values a grid's key takes: a list, a range string or one value.
std::vector<Value> values_of(const toml::node& node, const KeyInfo& k, const std::string& context) {
  std::vector<Value> values;
  if (const toml::array* list = node.as_array()) {
    if (list->empty()) throw StudyError(context + ": key '" + k.key + "' is an empty list");
    for (const toml::node& item : *list) values.push_back(typed(item, k, context));
  } else if (node.is_string() && node.as_string()->get().find(':') != std::string::npos) {
    const std::string text = node.as_string()->get();
    if (k.kind != Kind::integer && k.kind != Kind::real)
      throw StudyError(context + ": key '" + k.key + "' takes no range (got \"" + text + "\")");
    try {
      values = parse_range(text, k.kind == Kind::integer);
    } catch (const StudyError& e) {
      throw StudyError(context + ": key '" + k.key + "': " + e.what());
    }
  } else {
    values.push_back(typed(node, k, context));
  }
  std::set<std::string> seen;
  for (const Value& v : values)
    if (!seen.insert(display(v)).second)
      throw StudyError(context + ": key '" + k.key + "' lists " + display(v) + " twice");
  return values;
}

/// [run] or [analyze]: fixed options, each one value of a key of that section.
Options fixed_options(const toml::table& table, Section section, const fs::path& file,
                      const char* name) {
  Options options;
  for (const auto& [key_, node] : table) {
    const std::string key(key_.str());
    const std::string context = where(file, node.source()) + ": [" + name + "]";
    const KeyInfo* k = detail::find_key(key);
    if (detail::managed_key(key))
      throw StudyError(context + ": key '" + key + "' is set by the sweep for each run");
    const auto section_name = [](Section s) { return s == Section::run ? "run" : "analyze"; };
    if (k == nullptr) {
      // The nearest key of either section, and where it belongs if not here.
      const std::string guess = options::nearest(key, key_names(std::nullopt));
      const KeyInfo* g = guess.empty() ? nullptr : detail::find_key(guess);
      throw StudyError(context + ": unknown key '" + key + "'" +
                       (g ? "; did you mean '" + guess + "'?" +
                                (g->section != section ? std::string(" (it belongs in [") +
                                                             section_name(g->section) + "])"
                                                       : std::string())
                          : std::string()));
    }
    if (k->section != section)
      throw StudyError(context + ": unknown key '" + key + "' (it belongs in [" +
                       section_name(k->section) + "])");
    if (node.is_array())
      throw StudyError(context + ": key '" + key + "' takes one value here (lists go in a [[grid]])");
    if (options.count(k->key))  // under its alias too (Ia and I_a)
      throw StudyError(context + ": keys '" + first_name(table, *k) + "' and '" + key +
                       "' are one option: give it once");
    options[k->key] = typed(node, *k, context);
  }
  return options;
}

Grid read_grid(const toml::table& table, int index, const fs::path& file) {
  Grid grid;
  grid.index = index;
  grid.line = int(table.source().begin.line);
  const std::string context = file.string() + ":" + std::to_string(grid.line) + ": grid " +
                              std::to_string(index);
  std::vector<Axis> axes;
  for (const auto& [key_, node] : table) {
    const std::string key(key_.str());
    const std::string at = where(file, node.source()) + ": grid " + std::to_string(index);
    if (key == "label" || key == "paper_P") {
      std::string text;
      if (const auto* s = node.as_string()) text = s->get();
      else if (node.is_number()) text = display(node.is_integer() ? Value(*node.value<std::int64_t>())
                                                                       : Value(*node.value<double>()));
      else throw StudyError(at + ": key '" + key + "' must be a string");
      (key == "label" ? grid.label : grid.paper_P) = text;
      continue;
    }
    if (key == "seeds") {
      if (table.contains("seed"))
        throw StudyError(at + ": give 'seeds' or 'seed', not both");
      const KeyInfo& seed = *detail::find_key("seed");
      Axis axis{"seed", {}};
      if (const auto* count = node.as_integer()) {
        if (count->get() < 1)
          throw StudyError(at + ": key 'seeds' must be at least 1 (got " +
                           std::to_string(count->get()) + ")");
        for (std::int64_t s = 1; s <= count->get(); ++s) axis.values.push_back(s);
      } else if (node.is_array() || node.is_string()) {
        axis.values = values_of(node, seed, at);
      } else {
        throw StudyError(at + ": key 'seeds' must be a count or a list of seeds");
      }
      axes.push_back(std::move(axis));
      continue;
    }
    if (detail::managed_key(key))
      throw StudyError(at + ": key '" + key + "' is set by the sweep for each run");
    const KeyInfo* k = detail::find_key(key);
    if (k == nullptr)
      throw StudyError(at + ": unknown key '" + key + "'" +
                       suggestion(key, key_names(std::nullopt, {"seeds", "label", "paper_P"})));
    for (const Axis& a : axes)
      if (a.key == k->key)  // under its alias too (Ia and I_a)
        throw StudyError(at + ": keys '" + first_name(table, *k) + "' and '" + key +
                         "' are one option: give it once");
    axes.push_back(Axis{k->key, values_of(node, *k, at)});
  }
  if (axes.empty()) throw StudyError(context + " sets no option: an empty grid");
  // The option list's order, so that a folder's name does not depend on how the file is written.
  for (const KeyInfo& k : detail::study_keys())
    for (Axis& a : axes)
      if (a.key == k.key) grid.axes.push_back(std::move(a));
  return grid;
}

/// The name of a run: its options that differ from the study's fixed ones, then its seed.
std::string run_name(const Options& resolved, const Options& baseline) {
  std::string name;
  for (const KeyInfo& k : detail::study_keys()) {
    const auto it = resolved.find(k.key);
    const auto base = baseline.find(k.key);
    const bool seed = k.key == "seed";
    if (!seed && (it == resolved.end() || (base != baseline.end() && base->second == it->second)))
      continue;
    if (it == resolved.end()) continue;
    std::string value = display(it->second);
    for (char& c : value)
      if (c == '/' || c == ' ' || c == ':' || c == ',') c = '-';
    name += (name.empty() ? "" : "_") + k.key + value;
  }
  return name;
}

}  // namespace

/// A parsed study file -> the study (read_study and parse_study).
Study study_from(const toml::table& root, const fs::path& file);

std::vector<Value> parse_range(const std::string& text, bool integer) {
  const auto bad = [&](const std::string& why) {
    return StudyError("bad range \"" + text + "\": " + why + " (a range is start:stop:step, " +
                      "both ends included, e.g. \"110:540:10\")");
  };
  std::vector<std::string> parts;
  std::size_t at = 0;
  for (std::size_t colon; (colon = text.find(':', at)) != std::string::npos; at = colon + 1)
    parts.push_back(text.substr(at, colon - at));
  parts.push_back(text.substr(at));
  if (parts.size() != 3) throw bad("it needs three numbers");
  double start = 0, stop = 0, step = 0;
  if (!parse_number(parts[0], start) || !parse_number(parts[1], stop) ||
      !parse_number(parts[2], step))
    throw bad("not three numbers");
  if (!(step > 0)) throw bad("the step must be positive");
  if (stop < start) throw bad("the stop is below the start");
  const double count = (stop - start) / step;
  const double whole = std::round(count);
  if (std::abs(count - whole) > 1e-9 * std::max(1.0, count))
    throw bad("the steps do not land on the stop");
  if (whole > 1e6) throw bad("more than a million values");
  std::vector<Value> values;
  if (integer) {
    for (const std::string& p : parts)
      if (p.find_first_not_of("+-0123456789") != std::string::npos)
        throw bad("an integer key takes integers");
    for (std::int64_t i = 0; i <= std::int64_t(whole); ++i)
      values.push_back(std::int64_t(std::llround(start + double(i) * step)));
    return values;
  }
  // The decimal value nearest each start + i step, so that 0.3:0.7:0.2 gives 0.5 and 0.7 exactly
  // as written, not 0.7000000000000001.
  int places = 0;
  for (const std::string& p : parts) places = decimals(p) < 0 ? -1 : std::max(places, decimals(p));
  for (std::int64_t i = 0; i <= std::int64_t(whole); ++i) {
    const double v = i == std::int64_t(whole) ? stop : start + double(i) * step;
    if (places < 0) {
      values.push_back(v);
      continue;
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", places, v);
    values.push_back(std::strtod(buf, nullptr));
  }
  return values;
}

Study parse_study(const std::string& text, const fs::path& file) {
  toml::table root;
  try {
    root = toml::parse(text, file.string());
  } catch (const toml::parse_error& e) {
    throw StudyError(where(file, e.source()) + ": " + std::string(e.description()));
  }
  return study_from(root, file);
}

Study study_from(const toml::table& root, const fs::path& file) {
  Study study;
  study.file = file;
  for (const auto& [key_, node] : root) {
    const std::string key(key_.str());
    const std::string at = where(file, node.source());
    if (key == "name" || key == "description" || key == "out") {
      if (!node.is_string()) throw StudyError(at + ": key '" + key + "' must be a string");
      const std::string value = node.as_string()->get();
      if (key == "name") study.name = value;
      if (key == "description") study.description = value;
      if (key == "out") study.out = file.parent_path() / value;
    } else if (key == "run" || key == "analyze") {
      if (!node.is_table()) throw StudyError(at + ": '" + key + "' must be a table, [" + key + "]");
      (key == "run" ? study.run : study.analyze) = fixed_options(
          *node.as_table(), key == "run" ? Section::run : Section::analyze, file, key.c_str());
    } else if (key == "grid") {
      const toml::array* grids = node.as_array();
      if (grids == nullptr || !grids->is_array_of_tables())
        throw StudyError(at + ": 'grid' must be tables, each starting [[grid]]");
      for (const toml::node& g : *grids)
        study.grids.push_back(read_grid(*g.as_table(), int(study.grids.size()) + 1, file));
    } else {
      throw StudyError(at + ": unknown key '" + key + "'" +
                       suggestion(key, {"name", "description", "out", "run", "analyze", "grid"}) +
                       " (a study has name, description, out, [run], [analyze], [[grid]])");
    }
  }
  if (study.name.empty()) throw StudyError(file.string() + ": the study has no name (name = \"...\")");
  if (study.grids.empty()) throw StudyError(file.string() + ": the study has no [[grid]]");
  if (study.out.empty()) {
    fs::path out = file;
    study.out = out.replace_extension();
  }
  return study;
}

Study read_study(const fs::path& file) {
  toml::table root;
  try {
    root = options::read_toml_file(file.string(), "study file");
  } catch (const UsageError& e) {
    throw StudyError(e.what());
  }
  return study_from(root, file);
}

std::vector<Run> expand(const Study& study) {
  const Options run_base = detail::baseline(study, Section::run);
  const Options analyze_base = detail::baseline(study, Section::analyze);
  std::vector<Run> runs;
  std::map<std::string, std::size_t> by_name;
  for (const Grid& grid : study.grids) {
    std::vector<std::size_t> at(grid.axes.size(), 0);  // an odometer over the axes
    while (true) {
      Run run;
      run.run = run_base;
      run.analyze = analyze_base;
      for (std::size_t a = 0; a < grid.axes.size(); ++a) {
        const Axis& axis = grid.axes[a];
        const KeyInfo& k = *detail::find_key(axis.key);
        (k.section == Section::run ? run.run : run.analyze)[axis.key] = axis.values[at[a]];
      }
      std::string problem;
      try {
        detail::resolve(run);
      } catch (const UsageError& e) {
        problem = e.what();
      }
      if (!problem.empty()) {
        std::string values;
        for (std::size_t a = 0; a < grid.axes.size(); ++a)
          values += (a ? ", " : "") + grid.axes[a].key + " = " +
                    display(grid.axes[a].values[at[a]]);
        throw StudyError(study.file.string() + ":" + std::to_string(grid.line) + ": grid " +
                         std::to_string(grid.index) + " (" + values + "): " + problem);
      }
      Options named = run.run;
      named.insert(run.analyze.begin(), run.analyze.end());
      Options base = run_base;
      base.insert(analyze_base.begin(), analyze_base.end());
      run.name = run_name(named, base);
      run.grids = {grid.index};
      run.N = std::get<std::int64_t>(run.run.at("N"));
      run.steps = steps_to_reach(std::get<double>(run.run.at("T")),
                                 std::get<double>(run.run.at("dt")));  // whole: validated
      const std::int64_t every = std::get<std::int64_t>(run.run.at("save-every"));
      run.frames = run.steps / every + 1 + (run.steps % every != 0);
      const auto found = by_name.find(run.name);
      if (found == by_name.end()) {
        by_name[run.name] = runs.size();
        runs.push_back(std::move(run));
      } else if (runs[found->second].grids.back() != grid.index) {
        runs[found->second].grids.push_back(grid.index);
      }
      // The next point: the last axis varies fastest.
      std::size_t a = grid.axes.size();
      while (a > 0 && ++at[a - 1] == grid.axes[a - 1].values.size()) at[--a] = 0;
      if (a == 0) break;
    }
  }
  return runs;
}

Filter::Filter(const std::string& text) {
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    at = comma + 1;
    if (item.empty()) continue;
    const std::size_t op_at = item.find_first_of("=!<>");
    std::size_t op_end = op_at;
    while (op_end < item.size() && std::string("=!<>").find(item[op_end]) != std::string::npos)
      ++op_end;
    Condition c;
    if (op_at != std::string::npos) {
      c.key = item.substr(0, op_at);
      c.op = item.substr(op_at, op_end - op_at);
    }
    const std::string value = op_at == std::string::npos ? "" : item.substr(op_end);
    const bool known_op = c.op == "=" || c.op == "==" || c.op == "!=" || c.op == "<" ||
                          c.op == "<=" || c.op == ">" || c.op == ">=";
    if (c.key.empty() || !known_op || value.empty())
      throw StudyError("--only: '" + item + "' is not KEY=VALUE (or !=, <, <=, >, >=)");
    if (c.key != "grid" && detail::find_key(c.key) == nullptr)
      throw StudyError("--only: unknown key '" + c.key + "'" +
                       suggestion(c.key, key_names(std::nullopt, {"grid"})));
    if (c.key != "grid") c.key = detail::find_key(c.key)->key;  // I_a: Ia
    double number = 0;
    if (parse_number(value, number)) c.value = number;
    else c.value = value;
    if (c.op == "==") c.op = "=";
    conditions_.push_back(std::move(c));
  }
}

bool Filter::accepts(const Run& run) const {
  for (const Condition& c : conditions_) {
    if (c.key == "grid") {
      const double want = std::holds_alternative<double>(c.value) ? std::get<double>(c.value) : -1;
      bool in = false;
      for (int g : run.grids) in = in || g == want;
      if ((c.op == "=") != in) return false;
      continue;
    }
    const Options& o = run.run.count(c.key) ? run.run : run.analyze;
    const auto it = o.find(c.key);
    if (it == o.end()) return false;
    double have = 0;
    if (const auto* i = std::get_if<std::int64_t>(&it->second)) have = double(*i);
    else if (const auto* d = std::get_if<double>(&it->second)) have = *d;
    else {
      const std::string text = display(it->second);
      const std::string want = display(c.value);
      if (c.op == "=" ? text != want : c.op == "!=" ? text == want : true) return false;
      continue;
    }
    if (!std::holds_alternative<double>(c.value)) return false;
    const double want = std::get<double>(c.value);
    const bool ok = c.op == "="    ? have == want
                    : c.op == "!=" ? have != want
                    : c.op == "<"  ? have < want
                    : c.op == "<=" ? have <= want
                    : c.op == ">"  ? have > want
                                   : have >= want;
    if (!ok) return false;
  }
  return true;
}

}  // namespace shoal::study
