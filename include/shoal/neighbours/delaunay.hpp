#pragma once
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Kokkos_Core.hpp>

#include "kernels/neighbour_graph.hpp"

namespace shoal {

/// Thrown when two swimmers sit at exactly the same position (the flow is singular there).
struct CoincidentSwimmers : std::runtime_error {
  CoincidentSwimmers(int first, int second);
  int first, second;
};

/// Which edges of the triangulation make the neighbour graph. Where four or more swimmers lie on
/// one circle (a lattice) the Delaunay triangulation picks some diagonals arbitrarily; their
/// Voronoi cells touch in a single point. `delaunay` keeps every edge (the simulation: such ties
/// have probability zero there), `voronoi` keeps only pairs whose cells share an edge of positive
/// length (the analyses' VND, exact on lattices).
enum class NeighbourEdges { delaunay, voronoi };

/// How a call after the first finds the triangulation. `rebuild` triangulates the positions afresh.
/// `repair` moves the last call's vertices to the new positions and restores the Delaunay
/// property by edge flips (Lawson, exact predicates); the corners of a triangle that turned over
/// are held back, then removed and reinserted one at a time. It falls back to a rebuild where
/// those or the flips would cost more than a rebuild, or the hull folded. Without four cocircular
/// swimmers the Delaunay triangulation is unique, so both give the same graph. With them, the
/// flips break the ties by CGAL's own symbolic perturbation, as its insertion does (a cocircular
/// lattice repairs to its rebuild); only a removal could still choose other diagonals there.
enum class DelaunayMethod { repair, rebuild };

/// \brief What the calls so far did: `rebuilds` counts every fresh triangulation (the first call, a
/// change of N, a degenerate school, `rebuild`, the fallbacks, which `fallbacks` also counts, and
/// those after rebuild_every() repairs in a row, which `reorders` also counts), `repairs` the calls
/// that a repair completed, `flips` the edges it flipped and `moves` the swimmers it removed and
/// reinserted (the corners of triangles that turned over); `parallel_flips` counts the flips that
/// the threads made at once, each among the swimmers it owns, a compact part of the school (the
/// rest, between two threads' swimmers or on the hull, are made by one thread after). The seconds
/// split the calls' wall time into their phases, for the benchmarks: `rebuild_seconds` the fresh
/// triangulations; of the repairs, `search_seconds` moving the vertices and finding the edges to
/// flip, `flip_seconds` the flips (with the held swimmers' stepping back), `move_seconds` the held
/// swimmers' removals and insertions; `rows_seconds` the graph's rows, from either.
struct DelaunayCounters {
  std::int64_t rebuilds = 0, repairs = 0, fallbacks = 0, reorders = 0, flips = 0, moves = 0,
               parallel_flips = 0;
  double rebuild_seconds = 0, search_seconds = 0, flip_seconds = 0, move_seconds = 0,
         rows_seconds = 0;
  // Where build's time goes on several threads: the wall time of its parallel regions, and the
  // threads' time at work in them, summed over the threads. The rest of build's time is one
  // thread's (serial); threads × parallel − busy is the threads' wait (at a region's start and
  // end). So a step's Delaunay on p threads would take about serial + busy / p (Amdahl).
  double parallel_seconds = 0, busy_thread_seconds = 0;
};

/// \brief The Voronoi neighbours of a school: CGAL's 2D Delaunay triangulation of all positions
/// (exact predicates, range insertion with the swimmer index as vertex info), turned into CSR.
/// Fewer than three swimmers or a collinear school give the chain of sorted points.
/// The triangulation and buffers are kept between calls so that a step allocates nothing, and,
/// with DelaunayMethod::repair, so that a step's small moves cost flips rather than a rebuild.
class DelaunayNeighbours {
 public:
  explicit DelaunayNeighbours(DelaunayMethod method = DelaunayMethod::repair);
  ~DelaunayNeighbours();
  DelaunayNeighbours(DelaunayNeighbours&&) noexcept;
  DelaunayNeighbours& operator=(DelaunayNeighbours&&) noexcept;

  /// Fills graph (resized as needed; rows sorted ascending, symmetric) from x, y.
  /// Throws CoincidentSwimmers if two positions are equal, std::domain_error if one is NaN or
  /// infinite (CGAL's predicates are undefined there).
  void build(Kokkos::View<const double*, Kokkos::HostSpace> x,
             Kokkos::View<const double*, Kokkos::HostSpace> y,
             NeighbourGraph<Kokkos::HostSpace>& graph,
             NeighbourEdges edges = NeighbourEdges::delaunay);

  /// The swimmers were renumbered: the one that was i is now slot_of[i]. The triangulation is
  /// relabelled (not rebuilt), so the next repair goes on from it; its graph is read afresh.
  void relabel(const std::vector<int>& slot_of);

  DelaunayMethod method() const;
  void set_method(DelaunayMethod method);

  /// A repair leaves the vertices and faces where the last rebuild put them in memory, in the
  /// spatial order of the school at that time. As the swimmers drift among each other, faces that
  /// are neighbours in the school end up far apart in memory, and the repairs slow (at 10^5 fish
  /// of the default model, by a third in 6,000 steps). So the call after this many repairs in a
  /// row rebuilds instead (the same graph: the run is unchanged); 0: never. Default 500: the
  /// rebuild costs about as much as 8 repairs, and a rebuild's memory order pays for it within a
  /// few hundred steps (perf/bench_delaunay.cpp, delaunay_repair_aged).
  std::int64_t rebuild_every() const;
  void set_rebuild_every(std::int64_t repairs);
  const DelaunayCounters& counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal
