#pragma once
// The `shoal` executable under test, run from a fresh directory per test.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace shoal::test {

struct Result {
  int status;
  std::string output;  // stdout and stderr together
};

/// The shoal this build made (tests/support/cli_executable.cpp).
const char* built_shoal_executable();
/// The project's source folder (tests/support/cli_executable.cpp): studies/, scripts/.
const char* source_folder();

/// The shoal under test: the one this build made, or SHOAL_EXECUTABLE (the GPU bundle's).
inline const char* shoal_executable() {
  const char* moved = std::getenv("SHOAL_EXECUTABLE");
  return moved ? moved : built_shoal_executable();
}

/// A fresh directory per test, removed afterwards.
class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("shoal-cli-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  /// Runs `shoal args` in the test's directory with `env` (VAR=value ...) set.
  Result shoal(const std::string& args, const std::string& env = "") const {
    const std::string log = path("output.log");
    const std::string cmd = "cd '" + dir_.string() + "' && env OMP_PROC_BIND=false " + env + " " +
                            shoal_executable() + " " + args + " > '" + log + "' 2>&1";
    const int raw = std::system(cmd.c_str());
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text.str()};
  }

  /// True if the two files hold the same datasets and attributes, bit for bit (h5diff).
  bool identical(const std::string& a, const std::string& b, const std::string& object = "") const {
    const std::string cmd = "h5diff -q '" + a + "' '" + b + "' " + object + " > /dev/null 2>&1";
    return std::system(cmd.c_str()) == 0;
  }

  std::filesystem::path dir_;
};

}  // namespace shoal::test
