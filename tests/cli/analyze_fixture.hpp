#pragma once
// What the tests of `shoal analyze` share: the fixture (a scratch folder, the shoal under test,
// reading a dataset) and a hand-made frame on a lattice.
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "hdf5_attributes.hpp"
#include "shoal/io/trajectory.hpp"
#include "test_helpers.hpp"

namespace shoal::test {


class Analyze : public shoal::test::CliFixture {
 protected:
  std::vector<double> read(const std::string& file, const std::string& name) const {
    const hid_t f = H5Fopen(path(file).c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    EXPECT_GE(f, 0) << file;
    const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    EXPECT_GE(d, 0) << name;
    const hid_t space = H5Dget_space(d);
    std::vector<double> v(std::size_t(H5Sget_simple_extent_npoints(space)));
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(space);
    H5Dclose(d);
    H5Fclose(f);
    return v;
  }

  nlohmann::json summary(const std::string& file) const {
    std::ifstream in(path(file));
    return nlohmann::json::parse(in);
  }

  std::string bytes(const std::string& file) const {
    std::ifstream in(path(file), std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

};

/// A square lattice of m x m fish at spacing a, all heading along theta.
inline shoal::HostState lattice(int m, double a, double theta, double time, std::int64_t step) {
  shoal::HostState s;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) {
      s.x.push_back(a * i);
      s.y.push_back(a * j);
      s.theta.push_back(theta);
    }
  s.time = time;
  s.step = step;
  return s;
}

/// A trajectory without flow (I_f = 0, so v = p exactly) whose frames are given.
inline void write_trajectory(const std::string& file, const std::vector<shoal::HostState>& frames,
                             double T) {
  shoal::RunInfo info;
  info.N = std::int64_t(frames[0].size());
  info.params.I_f = 0.0;
  info.params.dt = 0.1;
  info.save_every = 1;
  info.T = T;
  shoal::create_trajectory(file, info, frames[0], 0.0, true);
  for (std::size_t f = 1; f < frames.size(); ++f) shoal::append_frame(file, frames[f], 0.0);
}


}  // namespace shoal::test
