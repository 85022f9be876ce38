#include "test_helpers.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <stdexcept>

namespace shoal::test {

std::string data_file(const std::string& name) {
  // The GPU bundle carries the data beside the binaries and says where in SHOAL_TEST_DATA.
  const char* moved = std::getenv("SHOAL_TEST_DATA");
  return std::string(moved ? moved : SHOAL_TEST_DATA) + "/" + name;
}

nlohmann::json load_reference(const std::string& name) {
  const std::string path = data_file(name);
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open reference file " + path);
  return nlohmann::json::parse(in);
}


std::string source_file(const std::string& path) {
  return std::string(SHOAL_TEST_DATA) + "/../../" + path;  // tests/data is two folders down
}

namespace {
constexpr double kPi = 3.141592653589793238462643383279502884;
}

RandomSchool random_school(int n, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double radius = std::sqrt(n / kPi);
  RandomSchool s;
  for (int i = 0; i < n; ++i) {
    const double r = radius * std::sqrt(unit(gen)), phi = 2 * kPi * unit(gen);
    s.x.push_back(r * std::cos(phi));
    s.y.push_back(r * std::sin(phi));
    s.theta.push_back(kPi * (2 * unit(gen) - 1));
  }
  return s;
}

SyntheticTurn turning_disc(int n, double c, unsigned seed) {
  const double radius = std::sqrt(n / kPi), width = 0.4;
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x0 = {0.0}, y0 = {0.0};
  while (int(x0.size()) < n) {
    const double r = radius * std::sqrt(u(gen)), a = 2 * kPi * u(gen);
    x0.push_back(r * std::cos(a));
    y0.push_back(r * std::sin(a));
  }
  SyntheticTurn s;
  s.n = n;
  const double dt = 0.1, t0 = -3.0;
  const int m = int((radius / c + 6.0) / dt);
  for (int k = 0; k < m; ++k) s.t.push_back(t0 + k * dt);
  const auto heading = [&](double t) { return 0.25 * kPi * (1 + std::tanh(t / width)); };
  s.x.resize(std::size_t(n) * m);
  s.y.resize(std::size_t(n) * m);
  for (int i = 0; i < n; ++i) {
    const double delay = std::hypot(x0[i], y0[i]) / c;
    double x = x0[i], y = y0[i];
    const int sub = 50;  // midpoint rule between frames
    for (int k = 0; k < m; ++k) {
      s.x[std::size_t(i) * m + k] = x;
      s.y[std::size_t(i) * m + k] = y;
      for (int q = 0; q < sub; ++q) {
        const double t = s.t[k] + (q + 0.5) * dt / sub - delay;
        x += std::cos(heading(t)) * dt / sub;
        y += std::sin(heading(t)) * dt / sub;
      }
    }
  }
  return s;
}

}  // namespace shoal::test
