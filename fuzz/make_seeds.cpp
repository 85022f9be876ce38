// Writes the trajectory fuzzers' seed: shoal_fuzz_seeds PATH.h5
#include <cstdio>

#include "fuzz_support.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: shoal_fuzz_seeds PATH.h5\n");
    return 2;
  }
  shoal::fuzz::write_valid_trajectory(argv[1]);
  return 0;
}
