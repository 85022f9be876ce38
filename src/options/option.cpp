#include "shoal/options/option.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace shoal::options {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

std::string kind_name(Kind kind) {
  switch (kind) {
    case Kind::integer: return "an integer";
    case Kind::real: return "a number";
    case Kind::boolean: return "true or false";
    case Kind::text: return "text";
  }
  return "";
}

std::string placeholder_of(const Spec& s) {
  if (!s.placeholder.empty()) return s.placeholder;
  if (!s.choices.empty()) {
    std::string text;
    for (const std::string& c : s.choices) text += (text.empty() ? "" : "|") + c;
    return text;
  }
  switch (s.kind) {
    case Kind::integer: return "INT";
    case Kind::real: return "REAL";
    case Kind::boolean: return "true|false";
    case Kind::text: return "TEXT";
  }
  return "";
}

std::string number_text(double v, Kind kind) {
  if (v == inf) return "inf";
  if (v == -inf) return "-inf";
  if (kind != Kind::integer) return exact(v);
  if (v >= 9.2e18) return std::to_string(std::numeric_limits<std::int64_t>::max());  // 2^63 - 1
  return std::to_string(std::int64_t(v));
}

std::string folded(std::string s) {
  for (char& c : s) c = c == '_' ? '-' : char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Edits between a and b (insertions, deletions, substitutions, swaps of neighbours).
std::size_t distance(const std::string& x, const std::string& y) {
  std::vector<std::vector<std::size_t>> d(x.size() + 1, std::vector<std::size_t>(y.size() + 1));
  for (std::size_t i = 0; i <= x.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= y.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= x.size(); ++i) {
    for (std::size_t j = 1; j <= y.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1,
                          d[i - 1][j - 1] + (x[i - 1] == y[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && x[i - 1] == y[j - 2] && x[i - 2] == y[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[x.size()][y.size()];
}

}  // namespace

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  const bool above = lo_open ? v > lo : v >= lo;
  const bool below = hi_open ? v < hi : v <= hi;
  return above && below;
}

std::string Range::text(Kind kind) const {
  if (lo == -inf && hi == inf) return "";
  if (hi == inf) {
    if (lo == 0 && lo_open) return "positive";
    return (lo_open ? "above " : "at least ") + number_text(lo, kind);
  }
  if (lo == -inf) return (hi_open ? "below " : "at most ") + number_text(hi, kind);
  if (kind == Kind::integer) return "from " + number_text(lo, kind) + " to " + number_text(hi, kind);
  return std::string("in ") + (lo_open ? "(" : "[") + number_text(lo, kind) + ", " +
         number_text(hi, kind) + (hi_open ? ")" : "]");
}

Range at_least(double lo) { return Range{lo, inf, false, false}; }
Range positive() { return Range{0, inf, true, false}; }
Range between(double lo, double hi) { return Range{lo, hi, false, false}; }

std::string Spec::flag_name() const { return flag_name(key); }

std::string Spec::flag_name(const std::string& name) const {
  if (flag == Flag::positional) return placeholder_of(*this);
  return (flag == Flag::set_false ? "--no-" : "--") + name;
}

bool Spec::named(const std::string& name) const {
  return name == key || std::find(aliases.begin(), aliases.end(), name) != aliases.end();
}

std::string key_comment(const Spec& spec) {
  std::string text = spec.key_meaning.empty() ? spec.help : spec.key_meaning;
  if (spec.flag == Flag::set_false && !spec.key_meaning.empty())
    text += "; false: " + spec.flag_name() + ", " + spec.help;
  return text + (spec.units.empty() ? "" : " (" + spec.units + ")");
}

std::string subject_from_flag(const Spec& spec) { return spec.flag_name(); }

std::string subject_from_table(const Spec& spec, const std::string& origin) {
  return "key '" + spec.key + "' in " + origin;
}

std::string display(const Value& value) {
  if (const auto* i = std::get_if<std::int64_t>(&value)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&value)) return exact(*d);
  if (const auto* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  return std::get<std::string>(value);
}

std::string toml_literal(const Value& value) {
  if (const auto* d = std::get_if<double>(&value)) {
    if (std::isnan(*d)) return "nan";
    std::string text = exact(*d);  // "inf", "-inf", "1e-10", "0.01", "9"
    if (text.find_first_of(".ein") == std::string::npos) text += ".0";  // a TOML float
    return text;
  }
  if (const auto* s = std::get_if<std::string>(&value)) {
    std::string text = "\"";
    for (const char c : *s) {
      if (c == '"' || c == '\\') {
        text += '\\';
        text += c;
      } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        char escape[8];
        std::snprintf(escape, sizeof escape, "\\u%04x", unsigned(static_cast<unsigned char>(c)));
        text += escape;
      } else {
        text += c;
      }
    }
    return text + "\"";
  }
  return display(value);
}

void check(const Spec& spec, const Value& value, const std::string& subject) {
  if (spec.kind == Kind::integer || spec.kind == Kind::real) {
    const double v = spec.kind == Kind::integer ? double(std::get<std::int64_t>(value))
                                                : std::get<double>(value);
    if (spec.kind == Kind::real && !std::isfinite(v))
      throw UsageError(subject + " must be a finite number" +
                       (spec.range.text(spec.kind).empty() ? "" : ", " + spec.range.text(spec.kind)) +
                       " (got " + display(value) + ")");
    // An int64 beyond 2^53 rounds in the double; the ranges' integer ends are exact.
    const bool inside =
        spec.kind == Kind::integer
            ? (spec.range.lo == -inf || std::get<std::int64_t>(value) >= std::int64_t(spec.range.lo)) &&
                  (spec.range.hi == inf || spec.range.hi >= 9.2e18 ||
                   std::get<std::int64_t>(value) <= std::int64_t(spec.range.hi))
            : spec.range.contains(v);
    if (!inside)
      throw UsageError(subject + " must be " + spec.range.text(spec.kind) + " (got " +
                       display(value) + ")");
  }
  if (spec.kind == Kind::text && !spec.choices.empty()) {
    const std::string& s = std::get<std::string>(value);
    if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end()) {
      std::string list;
      for (const std::string& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
      throw UsageError(subject + " must be one of " + list + " (got '" + s + "')");
    }
  }
}

Value parse_text(const Spec& spec, const std::string& text, const std::string& subject) {
  const std::string bad = subject + " must be " + kind_name(spec.kind);
  switch (spec.kind) {
    case Kind::integer: {
      std::int64_t v = 0;
      const char* end = text.data() + text.size();
      const auto [ptr, error] = std::from_chars(text.data(), end, v);
      if (error == std::errc::result_out_of_range && ptr == end) {
        const std::string range = spec.range.text(spec.kind);
        throw UsageError(subject + " must be " + (range.empty() ? "a 64-bit integer" : range) +
                         " (got " + text + ")");
      }
      if (error != std::errc() || ptr != end || text.empty())
        throw UsageError(bad + " (got '" + text + "')");
      return v;
    }
    case Kind::real: {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || end != text.c_str() + text.size() || std::isspace(text[0]))
        throw UsageError(bad + " (got '" + text + "')");
      return v;
    }
    case Kind::boolean:
      if (text == "true") return true;
      if (text == "false") return false;
      throw UsageError(bad + " (got '" + text + "')");
    case Kind::text:
      return text;
  }
  return text;
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string w = folded(word);
  // The one candidate that the word begins (--min-cluster: --min-cluster-size) ...
  std::vector<std::string> extending;
  for (const std::string& c : candidates)
    if (w.size() >= 3 && folded(c).rfind(w, 0) == 0) extending.push_back(c);
  if (extending.size() == 1) return extending.front();
  // ... else the closest within a few edits (case, '-' and '_' aside).
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(1, w.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = distance(w, folded(c));
    if (d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

CommandLine parse_command_line(const std::vector<Spec>& specs, const std::vector<std::string>& args,
                               const std::string& command) {
  CommandLine line;
  const std::string see = " (" + command + " --help)";
  std::vector<std::string> flags;
  for (const Spec& s : specs)
    if (s.flag != Flag::positional) flags.push_back(s.flag_name());
  std::set<std::size_t> seen;
  auto assign = [&](std::size_t i, Value v, const std::string& subject) {
    if (!seen.insert(i).second) {
      std::string before;  // the name it was given by first, where another (--Ia, then --I_a)
      for (const Assignment& a : line.assignments)
        if (a.option == i && a.subject != subject)
          before = " (as " + a.subject + " and " + subject + ")";
      throw UsageError(subject + " given twice" + before + see);
    }
    check(specs[i], v, subject);
    line.assignments.push_back({i, std::move(v), subject});
  };

  for (std::size_t a = 0; a < args.size(); ++a) {
    const std::string& word = args[a];
    if (word == "-h" || word == "--help") {
      line.help = true;
      continue;
    }
    if (word.rfind("--kokkos-threads", 0) == 0) {
      std::string value;
      if (word.size() > 16 && word[16] == '=') value = word.substr(17);
      else if (word.size() == 16 && a + 1 < args.size()) value = args[++a];
      else throw UsageError("--kokkos-threads needs a value: --kokkos-threads=N" + see);
      Spec threads{"kokkos-threads", Kind::integer};
      threads.range = at_least(1);
      const Value v = parse_text(threads, value, "--kokkos-threads");
      check(threads, v, "--kokkos-threads");
      line.kokkos_threads = int(std::min<std::int64_t>(std::get<std::int64_t>(v), 1 << 20));
      continue;
    }
    if (word.rfind("--kokkos-", 0) == 0) {
      line.kokkos.push_back(word);
      continue;
    }
    if (word.size() > 1 && word[0] == '-' && !(word.size() > 1 && (std::isdigit(word[1]) || word[1] == '.'))) {
      const std::size_t equals = word.find('=');
      const std::string name = word.substr(0, equals);
      const auto found = std::find_if(specs.begin(), specs.end(), [&](const Spec& s) {
        if (s.flag == Flag::positional) return false;
        if (s.flag_name() == name) return true;
        for (const std::string& alias : s.aliases)
          if (s.flag_name(alias) == name) return true;
        return false;
      });
      if (found == specs.end()) {
        const std::string guess = nearest(name, flags);
        throw UsageError("unknown option " + name + (guess.empty() ? "" : "; did you mean " + guess + "?") + see);
      }
      const std::size_t i = std::size_t(found - specs.begin());
      if (found->flag == Flag::set_true || found->flag == Flag::set_false) {
        if (equals != std::string::npos) throw UsageError(name + " takes no value" + see);
        assign(i, Value(found->flag == Flag::set_true), name);
        continue;
      }
      std::string value;
      if (equals != std::string::npos) {
        value = word.substr(equals + 1);
      } else if (a + 1 < args.size()) {
        value = args[++a];
      } else {
        throw UsageError(name + " needs a value (" + placeholder_of(*found) + ")" + see);
      }
      assign(i, parse_text(*found, value, name), name);
      continue;
    }
    // A word without a dash: the command's positional argument, once.
    const auto positional = std::find_if(specs.begin(), specs.end(), [&](const Spec& s) {
      return s.flag == Flag::positional;
    });
    const std::size_t i = std::size_t(positional - specs.begin());
    if (positional == specs.end() || seen.count(i))
      throw UsageError("unexpected argument '" + word + "'" + see);
    assign(i, parse_text(*positional, word, positional->flag_name()), positional->flag_name());
  }
  return line;
}

std::string help_text(const HelpText& text, const std::vector<Spec>& specs,
                      const std::vector<std::optional<Value>>& defaults) {
  std::string out = "Usage: " + text.usage + "\n\n" + text.summary + "\n";
  std::vector<std::pair<std::string, std::string>> rows;
  std::size_t width = 0;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const Spec& s = specs[i];
    std::string left = s.flag_name();
    if (s.flag == Flag::value) left += " " + placeholder_of(s);
    std::string right = s.help;
    if (!s.units.empty()) right += " (" + s.units + ")";
    const std::string range = s.range.text(s.kind);
    if ((s.kind == Kind::integer || s.kind == Kind::real) && !range.empty()) right += "; " + range;
    if (s.flag == Flag::value) {
      if (defaults[i]) right += "; default " + display(*defaults[i]);
      else if (!s.unset.empty()) right += "; default " + s.unset;
    }
    // One row an option: its other names in its help, not as options of their own.
    for (std::size_t a = 0; a < s.aliases.size(); ++a)
      right += (a == 0 ? "; also " : ", ") + s.flag_name(s.aliases[a]);
    rows.emplace_back(left, right);
  }
  if (text.kokkos)
    rows.emplace_back("--kokkos-threads=INT",
                      "threads of the OpenMP backend; default OMP_NUM_THREADS, else every core");
  rows.emplace_back("-h, --help", "this help");
  // Flags in a column of at most 26 characters (a longer one puts its help on the next line),
  // the help wrapped at 100.
  width = 0;
  for (const auto& row : rows)
    if (row.first.size() <= 24) width = std::max(width, row.first.size());
  const std::size_t indent = 2 + width + 2, columns = 100;
  out += "\n" + text.heading + ":\n";
  for (const auto& [left, right] : rows) {
    std::string line = "  " + left;
    if (left.size() > width) {
      out += line + "\n";
      line.clear();
    }
    line += std::string(indent - line.size(), ' ');
    std::size_t at = 0;
    while (at < right.size()) {
      std::size_t end = right.size();
      if (indent + (end - at) > columns) {
        end = right.rfind(' ', at + columns - indent);
        if (end == std::string::npos || end <= at) end = right.find(' ', at + 1);
        if (end == std::string::npos) end = right.size();
      }
      out += line + right.substr(at, end - at) + "\n";
      line = std::string(indent, ' ');
      at = end < right.size() ? end + 1 : end;
    }
  }
  if (!text.notes.empty()) out += "\n" + text.notes + "\n";
  return out;
}

}  // namespace shoal::options
