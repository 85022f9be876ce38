#include "shoal/analyze/analyze_options.hpp"

#include <cmath>

namespace shoal {

using analysis::AnalyzeOptions;
using options::between;
using options::Flag;
using options::Option;
using options::Spec;
using options::Value;

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr int max_int = 2147483647;

/// "T0:T1" -> (T0, T1).
void parse_turn(const std::string& text, AnalyzeOptions& o, const std::string& subject) {
  const std::size_t colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t used = 0;
    o.turn_from = std::stod(text.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("trailing text");
    const std::string rest = text.substr(colon + 1);
    o.turn_to = std::stod(rest, &used);
    if (used != rest.size()) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw UsageError(subject + " must be T0:T1, two times (got '" + text + "')");
  }
  o.turn = true;
}

/// "0-99,120,130-139" -> the fish indices.
std::vector<int> parse_fish(const std::string& text, const std::string& subject) {
  std::vector<int> fish;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    try {
      const std::size_t dash = item.find('-', 1);
      std::size_t used = 0;
      const int first = std::stoi(item.substr(0, dash), &used);
      if (used != std::min(dash, item.size())) throw std::invalid_argument("trailing text");
      int last = first;
      if (dash != std::string::npos) {
        const std::string tail = item.substr(dash + 1);
        last = std::stoi(tail, &used);
        if (used != tail.size()) throw std::invalid_argument("trailing text");
      }
      if (last < first || first < 0) throw std::invalid_argument("reversed range");
      for (int i = first; i <= last; ++i) fish.push_back(i);
    } catch (const std::exception&) {
      throw UsageError(subject + " must be fish indices (from 0) and ranges like 0-99,120 (got '" +
                       text + "')");
    }
    at = comma + 1;
  }
  return fish;
}

/// The fish indices as parse_fish reads them, runs of consecutive ones as ranges.
std::string fish_text(const std::vector<int>& fish) {
  std::string text;
  for (std::size_t i = 0; i < fish.size();) {
    std::size_t j = i;
    while (j + 1 < fish.size() && fish[j + 1] == fish[j] + 1) ++j;
    text += (text.empty() ? "" : ",") + std::to_string(fish[i]);
    if (j > i) text += "-" + std::to_string(fish[j]);
    i = j + 1;
  }
  return text;
}

std::vector<Option<AnalyzeOptions>> describe() {
  using O = AnalyzeOptions;
  using H = analysis::HdbscanOptions;
  Option<O> turn;
  turn.spec = Spec{"turn", options::Kind::text, "analyse the turn in this time window"}
                  .with_units("time")
                  .shown_as("T0:T1");
  turn.set = [](O& o, const Value& v, const std::string& subject) {
    parse_turn(std::get<std::string>(v), o, subject);
  };
  turn.get = [](const O& o) -> std::optional<Value> {
    if (!o.turn) return std::nullopt;
    return Value(options::exact(o.turn_from) + ":" + options::exact(o.turn_to));
  };
  Option<O> turn_fish;
  turn_fish.spec = Spec{"turn-fish", options::Kind::text, "... over these fish"}
                       .shown_as("0-99,120")
                       .unless_set("every fish");
  turn_fish.set = [](O& o, const Value& v, const std::string& subject) {
    o.turn_fish = parse_fish(std::get<std::string>(v), subject);
  };
  turn_fish.get = [](const O& o) -> std::optional<Value> {
    if (o.turn_fish.empty()) return std::nullopt;
    return Value(fish_text(o.turn_fish));
  };
  return {
      field(Spec{"input", {}, "trajectory file written by shoal run"}
                .as(Flag::positional)
                .command_line_only()
                .shown_as("RUN.h5"),
            &O::input),
      field(Spec{"out", {}, "analysis file to write"}
                .shown_as("FILE")
                .unless_set("RUN.analysis.h5")
                .a_file(),
            &O::out, std::optional<std::string>("")),
      field(Spec{"json", {}, "summary to write"}
                .shown_as("FILE")
                .unless_set("RUN.summary.json")
                .a_file(),
            &O::json, std::optional<std::string>("")),
      field(Spec{"from", {}, "analyse the frames from this time on"}.with_units("time").unless_set(
                "the first frame"),
            &O::from, std::optional<double>(-inf)),
      field(Spec{"to", {}, "... up to this time"}.with_units("time").unless_set(
                "the last complete frame"),
            &O::to, std::optional<double>(inf)),
      field(Spec{"every", {}, "every K-th frame of that window"}.within(options::at_least(1)),
            &O::every),
      field(Spec{"overwrite", {}, "replace existing --out and --json files"}.as(Flag::set_true),
            &O::overwrite),
      field(Spec{"quiet", {}, "nothing but errors (no progress, no final line)"}.as(Flag::set_true),
            &O::quiet),
      field(Spec{"clusters", {}, "skip HDBSCAN"}
                .as(Flag::set_false)
                .as_key("find the clusters of each frame (HDBSCAN)"),
            &O::clusters),
      field(Spec{"min-cluster-size", {}, "HDBSCAN min_cluster_size"}.within(between(2, max_int)),
            &O::hdbscan, &H::min_cluster_size),
      field(Spec{"min-samples", {},
                 "HDBSCAN min_samples, counting the point itself (0: the min cluster size)"}
                .within(between(0, max_int)),
            &O::hdbscan, &H::min_samples),
      field(Spec{"allow-single-cluster", {},
                 "let one cluster hold the whole school (scikit-learn: false)"},
            &O::hdbscan, &H::allow_single_cluster),
      field(Spec{"single-cluster-margin", {},
                 "with allow-single-cluster, split the whole school only where the clusters below "
                 "it hold more than this many times its stability (1: scikit-learn's rule)"}
                .within(options::at_least(1)),
            &O::hdbscan, &H::single_cluster_margin),
      field(Spec{"correlation", {}, "skip the correlation functions C(r)"}
                .as(Flag::set_false)
                .as_key("compute the correlation functions C(r)"),
            &O::correlation),
      field(Spec{"corr-bin-width", {}, "bin width of C(r)"}.with_units("length").within(
                options::positive()),
            &O::corr_bin_width),
      field(Spec{"corr-min-polarization", {},
                 "clusters more polarized than this get C(r) and enter the xi(L) fit"}
                .within(between(0, 1)),
            &O::corr_min_polarization),
      field(Spec{"corr-min-size", {}, "... and at least this many fish"}.within(between(2, max_int)),
            &O::corr_min_size),
      turn,
      turn_fish,
      field(Spec{"turn-cluster", {}, "... or this cluster of the turn's first frame (HDBSCAN label)"}
                .within(between(0, max_int))
                .unless_set("none"),
            &O::turn_cluster, std::optional<int>(-1)),
      field(Spec{"turn-max-lag", {}, "largest delay considered"}
                .with_units("time")
                .within(options::positive())
                .unless_set("the whole window"),
            &O::turn_max_lag, std::optional<double>(-1.0)),
      field(Spec{"turn-fit", {}, "fit the information speed over this fraction of ranks"}.within(
                {0, 1, true, false}),
            &O::turn_fit),
  };
}

}  // namespace

const std::vector<Option<AnalyzeOptions>>& analyze_options() {
  static const std::vector<Option<AnalyzeOptions>> list = describe();
  return list;
}

void validate_analyze_options(const AnalyzeOptions& o) {
  options::check_all(analyze_options(), o);
  if (std::isnan(o.from) || std::isnan(o.to)) throw UsageError("--from and --to must be numbers");
  if (o.from > o.to)
    throw UsageError("--from " + exact(o.from) + " is past --to " + exact(o.to) +
                     ": the window is empty");
  if (o.turn) {
    if (!std::isfinite(o.turn_from) || !std::isfinite(o.turn_to) || o.turn_from >= o.turn_to)
      throw UsageError("--turn T0:T1 needs T0 < T1 (got " + exact(o.turn_from) + ":" +
                       exact(o.turn_to) + ")");
    for (const int i : o.turn_fish)
      if (i < 0) throw UsageError("--turn-fish: fish indices start at 0 (got " + std::to_string(i) + ")");
    if (!o.turn_fish.empty() && o.turn_cluster >= 0)
      throw UsageError("--turn-fish and --turn-cluster exclude each other");
  } else if (!o.turn_fish.empty() || o.turn_cluster >= 0) {
    throw UsageError("--turn-fish and --turn-cluster need --turn T0:T1");
  }
}

}  // namespace shoal
