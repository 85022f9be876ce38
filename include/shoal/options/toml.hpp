#pragma once
/// \brief shoal's one TOML reader (toml++), for config files and study files, and the reading of
/// a table against a command's option specs.
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "shoal/options/option.hpp"

namespace shoal::options {

/// Parses the TOML file at path; `what` names it in messages ("config file", "study"). Throws
/// UsageError: "cannot read config file 'a.toml': no such file", "config file 'a.toml', line 3:
/// <the parser's reason>".
toml::table read_toml_file(const std::string& path, const std::string& what);

/// A TOML value -> the spec's kind (an integer is also a real); throws UsageError naming subject.
Value from_toml(const Spec& spec, const toml::node& node, const std::string& subject);

/// The value as TOML writes it, for messages: 100, 1.5, "fmm", [1, 2].
std::string toml_text(const toml::node& node);

/// A table's keys as assignments: each must be a config key of specs, of the right type and in
/// range. origin names the table in messages ("config file 'a.toml'", "study 'q.toml', grid 2").
/// Throws UsageError: "unknown key 'save_every' in config file 'a.toml'; did you mean
/// 'save-every'?", "key 'N' in config file 'a.toml' must be an integer (got 1.5)".
std::vector<Assignment> read_table(const std::vector<Spec>& specs, const toml::table& table,
                                   const std::string& origin);

}  // namespace shoal::options
