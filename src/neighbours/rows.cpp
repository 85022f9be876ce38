// The neighbour graph's rows (CSR, each row sorted by neighbour): read off the triangulation after
// a rebuild (or for the Voronoi edges), edited by a repair's flips and moves, moved and renamed
// when the swimmers are renumbered. A repair's rows are merged on the threads, each over a
// contiguous share of the swimmers.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "delaunay_impl.hpp"

namespace shoal {

namespace {

using delaunay_detail::share_begin;

// Room for `entries` edge entries and a quarter more, so that a school whose edge count wobbles
// or creeps up (as the hull shrinks) does not reallocate every step.
std::size_t with_headroom(std::size_t entries) { return entries + entries / 4 + 16; }

// graph's Views sized for n swimmers and at least `entries` indices.
void size_graph(NeighbourGraph<Kokkos::HostSpace>& graph, int n, std::size_t entries) {
  // Uninitialised: every entry that is read is written first, and an initialising allocation
  // would launch a kernel, which this call must not when it runs beside the flow (Overlap).
  using Ints = Kokkos::View<int*, Kokkos::HostSpace>;
  auto uninitialised = [](const char* label, std::size_t size) {
    return Ints(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string(label)), size);
  };
  if (static_cast<int>(graph.offsets.extent(0)) != n + 1)
    graph.offsets = uninitialised("shoal::neighbours::offsets", n + 1);
  if (graph.indices.extent(0) < entries)
    graph.indices = uninitialised("shoal::neighbours::indices", with_headroom(entries));
}

// A rows buffer sized for `entries`, with the graph's headroom: each reallocation would copy
// every row on one thread (20-50 ms a step at 10^6 in a run's first steps, before the two
// buffers had room to spare).
void size_rows(std::vector<int>& rows, std::size_t entries) {
  if (rows.capacity() < entries) rows.reserve(with_headroom(entries));
  rows.resize(entries);
}

// Rows hold about six entries: insertion sort beats std::sort there. An empty row may be
// [nullptr, nullptr) (no edges at all: a View of size 0), where begin + 1 is undefined.
void sort_row(int* begin, int* end) {
  if (end - begin < 2) return;
  for (int* i = begin + 1; i < end; ++i) {
    const int v = *i;
    int* j = i;
    for (; j > begin && *(j - 1) > v; --j) *j = *(j - 1);
    *j = v;
  }
}

}  // namespace

// The rows of every finite edge, or of the Voronoi edges only (`which`); those of the Delaunay
// edges are kept for the next repair to edit.
void DelaunayNeighbours::Impl::read_rows(int n, NeighbourGraph<Kokkos::HostSpace>& graph,
                                         NeighbourEdges which) {
  // Finite edges in dimension 1 are the segments of the sorted chain, in dimension 2 the
  // triangle sides; an edge (f, k) joins the two vertices of f other than vertex k.
  edges.clear();
  for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
    const auto face = e->first;
    const int k = e->second;
    if (which == NeighbourEdges::voronoi && dt.dimension() == 2) {
      // The dual Voronoi edge has zero length when the vertex across the edge lies on this
      // face's circumcircle (exact predicate). Hull edges have an infinite dual: always kept.
      const auto across = face->neighbor(k);
      if (!dt.is_infinite(face) && !dt.is_infinite(across) &&
          dt.side_of_oriented_circle(face, across->vertex(across->index(face))->point()) ==
              CGAL::ON_ORIENTED_BOUNDARY)
        continue;
    }
    edges.emplace_back(face->vertex(Triangulation::cw(k))->info(),
                       face->vertex(Triangulation::ccw(k))->info());
  }

  size_graph(graph, n, 2 * edges.size());
  int* offsets = graph.offsets.data();
  int* indices = graph.indices.data();

  // Degrees, then their prefix sum, then the rows filled through a cursor per swimmer.
  std::fill(offsets, offsets + n + 1, 0);
  for (const auto& [a, b] : edges) {
    ++offsets[a + 1];
    ++offsets[b + 1];
  }
  for (int i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
  cursor.assign(offsets, offsets + n);
  for (const auto& [a, b] : edges) {
    indices[cursor[a]++] = b;
    indices[cursor[b]++] = a;
  }
  for (int i = 0; i < n; ++i) sort_row(indices + offsets[i], indices + offsets[i + 1]);

  // The Delaunay-edge rows that the next repair starts fro
  rows_valid = reusable && which == NeighbourEdges::delaunay;
  if (rows_valid) {
    row_offsets.assign(offsets, offsets + n + 1);
    size_rows(row_indices, std::size_t(offsets[n]));
    std::copy(indices, indices + offsets[n], row_indices.begin());
  }
}

// The rows, by swimmer and sorted by neighbour, in the new slots: each row moved to its
// swimmer's slot, its neighbours renamed and sorted again, on the threads. (Reading them all off
// the triangulation instead, as after a rebuild, is one thread's work.)
void DelaunayNeighbours::Impl::relabel_rows(const std::vector<int>& slot_of) {
  const int n = static_cast<int>(slot_of.size());
  const int threads = threads_for(n);
  new_offsets.assign(n + 1, 0);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int i = 0; i < n; ++i) new_offsets[slot_of[i] + 1] = row_offsets[i + 1] - row_offsets[i];
  for (int k = 0; k < n; ++k) new_offsets[k + 1] += new_offsets[k];
  size_rows(new_indices, row_indices.size());
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int i = 0; i < n; ++i) {
    int* out = new_indices.data() + new_offsets[slot_of[i]];
    int* end = out;
    for (int e = row_offsets[i]; e < row_offsets[i + 1]; ++e) *end++ = slot_of[row_indices[e]];
    sort_row(out, end);
  }
  row_offsets.swap(new_offsets);
  row_indices.swap(new_indices);
}

// The Delaunay-edge rows after a repair, into graph too: the last call's, edited by the flips,
// with the rows around the swimmers moved on their own read off the triangulation. Each thread
// merges the rows of its share of the swimmers into a buffer of its own, then copies it into
// place.
void DelaunayNeighbours::Impl::update_rows(int n, NeighbourGraph<Kokkos::HostSpace>& graph) {
  const int threads = threads_for(n);
  std::sort(reread.begin(), reread.end());
  const int r = static_cast<int>(reread.size());
  reread_offsets.assign(r + 1, 0);
  reread_rows.clear();
  for (int k = 0; k < r; ++k) {
    const std::size_t begin = reread_rows.size();
    auto w = dt.incident_vertices(vertex_of[reread[k]]), done = w;
    do
      if (!dt.is_infinite(w)) reread_rows.push_back(w->info());
    while (++w != done);
    sort_row(reread_rows.data() + begin, reread_rows.data() + reread_rows.size());
    reread_offsets[k + 1] = static_cast<int>(reread_rows.size());
  }

  chunk_base.assign(threads + 1, 0);
  new_offsets.resize(n + 1);
  auto share = [&](int t) { return int(share_begin(n, t, threads)); };
  in_parallel(threads, [&](int t) {
    const int first = share(t), last = share(t + 1);
    std::vector<int>& out = scratch[t].rows;
    out.clear();
    // The edits of this share's swimmers, from every thread's flips and the serial ones.
    std::vector<RowEdit>& mine = scratch[t].share_edits;
    mine.clear();
    auto take = [&](const std::vector<RowEdit>& from) {
      for (const RowEdit& edit : from)
        if (edit.swimmer >= first && edit.swimmer < last) mine.push_back(edit);
    };
    if (threads > 1)
      for (int other = 0; other < threads; ++other) take(scratch[other].edits);
    take(edits);
    std::sort(mine.begin(), mine.end());
    std::size_t e = 0;
    const std::size_t e_end = mine.size();
    int k = int(std::lower_bound(reread.begin(), reread.end(), first) - reread.begin());
    for (int i = first; i < last; ++i) {
      const int* a = row_indices.data() + row_offsets[i];
      const int* a_end = row_indices.data() + row_offsets[i + 1];
      if (k < r && reread[k] == i) {
        out.insert(out.end(), reread_rows.data() + reread_offsets[k],
                   reread_rows.data() + reread_offsets[k + 1]);
        ++k;
        while (e < e_end && mine[e].swimmer == i) ++e;
      } else {
        // A sorted merge: each neighbour edited ends in the row if it was there, plus its
        // edits' sum (one in, one out, in any order), comes to one.
        while (e < e_end && mine[e].swimmer == i) {
          const int neighbour = mine[e].neighbour;
          int count = 0;
          for (; e < e_end && mine[e].swimmer == i && mine[e].neighbour == neighbour; ++e)
            count += mine[e].delta;
          while (a < a_end && *a < neighbour) out.push_back(*a++);
          if (a < a_end && *a == neighbour) {
            ++count;
            ++a;
          }
          if (count == 1) out.push_back(neighbour);
        }
        out.insert(out.end(), a, a_end);
      }
      new_offsets[i + 1] = static_cast<int>(out.size());  // within the share, for now
    }
    chunk_base[t + 1] = out.size();
  });
  for (int t = 0; t < threads; ++t) chunk_base[t + 1] += chunk_base[t];
  size_rows(new_indices, chunk_base[threads]);
  size_graph(graph, n, new_indices.size());
  int* offsets = graph.offsets.data();
  int* indices = graph.indices.data();
  in_parallel(threads, [&](int t) {
    const int shift = static_cast<int>(chunk_base[t]);
    for (int i = share(t); i < share(t + 1); ++i) {
      new_offsets[i + 1] += shift;
      offsets[i + 1] = new_offsets[i + 1];
    }
    const std::vector<int>& rows = scratch[t].rows;
    std::copy(rows.begin(), rows.end(), new_indices.begin() + shift);
    std::copy(rows.begin(), rows.end(), indices + shift);
  });
  new_offsets[0] = offsets[0] = 0;
  row_offsets.swap(new_offsets);
  row_indices.swap(new_indices);
}

}  // namespace shoal
