#pragma once
// What the tests of `shoal sweep` share: the Sweep fixture (a folder of its own, shoal run in it),
// reading a study's files, and comparing two study folders file by file.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

namespace shoal::test {

namespace fs = std::filesystem;

inline std::string read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

inline std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

/// summary.csv without its wall_s column (the one thing a clock decides).
inline std::string csv_without_wall(const fs::path& file) {
  std::string out;
  std::size_t wall = std::string::npos;
  for (const std::string& line : lines(read(file))) {
    std::vector<std::string> cells = split(line);
    if (wall == std::string::npos)
      wall = std::size_t(std::find(cells.begin(), cells.end(), "wall_s") - cells.begin());
    if (wall < cells.size()) cells.erase(cells.begin() + std::ptrdiff_t(wall));
    for (const std::string& c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

inline const char* small_study = R"(name = "small"
[run]
T = 4
save-every = 50
[[grid]]
N = [40, 80]
seeds = 2
[[grid]]
N = 60
Ia = [5, 9]
)";

class Sweep : public shoal::test::CliFixture {
 protected:
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
  }
  void copy_study(const std::string& name) const {
    fs::copy_file(fs::path(shoal::test::source_folder()) / "studies" / name, path(name), fs::copy_options::overwrite_existing);
  }

  /// Every file of study folder `a` is in `b` with the same content (HDF5 files by h5diff, which
  /// compares every dataset and attribute bit for bit), and `b` holds no other file; run.log
  /// (the runs' own output, with timings) and wall_s are left out.
  void expect_same_files(const fs::path& a, const fs::path& b) const {
    std::set<std::string> in_a, in_b;
    for (const auto& e : fs::recursive_directory_iterator(a))
      if (e.is_regular_file()) in_a.insert(fs::relative(e.path(), a).string());
    for (const auto& e : fs::recursive_directory_iterator(b))
      if (e.is_regular_file()) in_b.insert(fs::relative(e.path(), b).string());
    EXPECT_EQ(in_a, in_b);
    int compared = 0;
    for (const std::string& f : in_a) {
      if (!in_b.count(f)) continue;
      const fs::path name = fs::path(f).filename();
      if (name == "run.log") continue;
      ++compared;
      if (name == "run.analysis.h5") {
        // Its root attributes are its summary's (run.summary.json, compared as text too) and
        // source_absolute, the run's absolute path, which differs between the two folders.
        const std::string cmd = "h5diff -q --exclude-attribute / '" + (a / f).string() + "' '" +
                                (b / f).string() + "' > /dev/null 2>&1";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << f;
      } else if (name.extension() == ".h5") {
        EXPECT_TRUE(identical((a / f).string(), (b / f).string())) << f;
      } else if (name == "summary.csv") {
        EXPECT_EQ(csv_without_wall(a / f), csv_without_wall(b / f)) << f;
      } else if (name == "status.json" || name == "summary.json") {
        auto without_wall = [](nlohmann::json j) {
          if (j.contains("wall_s")) j.erase("wall_s");
          for (const char* key : {"attempt_wall_s", "attempt_run_cpu_s", "attempt_analyze_cpu_s"})
            if (j.contains(key)) j.erase(key);
          if (j.contains("runs"))
            for (auto& r : j["runs"]) r.erase("wall_s");
          return j;
        };
        EXPECT_EQ(without_wall(nlohmann::json::parse(read(a / f))),
                  without_wall(nlohmann::json::parse(read(b / f))))
            << f;
      } else {
        EXPECT_EQ(read(a / f), read(b / f)) << f;
      }
    }
    EXPECT_GT(compared, 0);
  }

  /// The summary.csv rows as maps column -> cell.
  std::vector<std::map<std::string, std::string>> summary_rows(const fs::path& csv) const {
    const std::vector<std::string> all = lines(read(csv));
    std::vector<std::map<std::string, std::string>> rows;
    if (all.empty()) return rows;
    const std::vector<std::string> header = split(all[0]);
    for (std::size_t i = 1; i < all.size(); ++i) {
      const std::vector<std::string> cells = split(all[i]);
      std::map<std::string, std::string> row;
      for (std::size_t c = 0; c < header.size() && c < cells.size(); ++c) row[header[c]] = cells[c];
      rows.push_back(row);
    }
    return rows;
  }

  /// The run's trajectory's checkpoint step (the newer of its two slots), by h5dump; -1 if none.
  long long checkpoint_step(const fs::path& trajectory) const {
    long long newest = -1;
    for (const char* slot : {"slot0", "slot1"}) {
      const std::string cmd = "h5dump -a /checkpoint/" + std::string(slot) + "/step '" +
                              trajectory.string() + "' > '" + path("step.txt") + "' 2>/dev/null";
      if (std::system(cmd.c_str()) != 0) continue;
      const std::string dump = read(path("step.txt"));
      const std::size_t at = dump.find("(0): ");
      if (at != std::string::npos) newest = std::max(newest, std::atoll(dump.c_str() + at + 5));
    }
    return newest;
  }
  /// Starts `shoal args` in the test's folder without waiting; its output goes to `log`.
  pid_t start(const std::string& args, const std::string& log) const {
    const pid_t pid = fork();
    if (pid == 0) {
      if (chdir(dir_.c_str()) != 0) _exit(127);
      const std::string command = "exec " + std::string(shoal_executable()) + " " + args +
                                  " >> '" + path(log) + "' 2>&1";
      execl("/bin/sh", "sh", "-c", command.c_str(), nullptr);
      _exit(127);
    }
    return pid;
  }
};

}  // namespace shoal::test
