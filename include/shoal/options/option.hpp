#pragma once
/// \brief One description of a command's options: its key (the config key and the flag), type,
/// default, range, units and help. The command line, config files, the `config.toml` a run
/// writes and the help are all made from it, so that an option is described in one place.
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "shoal/core/text.hpp"
#include "shoal/core/usage_error.hpp"

namespace shoal::options {

/// The type of an option's value, which is also its TOML type (an integer is also a real).
enum class Kind { integer, real, boolean, text };

/// How an option is given on the command line.
enum class Flag {
  value,       // --key VALUE (a boolean: --key true|false)
  set_true,    // --key alone sets it true
  set_false,   // --no-key alone sets it false (in a config file: key = false)
  positional,  // the command's argument, without a flag (command line only)
};

/// The values a number may take: an interval, open or closed at each end. Reals are finite.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  bool contains(double v) const;
  /// "at least 1", "from 0 to 9223372036854775807", "in (0, 1]", "positive", "" (any).
  std::string text(Kind kind) const;
};
Range at_least(double lo);
Range positive();
Range between(double lo, double hi);  // [lo, hi]

using Value = std::variant<std::int64_t, double, bool, std::string>;

/// What an option is, apart from where its value lives.
struct Spec {
  std::string key;   // the config key; the flag is --key (--no-key for Flag::set_false)
  Kind kind = Kind::text;
  std::string help;  // one line, lower case, no final full stop
  std::string units;                 // "time", "length", ...; empty for pure numbers
  Range range;                       // numbers
  std::vector<std::string> choices;  // text: the values allowed (empty: any)
  Flag flag = Flag::value;
  bool in_config = true;    // false: command line only (--config, analyze's input)
  std::string placeholder;  // in the help: FILE, T0:T1 (default from the kind: INT, REAL, TEXT)
  std::string unset;        // in the help, the default of an option without one ("every frame")
  // What the key means in a config file, where help says what the flag does and the two differ:
  // a set_false option's help describes --no-key ("skip HDBSCAN"), its key clusters = true the
  // opposite ("find the clusters"). Empty: the help.
  std::string key_meaning;
  // Other names of the option, as a flag (--I_a) and a key (I_a = 2): the HDF5 attributes'
  // spellings of Ia, In, If. Help and written configs use the key.
  std::vector<std::string> aliases;
  // A file's name: in a config file, a relative one is from that file's folder.
  bool names_file = false;

  Spec& with_units(std::string u) { units = std::move(u); return *this; }
  Spec& within(Range r) { range = r; return *this; }
  Spec& one_of(std::vector<std::string> c) { choices = std::move(c); return *this; }
  Spec& as(Flag f) { flag = f; return *this; }
  Spec& command_line_only() { in_config = false; return *this; }
  Spec& shown_as(std::string p) { placeholder = std::move(p); return *this; }
  Spec& unless_set(std::string text) { unset = std::move(text); return *this; }
  Spec& as_key(std::string meaning) { key_meaning = std::move(meaning); return *this; }
  Spec& also(std::string alias) { aliases.push_back(std::move(alias)); return *this; }
  Spec& a_file() { names_file = true; return *this; }

  /// Whether name is the key or one of its aliases (a config key, a study key).
  bool named(const std::string& name) const;

  /// "--N", "--no-clusters", "RUN.h5" (positional); with an alias: "--I_a".
  std::string flag_name() const;
  std::string flag_name(const std::string& name) const;
};

/// The option's name in messages: "--N" from the command line, "key 'N' in config file 'a.toml'"
/// from a table.
std::string subject_from_flag(const Spec& spec);
std::string subject_from_table(const Spec& spec, const std::string& origin);

/// Throws UsageError("SUBJECT must be RANGE (got VALUE)") unless the value is in the spec's
/// range or choices.
void check(const Spec& spec, const Value& value, const std::string& subject);
/// A command-line word -> the spec's kind (throws UsageError naming subject and text).
Value parse_text(const Spec& spec, const std::string& text, const std::string& subject);

/// The value as a TOML literal that reads back to the same value (doubles exactly).
std::string toml_literal(const Value& value);
/// The value as a person reads it: 0.01, 1e-10, true, fmm.
std::string display(const Value& value);
/// The shortest text that reads back to exactly v ("0.01", "1e-10", "9"): shoal::exact.
using shoal::exact;

/// The candidate closest to word (case, '-' and '_' aside, then a few edits); "" if none is close.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

/// An option: its Spec, and where its value lives in the options struct O.
template <class O>
struct Option {
  Spec spec;
  std::function<void(O&, const Value&, const std::string& subject)> set;  // checked already
  std::function<std::optional<Value>(const O&)> get;  // nullopt: not set (no default)
};

template <class T>
constexpr Kind kind_of() {
  if constexpr (std::is_same_v<T, bool>) return Kind::boolean;
  else if constexpr (std::is_integral_v<T>) return Kind::integer;
  else if constexpr (std::is_floating_point_v<T>) return Kind::real;
  else return Kind::text;
}

/// An option held in a field of O, reached by ref(o); `unset` is the field's value that means
/// "not given" (e.g. 0 for "at every saved frame").
template <class O, class T, class Ref>
Option<O> field_at(Spec spec, Ref ref, std::optional<T> unset = std::nullopt) {
  spec.kind = kind_of<T>();
  Option<O> o;
  o.spec = std::move(spec);
  o.set = [ref](O& options, const Value& v, const std::string&) {
    T& slot = ref(options);
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) slot = std::get<T>(v);
    else if constexpr (std::is_integral_v<T>) slot = T(std::get<std::int64_t>(v));
    else slot = std::get<double>(v);
  };
  o.get = [ref, unset](const O& options) -> std::optional<Value> {
    const T& slot = ref(const_cast<O&>(options));
    if (unset && slot == *unset) return std::nullopt;
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) return Value(slot);
    else if constexpr (std::is_integral_v<T>) return Value(std::int64_t(slot));
    else return Value(double(slot));
  };
  return o;
}

/// An option held in o.*member.
template <class O, class T>
Option<O> field(Spec spec, T O::*member, std::optional<T> unset = std::nullopt) {
  return field_at<O, T>(std::move(spec), [member](O& o) -> T& { return o.*member; }, unset);
}
/// An option held in (o.*outer).*inner.
template <class O, class P, class T>
Option<O> field(Spec spec, P O::*outer, T P::*inner, std::optional<T> unset = std::nullopt) {
  return field_at<O, T>(std::move(spec),
                        [outer, inner](O& o) -> T& { return (o.*outer).*inner; }, unset);
}

template <class O>
std::vector<Spec> specs_of(const std::vector<Option<O>>& options) {
  std::vector<Spec> specs;
  for (const Option<O>& o : options) specs.push_back(o.spec);
  return specs;
}

/// One value for one option, read from the command line or a table, not yet applied.
struct Assignment {
  std::size_t option;   // index into the spec list
  Value value;
  std::string subject;  // "--N" or "key 'N' in config file 'a.toml'"
};

/// A command line, parsed against a command's specs.
struct CommandLine {
  std::vector<Assignment> assignments;  // in the order given, each option at most once
  std::vector<std::string> kokkos;      // --kokkos-* arguments, for Kokkos
  int kokkos_threads = 0;               // --kokkos-threads=N (0: not given)
  bool help = false;                    // -h or --help
};

/// Parses args (the words after the command's name) against specs. `command` ("shoal run")
/// names the command in messages. Throws UsageError: an unknown option (with the nearest known
/// one), a missing or malformed value, an option given twice, a stray argument.
CommandLine parse_command_line(const std::vector<Spec>& specs, const std::vector<std::string>& args,
                               const std::string& command);

/// Applies assignments to options (each is checked already), and records their keys in given.
template <class O>
void apply(const std::vector<Option<O>>& list, const std::vector<Assignment>& assignments,
           O& options, std::set<std::string>* given = nullptr) {
  for (const Assignment& a : assignments) {
    list[a.option].set(options, a.value, a.subject);
    if (given) given->insert(list[a.option].spec.key);
  }
}

/// Checks every option of o against its range, named by its flag (for options filled in C++).
template <class O>
void check_all(const std::vector<Option<O>>& list, const O& o) {
  for (const Option<O>& option : list)
    if (const std::optional<Value> v = option.get(o)) check(option.spec, *v, option.spec.flag_name());
}

/// The comment of the key in a config file: what the key means (a set_false option's: what true
/// means, then what false does, "...; false: --no-clusters, skip HDBSCAN"), and its units.
std::string key_comment(const Spec& spec);

/// The TOML lines `key = value  # comment` of every option of o that has a value, in list order.
template <class O>
std::string toml_lines(const std::vector<Option<O>>& list, const O& o) {
  std::string text;
  for (const Option<O>& option : list) {
    if (!option.spec.in_config) continue;
    if (const std::optional<Value> v = option.get(o))
      text += option.spec.key + " = " + toml_literal(*v) + "  # " + key_comment(option.spec) + "\n";
  }
  return text;
}

/// The help of a command: its usage line, what it does, and one line per option with its
/// units, range and default (defaults from a default-constructed O).
struct HelpText {
  std::string usage;    // "shoal run [OPTIONS]"
  std::string summary;  // one sentence
  std::string notes;    // after the options (may be empty)
  std::string heading = "Options";  // e.g. "Options (units: ...)"
  bool kokkos = true;   // the command runs on Kokkos: list --kokkos-threads
};
std::string help_text(const HelpText& text, const std::vector<Spec>& specs,
                      const std::vector<std::optional<Value>>& defaults);
template <class O>
std::string help_of(const HelpText& text, const std::vector<Option<O>>& list) {
  const O defaults{};
  std::vector<std::optional<Value>> values;
  for (const Option<O>& o : list) values.push_back(o.get(defaults));
  return help_text(text, specs_of(list), values);
}

}  // namespace shoal::options
