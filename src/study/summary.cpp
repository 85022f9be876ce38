// The study's summary: summary.csv and summary.json (one row per run) and table.md (grouped like
// the paper's Table S1, with the study-level fits).
#include <fcntl.h>
#include <hdf5.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "shoal/analysis/correlation.hpp"
#include "shoal/io/output_file.hpp"
#include "shoal/core/text.hpp"
#include "sweep_internal.hpp"

namespace shoal::study::detail {

namespace {

using json = nlohmann::ordered_json;

json read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return json::object();
  try {
    json j = json::parse(in);
    return j.is_object() ? j : json::object();
  } catch (const json::exception&) {
    return json::object();
  }
}

json to_json(const Value& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
  if (const auto* d = std::get_if<double>(&v)) return std::isfinite(*d) ? json(*d) : json(options::display(v));
  if (const auto* b = std::get_if<bool>(&v)) return *b;
  return std::get<std::string>(v);
}

std::string csv_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string quoted = "\"";
    for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
  }
  return v.dump();
}

/// The (L, xi) of every polarized cluster of a run's analysis (xi is NaN where not computed).
void cluster_points(const fs::path& analysis, std::vector<double>& L, std::vector<double>& xi) {
  const hid_t file = H5Fopen(analysis.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return;
  auto read = [&](const char* name) {
    std::vector<double> v;
    if (H5Lexists(file, "/clusters", H5P_DEFAULT) <= 0 ||
        H5Lexists(file, "/clusters/table", H5P_DEFAULT) <= 0 ||
        H5Lexists(file, name, H5P_DEFAULT) <= 0)
      return v;
    const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(space, &n, nullptr);
    v.resize(n);
    if (n > 0) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(space);
    H5Dclose(d);
    return v;
  };
  const std::vector<double> length = read("/clusters/table/group_length");
  const std::vector<double> x = read("/clusters/table/xi");
  H5Fclose(file);
  for (std::size_t i = 0; i < std::min(length.size(), x.size()); ++i)
    if (std::isfinite(x[i]) && std::isfinite(length[i])) {
      L.push_back(length[i]);
      xi.push_back(x[i]);
    }
}

/// A table's cell: v to `digits` significant digits, or a dash where it is not finite.
std::string cell(double v, int digits = 3) {
  return std::isfinite(v) ? significant(v, digits) : "–";
}

/// A grid's column: the fixed value, or its values ("110–540, step 10" when evenly spaced).
std::string column(const Grid& grid, const Options& base, const std::string& key) {
  for (const Axis& a : grid.axes) {
    if (a.key != key) continue;
    if (a.values.size() == 1) return options::display(a.values[0]);
    std::vector<double> v;
    for (const Value& x : a.values)
      v.push_back(std::holds_alternative<std::int64_t>(x) ? double(std::get<std::int64_t>(x))
                  : std::holds_alternative<double>(x)      ? std::get<double>(x)
                                                           : NAN);
    bool even = v.size() >= 3;
    for (std::size_t i = 2; even && i < v.size(); ++i)
      even = std::abs((v[i] - v[i - 1]) - (v[1] - v[0])) <= 1e-9 * std::abs(v[1] - v[0]);
    if (even && v[1] > v[0])
      return options::display(a.values.front()) + "–" + options::display(a.values.back()) +
             ", step " + cell(v[1] - v[0], 6);
    std::string s;
    for (const Value& x : a.values) s += (s.empty() ? "" : ", ") + options::display(x);
    return s;
  }
  const auto it = base.find(key);
  return it == base.end() ? "" : options::display(it->second);
}

}  // namespace

void write_summary(const fs::path& out, const Study& study, const std::vector<Run>& runs,
                   bool quiet) {
  // Slurm's tasks each write it when they end: one at a time, the last one sees every run.
  const int lock = ::open((out / "sweep.json").c_str(), O_RDONLY | O_CLOEXEC);
  if (lock >= 0) ::flock(lock, LOCK_EX);
  struct Unlock {
    int fd;
    ~Unlock() {
      if (fd >= 0) ::close(fd);
    }
  } unlock{lock};
  // One row per run: its folder, status, options, steps, wall time, then its summary's values.
  std::vector<std::string> option_columns;
  for (const KeyInfo& k : study_keys())
    if (k.section == Section::run) option_columns.push_back(k.key);
  std::vector<json> rows;
  std::vector<std::string> summary_columns;
  std::set<std::string> seen;
  std::vector<double> ratio, order, lengths, xis;
  std::map<std::string, double> polarization;  // complete runs' P
  for (const Run& run : runs) {
    const fs::path folder = out / run.name;
    const RunState state = fs::exists(folder) ? run_state(folder) : RunState::absent;
    const json status = read_json(folder / "status.json");
    json row;
    row["run"] = run.name;
    row["status"] = state == RunState::complete ? "complete"
                    : status.value("status", "") == "failed" ? "failed"
                                                               : "pending";
    for (const std::string& k : option_columns) {
      const auto it = run.run.find(k);
      row[k] = it == run.run.end() ? json() : to_json(it->second);
    }
    row["steps"] = run.steps;
    row["wall_s"] = state == RunState::complete && status.contains("wall_s") ? status["wall_s"] : json();
    json values;
    if (state == RunState::complete) {
      const json summary = read_json(folder / "run.summary.json");
      for (const auto& [key, value] : summary.items()) {
        if (value.is_structured()) continue;  // `options`: the config's, already columns
        if (key == "N") continue;  // the option's column already
        if (seen.insert(key).second) summary_columns.push_back(key);
        values[key] = value;
      }
      // A double default: value(key, NAN) would read the P as a float.
      const double P =
          summary.value("polarization_mean_last80", std::numeric_limits<double>::quiet_NaN());
      polarization[run.name] = P;
      const double In = std::get<double>(run.run.at("In")), Ia = std::get<double>(run.run.at("Ia"));
      const auto base_If = study.run.find("If");
      const double If = std::get<double>(run.run.at("If"));
      const double study_If = base_If == study.run.end() ? std::get<double>(*find_key("If")->default_value)
                                                         : std::get<double>(base_If->second);
      if (In > 0 && If == study_If && std::isfinite(P) && P < 1) {
        ratio.push_back(Ia / In);
        order.push_back(1 / (1 - P));
      }
      cluster_points(folder / "run.analysis.h5", lengths, xis);
    } else if (row["status"] == "failed") {
      row["message"] = status.value("message", "");
    }
    row["summary"] = values;
    rows.push_back(row);
  }
  const analysis::LinearFit p_fit = analysis::linear_fit(ratio, order);
  const analysis::LinearFit xi_fit = analysis::linear_fit(lengths, xis);

  // summary.csv: the columns in a fixed order, summary keys in the order first met.
  std::ostringstream csv;
  std::vector<std::string> header{"run", "status"};
  header.insert(header.end(), option_columns.begin(), option_columns.end());
  header.push_back("steps");
  header.push_back("wall_s");
  header.insert(header.end(), summary_columns.begin(), summary_columns.end());
  for (std::size_t i = 0; i < header.size(); ++i) csv << (i ? "," : "") << header[i];
  csv << "\n";
  json table = json::array();
  for (const json& row : rows) {
    json flat;
    for (std::size_t i = 0; i < header.size(); ++i) {
      const std::string& h = header[i];
      const json v = i < header.size() - summary_columns.size()
                         ? (row.contains(h) ? row[h] : json())
                         : (row["summary"].contains(h) ? row["summary"][h] : json());
      csv << (i ? "," : "") << csv_cell(v);
      flat[h] = v;
    }
    csv << "\n";
    if (row.contains("message")) flat["message"] = row["message"];
    table.push_back(flat);
  }
  json fits;
  fits["order_vs_Ia_over_In"] = {{"slope", p_fit.slope}, {"intercept", p_fit.intercept},
                                 {"r2", p_fit.r2}, {"points", p_fit.points},
                                 {"paper", {{"slope", 1.23}, {"intercept", 3.23}, {"r2", 0.964}}}};
  fits["xi_vs_L"] = {{"slope", xi_fit.slope}, {"intercept", xi_fit.intercept}, {"r2", xi_fit.r2},
                     {"points", xi_fit.points}, {"paper", {{"slope", "0.3-0.37"}}}};
  for (auto& [name, fit] : fits.items())
    for (const char* k : {"slope", "intercept", "r2"})
      if (fit[k].is_number_float() && !std::isfinite(fit[k].get<double>())) fit[k] = nullptr;
  json document;
  document["format"] = "shoal-study-summary";
  document["format_version"] = 1;
  document["study"] = study.name;
  document["runs"] = table;
  document["fits"] = fits;

  // table.md: one row per grid, like Table S1.
  const Options base = baseline(study, Section::run);
  std::size_t complete = 0;
  for (const json& row : rows) complete += row["status"] == "complete";
  std::ostringstream md;
  md << "# " << study.name << "\n\n";
  if (!study.description.empty()) md << study.description << "\n\n";
  md << complete << " of " << runs.size() << " runs complete. P is the mean polarization over the "
     << "last 80 % of each run (polarization_mean_last80): the mean over the seeds of each "
     << "parameter set, a range where a row spans several.\n\n";
  // The options that a grid varies or sets beyond Table S1's (flow-switch-distance, flow, ...)
  // get a column each, after T, so that a row says what its runs ran with.
  static const std::set<std::string> table_s1_keys{"Ia", "In", "If", "N", "T", "seed"};
  std::vector<std::string> extra;
  for (const Grid& grid : study.grids)
    for (const Axis& a : grid.axes)
      if (!table_s1_keys.count(a.key) &&
          std::find(extra.begin(), extra.end(), a.key) == extra.end())
        extra.push_back(a.key);
  md << "| grid | I_a | I_n | I_f | N | T | ";
  for (const std::string& k : extra) md << k << " | ";
  md << "#MC | #runs | complete | P | paper P |\n";
  md << "|---|---|---|---|---|---|";
  for (std::size_t i = 0; i < extra.size(); ++i) md << "---|";
  md << "---|---|---|---|---|\n";
  for (const Grid& grid : study.grids) {
    std::size_t seeds = 1;
    for (const Axis& a : grid.axes)
      if (a.key == "seed") seeds = a.values.size();
    std::map<std::string, std::vector<double>> by_point;  // P of each parameter set, over seeds
    std::size_t in_grid = 0, done = 0;
    for (const Run& run : runs) {
      if (std::find(run.grids.begin(), run.grids.end(), grid.index) == run.grids.end()) continue;
      ++in_grid;
      const auto p = polarization.find(run.name);
      if (p == polarization.end()) continue;
      ++done;
      Options point = run.run;
      point.erase("seed");
      std::string key;
      for (const auto& [k, v] : point) key += k + "=" + options::display(v) + ";";
      by_point[key].push_back(p->second);
    }
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& [point, ps] : by_point) {
      double mean = 0;
      for (double p : ps) mean += p / double(ps.size());
      lo = std::min(lo, mean);
      hi = std::max(hi, mean);
    }
    const std::string P = by_point.empty() ? "" : by_point.size() == 1 ? cell(lo, 2)
                                                                        : cell(lo, 2) + "–" + cell(hi, 2);
    md << "| " << grid.index << (grid.label.empty() ? "" : " " + grid.label) << " | "
       << column(grid, base, "Ia") << " | " << column(grid, base, "In") << " | "
       << column(grid, base, "If") << " | " << column(grid, base, "N") << " | "
       << column(grid, base, "T") << " | ";
    for (const std::string& k : extra) md << column(grid, base, k) << " | ";
    md << seeds << " | " << in_grid << " | " << done << " | "
       << P << " | " << grid.paper_P << " |\n";
  }
  md << "\nFits over the study's complete runs (`summary.json` → `fits`):\n\n";
  md << "| fit | over | slope | intercept | R² | points | paper |\n|---|---|---|---|---|---|---|\n";
  md << "| 1/(1 − P) = a I_a/I_n + b | the runs at the study's I_f (" << options::display(base.at("If"))
     << "), I_n > 0 | " << cell(p_fit.slope) << " | " << cell(p_fit.intercept) << " | "
     << cell(p_fit.r2) << " | " << p_fit.points << " | 1.23, 3.23, R² 0.964 |\n";
  md << "| ξ = a L + b | every polarized cluster (P > corr-min-polarization, ≥ corr-min-size fish) "
     << "of every frame of every run | " << cell(xi_fit.slope) << " | "
     << cell(xi_fit.intercept) << " | " << cell(xi_fit.r2) << " | " << xi_fit.points
     << " | slope ≈ 0.3–0.37 |\n";

  write_text_file((out / "summary.csv").string(), csv.str());
  write_text_file((out / "summary.json").string(), document.dump(2) + "\n");
  write_text_file((out / "table.md").string(), md.str());
  if (!quiet)
    std::fprintf(stderr, "sweep: summary in %s, %s and %s\n", (out / "summary.csv").c_str(),
                 (out / "summary.json").c_str(), (out / "table.md").c_str());
}

}  // namespace shoal::study::detail
