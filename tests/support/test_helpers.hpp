#pragma once
// Shared by the tests: reading the reference JSON files, comparisons with stated tolerances.
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

namespace shoal::test {

/// The path of tests/data/NAME (or of the GPU bundle's copy).
std::string data_file(const std::string& name);
nlohmann::json load_reference(const std::string& name);

/// A file of the project's sources, by its path from the project's root ("README.md"). The GPU
/// bundle carries no sources: there the tests that need them do not ask.
std::string source_file(const std::string& path);

/// |a - b| / max(|b|, floor): relative error, absolute near zero.
inline double rel_err(double a, double b, double floor = 1e-300) {
  return std::abs(a - b) / std::max(std::abs(b), floor);
}

}  // namespace shoal::test

#include <algorithm>
#include <vector>

namespace shoal::test {

/// max_i |a_i - b_i| / max_i |b_i|: the relative error in the inf-norm.
inline double rel_inf_err(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(b[i]));
  }
  return scale > 0 ? diff / scale : diff;
}

/// Random positions uniform in the disk of density 1 and uniform headings (std::mt19937_64).
struct RandomSchool {
  std::vector<double> x, y, theta;
};
RandomSchool random_school(int n, unsigned seed);

/// A disc of n fish at density 1 with one at the centre; every fish follows the same smooth
/// 90-degree turn Theta(t - r_i / c) at unit speed, so the turn spreads from the centre at c.
/// Frames every 0.1 from t = -3 until 3 after the front reaches the edge.
struct SyntheticTurn {
  std::vector<double> x, y, t;  // x, y: n x m row-major (fish i's frame k at i m + k)
  int n = 0;
  double density = 1.0;
};
SyntheticTurn turning_disc(int n, double c, unsigned seed);

}  // namespace shoal::test
