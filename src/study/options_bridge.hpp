#pragma once
// The study's view of the options of `shoal run` and `shoal analyze` (their one description,
// shoal/options/): which keys a study may set, their types and defaults, validation, config.toml,
// and the command lines of a run's child processes.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "shoal/options/option.hpp"
#include "shoal/study/study.hpp"

namespace shoal::study::detail {

enum class Section { run, analyze };
using options::Kind;

struct KeyInfo {
  std::string key;
  Section section;
  Kind kind;
  std::optional<Value> default_value;  // none: absent unless set (e.g. analyze's `from`)
};

/// Every key a study may set, in the order folder names and summaries list them.
const std::vector<KeyInfo>& option_keys();
/// The key's entry, or nullptr.
const KeyInfo* find_key(const std::string& key);
/// Keys the sweep sets itself (paths, overwrite, quiet): a study may not.
bool managed_key(const std::string& key);

/// Checks a resolved run as `shoal run` and `shoal analyze` would. Returns the problem, or "" if
/// none (the message names the option, as the command line's do).
std::string validate(const Run& run);

/// The run's config.toml: [run] and [analyze], every option. Written by the caller atomically.
std::string config_text(const Run& run);
/// Reads a config.toml back into (run, analyze) options. Throws StudyError.
void read_config(const std::filesystem::path& file, Options& run, Options& analyze);

/// The arguments (after the executable) of the child processes, run in the run's folder.
std::vector<std::string> run_arguments(const Run& run);
std::vector<std::string> restart_arguments(const Run& run);
std::vector<std::string> analyze_arguments(const Run& run);

}  // namespace shoal::study::detail
