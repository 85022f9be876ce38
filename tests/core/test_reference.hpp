// The reference vectors of an independent implementation (tests/data, see its README): every
// term of the right-hand side for three static schools, and whole trajectories.
#include <cmath>
#include <string>

#include "kernels/update.hpp"
#include "kernels/vision.hpp"
#include "shoal/core/simulation.hpp"
#include "test_backend.hpp"

namespace shoal::test {
namespace {

constexpr double pi = 3.141592653589793238462643383279502884;

std::vector<double> column(const nlohmann::json& rows, int k) {
  std::vector<double> out;
  for (const auto& r : rows) out.push_back(r[k].get<double>());
  return out;
}

HostState state_from(const nlohmann::json& j) {
  HostState s;
  s.x = j["x"].get<std::vector<double>>();
  s.y = j["y"].get<std::vector<double>>();
  s.theta = j["theta"].get<std::vector<double>>();
  return s;
}

ModelParameters parameters_from(const nlohmann::json& params) {
  ModelParameters p;
  p.I_a = params["Ia"];
  p.I_n = params["In"];
  p.I_f = params["If"];
  p.dt = params["dt"];
  p.gamma = 1.0;  // the reference's weights are 1 + cos(theta_ij)
  return p;
}

/// The weighted averages <r sin theta_ij>, <sin phi_ij> and the weight sums, per swimmer.
struct VisionAverages {
  std::vector<double> weight, attraction, alignment;
};

VisionAverages vision_averages(const Simulation<Space>& sim, const HostState& s) {
  const std::size_t n = s.size();
  Kokkos::View<double* [3], Memory> out("averages", n);
  const HeadingViews<Memory> school{device_copy(s.x), device_copy(s.y), sim.cos_theta(),
                                    sim.sin_theta()};
  const NeighbourGraph<Memory> graph = sim.neighbours();
  const double gamma = sim.parameters().gamma;
  Kokkos::parallel_for(
      "test::vision_averages", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int i) {
        const VisionSums sums = vision_sums(i, gamma, school, graph);
        out(i, 0) = sums.weight;
        out(i, 1) = sums.attraction / sums.weight;
        out(i, 2) = sums.alignment / sums.weight;
      });
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  VisionAverages a;
  for (std::size_t i = 0; i < n; ++i) {
    a.weight.push_back(h(i, 0));
    a.attraction.push_back(h(i, 1));
    a.alignment.push_back(h(i, 2));
  }
  return a;
}

void check_static_case(const std::string& file) {
  SCOPED_TRACE(file);
  const auto ref = load_reference(file);
  const HostState s = state_from(ref);
  Simulation<Space> sim(Space(), parameters_from(ref["params"]), 1, s);
  sim.compute_rates();
  const std::size_t n = s.size();

  // Neighbours: exactly the same sorted lists.
  auto offsets = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.neighbours().offsets);
  auto indices = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.neighbours().indices);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<int> row(indices.data() + offsets(i), indices.data() + offsets(i + 1));
    EXPECT_EQ(row, ref["neighbours"][i].get<std::vector<int>>()) << "swimmer " << i;
  }

  const auto u = host_copy(sim.flow().u), v = host_copy(sim.flow().v);
  const auto dwr = host_copy(sim.flow().dw_re), dwi = host_copy(sim.flow().dw_im);
  const auto c = host_copy(sim.cos_theta()), sn = host_copy(sim.sin_theta());
  const auto rate = host_copy(sim.vision_rate());
  std::vector<double> gxx, gxy, gyy, omega, dxdt, dydt, dthdt;
  for (std::size_t i = 0; i < n; ++i) {
    gxx.push_back(dwr[i]);
    gxy.push_back(-dwi[i]);
    gyy.push_back(-dwr[i]);
    omega.push_back(flow_rotation(dwr[i], dwi[i], c[i], sn[i]));
    dxdt.push_back(c[i] + u[i]);
    dydt.push_back(sn[i] + v[i]);
    dthdt.push_back(rate[i] + omega.back());
  }
  // 1e-12 relative in the inf-norm of each quantity (the reference agrees with its second
  // formulation to ~1e-15).
  const double tol = 1e-12;
  if (ref["params"]["If"].get<double>() == 0.0) {
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(u[i], 0.0);
      EXPECT_EQ(v[i], 0.0);
      EXPECT_EQ(omega[i], 0.0);
    }
  } else {
    EXPECT_LT(rel_inf_err(u, column(ref["U"], 0)), tol);
    EXPECT_LT(rel_inf_err(v, column(ref["U"], 1)), tol);
    EXPECT_LT(rel_inf_err(gxx, column(ref["G"], 0)), tol);
    EXPECT_LT(rel_inf_err(gxy, column(ref["G"], 1)), tol);
    EXPECT_LT(rel_inf_err(gxy, column(ref["G"], 2)), tol);
    EXPECT_LT(rel_inf_err(gyy, column(ref["G"], 3)), tol);
    EXPECT_LT(rel_inf_err(omega, ref["Omega"].get<std::vector<double>>()), tol);
  }
  const VisionAverages a = vision_averages(sim, s);
  EXPECT_LT(rel_inf_err(a.weight, ref["vision_weight_sum"].get<std::vector<double>>()), tol);
  EXPECT_LT(rel_inf_err(a.attraction, ref["vision_attraction"].get<std::vector<double>>()), tol);
  EXPECT_LT(rel_inf_err(a.alignment, ref["vision_alignment"].get<std::vector<double>>()), tol);
  EXPECT_LT(rel_inf_err(dxdt, column(ref["rhs_dxdt"], 0)), tol);
  EXPECT_LT(rel_inf_err(dydt, column(ref["rhs_dxdt"], 1)), tol);
  EXPECT_LT(rel_inf_err(dthdt, ref["rhs_dthetadt"].get<std::vector<double>>()), tol);
  EXPECT_NEAR(sim.polarization(), ref["polarization"].get<double>(), 1e-14);
}

TEST(SHOAL_TEST_SUITE, reference_static_schools) {
  check_static_case("static_N64_If0.01.json");
  check_static_case("static_N64_If0.json");
  check_static_case("static_N64_If0.5.json");
}

/// Largest difference of positions and of angles (modulo 2 pi) between two states.
double state_distance(const HostState& a, const HostState& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d = std::max({d, std::abs(a.x[i] - b.x[i]), std::abs(a.y[i] - b.y[i]),
                  std::abs(std::remainder(a.theta[i] - b.theta[i], 2 * pi))});
  }
  return d;
}

void check_trajectory(const std::string& file) {
  SCOPED_TRACE(file);
  const auto ref = load_reference(file);
  const ModelParameters params = parameters_from(ref["params"]);
  HostState initial = state_from(ref["initial"]);
  for (double& t : initial.theta) t = wrap_angle(t);
  Simulation<Space> sim(Space(), params, 1, initial);
  // The tolerance is the file's floor: how far a 1e-12 change of the initial positions moves
  // the final state (chaos amplifies round-off as much).
  const double tol = ref["internal_checks"]["final_dev_after_1e-12_initial_perturbation"];
  const bool given_noise = ref.contains("noise_xi");
  const auto& snapshots = ref["snapshots"];
  const auto polarization = ref["polarization_per_step"].get<std::vector<double>>();
  std::size_t next_snapshot = 0;
  const int steps = ref["params"]["nsteps"];
  for (int step = 0; step <= steps; ++step) {
    EXPECT_NEAR(sim.polarization(), polarization[step], tol) << "step " << step;
    if (next_snapshot < snapshots.size() && snapshots[next_snapshot]["step"] == step) {
      EXPECT_LT(state_distance(sim.state(), state_from(snapshots[next_snapshot])), tol)
          << "step " << step;
      ++next_snapshot;
    }
    if (step == steps) break;
    if (given_noise) {
      sim.step_with_noise(device_copy(ref["noise_xi"][step].get<std::vector<double>>()));
    } else {
      sim.step();  // I_n = 0: the draws are multiplied by zero
    }
  }
  EXPECT_EQ(next_snapshot, snapshots.size());
  EXPECT_LT(state_distance(sim.state(), state_from(ref["final"])), tol);
}

TEST(SHOAL_TEST_SUITE, reference_trajectory_with_flow) {
  check_trajectory("traj_N50_In0_If0.01_200steps.json");
}
TEST(SHOAL_TEST_SUITE, reference_trajectory_without_flow) {
  check_trajectory("traj_N50_In0_If0_200steps.json");
}
TEST(SHOAL_TEST_SUITE, reference_trajectory_with_given_noise) {
  check_trajectory("traj_N20_In0.5_If0.01_50steps_givennoise.json");
}

}  // namespace
}  // namespace shoal::test
