#pragma once
/// \brief A study: many runs of `shoal run` + `shoal analyze` described by one TOML file
/// (`shoal sweep`, docs/guide/sweep.md). The file's shape (a contract):
///
///   name = "quick"          # required
///   out = "quick-runs"      # optional: the output folder, relative to the file (--out wins)
///   [run]                   # fixed options of every run: any key of a `shoal run` config
///   [analyze]               # fixed options of every `shoal analyze`
///   [[grid]]                # one or more; a grid is the product of its keys
///   N = [100, 200]          # a list, a range "start:stop:step" (both ends included) or a value
///   seeds = 2               # seeds 1..2, or a list: seeds = [7, 9]
///   label = "..."           # optional, shown in table.md
///   paper_P = "0.87-0.96"   # optional: the paper's P, shown beside shoal's in table.md
///
/// A study is the union of its grids: a run that two grids name is one run (one folder).
#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "shoal/options/option.hpp"
#include "shoal/core/usage_error.hpp"

namespace shoal::study {

/// One option's value: TOML's integer, float, boolean or string (as the options model's).
using Value = options::Value;
/// Options by their config key.
using Options = std::map<std::string, Value>;

/// A bad study file (or a bad --only filter): the message names the file, the grid, the key and
/// the value. `shoal sweep` exits with status 2 and starts nothing.
struct StudyError : UsageError {
  using UsageError::UsageError;
};

/// One key of a grid and the values it takes, in the order written (a range expanded).
struct Axis {
  std::string key;
  std::vector<Value> values;
};

struct Grid {
  int index = 0;  // 1, 2, ... in file order
  int line = 0;   // where [[grid]] starts in the file
  std::string label, paper_P;
  std::vector<Axis> axes;  // in the option list's order, `seed` last
};

struct Study {
  std::string name, description;
  std::filesystem::path file;  // the study file
  std::filesystem::path out;   // from `out` (relative to the file) or else beside it: FILE without .toml
  Options run, analyze;        // the fixed options ([run], [analyze]) as written
  std::vector<Grid> grids;
};

/// One run of a study: its folder name and every option it runs with, defaults included.
struct Run {
  std::string name;        // its folder under the study's output folder, e.g. "N100_In0.3_seed1"
  Options run, analyze;    // resolved: defaults, then [run]/[analyze], then the grid's values
  std::vector<int> grids;  // the grids that name it (one, or more where grids overlap)
  std::int64_t N = 0, steps = 0, frames = 0;  // its size, for the cost model and the summary
};

/// Reads and checks a study file. Throws StudyError.
Study read_study(const std::filesystem::path& file);
/// Parses the study text (as read_study; `file` names it in messages and anchors `out`).
Study parse_study(const std::string& text, const std::filesystem::path& file);

/// The study's runs, grid by grid, each grid's product with the last key varying fastest; a run
/// that an earlier grid already named is not repeated (its `grids` gains the later grid). Every
/// run is validated as `shoal run` and `shoal analyze` would; the first bad one throws StudyError
/// naming its grid, key and value.
std::vector<Run> expand(const Study& study);

/// "start:stop:step" (both ends included) -> its values; integers if the key is an integer key.
/// Throws StudyError naming the text.
std::vector<Value> parse_range(const std::string& text, bool integer);

/// A run filter for --only: comma-separated conditions KEY=V, KEY!=V, KEY<V, KEY<=V, KEY>V,
/// KEY>=V over the runs' options (`grid=K` picks the runs of grid K). Throws StudyError.
class Filter {
 public:
  Filter() = default;
  explicit Filter(const std::string& text);
  bool accepts(const Run& run) const;
  bool empty() const { return conditions_.empty(); }

 private:
  struct Condition {
    std::string key, op;
    Value value;
  };
  std::vector<Condition> conditions_;
};

}  // namespace shoal::study
