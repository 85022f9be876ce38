#pragma once
// Included by every generated per-backend test file, after SHOAL_TEST_SPACE (the execution space)
// and SHOAL_TEST_SUITE (the GoogleTest suite name, the backend's name) are defined.
#include <string>
#include <vector>

#include <Kokkos_Core.hpp>
#include <gtest/gtest.h>

#include "shoal/neighbours/delaunay.hpp"
#include "test_helpers.hpp"

namespace shoal::test {

using Space = SHOAL_TEST_SPACE;
using Memory = Space::memory_space;
using DeviceView = Kokkos::View<double*, Memory>;

inline DeviceView device_copy(const std::vector<double>& values, const char* label = "test") {
  DeviceView v(std::string(label), values.size());
  auto h = Kokkos::create_mirror_view(v);
  for (std::size_t i = 0; i < values.size(); ++i) h(i) = values[i];
  Kokkos::deep_copy(v, h);
  return v;
}

template <class View>
std::vector<double> host_copy(const View& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  return std::vector<double>(h.data(), h.data() + h.extent(0));
}

/// The Delaunay neighbours of a school, as plain vectors.
struct HostGraph {
  std::vector<int> offsets, indices;
};

inline HostGraph delaunay_graph(const RandomSchool& s) {
  Kokkos::View<double*, Kokkos::HostSpace> x("x", s.x.size()), y("y", s.y.size());
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    x(i) = s.x[i];
    y(i) = s.y[i];
  }
  NeighbourGraph<Kokkos::HostSpace> g;
  DelaunayNeighbours().build(x, y, g);
  HostGraph h;
  h.offsets.assign(g.offsets.data(), g.offsets.data() + g.offsets.extent(0));
  h.indices.assign(g.indices.data(), g.indices.data() + h.offsets.back());
  return h;
}

inline NeighbourGraph<Memory> device_graph(const HostGraph& h) {
  NeighbourGraph<Memory> g{Kokkos::View<int*, Memory>("offsets", h.offsets.size()),
                           Kokkos::View<int*, Memory>("indices", h.indices.size())};
  auto o = Kokkos::create_mirror_view(g.offsets);
  auto k = Kokkos::create_mirror_view(g.indices);
  for (std::size_t i = 0; i < h.offsets.size(); ++i) o(i) = h.offsets[i];
  for (std::size_t i = 0; i < h.indices.size(); ++i) k(i) = h.indices[i];
  Kokkos::deep_copy(g.offsets, o);
  Kokkos::deep_copy(g.indices, k);
  return g;
}

}  // namespace shoal::test
