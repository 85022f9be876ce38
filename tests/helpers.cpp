#include "test_helpers.hpp"

#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace shoal::test {

nlohmann::json load_reference(const std::string& name) {
  // The GPU bundle carries the data beside the binaries and says where in SHOAL_TEST_DATA.
  const char* moved = std::getenv("SHOAL_TEST_DATA");
  const std::string path = std::string(moved ? moved : SHOAL_TEST_DATA) + "/" + name;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open reference file " + path);
  return nlohmann::json::parse(in);
}

}  // namespace shoal::test

#include <cmath>
#include <random>

namespace shoal::test {

RandomSchool random_school(int n, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double pi = 3.141592653589793;
  const double radius = std::sqrt(n / pi);
  RandomSchool s;
  for (int i = 0; i < n; ++i) {
    const double r = radius * std::sqrt(unit(gen)), phi = 2 * pi * unit(gen);
    s.x.push_back(r * std::cos(phi));
    s.y.push_back(r * std::sin(phi));
    s.theta.push_back(pi * (2 * unit(gen) - 1));
  }
  return s;
}

}  // namespace shoal::test
