// A run's folder: its state (from the trajectory file), its lock, its child processes, its record.
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <set>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "shoal/config/config.hpp"
#include "shoal/io/output_file.hpp"
#include "shoal/io/trajectory.hpp"
#include "sweep_internal.hpp"

namespace shoal::study::detail {

namespace {

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

const char* marker_name = "sweep.json";

/// A run folder's config.toml, read back (by the reader of every config file) into the keys a
/// study sets. Throws StudyError.
void read_config(const fs::path& file, Options& run, Options& analyze) {
  try {
    const ConfigTables tables = read_config_file(file.string());
    const std::string origin = "config file '" + file.string() + "'";
    run.clear();
    analyze.clear();
    const auto& run_list = run_options();
    for (const options::Assignment& a :
         options::read_table(options::specs_of(run_list), tables.run, origin))
      if (find_key(run_list[a.option].spec.key)) run[run_list[a.option].spec.key] = a.value;
    const auto& analyze_list = analyze_options();
    for (const options::Assignment& a :
         options::read_table(options::specs_of(analyze_list), tables.analyze, origin))
      if (find_key(analyze_list[a.option].spec.key))
        analyze[analyze_list[a.option].spec.key] = a.value;
  } catch (const StudyError&) {
    throw;
  } catch (const UsageError& e) {
    throw StudyError(e.what());
  }
}

/// The value that a key added to the options after a study's runs were made had then (the
/// behaviour before the key), or null for a key that is no such: a run folder whose config.toml
/// lacks it holds a run made with that value.
const options::Value* value_before_the_key(const std::string& section, const std::string& key) {
  static const std::map<std::pair<std::string, std::string>, options::Value> before = {
      {{"run", "flow-switch-distance"}, options::Value{0.0}},
      {{"run", "initial-headings"}, options::Value{std::string("random")}},
      {{"analyze", "single-cluster-margin"}, options::Value{1.0}},
      {{"run", "force-memory"}, options::Value{false}},
  };
  const auto found = before.find({section, key});
  return found == before.end() ? nullptr : &found->second;
}

/// The defaults that changed, with the value each had before: section, key, former value.
const std::vector<std::tuple<std::string, std::string, options::Value>>& former_defaults() {
  static const std::vector<std::tuple<std::string, std::string, options::Value>> changed = {
      {"run", "flow-tol", options::Value{1e-10}},
  };
  return changed;
}

}  // namespace

std::vector<Run> keep_former_defaults(const fs::path& out, const Study& study,
                                      std::vector<Run> runs, bool quiet) {
  for (const auto& [section, key, then] : former_defaults()) {
    bool set = (section == "run" ? study.run : study.analyze).count(key) > 0;
    for (const Grid& g : study.grids)
      for (const Axis& a : g.axes) set = set || a.key == key;
    if (set) continue;  // the study's own value: its folders are checked against it
    bool made_then = false;
    for (const Run& run : runs) {
      const fs::path config = out / run.name / "config.toml";
      if (made_then || !fs::exists(config)) continue;
      Options run_read, analyze_read;
      read_config(config, run_read, analyze_read);
      const Options& theirs = section == "run" ? run_read : analyze_read;
      const auto found = theirs.find(key);
      made_then = found != theirs.end() && found->second == then;
    }
    if (!made_then) continue;
    for (Run& run : runs) (section == "run" ? run.run : run.analyze)[key] = then;
    if (!quiet)
      std::fprintf(stderr,
                   "sweep: %s was made when [%s] %s's default was %s: all its runs keep %s "
                   "(set %s in the study's [%s] to choose)\n",
                   out.string().c_str(), section.c_str(), key.c_str(),
                   options::display(then).c_str(), options::display(then).c_str(), key.c_str(),
                   section.c_str());
  }
  return runs;
}

RunState run_state(const fs::path& folder) {
  const fs::path trajectory = folder / "run.h5";
  if (!fs::exists(trajectory)) return RunState::absent;
  try {
    const RunInfo info = read_run_info(trajectory.string());
    const Checkpoint last = read_checkpoint(trajectory.string());
    if (last.state.step < steps_to_reach(info.T, info.params.dt) || count_frames(trajectory.string()) < last.frame_count)
      return RunState::partial;
  } catch (const TrajectoryError&) {
    return RunState::partial;  // the restart says what is wrong with it
  }
  const fs::path summary = folder / "run.summary.json";
  if (!fs::exists(folder / "run.analysis.h5") || !fs::exists(summary)) return RunState::simulated;
  try {
    const nlohmann::json j = nlohmann::json::parse(read_text(summary));
    if (!j.value("run_complete", false)) return RunState::simulated;
  } catch (const nlohmann::json::exception&) {
    return RunState::simulated;
  }
  return RunState::complete;
}

bool recorded_complete(const fs::path& folder) {
  try {
    const nlohmann::json j = nlohmann::json::parse(read_text(folder / "status.json"));
    return j.value("status", "") == "complete";
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

namespace {

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// The file's last change in seconds since the epoch, or -1 if there is no file.
double modified(const fs::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return -1;
  return double(st.st_mtim.tv_sec) + 1e-9 * double(st.st_mtim.tv_nsec);
}

/// The wall time of the run's earlier attempts, from its status.json: a failed or interrupted
/// attempt's record holds it; an attempt killed with its sweep left its "running" record, and
/// lasted until its children last wrote (run.h5, run.log: the work after that is redone
/// anyway). 0 without a record, or after a complete one (a fresh start).
double earlier_wall(const fs::path& folder) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text(folder / "status.json"));
  } catch (const nlohmann::json::exception&) {
    return 0;
  }
  const auto number = [&](const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
  };
  const std::string status = j.value("status", "");
  if (status == "running") {
    const double last =
        std::max(modified(folder / "run.h5"), modified(folder / "run.log"));
    return number("earlier_wall_s") + std::max(0.0, last - number("started_unix"));
  }
  if (status == "failed" || status == "interrupted") return number("wall_s");
  return 0;
}

/// The record of an attempt under way, which the next attempt reads if this one is killed.
void write_running(const fs::path& folder, double started_unix, double earlier) {
  nlohmann::ordered_json j;
  j["status"] = "running";
  j["started_unix"] = started_unix;
  j["earlier_wall_s"] = earlier;
  write_text_file((folder / "status.json").string(), j.dump(2) + "\n");
}

/// Whether a file is a temporary of the marker: what a sweep killed as it began leaves.
bool marker_temporary(const fs::path& file) {
  return file.filename().string().rfind(std::string(marker_name) + ".tmp-", 0) == 0;
}

/// Whether `out` holds nothing, or nothing but the marker's temporaries.
bool only_marker_temporaries(const fs::path& out) {
  for (const fs::directory_entry& e : fs::directory_iterator(out))
    if (!marker_temporary(e.path())) return false;
  return true;
}

}  // namespace

void open_study_folder(const fs::path& out, const Study& study, const std::vector<Run>& runs,
                       bool create) {
  const fs::path marker = out / marker_name;
  if (fs::exists(out)) {
    if (!fs::is_directory(out)) throw StudyError("output '" + out.string() + "' is not a folder");
    if (fs::exists(marker)) {
      std::string name;
      try {
        name = nlohmann::json::parse(read_text(marker)).value("study", "");
      } catch (const nlohmann::json::exception&) {
      }
      if (name != study.name)
        throw StudyError("output folder '" + out.string() + "' holds the runs of study '" + name +
                         "', not of '" + study.name + "': give another --out");
    } else if (!only_marker_temporaries(out)) {
      throw StudyError("output folder '" + out.string() +
                       "' exists and is not a study's folder (no " + marker_name +
                       "): give another --out");
    }
  }
  // Every run folder already there must hold this run: the same options, exactly.
  for (const Run& run : runs) {
    const fs::path config = out / run.name / "config.toml";
    if (!fs::exists(out / run.name)) continue;
    if (!fs::exists(config)) {
      if (fs::exists(out / run.name / "run.h5"))
        throw StudyError("run folder '" + (out / run.name).string() +
                         "' holds a run.h5 but no config.toml: move it away");
      continue;
    }
    if (read_text(config) == config_text(run)) continue;
    Options run_read, analyze_read;
    read_config(config, run_read, analyze_read);
    const Options &run_options = run_read, &analyze_options = analyze_read;
    for (const auto& [mine, theirs, section] :
         {std::tuple{&run.run, &run_options, "run"}, std::tuple{&run.analyze, &analyze_options, "analyze"}}) {
      std::set<std::string> keys;
      for (const auto& [k, v] : *mine) keys.insert(k);
      for (const auto& [k, v] : *theirs) keys.insert(k);
      for (const std::string& k : keys) {
        const auto a = mine->find(k), b = theirs->find(k);
        if (a != mine->end() && b == theirs->end()) {
          // A config.toml written before the key existed: its run had the key's value of then.
          if (const options::Value* then = value_before_the_key(section, k)) {
            if (a->second == *then) continue;
            throw StudyError("run folder '" + (out / run.name).string() + "' was made before [" +
                             section + "] " + k + " existed, as with " + k + " = " +
                             options::display(*then) + "; the study says " +
                             options::display(a->second) + " (to keep its runs, set " + k +
                             " = " + options::display(*then) + " in the study's [" + section +
                             "]; or give another --out)");
          }
        }
        const std::string want = a == mine->end() ? "(unset)" : options::display(a->second);
        const std::string have = b == theirs->end() ? "(unset)" : options::display(b->second);
        if (a == mine->end() || b == theirs->end() || !(a->second == b->second))
          throw StudyError("run folder '" + (out / run.name).string() + "' holds another run: its " +
                           "config.toml has [" + section + "] " + k + " = " + have +
                           ", the study says " + want + " (move it away, or give another --out)");
      }
    }
  }
  if (!create) return;
  fs::create_directories(out);
  if (!fs::exists(marker)) {
    for (const fs::directory_entry& e : fs::directory_iterator(out))
      if (marker_temporary(e.path())) fs::remove(e.path());
    nlohmann::ordered_json j;
    j["format"] = "shoal-sweep";
    j["format_version"] = 1;
    j["study"] = study.name;
    write_text_file(marker.string(), j.dump(2) + "\n");
  }
}

int lock_run(const fs::path& folder, const Run& run) {
  fs::create_directories(folder);
  const fs::path config = folder / "config.toml";
  if (!fs::exists(config)) write_text_file(config.string(), config_text(run));
  const int fd = ::open(config.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open '" + config.string() + "': " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    std::fprintf(stderr, "sweep: %s is in use by another process (an earlier sweep's run still "
                         "stopping?); waiting for it\n", run.name.c_str());
    while (::flock(fd, LOCK_EX) != 0 && errno == EINTR) {
    }
  }
  // What a killed writer left: temporary files no one will rename.
  for (const fs::directory_entry& e : fs::directory_iterator(folder))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) fs::remove(e.path());
  return fd;
}

void unlock_run(int fd) { ::close(fd); }

long log_size(const fs::path& folder) {
  std::error_code ec;
  const auto size = fs::file_size(folder / "run.log", ec);
  return ec ? 0 : long(size);
}

std::string last_log_line(const fs::path& folder, long from, bool errors_only) {
  std::ifstream in(folder / "run.log");
  in.seekg(from);
  // The child's own error line if it printed one (Kokkos may print more after it), else its last
  // (the sweep's own line that names the command aside).
  std::string line, last, error;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \r\t") != std::string::npos && line.rfind("sweep: ", 0) != 0)
      last = line;
    if (line.rfind("shoal: error", 0) == 0) error = line;
  }
  return error.empty() && !errors_only ? last : error;
}

int spawn(const std::vector<std::string>& args, const fs::path& folder, const Placement& p,
          int lock_fd) {
  // Everything the child needs is made here: between fork and exec a child of a threaded process
  // may only make system calls.
  static const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::vector<std::string> argv_text{self};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_text;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    if (entry.rfind("OMP_NUM_THREADS=", 0) != 0) env_text.push_back(entry);
  }
  env_text.push_back("OMP_NUM_THREADS=" + std::to_string(p.threads));
  // Pinned runs bind their threads within their CPUs; unpinned ones must not bind at all, or
  // every run would crowd onto the first CPUs. A binding the user chose is kept.
  if (!std::getenv("OMP_PROC_BIND")) {
    env_text.push_back(p.cpus.empty() ? "OMP_PROC_BIND=false" : "OMP_PROC_BIND=close");
    if (!p.cpus.empty() && !std::getenv("OMP_PLACES")) env_text.push_back("OMP_PLACES=threads");
  }
  std::vector<char*> envp;
  for (std::string& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : p.cpus) CPU_SET(c, &set);
  const std::string log = (folder / "run.log").string();
  const std::string dir = folder.string();
  // The log's line before the child's own: which command, when (a resumed run's log has several).
  std::string command = "shoal";
  for (const std::string& a : args) command += " " + a;
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", &utc);
  const std::string header = "sweep: " + command + " (" + when + ")\n";
  const pid_t parent = ::getpid();
  sigset_t none;
  sigemptyset(&none);

  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("cannot start a run: ") + std::strerror(errno));
  if (pid > 0) return pid;
  // The child: a process group of its own (a terminal's Ctrl-C reaches the sweep alone), killed
  // with the sweep, holding this run's lock. A stopping sweep sends it SIGTERM (ChildRegistry),
  // on which a run checkpoints where it is: that checkpoint is marked, the restart replaces it
  // and ends with the file of a run never stopped, bit for bit.
  ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(130);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  if (lock_fd >= 0) ::fcntl(lock_fd, F_SETFD, 0);
  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (out < 0 || ::chdir(dir.c_str()) != 0) ::_exit(127);
  ::dup2(out, STDOUT_FILENO);
  ::dup2(out, STDERR_FILENO);
  // A log line that cannot be written does not stop the run.
  [[maybe_unused]] const ssize_t written = ::write(out, header.data(), header.size());
  const int in = ::open("/dev/null", O_RDONLY);
  if (in >= 0) ::dup2(in, STDIN_FILENO);
  if (!p.cpus.empty()) ::sched_setaffinity(0, sizeof set, &set);
  ::execve(self.c_str(), argv.data(), envp.data());
  ::_exit(127);
}

int exit_status_of(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

void write_outcome(const fs::path& folder, const Outcome& o) {
  nlohmann::ordered_json j;
  j["status"] = o.ok ? "complete" : o.interrupted ? "interrupted" : "failed";
  if (!o.ok && !o.interrupted) {
    j["stage"] = o.stage;
    j["exit_status"] = o.exit_status;
    j["message"] = o.message;
  }
  const auto seconds = [](double s) {
    return s < 0 ? nlohmann::json() : nlohmann::json(std::round(s * 1000) / 1000);
  };
  j["wall_s"] = seconds(o.wall_s);  // every attempt's
  j["attempt_wall_s"] = seconds(o.attempt_wall_s);
  j["attempt_run_cpu_s"] = seconds(o.run_cpu_s);
  j["attempt_analyze_cpu_s"] = seconds(o.analyze_cpu_s);
  write_text_file((folder / "status.json").string(), j.dump(2) + "\n");
}

Outcome execute(const fs::path& out, const Run& run, const Placement& p,
                const std::atomic<bool>* stop, ChildRegistry* children) {
  const fs::path folder = out / run.name;
  const int lock = lock_run(folder, run);
  Outcome o;
  const auto started = std::chrono::steady_clock::now();
  const RunState state = run_state(folder);
  const bool recorded = fs::exists(folder / "status.json");
  const double earlier = earlier_wall(folder);
  if (state == RunState::complete) {
    // Complete, but the sweep that finished it may have died before its record.
    if (!recorded_complete(folder)) {
      o.ok = true;
      o.wall_s = recorded ? earlier : -1;  // without a record: unknown
      o.attempt_wall_s = -1;
      write_outcome(folder, o);
    }
    unlock_run(lock);
    o.ok = true;
    o.skipped = true;
    return o;
  }
  write_running(folder, unix_now(), earlier);
  auto stage = [&](const std::vector<std::string>& args, const char* name) {
    if (stop && *stop) {
      o.interrupted = true;
      return false;
    }
    const long from = log_size(folder);
    const int pid = spawn(args, folder, p, lock);
    if (children) children->add(pid);
    // A stop asked for between the check above and the registry's add: pass it on.
    if (stop && *stop) ::kill(pid, SIGTERM);
    int status = 0;
    struct rusage usage {};
    while (::wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
    }
    if (children) children->remove(pid);
    const double cpu = double(usage.ru_utime.tv_sec) + 1e-6 * double(usage.ru_utime.tv_usec) +
                       double(usage.ru_stime.tv_sec) + 1e-6 * double(usage.ru_stime.tv_usec);
    (std::string(name) == "run" ? o.run_cpu_s : o.analyze_cpu_s) = cpu;
    o.exit_status = exit_status_of(status);
    if (o.exit_status != 0) {
      o.stage = name;
      // Its error line; else, killed by a signal, that (its last line would be a progress line).
      o.message = last_log_line(folder, from, WIFSIGNALED(status));
      if (o.message.empty() && WIFSIGNALED(status))
        o.message = std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
                    ::strsignal(WTERMSIG(status)) + ")";
      o.interrupted = o.exit_status == 130 || (stop && *stop);
    }
    return o.exit_status == 0;
  };
  bool ok = true;
  // In the run's folder: its config.toml holds every option (config_text). Not --quiet: what
  // the run and the analysis print (progress every few seconds, their summaries) is run.log.
  if (state == RunState::absent)
    ok = stage({"run", "--config", "config.toml", "--out", "run.h5"}, "run");
  else if (state == RunState::partial)
    ok = stage({"run", "--restart", "run.h5"}, "run");
  if (ok)
    ok = stage({"analyze", "run.h5", "--config", "config.toml", "--overwrite"}, "analyze");
  o.ok = ok;
  o.attempt_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  o.wall_s = earlier + o.attempt_wall_s;
  write_outcome(folder, o);  // an interrupted attempt too: the next one adds its wall time
  unlock_run(lock);
  return o;
}

void ChildRegistry::add(int pid) {
  std::lock_guard<std::mutex> hold(mutex_);
  pids_.insert(pid);
}
void ChildRegistry::remove(int pid) {
  std::lock_guard<std::mutex> hold(mutex_);
  pids_.erase(pid);
}
void ChildRegistry::signal(int sig) {
  std::lock_guard<std::mutex> hold(mutex_);
  for (int pid : pids_) ::kill(pid, sig);
}

}  // namespace shoal::study::detail
