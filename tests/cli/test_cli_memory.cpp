// The run's memory, known before it is spent: the estimate (src/run/memory.cpp) against the peak
// resident memory of real runs, the memory line at the start, and the refusal of a run that
// cannot fit.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cli_fixture.hpp"
#include "shoal/core/parameters.hpp"
#include "shoal/run/memory.hpp"

namespace {

class Memory : public shoal::test::CliFixture {
 protected:
  /// The peak resident bytes of `shoal run --N n --flow flow ...` (one step), from getrusage of
  /// the child.
  double peak_bytes(std::int64_t n, const std::string& flow) const {
    const std::string out = path("m.h5"), count = std::to_string(n);
    const pid_t child = fork();
    if (child == 0) {
      setenv("OMP_PROC_BIND", "false", 1);
      setenv("OMP_NUM_THREADS", "1", 1);
      execl(shoal::test::shoal_executable(), shoal::test::shoal_executable(), "run", "--N",
            count.c_str(), "--flow", flow.c_str(), "--T", "0.01", "--save-every", "1", "--out",
            out.c_str(), "--overwrite", "--quiet", static_cast<char*>(nullptr));
      _exit(127);
    }
    int status = 0;
    struct rusage usage {};
    wait4(child, &status, 0, &usage);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    return double(usage.ru_maxrss) * 1024;  // KiB on Linux
  }
};

TEST_F(Memory, estimate_is_within_a_quarter_of_the_measured_peak) {
  // A CUDA build's process holds the CUDA runtime's context on the host too, whatever backend
  // runs: the model is of the CPU builds, where it was measured.
  if (shoal("--version").output.find("Cuda") != std::string::npos)
    GTEST_SKIP() << "the memory estimate is measured on CPU builds only";
  for (const auto& [n, flow] : {std::pair<std::int64_t, std::string>{10000, "direct"},
                                {10000, "fmm"}, {100000, "fmm"}}) {
    const double measured = peak_bytes(n, flow);
    const double estimate =
        shoal::estimated_run_bytes(n, flow == "fmm", shoal::default_flow_tolerance);
    EXPECT_NEAR(estimate / measured, 1.0, 0.25)
        << n << " fish, " << flow << ": estimated " << estimate << " B, measured " << measured;
  }
}

TEST_F(Memory, the_run_says_its_memory_at_the_start) {
  const shoal::test::Result r = shoal("run --N 200 --T 0.1 --out r.h5");
  ASSERT_EQ(r.status, 0) << r.output;
  const double bytes = shoal::estimated_run_bytes(200, false, shoal::default_flow_tolerance);
  const std::string line = "shoal: memory: about " + shoal::gigabytes(bytes) + " of ";
  EXPECT_EQ(r.output.rfind(line, 0), 0u) << r.output;
  EXPECT_NE(r.output.find(" GB available\n"), std::string::npos) << r.output;
  EXPECT_EQ(shoal("run --N 200 --T 0.1 --out q.h5 --quiet").output, "");
}

TEST_F(Memory, a_school_too_big_is_refused_at_once_with_both_numbers) {
  const auto began = std::chrono::steady_clock::now();
  const shoal::test::Result r = shoal("run --N 500000000 --out big.h5");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_LT(seconds, 10.0);  // no initial state of 5 x 10^8 fish was made (12 GB)
  const std::string needed = shoal::gigabytes(
      shoal::estimated_run_bytes(500000000, true, shoal::default_flow_tolerance));
  EXPECT_NE(r.output.find("needs about " + needed + " of memory"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" available (MemAvailable)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--force-memory"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(path("big.h5")));
  EXPECT_GT(shoal::available_memory_bytes(), 0);
}

}  // namespace
