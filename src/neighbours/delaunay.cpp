// DelaunayNeighbours' calls: the checks of the positions, the choice between a repair (repair.cpp)
// and a fresh triangulation (here), then the rows (rows.cpp); the relabelling when the swimmers
// are renumbered, and the settings.
#include "shoal/neighbours/delaunay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CGAL/Spatial_sort_traits_adapter_2.h>
#include <CGAL/hilbert_sort.h>
#include <CGAL/property_map.h>
#include <omp.h>

#include "delaunay_impl.hpp"

namespace shoal {

CoincidentSwimmers::CoincidentSwimmers(int first_, int second_)
    : std::runtime_error("swimmers " + std::to_string(first_) + " and " + std::to_string(second_) +
                         " are at the same position"),
      first(first_),
      second(second_) {}


namespace {

// Adds the wall time of its scope to `to`.
struct AddSeconds {
  double& to;
  double start = omp_get_wtime();
  ~AddSeconds() { to += omp_get_wtime() - start; }
};

}  // namespace

// Called when CGAL merged equal points: names one merged swimmer and the one it sits on.
void DelaunayNeighbours::Impl::throw_coincident(HostPositions x, HostPositions y, int n) {
  has_vertex.assign(n, 0);
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v)
    has_vertex[v->info()] = 1;
  for (int i = 0; i < n; ++i) {
    if (has_vertex[i]) continue;
    // A linear scan (error path only) rather than locate(), which has no face in dimension 0.
    for (int j = 0; j < n; ++j)
      if (j != i && x(j) == x(i) && y(j) == y(i))
        throw CoincidentSwimmers(std::min(i, j), std::max(i, j));
  }
  throw CoincidentSwimmers(-1, -1);  // unreachable: fewer vertices means a swimmer is missing
}

void DelaunayNeighbours::Impl::rebuild(HostPositions x, HostPositions y, int n) {
  const AddSeconds timer{counters.rebuild_seconds};
  reusable = false;
  rows_valid = false;
  ++counters.rebuilds;
  pairs.clear();
  for (int i = 0; i < n; ++i) pairs.emplace_back(Point(x(i), y(i)), i);
  dt.clear();
  // In Hilbert order, each point located from the last one's face. The vertices and faces then
  // lie in memory in that order, which the repairs walk. CGAL's range insertion shuffles and
  // inserts in rounds (a biased randomized order) and leaves a quarter of them in coarser
  // rounds: at 10^6 its repairs took 5-11 % longer, and the rebuild 9 %.
  using ByPoint = CGAL::Spatial_sort_traits_adapter_2<
      delaunay_detail::Kernel, CGAL::First_of_pair_property_map<std::pair<Point, int>>>;
  CGAL::hilbert_sort(pairs.begin(), pairs.end(), ByPoint());
  FaceHandle hint;
  for (const auto& [p, i] : pairs) {
    const auto before = dt.number_of_vertices();
    const VertexHandle v = dt.insert(p, hint);
    if (dt.number_of_vertices() > before) v->info() = i;  // else i sits on v's swimmer
    hint = v->face();
  }
  if (static_cast<int>(dt.number_of_vertices()) < n) throw_coincident(x, y, n);
  if (method != DelaunayMethod::repair || dt.dimension() < 2) return;  // nothing to repair
  vertex_of.resize(n);
  owner.resize(n);
  const int threads = threads_for(n);
  std::int64_t k = 0;
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v, ++k) {
    vertex_of[v->info()] = v;
    owner[v->info()] = int(k * threads / n);
  }
  list_faces();
  reusable = true;
}

DelaunayNeighbours::DelaunayNeighbours(DelaunayMethod method) : impl_(std::make_unique<Impl>()) {
  impl_->method = method;
}
DelaunayNeighbours::~DelaunayNeighbours() = default;
DelaunayNeighbours::DelaunayNeighbours(DelaunayNeighbours&&) noexcept = default;
DelaunayNeighbours& DelaunayNeighbours::operator=(DelaunayNeighbours&&) noexcept = default;

void DelaunayNeighbours::relabel(const std::vector<int>& slot_of) {
  Impl& m = *impl_;
  if (!m.reusable) return;  // the next call rebuilds anyway
  if (slot_of.size() != m.vertex_of.size())
    throw std::invalid_argument("DelaunayNeighbours::relabel: the swimmer count differs");
  const int n = static_cast<int>(slot_of.size());
  std::vector<Impl::VertexHandle> relabelled(m.vertex_of.size());
  std::vector<int> owner(m.owner.size());
#pragma omp parallel for num_threads(m.threads_for(n)) schedule(static)
  for (int i = 0; i < n; ++i) {
    relabelled[slot_of[i]] = m.vertex_of[i];
    m.vertex_of[i]->info() = slot_of[i];
    owner[slot_of[i]] = m.owner[i];
  }
  m.vertex_of.swap(relabelled);
  m.owner.swap(owner);
  if (m.rows_valid) m.relabel_rows(slot_of);
}

DelaunayMethod DelaunayNeighbours::method() const { return impl_->method; }
void DelaunayNeighbours::set_method(DelaunayMethod method) { impl_->method = method; }
std::int64_t DelaunayNeighbours::rebuild_every() const { return impl_->rebuild_every; }
void DelaunayNeighbours::set_rebuild_every(std::int64_t repairs) {
  if (repairs < 0)
    throw std::invalid_argument("DelaunayNeighbours::set_rebuild_every: " +
                                std::to_string(repairs) + " repairs (at least 0)");
  impl_->rebuild_every = repairs;
}
const DelaunayCounters& DelaunayNeighbours::counters() const { return impl_->counters; }

void DelaunayNeighbours::build(Kokkos::View<const double*, Kokkos::HostSpace> x,
                               Kokkos::View<const double*, Kokkos::HostSpace> y,
                               NeighbourGraph<Kokkos::HostSpace>& graph, NeighbourEdges edges) {
  if (x.extent(0) != y.extent(0))
    throw std::invalid_argument("DelaunayNeighbours::build: x and y differ in length");
  const int n = static_cast<int>(x.extent(0));
  Impl& m = *impl_;

  // CGAL's predicates are undefined on NaN or infinity (it may loop or crash): refuse them here.
  int first_bad = n;
  m.in_parallel(m.threads_for(n), [&](int) {
    int mine = n;  // not a reduction clause: clang refuses one on a variable the lambda shares
#pragma omp for nowait
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(x(i)) || !std::isfinite(y(i))) mine = std::min(mine, i);
    if (mine < n) {
#pragma omp critical(shoal_delaunay_first_bad)
      first_bad = std::min(first_bad, mine);
    }
  });
  if (first_bad < n)
    throw std::domain_error("DelaunayNeighbours::build: swimmer " + std::to_string(first_bad) +
                            " has a non-finite position");
  bool repaired = false;
  if (m.method == DelaunayMethod::repair && m.reusable &&
      static_cast<int>(m.vertex_of.size()) == n) {
    if (m.rebuild_every > 0 && m.repairs_in_a_row >= m.rebuild_every) {
      ++m.counters.reorders;  // the triangulation made again in today's spatial order
    } else {
      repaired = m.repair(x, y, n);
      if (repaired)
        ++m.counters.repairs;
      else
        ++m.counters.fallbacks;
    }
  }
  if (repaired) {
    ++m.repairs_in_a_row;
  } else {
    m.rebuild(x, y, n);
    m.repairs_in_a_row = 0;
  }
  const AddSeconds timer{m.counters.rows_seconds};

  if (repaired && m.rows_valid && edges == NeighbourEdges::delaunay) {
    m.update_rows(n, graph);
    return;
  }
  m.read_rows(n, graph, edges);
}

}  // namespace shoal
