#include "src/study/options_bridge.hpp"

#include "shoal/options/config.hpp"

namespace shoal::study::detail {

namespace {

toml::table to_table(const Options& options) {
  toml::table t;
  for (const auto& [key, value] : options)
    std::visit([&, k = key](const auto& v) { t.insert(k, v); }, value);
  return t;
}

/// The options of a run as `shoal run` and `shoal analyze` hold them: over the defaults, each key
/// checked (type, range) and the whole (dt <= T, T a multiple of dt, ...). Throws UsageError.
std::pair<RunOptions, analysis::AnalyzeOptions> resolve(const Run& run) {
  RunOptions r = run_options_from(to_table(run.run), "this run");
  r.out = "run.h5";  // as the sweep runs it, in the run's folder
  return {r, analyze_options_from(to_table(run.analyze), "this run")};
}

template <class O>
void add_keys(std::vector<KeyInfo>& keys, const std::vector<options::Option<O>>& list,
              Section section) {
  const O defaults{};
  for (const options::Option<O>& o : list)
    if (o.spec.in_config && !managed_key(o.spec.key) && o.spec.key != "seed")
      keys.push_back({o.spec.key, section, o.spec.kind, o.get(defaults)});
}

}  // namespace

const std::vector<KeyInfo>& option_keys() {
  static const std::vector<KeyInfo> keys = [] {
    std::vector<KeyInfo> k;
    add_keys(k, run_options(), Section::run);
    add_keys(k, analyze_options(), Section::analyze);
    const RunOptions defaults;
    k.push_back({"seed", Section::run, Kind::integer, Value(std::int64_t(defaults.seed))});
    return k;
  }();
  return keys;
}

const KeyInfo* find_key(const std::string& key) {
  for (const KeyInfo& k : option_keys())
    if (k.key == key) return &k;
  return nullptr;
}

bool managed_key(const std::string& key) {
  for (const char* k : {"out", "overwrite", "quiet", "restart", "init", "config", "input", "json"})
    if (key == k) return true;
  return false;
}

std::string validate(const Run& run) {
  try {
    resolve(run);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

std::string config_text(const Run& run) {
  const auto [r, a] = resolve(run);
  return config_toml(r, a);
}

void read_config(const std::filesystem::path& file, Options& run, Options& analyze) {
  ConfigTables tables;
  try {
    tables = read_config_file(file.string());
  } catch (const UsageError& e) {
    throw StudyError(e.what());
  }
  for (auto [table, options] : {std::pair{&tables.run, &run}, std::pair{&tables.analyze, &analyze}}) {
    options->clear();
    for (const auto& [key, node] : *table) {
      const KeyInfo* k = find_key(std::string(key.str()));
      if (k == nullptr) continue;  // paths: the sweep's own
      (*options)[k->key] = options::from_toml(options::Spec{k->key, k->kind}, node, k->key);
    }
  }
}

std::vector<std::string> run_arguments(const Run&) {
  return {"run", "--config", "config.toml", "--out", "run.h5", "--quiet"};
}

std::vector<std::string> restart_arguments(const Run&) {
  return {"run", "--restart", "run.h5", "--quiet"};
}

std::vector<std::string> analyze_arguments(const Run&) {
  return {"analyze", "run.h5", "--config", "config.toml", "--overwrite", "--quiet"};
}

}  // namespace shoal::study::detail
