// The Delaunay repair (DelaunayMethod::repair): the last call's vertices moved to the new
// positions, the search for the edges to flip (in parallel over the list of faces), the flips
// (each thread among its own swimmers, then one thread the rest), and the swimmers held back
// where a face turned over, removed and inserted again one at a time. What it changes in the rows
// it records as edits, which rows.cpp applies.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <omp.h>

#include "delaunay_impl.hpp"
#include "exact_predicates.hpp"

namespace shoal {

namespace {

using delaunay_detail::incircle_if_sure;
using delaunay_detail::orientation_if_sure;

// How many faces ahead the search prefetches (24-96 measured alike, perf/bench_delaunay.cpp).
constexpr std::ptrdiff_t prefetch_ahead = 32;
// The faces a thread searches in one go (a chunk at a time): small enough to even out the
// threads, large enough that the prefetch runs ahead within one.
constexpr int search_chunk = 2048;
// A repair gives up, and rebuilds, past this many flips per swimmer, or past one swimmer in
// max_held_fraction held back (each costs a removal and an insertion). A rebuild costs about
// as much (perf/bench_delaunay.cpp); a real step needs far fewer (about 0.03 flips and 0.001
// held per swimmer at dt = 0.01).
constexpr double max_flips_per_swimmer = 1.0;
constexpr int max_held_fraction = 32;

}  // namespace

// Whether faces[k] is a face of the triangulation listed there: the held swimmers' moves
// delete faces, whose entries stay until the list is made again, and a face made since in a
// deleted one's place has no place (-1) until list_new_faces gives it one.
inline bool DelaunayNeighbours::Impl::listed_at(std::size_t k) const {
  return dt.tds().faces().is_used(faces[k]) && faces[k]->info().index == static_cast<int>(k);
}

// After a rebuild: every face.
void DelaunayNeighbours::Impl::list_faces() {
  faces.clear();
  for (auto f = dt.all_faces_begin(); f != dt.all_faces_end(); ++f) {
    f->info().index = static_cast<int>(faces.size());
    faces.push_back(f);
  }
}

// After the held swimmers' moves: the faces they made join the list, rather than the whole list
// being made again (a pass over every face, on one thread). Every such face has its corners among
// the swimmers around those moved, before or after (`reread`; the infinite vertex aside): a
// removal fills its hole with faces of the removed swimmer's neighbours, an insertion makes the
// faces around the new vertex. Past twice the faces, the deleted entries are dropped.
inline void DelaunayNeighbours::Impl::list_new_faces() {
  for (const int i : reread) {
    auto f = dt.incident_faces(vertex_of[i]), done = f;
    do
      if (f->info().index < 0) {
        f->info().index = static_cast<int>(faces.size());
        faces.push_back(f);
      }
    while (++f != done);
  }
  if (faces.size() <= 2 * dt.tds().number_of_faces()) return;
  std::size_t kept = 0;
  for (std::size_t k = 0; k < faces.size(); ++k)
    if (listed_at(k)) {
      faces[k]->info().index = static_cast<int>(kept);
      faces[kept++] = faces[k];
    }
  faces.resize(kept);
}

// The thread owning all three corners of f, or -1 (corners of two owners, or infinite).
inline int DelaunayNeighbours::Impl::owner_of(FaceHandle f) const {
  int t = -1;
  for (int k = 0; k < 3; ++k) {
    const VertexHandle v = f->vertex(k);
    if (dt.is_infinite(v)) return -1;
    const int o = owner[v->info()];
    if (k > 0 && o != t) return -1;
    t = o;
  }
  return t;
}

// Whether edge i of f must flip for the triangulation to be Delaunay. Between finite faces: the
// vertex across lies in f's circumcircle, with CGAL's symbolic perturbation deciding cocircular
// points exactly as its insertion does. Between two infinite faces, edge (infinity, b): the
// hull turns the wrong way at b (a swimmer moved inside the hull), and the flip takes b off it.
// A hull edge never flips: the orientation test has held back faces that turned over.
inline bool DelaunayNeighbours::Impl::flippable(FaceHandle f, int i) const {
  const FaceHandle g = f->neighbor(i);
  const VertexHandle across = g->vertex(g->index(f));
  if (dt.is_infinite(across)) return false;
  if (dt.is_infinite(f)) {
    return dt.is_infinite(g) &&
           dt.side_of_oriented_circle(f, across->point()) == CGAL::ON_POSITIVE_SIDE;
  }
  const int sure = incircle_if_sure(f->vertex(0)->point(), f->vertex(1)->point(),
                                    f->vertex(2)->point(), across->point());
  if (sure != 0) return sure > 0;
  return dt.side_of_oriented_circle(f, across->point(), true) == CGAL::ON_POSITIVE_SIDE;
}

// Each edge is searched from one of its faces: the one that sees its endpoints' indices rise
// counter-clockwise (the infinite vertex counts as -1), so that a search is the same every run.
inline bool DelaunayNeighbours::Impl::seen_from_here(FaceHandle f, int i) const {
  const VertexHandle a = f->vertex(Triangulation::ccw(i)), b = f->vertex(Triangulation::cw(i));
  const int ia = dt.is_infinite(a) ? -1 : a->info(), ib = dt.is_infinite(b) ? -1 : b->info();
  return ia < ib;
}

inline bool DelaunayNeighbours::Impl::positive(FaceHandle f) const {
  const int sure = orientation_if_sure(f->vertex(0)->point(), f->vertex(1)->point(),
                                       f->vertex(2)->point());
  if (sure != 0) return sure > 0;
  return dt.orientation(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point()) ==
         CGAL::POSITIVE;
}

// True if the hull polygon is convex and goes around once. With every finite face positively
// oriented this makes the triangulation an embedding (each point of the hull is covered once),
// so a Delaunay one. After the flips no corner is reflex; a straight corner must lie between
// its neighbours, and a convex polygon that turns k times has k lowest corners (by y, then x).
inline bool DelaunayNeighbours::Impl::hull_winds_once() {
  hull.clear();
  auto c = dt.incident_vertices(dt.infinite_vertex()), done = c;
  do hull.push_back(c);
  while (++c != done);
  const std::size_t h = hull.size();
  auto below = [](const Point& p, const Point& q) {
    return p.y() < q.y() || (p.y() == q.y() && p.x() < q.x());
  };
  int lowest = 0;
  for (std::size_t k = 0; k < h; ++k) {
    const Point& a = hull[(k + h - 1) % h]->point();
    const Point& b = hull[k]->point();
    const Point& d = hull[(k + 1) % h]->point();
    if (dt.orientation(a, b, d) == CGAL::COLLINEAR && !dt.collinear_between(a, b, d))
      return false;
    if (below(b, a) && below(b, d)) ++lowest;
  }
  return lowest == 1;
}

// v's row and its neighbours' rows are read off the triangulation after the repair.
inline void DelaunayNeighbours::Impl::reread_around(VertexHandle v) {
  auto mark = [&](VertexHandle w) {
    if (dt.is_infinite(w) || reread_mark[w->info()]) return;
    reread_mark[w->info()] = 1;
    reread.push_back(w->info());
  };
  mark(v);
  auto w = dt.incident_vertices(v), done = w;
  do mark(w);
  while (++w != done);
}

inline void DelaunayNeighbours::Impl::edit_rows(std::vector<RowEdit>& row_edits, VertexHandle a,
                                               VertexHandle b, int delta) const {
  if (dt.is_infinite(a) || dt.is_infinite(b)) return;  // not an edge of the graph
  row_edits.push_back({a->info(), b->info(), delta});
  row_edits.push_back({b->info(), a->info(), delta});
}

// Flips edge i of f (f and g then share their edges ccw(i) and ccw(gi)): a flip can break the
// four outer edges of its quadrilateral, so they go on the stack.
inline void DelaunayNeighbours::Impl::flip(FaceHandle f, int i, std::vector<Edge>& onto,
                                          std::vector<RowEdit>& row_edits) {
  const FaceHandle g = f->neighbor(i);
  const int gi = g->index(f);
  edit_rows(row_edits, f->vertex(Triangulation::cw(i)), f->vertex(Triangulation::ccw(i)), -1);
  edit_rows(row_edits, f->vertex(i), g->vertex(gi), +1);
  dt.tds().flip(f, i);
  onto.emplace_back(f, i);
  onto.emplace_back(f, Triangulation::cw(i));
  onto.emplace_back(g, gi);
  onto.emplace_back(g, Triangulation::cw(gi));
}

// Moves the vertices to (x, y) and flips the triangulation back to Delaunay (Lawson). Where a
// face turns over, its corners go back to their last positions (and so on outward until no
// face is turned over), the rest is flipped, and then each of those is removed and inserted
// again at its new position. False where those would cost more than a
// rebuild, the hull folded or two swimmers collide (the triangulation is then not Delaunay):
// the caller rebuilds.
bool DelaunayNeighbours::Impl::repair(HostPositions x, HostPositions y, int n) {
  const int threads = threads_for(n);
  double lap = omp_get_wtime();
  auto add_lap = [&](double& seconds) {
    const double now = omp_get_wtime();
    seconds += now - lap;
    lap = now;
  };
  previous.resize(n);
  in_parallel(threads, [&](int) {
#pragma omp for schedule(static) nowait
    for (int i = 0; i < n; ++i) {
      // The vertices lie in the triangulation's order, not the swimmers': ask for them ahead.
      if (i + prefetch_ahead / 2 < n)
        __builtin_prefetch(&*vertex_of[i + prefetch_ahead / 2], 1);
      previous[i] = vertex_of[i]->point();
      vertex_of[i]->set_point(Point(x(i), y(i)));
    }
  });

  // The search, in parallel over the faces, each thread mostly in a contiguous share of the
  // list: faces near in the list are near in the school, and the corners of its share's faces
  // are mostly the swimmers it owns. With the chunks dealt to whichever thread was free
  // (schedule(dynamic)), each thread also read the faces around the other's chunks: at 10^6 the
  // search took 91-96 thread-ms on two threads against 76-80 on one; in shares, 81-85
  // (delaunay_repair_phases). Which thread searches a face changes nothing found: each face is
  // searched once, and the flips' result is unique.
  const std::ptrdiff_t face_count = static_cast<std::ptrdiff_t>(faces.size());
  search_shares.deal((face_count + search_chunk - 1) / search_chunk, threads);
  in_parallel(threads, [&](int thread) {
    std::vector<EdgeBucket>& mine = scratch[thread].found;
    std::vector<FaceHandle>& over = scratch[thread].turned;
    mine.resize(threads + 1);
    for (EdgeBucket& bucket : mine) bucket.edges.clear();
    over.clear();
    for (std::int64_t chunk; (chunk = search_shares.next(thread)) >= 0;) {
      const std::ptrdiff_t end = std::min<std::ptrdiff_t>(face_count, (chunk + 1) * search_chunk);
      for (std::ptrdiff_t k = chunk * search_chunk; k < end; ++k) {
        // Ask for the faces and vertices ahead before they are needed: the face read next but
        // prefetch_ahead, then the neighbours and corners of the one half as far ahead (its
        // lines have arrived by then). Without it the search waits on one miss after another.
        if (k + prefetch_ahead < face_count) __builtin_prefetch(&*faces[k + prefetch_ahead]);
        if (k + prefetch_ahead / 2 < face_count) {
          const FaceHandle soon = faces[k + prefetch_ahead / 2];
          for (int j = 0; j < 3; ++j) {
            __builtin_prefetch(&*soon->neighbor(j));
            __builtin_prefetch(&*soon->vertex(j));
          }
        }
        if (!listed_at(std::size_t(k))) continue;
        const FaceHandle f = faces[k];
        if (!dt.is_infinite(f) && !positive(f)) {
          over.push_back(f);
          continue;
        }
        for (int i = 0; i < 3; ++i)
          if (seen_from_here(f, i) && flippable(f, i)) {
            const int t = threads > 1 ? owner_of(f) : -1;
            mine[t >= 0 ? t : threads].edges.emplace_back(f, i);
          }
      }
    }
  });
  add_lap(counters.search_seconds);

  // Turned-over faces: their corners step back, then any face around a corner that stepped back
  // and is still turned over (by its other corners) sends those back too. Each face that a step
  // back changes is tested after its last change; all corners back is the last, valid state.
  held.clear();
  held_mark.assign(n, 0);
  const std::size_t max_held = std::size_t(n) / max_held_fraction + 8;
  auto hold = [&](VertexHandle v) {
    if (held_mark[v->info()]) return;
    held_mark[v->info()] = 1;
    held.push_back(v);
    v->set_point(previous[v->info()]);
  };
  for (int t = 0; t < threads; ++t)
    for (const FaceHandle& f : scratch[t].turned)
      for (int k = 0; k < 3; ++k) hold(f->vertex(k));
  for (std::size_t k = 0; k < held.size(); ++k) {
    if (held.size() > max_held) return false;
    auto f = dt.incident_faces(held[k]), done = f;
    do
      if (!dt.is_infinite(f) && !positive(f))
        for (int j = 0; j < 3; ++j) hold(f->vertex(j));
    while (++f != done);
  }
  stack.clear();
  for (const VertexHandle& v : held) {  // their faces' edges are tested again
    auto f = dt.incident_faces(v), done = f;
    do
      for (int j = 0; j < 3; ++j) stack.emplace_back(f, j);
    while (++f != done);
  }

  // The flips: first each thread those among its own swimmers, then one thread the rest (the
  // search bucketed what it found; the held swimmers' edges are bucketed here). An entry
  // whose faces have changed since names some edge of the triangulation and is tested again;
  // the edges it named were pushed when their faces changed. Lawson's flips end in the one
  // Delaunay triangulation whatever their order (with CGAL's tie rule), so at any thread count.
  const std::int64_t max_flips = std::int64_t(double(n) * max_flips_per_swimmer) + 64;
  for (int t = 0; t < threads; ++t) scratch[t].to_flip.clear();
  std::vector<Edge>& serial = scratch[0].later;
  serial.clear();
  for (const Edge& e : stack) {
    const int t = threads > 1 ? owner_of(e.first) : -1;
    (t >= 0 ? scratch[t].to_flip : serial).push_back(e);
  }
  for (int t = 0; t < threads; ++t) {
    const std::vector<Edge>& found = scratch[t].found[threads].edges;
    serial.insert(serial.end(), found.begin(), found.end());
  }
  std::int64_t flips = 0;
  if (threads > 1) {
    std::atomic<bool> too_many{false};
    in_parallel(threads, [&](int t) {
      std::vector<Edge>& mine = scratch[t].to_flip;
      std::int64_t& my_flips = scratch[t].flips;
      my_flips = 0;
      for (int other = 0; other < threads; ++other) {
        const std::vector<Edge>& found = scratch[other].found[t].edges;
        mine.insert(mine.end(), found.begin(), found.end());
      }
      std::vector<Edge>& left = scratch[t].later;  // for thread 0, serial
      if (t > 0) left.clear();
      std::vector<RowEdit>& my_edits = scratch[t].edits;
      my_edits.clear();
      while (!mine.empty() && !too_many.load(std::memory_order_relaxed)) {
        // The edges deeper in the stack were found by the search, far apart: ask for them ahead.
        const std::size_t depth = mine.size();
        if (depth > prefetch_ahead / 2)
          __builtin_prefetch(&*mine[depth - 1 - prefetch_ahead / 2].first);
        if (depth > prefetch_ahead / 4) {
          const auto& [soon, si] = mine[depth - 1 - prefetch_ahead / 4];
          __builtin_prefetch(&*soon->neighbor(si));
          for (int j = 0; j < 3; ++j) __builtin_prefetch(&*soon->vertex(j));
        }
        const auto [f, i] = mine.back();
        mine.pop_back();
        // f is this thread's: it was when the entry was bucketed or pushed, and only this
        // thread changes a face whose corners are all its own.
        const FaceHandle g = f->neighbor(i);
        const VertexHandle across = g->vertex(g->index(f));
        if (dt.is_infinite(across) || owner[across->info()] != t) {
          left.emplace_back(f, i);
          continue;
        }
        if (!flippable(f, i)) continue;
        if (++my_flips > max_flips) too_many.store(true, std::memory_order_relaxed);
        flip(f, i, mine, my_edits);
      }
    });
    for (int t = 0; t < threads; ++t) flips += scratch[t].flips;
    if (flips > max_flips) return false;
    counters.parallel_flips += flips;
  }
  edits.clear();
  stack.clear();
  for (int t = 0; t < threads; ++t)
    stack.insert(stack.end(), scratch[t].later.begin(), scratch[t].later.end());
  while (!stack.empty()) {
    const auto [f, i] = stack.back();
    stack.pop_back();
    if (!flippable(f, i)) continue;
    if (++flips > max_flips) return false;
    flip(f, i, stack, edits);
  }
  if (!hull_winds_once()) return false;
  counters.flips += flips;
  add_lap(counters.flip_seconds);

  // The held swimmers, one at a time, in a Delaunay triangulation: each taken out and put in
  // again at its new position. Every edge that this makes or breaks joins two of its neighbours
  // before or after, whose rows are read again. This makes and deletes faces: the list of them
  // is made again.
  reread.clear();
  reread_mark.assign(n, 0);
  for (const VertexHandle& v : held) {
    const int i = v->info();
    reread_around(v);
    auto near = dt.incident_vertices(v);
    while (dt.is_infinite(near)) ++near;
    const VertexHandle start = near;
    dt.remove(v);
    const VertexHandle w = dt.insert(Point(x(i), y(i)), start->face());
    if (static_cast<int>(dt.number_of_vertices()) < n) return false;  // on another swimmer
    if (dt.dimension() < 2) return false;  // the school became collinear
    w->info() = i;
    vertex_of[i] = w;
    reread_around(w);
  }
  if (!held.empty()) {
    counters.moves += static_cast<std::int64_t>(held.size());
    list_new_faces();
  }
  add_lap(counters.move_seconds);
  return true;
}

}  // namespace shoal
