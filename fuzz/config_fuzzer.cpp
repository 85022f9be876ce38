// libFuzzer target: a config file (TOML) as `shoal run --config` and `shoal analyze --config` read
// it. Every input must be read, or refused with a UsageError (exit 2 at the command line); any
// other exception escapes and is reported as a crash. A file that is read must also survive its
// round trip: config_toml of what was read reads back to the same options.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "fuzz_support.hpp"
#include "shoal/config/config.hpp"
#include "shoal/core/usage_error.hpp"

namespace {

std::string read_back_text(const std::string& path) {
  const shoal::ConfigTables tables = shoal::read_config_file(path);
  const shoal::RunOptions run = shoal::run_options_from(tables.run, "config file");
  const shoal::analysis::AnalyzeOptions analyze =
      shoal::analyze_options_from(tables.analyze, "config file");
  return shoal::config_toml(run, analyze);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = shoal::fuzz::scratch_path(".toml");
  shoal::fuzz::write_bytes(path, data, size);
  std::string text;
  try {
    text = read_back_text(path);
  } catch (const shoal::UsageError&) {
    return 0;  // the clean refusal
  }
  const std::filesystem::path again = shoal::fuzz::scratch_path(".again.toml");
  shoal::fuzz::write_bytes(again.string(), reinterpret_cast<const std::uint8_t*>(text.data()),
                           text.size());
  // A relative path in a config file is from the file's folder. The first read joined the
  // input's paths to the scratch folder but left the defaults' (out = "shoal-run.h5") as they
  // are: so the text is read back from its own folder, by a name without one, where a relative
  // path means what it meant in the text.
  const std::filesystem::path working = std::filesystem::current_path();
  std::filesystem::current_path(again.parent_path());
  std::string twice;
  try {
    twice = read_back_text(again.filename().string());  // a UsageError here escapes: a crash
  } catch (...) {
    std::filesystem::current_path(working);
    throw;
  }
  std::filesystem::current_path(working);
  if (twice != text) {
    std::fprintf(stderr, "config_toml does not read back to itself:\n%s\n---\n%s\n", text.c_str(),
                 twice.c_str());
    std::abort();
  }
  return 0;
}
