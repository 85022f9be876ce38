// What DelaunayNeighbours keeps between calls (its Impl): the triangulation, the repair's lists and
// per-thread scratch, the last rows. Private to src/neighbours and shared by its three files, one
// job each: delaunay.cpp the calls (the checks, a rebuild or a repair, then the rows), repair.cpp
// the repair (moving the vertices, the search, the flips, the held swimmers), rows.cpp the rows
// (the neighbour graph's CSR, read off the triangulation or edited by a repair's flips).
//
// The members that only one file calls are declared inline and defined in that file, as they were
// inline in the class before the split: the search's and the flips' small tests inline there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <omp.h>

#include "shoal/neighbours/delaunay.hpp"
#include "thread_shares.hpp"

namespace shoal {

namespace delaunay_detail {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
// A face's place in the repair's list of faces (DelaunayNeighbours::Impl::faces), -1 until it
// has one.
struct ListPlace {
  int index = -1;
};
using FaceBase = CGAL::Triangulation_face_base_with_info_2<ListPlace, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Triangulation = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
using Point = Kernel::Point_2;
using FaceHandle = Triangulation::Face_handle;
using VertexHandle = Triangulation::Vertex_handle;
using Edge = Triangulation::Edge;

}  // namespace delaunay_detail

struct DelaunayNeighbours::Impl {
  using Triangulation = delaunay_detail::Triangulation;
  using Point = delaunay_detail::Point;
  using FaceHandle = delaunay_detail::FaceHandle;
  using VertexHandle = delaunay_detail::VertexHandle;
  using Edge = delaunay_detail::Edge;
  using HostPositions = Kokkos::View<const double*, Kokkos::HostSpace>;

  DelaunayMethod method = DelaunayMethod::repair;
  // Repairs give way to a rebuild after rebuild_every in a row (DelaunayNeighbours).
  std::int64_t rebuild_every = 500;
  std::int64_t repairs_in_a_row = 0;
  // The repair's threads: the constructing thread's count, also where a worker thread calls build
  // (a new thread starts from OpenMP's default count, not from what the program set).
  int max_threads = omp_get_max_threads();
  DelaunayCounters counters;
  Triangulation dt;
  // For a repair: the triangulation holds the last call's swimmers in dimension 2, vertex_of[i]
  // is swimmer i's vertex and faces lists every face, finite and infinite, once (listed_at; flips
  // reuse faces, and the faces that the held swimmers' moves make are appended).
  bool reusable = false;
  std::vector<VertexHandle> vertex_of;
  std::vector<FaceHandle> faces;
  std::vector<Point> previous;                  // the last call's positions
  std::vector<VertexHandle> held;               // swimmers moved one at a time
  std::vector<char> held_mark;
  std::vector<Edge> stack;
  std::vector<VertexHandle> hull;
  // The flips in parallel: each thread owns some swimmers and flips the edges whose
  // quadrilateral's four corners it owns. Such a flip reads and writes only faces with two or
  // three corners of its owner (its two, and the four around), which no other thread touches; the
  // edges whose corners have two owners, or lie on the hull, are left to the serial flips after.
  // A rebuild deals the swimmers out in equal shares of its vertices in memory order, which is
  // the school's Hilbert order then: each share a compact part of the school, whose faces lie
  // mostly in the same share of the faces' list (the search's).
  std::vector<int> owner;  // per swimmer: the thread that owns it
  // The last Delaunay-edge CSR (valid while rows_valid), so that a repair only edits it: each
  // flip takes one edge out and puts one in (`edits`, per swimmer); the rows of the swimmers
  // around one moved on its own are read off the triangulation (`reread`).
  struct RowEdit {
    int swimmer, neighbour, delta;
    bool operator<(const RowEdit& o) const {
      return swimmer != o.swimmer ? swimmer < o.swimmer : neighbour < o.neighbour;
    }
  };
  bool rows_valid = false;
  std::vector<int> row_offsets, row_indices, new_offsets, new_indices;
  std::vector<RowEdit> edits;  // the serial flips' edits
  std::vector<std::size_t> chunk_base;
  // Per thread, each on cache lines of its own: the threads push onto these all the time, and
  // vector headers side by side in one line would make each push a miss for the other threads.
  struct alignas(64) EdgeBucket {
    std::vector<Edge> edges;
  };
  struct alignas(64) ThreadScratch {
    // The edges that need a flip, by the thread that owns their face (the last: no thread, or
    // one thread in all), bucketed as the search finds them.
    std::vector<EdgeBucket> found;
    std::vector<FaceHandle> turned;    // the faces turned over
    std::vector<Edge> to_flip;         // its stack of flips among its own swimmers
    std::vector<Edge> later;           // what it left to the serial flips
    std::vector<RowEdit> edits;        // its flips' edits
    std::vector<RowEdit> share_edits;  // every edit of its share of the swimmers, sorted
    std::vector<int> rows;             // the rows of its share of the swimmers
    std::int64_t flips = 0;            // its flips among its own swimmers
    double busy = 0;                   // its time at work in the last parallel region
  };
  std::vector<ThreadScratch> scratch;
  delaunay_detail::ChunkShares search_shares;
  std::vector<char> reread_mark;
  std::vector<int> reread, reread_offsets, reread_rows;
  // Kept between calls; clear() keeps their capacity.
  std::vector<std::pair<Point, int>> pairs;  // a rebuild's points and swimmers, in Hilbert order
  std::vector<std::pair<int, int>> edges;  // swimmer indices of each finite edge
  std::vector<int> cursor;                 // per swimmer: next free slot of its row
  std::vector<char> has_vertex;

  int threads_for(int n) const { return delaunay_detail::threads_for(n, max_threads); }

  // body(t) on each thread t, timed (DelaunayCounters::parallel_seconds, busy_thread_seconds).
  // A worksharing loop in body takes `nowait`, so that a thread's time stops when its share
  // ends, before it waits for the others at the region's end.
  template <class Body>
  void in_parallel(int threads, Body&& body) {
    if (static_cast<int>(scratch.size()) < threads) scratch.resize(threads);
    const double start = omp_get_wtime();
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      const double begun = omp_get_wtime();
      body(t);
      scratch[t].busy = omp_get_wtime() - begun;
    }
    counters.parallel_seconds += omp_get_wtime() - start;
    for (int t = 0; t < threads; ++t) counters.busy_thread_seconds += scratch[t].busy;
  }

  // delaunay.cpp: a fresh triangulation of (x, y), ready for the next repair.
  void rebuild(HostPositions x, HostPositions y, int n);
  // Called when CGAL merged equal points: names one merged swimmer and the one it sits on.
  [[noreturn]] void throw_coincident(HostPositions x, HostPositions y, int n);

  // repair.cpp: the last call's triangulation moved to (x, y) and flipped back to Delaunay; false
  // where the caller must rebuild.
  bool repair(HostPositions x, HostPositions y, int n);
  void list_faces();  // after a rebuild: every face
  inline void list_new_faces();
  inline bool listed_at(std::size_t k) const;
  inline int owner_of(FaceHandle f) const;
  inline void flip(FaceHandle f, int i, std::vector<Edge>& onto, std::vector<RowEdit>& row_edits);
  inline bool flippable(FaceHandle f, int i) const;
  inline bool seen_from_here(FaceHandle f, int i) const;
  inline bool positive(FaceHandle f) const;
  inline bool hull_winds_once();
  inline void reread_around(VertexHandle v);
  inline void edit_rows(std::vector<RowEdit>& row_edits, VertexHandle a, VertexHandle b,
                        int delta) const;

  // rows.cpp: the graph's rows.
  void read_rows(int n, NeighbourGraph<Kokkos::HostSpace>& graph, NeighbourEdges which);
  void update_rows(int n, NeighbourGraph<Kokkos::HostSpace>& graph);
  void relabel_rows(const std::vector<int>& slot_of);
};

}  // namespace shoal
