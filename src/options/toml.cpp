#include "shoal/options/toml.hpp"

#include <filesystem>
#include <sstream>

namespace shoal::options {

toml::table read_toml_file(const std::string& path, const std::string& what) {
  std::error_code error;
  if (!std::filesystem::exists(path, error))
    throw UsageError("cannot read " + what + " '" + path + "': no such file");
  if (std::filesystem::is_directory(path, error))
    throw UsageError("cannot read " + what + " '" + path + "': it is a folder");
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const toml::source_position at = e.source().begin;
    std::string where = what + " '" + path + "'";
    if (at.line > 0) where += ", line " + std::to_string(at.line);
    // toml++ says "Error while parsing key-value pair: cannot redefine existing integer 'N'".
    std::string reason(e.description());
    const std::string prefix = "Error while parsing ";
    if (reason.rfind(prefix, 0) == 0 && reason.find(": ") != std::string::npos)
      reason = reason.substr(reason.find(": ") + 2);
    if (reason.find("cannot redefine") != std::string::npos) reason += " (given twice)";
    throw UsageError(where + ": " + reason);
  }
}

std::string toml_text(const toml::node& node) {
  std::ostringstream text;
  node.visit([&](const auto& v) { text << v; });
  return text.str();
}

Value from_toml(const Spec& spec, const toml::node& node, const std::string& subject) {
  auto wrong = [&]() -> UsageError {
    std::string expected = spec.kind == Kind::integer ? "an integer"
                           : spec.kind == Kind::real  ? "a number"
                           : spec.kind == Kind::boolean ? "true or false"
                                                        : "a string in quotes";
    return UsageError(subject + " must be " + expected + " (got " + toml_text(node) + ")");
  };
  switch (spec.kind) {
    case Kind::integer:
      if (const auto* v = node.as_integer()) return v->get();
      throw wrong();
    case Kind::real:
      if (const auto* v = node.as_floating_point()) return v->get();
      if (const auto* v = node.as_integer()) return double(v->get());
      throw wrong();
    case Kind::boolean:
      if (const auto* v = node.as_boolean()) return v->get();
      throw wrong();
    case Kind::text:
      if (const auto* v = node.as_string()) return v->get();
      throw wrong();
  }
  throw wrong();
}

std::vector<Assignment> read_table(const std::vector<Spec>& specs, const toml::table& table,
                                   const std::string& origin) {
  std::vector<std::string> keys;
  for (const Spec& s : specs)
    if (s.in_config) keys.push_back(s.key);
  std::vector<Assignment> assignments;
  std::vector<std::string> names;  // each assignment's key as the table writes it
  for (const auto& [key, node] : table) {
    const std::string name(key.str());
    std::size_t i = 0;
    while (i < specs.size() && !(specs[i].in_config && specs[i].named(name))) ++i;
    if (i == specs.size()) {
      const std::string guess = nearest(name, keys);
      throw UsageError("unknown key '" + name + "' in " + origin +
                       (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    }
    // A key and its alias (Ia and I_a) in one table: the parser sees two keys, the options one.
    for (std::size_t k = 0; k < assignments.size(); ++k)
      if (assignments[k].option == i)
        throw UsageError("keys '" + names[k] + "' and '" + name + "' in " + origin +
                         " are one option (" + specs[i].key + "): give it once");
    const std::string subject = "key '" + name + "' in " + origin;
    Value value = from_toml(specs[i], node, subject);
    check(specs[i], value, subject);
    assignments.push_back({i, std::move(value), subject});
    names.push_back(name);
  }
  return assignments;
}

}  // namespace shoal::options
