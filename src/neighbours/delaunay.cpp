#include "shoal/neighbours/delaunay.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Spatial_sort_traits_adapter_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/hilbert_sort.h>
#include <CGAL/property_map.h>
#include <omp.h>

namespace shoal {

CoincidentSwimmers::CoincidentSwimmers(int first_, int second_)
    : std::runtime_error("swimmers " + std::to_string(first_) + " and " + std::to_string(second_) +
                         " are at the same position"),
      first(first_),
      second(second_) {}

namespace {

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

// Below this many swimmers a repair runs on one thread (a parallel region costs more).
constexpr int parallel_from = 4096;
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

// Shewchuk's filters (stage A of orient2d and incircle, "Adaptive Precision Floating-Point
// Arithmetic and Fast Robust Geometric Predicates", 1997): the sign of the determinant computed
// in doubles, or 0 where rounding could have changed it; then the exact predicate decides. This
// file is compiled without FMA contraction, which the error bounds assume.
constexpr double epsilon = 0x1p-53;
constexpr double orient_bound = (3.0 + 16.0 * epsilon) * epsilon;
constexpr double incircle_bound = (10.0 + 96.0 * epsilon) * epsilon;
constexpr double smallest_permanent = 1e-250;  // below: underflow could break the bounds

int orientation_if_sure(const Point& a, const Point& b, const Point& c) {
  const double left = (a.x() - c.x()) * (b.y() - c.y());
  const double right = (a.y() - c.y()) * (b.x() - c.x());
  const double det = left - right;
  const double bound = orient_bound * (std::abs(left) + std::abs(right));
  if (bound < smallest_permanent) return 0;
  return det > bound ? 1 : -det > bound ? -1 : 0;
}

// > 0: d inside the circle through a, b, c (counter-clockwise).
int incircle_if_sure(const Point& a, const Point& b, const Point& c, const Point& d) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y();
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy, alift = adx * adx + ady * ady;
  const double cdxady = cdx * ady, adxcdy = adx * cdy, blift = bdx * bdx + bdy * bdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady, clift = cdx * cdx + cdy * cdy;
  const double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) +
                     clift * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * alift +
                           (std::abs(cdxady) + std::abs(adxcdy)) * blift +
                           (std::abs(adxbdy) + std::abs(bdxady)) * clift;
  const double bound = incircle_bound * permanent;
  if (bound < smallest_permanent) return 0;
  return det > bound ? 1 : -det > bound ? -1 : 0;
}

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

// Adds the wall time of its scope to `to`.
struct AddSeconds {
  double& to;
  double start = omp_get_wtime();
  ~AddSeconds() { to += omp_get_wtime() - start; }
};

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

// A loop's chunks dealt out in contiguous shares, one a thread. Each thread takes the chunks of its
// own share from the front; one whose share is done takes them from the back of the share with
// the most left. So each thread walks a part of memory of its own, as under a static schedule,
// and the threads still end together where the chunks' costs or the cores' speeds differ.
class ChunkShares {
 public:
  void deal(std::int64_t chunks, int threads) {
    if (room_ < threads) {
      shares_ = std::make_unique<Share[]>(threads);
      room_ = threads;
    }
    dealt_ = threads;
    for (int t = 0; t < threads; ++t)
      shares_[t].range.store(pack(chunks * t / threads, chunks * (t + 1) / threads),
                             std::memory_order_relaxed);
  }
  // Thread t's next chunk, or -1 when every chunk is taken. Each chunk is taken once: a share's
  // front and back change together, in one atomic word.
  std::int64_t next(int t) {
    if (const std::int64_t c = take(shares_[t], true); c >= 0) return c;
    for (;;) {
      int most = -1;
      std::int64_t most_left = 0;
      for (int u = 0; u < dealt_; ++u) {
        const std::uint64_t r = shares_[u].range.load(std::memory_order_relaxed);
        const std::int64_t left = std::int64_t(r & 0xffffffffu) - std::int64_t(r >> 32);
        if (left > most_left) most = u, most_left = left;
      }
      if (most < 0) return -1;
      if (const std::int64_t c = take(shares_[most], false); c >= 0) return c;
    }
  }

 private:
  // [front, back) of the chunks left in a share, on a cache line of its own.
  struct alignas(64) Share {
    std::atomic<std::uint64_t> range{0};
  };
  static std::uint64_t pack(std::int64_t front, std::int64_t back) {
    return std::uint64_t(front) << 32 | std::uint64_t(back);
  }
  static std::int64_t take(Share& share, bool from_front) {
    std::uint64_t r = share.range.load(std::memory_order_relaxed);
    for (;;) {
      const std::int64_t front = std::int64_t(r >> 32), back = std::int64_t(r & 0xffffffffu);
      if (front >= back) return -1;
      const std::uint64_t rest = from_front ? pack(front + 1, back) : pack(front, back - 1);
      if (share.range.compare_exchange_weak(r, rest, std::memory_order_relaxed))
        return from_front ? front : back - 1;
    }
  }
  std::unique_ptr<Share[]> shares_;
  int room_ = 0, dealt_ = 0;  // shares allocated, and dealt by the last deal
};

}  // namespace

struct DelaunayNeighbours::Impl {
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
  ChunkShares search_shares;
  std::vector<char> reread_mark;
  std::vector<int> reread, reread_offsets, reread_rows;
  // Kept between calls; clear() keeps their capacity.
  std::vector<std::pair<Point, int>> pairs;  // a rebuild's points and swimmers, in Hilbert order
  std::vector<std::pair<int, int>> edges;  // swimmer indices of each finite edge
  std::vector<int> cursor;                 // per swimmer: next free slot of its row
  std::vector<char> has_vertex;

  // Called when CGAL merged equal points: names one merged swimmer and the one it sits on.
  [[noreturn]] void throw_coincident(Kokkos::View<const double*, Kokkos::HostSpace> x,
                                     Kokkos::View<const double*, Kokkos::HostSpace> y, int n) {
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

  int threads_for(int n) const { return n >= parallel_from ? max_threads : 1; }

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

  // The thread owning all three corners of f, or -1 (corners of two owners, or infinite).
  int owner_of(FaceHandle f) const {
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

  // Flips edge i of f (f and g then share their edges ccw(i) and ccw(gi)): a flip can break the
  // four outer edges of its quadrilateral, so they go on the stack.
  void flip(FaceHandle f, int i, std::vector<Edge>& onto, std::vector<RowEdit>& row_edits) {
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

  void rebuild(Kokkos::View<const double*, Kokkos::HostSpace> x,
               Kokkos::View<const double*, Kokkos::HostSpace> y, int n) {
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
        Kernel, CGAL::First_of_pair_property_map<std::pair<Point, int>>>;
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

  // After a rebuild: every face.
  void list_faces() {
    faces.clear();
    for (auto f = dt.all_faces_begin(); f != dt.all_faces_end(); ++f) {
      f->info().index = static_cast<int>(faces.size());
      faces.push_back(f);
    }
  }

  // Whether faces[k] is a face of the triangulation listed there: the held swimmers' moves
  // delete faces, whose entries stay until the list is made again, and a face made since in a
  // deleted one's place has no place (-1) until list_new_faces gives it one.
  bool listed_at(std::size_t k) const {
    return dt.tds().faces().is_used(faces[k]) && faces[k]->info().index == static_cast<int>(k);
  }

  // After the held swimmers' moves: the faces they made join the list, rather than the whole list
  // being made again (a pass over every face, on one thread). Every such face has its corners among
  // the swimmers around those moved, before or after (`reread`; the infinite vertex aside): a
  // removal fills its hole with faces of the removed swimmer's neighbours, an insertion makes the
  // faces around the new vertex. Past twice the faces, the deleted entries are dropped.
  void list_new_faces() {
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

  // Whether edge i of f must flip for the triangulation to be Delaunay. Between finite faces: the
  // vertex across lies in f's circumcircle, with CGAL's symbolic perturbation deciding cocircular
  // points exactly as its insertion does. Between two infinite faces, edge (infinity, b): the
  // hull turns the wrong way at b (a swimmer moved inside the hull), and the flip takes b off it.
  // A hull edge never flips: the orientation test has held back faces that turned over.
  bool flippable(FaceHandle f, int i) const {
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
  bool seen_from_here(FaceHandle f, int i) const {
    const VertexHandle a = f->vertex(Triangulation::ccw(i)), b = f->vertex(Triangulation::cw(i));
    const int ia = dt.is_infinite(a) ? -1 : a->info(), ib = dt.is_infinite(b) ? -1 : b->info();
    return ia < ib;
  }

  bool positive(FaceHandle f) const {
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
  bool hull_winds_once() {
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
  void reread_around(VertexHandle v) {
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
  void edit_rows(std::vector<RowEdit>& row_edits, VertexHandle a, VertexHandle b,
                 int delta) const {
    if (dt.is_infinite(a) || dt.is_infinite(b)) return;  // not an edge of the graph
    row_edits.push_back({a->info(), b->info(), delta});
    row_edits.push_back({b->info(), a->info(), delta});
  }

  // Moves the vertices to (x, y) and flips the triangulation back to Delaunay (Lawson). Where a
  // face turns over, its corners go back to their last positions (and so on outward until no
  // face is turned over), the rest is flipped, and then each of those is removed and inserted
  // again at its new position. False where those would cost more than a
  // rebuild, the hull folded or two swimmers collide (the triangulation is then not Delaunay):
  // the caller rebuilds.
  bool repair(Kokkos::View<const double*, Kokkos::HostSpace> x,
              Kokkos::View<const double*, Kokkos::HostSpace> y, int n) {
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

  // The rows, by swimmer and sorted by neighbour, in the new slots: each row moved to its
  // swimmer's slot, its neighbours renamed and sorted again, on the threads. (Reading them all off
  // the triangulation instead, as after a rebuild, is one thread's work.)
  void relabel_rows(const std::vector<int>& slot_of) {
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
  void update_rows(int n, NeighbourGraph<Kokkos::HostSpace>& graph) {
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
    auto share = [&](int t) { return int(std::int64_t(n) * t / threads); };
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
};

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
  std::vector<VertexHandle> relabelled(m.vertex_of.size());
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

  // Finite edges in dimension 1 are the segments of the sorted chain, in dimension 2 the
  // triangle sides; an edge (f, k) joins the two vertices of f other than vertex k.
  m.edges.clear();
  for (auto e = m.dt.finite_edges_begin(); e != m.dt.finite_edges_end(); ++e) {
    const auto face = e->first;
    const int k = e->second;
    if (edges == NeighbourEdges::voronoi && m.dt.dimension() == 2) {
      // The dual Voronoi edge has zero length when the vertex across the edge lies on this
      // face's circumcircle (exact predicate). Hull edges have an infinite dual: always kept.
      const auto across = face->neighbor(k);
      if (!m.dt.is_infinite(face) && !m.dt.is_infinite(across) &&
          m.dt.side_of_oriented_circle(face, across->vertex(across->index(face))->point()) ==
              CGAL::ON_ORIENTED_BOUNDARY)
        continue;
    }
    m.edges.emplace_back(face->vertex(Triangulation::cw(k))->info(),
                         face->vertex(Triangulation::ccw(k))->info());
  }

  size_graph(graph, n, 2 * m.edges.size());
  int* offsets = graph.offsets.data();
  int* indices = graph.indices.data();

  // Degrees, then their prefix sum, then the rows filled through a cursor per swimmer.
  std::fill(offsets, offsets + n + 1, 0);
  for (const auto& [a, b] : m.edges) {
    ++offsets[a + 1];
    ++offsets[b + 1];
  }
  for (int i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
  m.cursor.assign(offsets, offsets + n);
  for (const auto& [a, b] : m.edges) {
    indices[m.cursor[a]++] = b;
    indices[m.cursor[b]++] = a;
  }
  for (int i = 0; i < n; ++i) sort_row(indices + offsets[i], indices + offsets[i + 1]);

  // The Delaunay-edge rows that the next repair starts from.
  m.rows_valid = m.reusable && edges == NeighbourEdges::delaunay;
  if (m.rows_valid) {
    m.row_offsets.assign(offsets, offsets + n + 1);
    size_rows(m.row_indices, std::size_t(offsets[n]));
    std::copy(indices, indices + offsets[n], m.row_indices.begin());
  }
}

}  // namespace shoal
