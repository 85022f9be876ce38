#pragma once
// What the command-line tests of `shoal run` share: the fixture and hand-made inputs.
#include <hdf5.h>

#include <cmath>
#include <string>
#include <vector>

#include "cli_fixture.hpp"

namespace shoal::test {

class Cli : public CliFixture {};

inline void write_minimal_init(const std::string& file, const std::vector<double>& x,
                        const std::vector<double>& y, const std::vector<double>& theta) {
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t g = H5Gcreate2(f, "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t dims[2] = {1, x.size()};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const std::pair<const char*, const std::vector<double>*> columns[] = {
      {"x", &x}, {"y", &y}, {"theta", &theta}};
  for (const auto& [name, values] : columns) {
    const hid_t d = H5Dcreate2(g, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT,
                               H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values->data());
    H5Dclose(d);
  }
  H5Sclose(space);
  H5Gclose(g);
  H5Fclose(f);
}

inline std::vector<double> ring(int n, double radius) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(radius * std::cos(2 * M_PI * i / n));
  return v;
}
inline std::vector<double> ring_y(int n, double radius) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(radius * std::sin(2 * M_PI * i / n));
  return v;
}
}  // namespace shoal::test
