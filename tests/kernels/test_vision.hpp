// The vision kernel against a brute-force evaluation over the same neighbour lists, written
// with the viewing angle (atan2) as the paper writes it.
#include <cmath>

#include "kernels/vision.hpp"
#include "test_backend.hpp"

namespace shoal::test {
namespace {

std::vector<double> kernel_vision(const RandomSchool& s, const HostGraph& graph, double I_a,
                                  double gamma) {
  std::vector<double> c, sn;
  for (double t : s.theta) {
    c.push_back(std::cos(t));
    sn.push_back(std::sin(t));
  }
  DeviceView rate("rate", s.x.size());
  vision<Space, Memory>(Space(), I_a, gamma,
                        HeadingViews<Memory>{device_copy(s.x), device_copy(s.y), device_copy(c),
                                             device_copy(sn)},
                        device_graph(graph), rate);
  return host_copy(rate);
}

std::vector<double> brute_force_vision(const RandomSchool& s, const HostGraph& graph, double I_a,
                                       double gamma) {
  std::vector<double> rate;
  for (std::size_t i = 0; i + 1 < graph.offsets.size(); ++i) {
    double weights = 0, sum = 0;
    for (int k = graph.offsets[i]; k < graph.offsets[i + 1]; ++k) {
      const int j = graph.indices[k];
      const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
      const double r = std::hypot(dx, dy);
      const double viewing = std::atan2(dy, dx) - s.theta[i];
      const double w = 1 + gamma * std::cos(viewing);
      weights += w;
      sum += w * (r * std::sin(viewing) + I_a * std::sin(s.theta[j] - s.theta[i]));
    }
    rate.push_back(weights != 0 ? sum / weights : 0.0);
  }
  return rate;
}

TEST(SHOAL_TEST_SUITE, vision_matches_brute_force_on_random_schools) {
  for (const int n : {3, 40, 3000}) {
    for (const double gamma : {1.0, 0.3, 0.0}) {
      const RandomSchool s = random_school(n, 100 + n);
      const HostGraph graph = delaunay_graph(s);
      const auto k = kernel_vision(s, graph, 9.0, gamma);
      const auto b = brute_force_vision(s, graph, 9.0, gamma);
      EXPECT_LT(rel_inf_err(k, b), 1e-13) << "N = " << n << ", gamma = " << gamma;
    }
  }
}

TEST(SHOAL_TEST_SUITE, vision_is_zero_without_weight) {
  // Swimmer 1 is exactly behind swimmer 0 (w = 1 + cos(pi) = 0); a lone swimmer has no one.
  RandomSchool pair{{0.0, -1.0}, {0.0, 0.0}, {0.0, 1.0}};
  const HostGraph graph{{0, 1, 2}, {1, 0}};
  const auto rate = kernel_vision(pair, graph, 9.0, 1.0);
  EXPECT_EQ(rate[0], 0.0);
  // Swimmer 1 (heading 1) sees swimmer 0 one unit away along x: w = 1 + cos 1,
  // attraction d.p_perp = -sin 1, alignment sin(0 - 1): V = -sin 1 - 9 sin 1.
  EXPECT_NEAR(rate[1], -10.0 * std::sin(1.0), 1e-14);

  RandomSchool lone{{2.0}, {3.0}, {0.5}};
  EXPECT_EQ(kernel_vision(lone, HostGraph{{0, 0}, {}}, 9.0, 1.0)[0], 0.0);
}

TEST(SHOAL_TEST_SUITE, vision_is_invariant_under_rotation_and_translation) {
  const RandomSchool s = random_school(500, 8);
  const double alpha = -1.1;
  RandomSchool moved = s;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    moved.x[i] = std::cos(alpha) * s.x[i] - std::sin(alpha) * s.y[i] - 40.0;
    moved.y[i] = std::sin(alpha) * s.x[i] + std::cos(alpha) * s.y[i] + 7.0;
    moved.theta[i] = s.theta[i] + alpha;
  }
  const HostGraph graph = delaunay_graph(s);
  const HostGraph moved_graph = delaunay_graph(moved);
  EXPECT_EQ(graph.indices, moved_graph.indices);
  EXPECT_LT(rel_inf_err(kernel_vision(moved, moved_graph, 9.0, 1.0),
                        kernel_vision(s, graph, 9.0, 1.0)),
            1e-12);
}

}  // namespace
}  // namespace shoal::test
