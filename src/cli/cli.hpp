#pragma once
/// \brief The `shoal` command line: a table of commands (src/cli/cli.cpp), each a function of the
/// words after its name. To add one: write `int my_command(const std::vector<std::string>&)`
/// (parse with options::parse_command_line, print options::help_of on --help, throw UsageError
/// on bad input), and add a row {"name", "one line", my_command} to the table in src/cli/cli.cpp.
#include <string>
#include <vector>

#include "shoal/options/option.hpp"

namespace shoal {

/// The `shoal` command line: dispatches to a command. Returns the exit status (0 done, 1 failed,
/// 2 bad input, 130 or 143 interrupted).
int main_cli(int argc, char** argv);

/// One command of `shoal`: its main gets the words after its name and returns the exit status;
/// a UsageError it throws becomes "shoal: error: ..." and status 2, another exception status 1.
struct Command {
  const char* name;
  const char* summary;  // one line for `shoal --help`
  int (*main)(const std::vector<std::string>& args);
};

/// Kokkos for the life of a command, with the command line's --kokkos-threads and other
/// --kokkos-* arguments. Where OMP_PROC_BIND is unset it states the binding the OpenMP runtime
/// chose (none, or true under OMP_PLACES), so that Kokkos does not warn about it.
class KokkosSession {
 public:
  explicit KokkosSession(const options::CommandLine& line);
  ~KokkosSession();
  KokkosSession(const KokkosSession&) = delete;
  KokkosSession& operator=(const KokkosSession&) = delete;
};

/// `shoal run` and `shoal analyze`.
int run_command(const std::vector<std::string>& args);
int analyze_command(const std::vector<std::string>& args);

}  // namespace shoal
