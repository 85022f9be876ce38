// The repaired triangulation (moved vertices, Lawson flips) against a rebuild: over a real run,
// relabelled, on the threads, and on the paths that fall back.
#include "delaunay_test_support.hpp"

using namespace shoal::delaunay_test;

namespace {

// The CSR of a call, with a fresh rebuild of the same positions (and edge kind) beside it.
struct Repaired {
  Rows repaired, rebuilt;
};

Repaired repaired_and_rebuilt(shoal::DelaunayNeighbours& dn, const std::vector<double>& x,
                              const std::vector<double>& y,
                              shoal::NeighbourEdges edges = shoal::NeighbourEdges::delaunay) {
  auto rows_of = [&](const Graph& g) {
    Rows rows(x.size());
    for (std::size_t i = 0; i < x.size(); ++i)
      for (int k = g.offsets(i); k < g.offsets(i + 1); ++k) rows[i].push_back(g.indices(k));
    return rows;
  };
  Graph a, b;
  dn.build(to_view(x, "x"), to_view(y, "y"), a, edges);
  shoal::DelaunayNeighbours fresh(shoal::DelaunayMethod::rebuild);
  fresh.build(to_view(x, "x"), to_view(y, "y"), b, edges);
  return {rows_of(a), rows_of(b)};
}

// Random real positions: no four cocircular, so the triangulation is unique without any tie rule.
std::vector<double> uniform(int n, double lo, double hi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(n);
  for (double& e : v) e = u(rng);
  return v;
}

}  // namespace

TEST(DelaunayRepair, EqualsARebuildAtEveryStepOfARealRun) {
  using Space = Kokkos::DefaultHostExecutionSpace;
  const int n = 600;
  shoal::Simulation<Space> sim(Space(), shoal::ModelParameters{}, 3,
                               shoal::disk_initial_state(n, 3));
  shoal::DelaunayNeighbours dn;  // repair is the default
  EXPECT_EQ(dn.method(), shoal::DelaunayMethod::repair);
  int differing = 0;
  for (int s = 0; s <= 1000; ++s) {
    const shoal::HostState state = sim.state();
    const Repaired r = repaired_and_rebuilt(dn, state.x, state.y);
    if (r.repaired != r.rebuilt) ++differing;
    if (s == 0) expect_well_formed(r.repaired);
    sim.step();
  }
  EXPECT_EQ(differing, 0);
  const shoal::DelaunayCounters& c = dn.counters();
  EXPECT_EQ(c.repairs + c.rebuilds, 1001);
  // the first call, then only fallbacks and the rebuilds after 500 repairs in a row
  EXPECT_EQ(c.rebuilds, 1 + c.fallbacks + c.reorders);
  EXPECT_GT(c.repairs, 990) << "fallbacks " << c.fallbacks;
  std::printf("1000 steps of %d fish: %lld repairs, %lld fallbacks, %lld flips, %lld moved alone\n",
              n, (long long)c.repairs, (long long)c.fallbacks, (long long)c.flips,
              (long long)c.moves);
  EXPECT_GT(c.flips, 0);
}

// After rebuild_every repairs in a row the next call rebuilds (to put the triangulation back in
// the school's spatial order in memory): the same graph as a rebuild at every step, and never a
// longer run of repairs.
TEST(DelaunayRepair, RebuildsAfterEveryRebuildEveryRepairsToTheSameGraph) {
  using Space = Kokkos::DefaultHostExecutionSpace;
  const int n = 600;
  shoal::Simulation<Space> sim(Space(), shoal::ModelParameters{}, 3,
                               shoal::disk_initial_state(n, 3));
  shoal::DelaunayNeighbours dn, never;
  EXPECT_EQ(dn.rebuild_every(), 500);
  dn.set_rebuild_every(7);
  never.set_rebuild_every(0);
  EXPECT_THROW(dn.set_rebuild_every(-1), std::invalid_argument);
  int differing = 0, in_a_row = 0, due = 0, misplaced = 0;
  for (int s = 0; s < 80; ++s) {
    const shoal::HostState state = sim.state();
    const shoal::DelaunayCounters before = dn.counters();
    const Repaired r = repaired_and_rebuilt(dn, state.x, state.y);
    if (r.repaired != r.rebuilt) ++differing;
    const bool reordered = dn.counters().reorders > before.reorders;
    if (s > 0 && reordered != (in_a_row == 7)) ++misplaced;  // exactly after 7 in a row
    due += in_a_row == 7;
    in_a_row = dn.counters().repairs > before.repairs ? in_a_row + 1 : 0;
    Graph g;
    never.build(to_view(state.x, "x"), to_view(state.y, "y"), g);
    sim.step();
  }
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(misplaced, 0);
  const shoal::DelaunayCounters& c = dn.counters();
  EXPECT_EQ(c.reorders, due);
  EXPECT_GE(due, 5) << c.fallbacks << " fallbacks";  // 9 (calls 8, 16, ..., 72) without any
  EXPECT_EQ(c.rebuilds, 1 + c.fallbacks + c.reorders);
  EXPECT_EQ(never.counters().reorders, 0);
  EXPECT_EQ(never.counters().rebuilds, 1 + never.counters().fallbacks);
}

// The simulation re-sorts its n fish every 5 steps; a triangulation that follows its slots,
// relabelled (rows included) at each re-sort, repairs (never rebuilds) to the rebuild's graph
// throughout.
namespace {
void expect_relabelled_repairs_equal_rebuilds(int n, int steps) {
  using Space = Kokkos::DefaultHostExecutionSpace;
  shoal::Simulation<Space> sim(Space(), shoal::ModelParameters{}, 3,
                               shoal::disk_initial_state(n, 3), {},
                               shoal::DelaunayMethod::repair, shoal::Overlap::off, 5);
  shoal::DelaunayNeighbours dn;
  std::vector<std::int64_t> before = sim.order();
  int differing = 0, relabels = 0;
  for (int s = 0; s <= steps; ++s) {
    const std::vector<std::int64_t> now = sim.order();
    if (now != before) {
      std::vector<int> slot_now(n), slot_of(n);
      for (int k = 0; k < n; ++k) slot_now[now[k]] = k;
      for (int k = 0; k < n; ++k) slot_of[k] = slot_now[before[k]];
      dn.relabel(slot_of);
      ++relabels;
      before = now;
    }
    const std::vector<double> x(sim.x().data(), sim.x().data() + n);
    const std::vector<double> y(sim.y().data(), sim.y().data() + n);
    const Repaired r = repaired_and_rebuilt(dn, x, y);
    if (r.repaired != r.rebuilt) ++differing;
    sim.step();
  }
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(relabels, steps / 5);  // the re-sorts of steps 0, 5, ..., steps - 5
  EXPECT_EQ(dn.counters().rebuilds, 1 + dn.counters().fallbacks + dn.counters().reorders);
  EXPECT_GT(dn.counters().repairs, steps - 10);
}
}  // namespace

TEST(DelaunayRepair, RelabelledForTheSpatialOrderStillEqualsARebuild) {
  expect_relabelled_repairs_equal_rebuilds(600, 200);
}

TEST(DelaunayRepair, RelabelledOnTheThreadsStillEqualsARebuild) {
  // 5,000 fish: over the size from which the repair, and the relabelling of its rows, use threads.
  expect_relabelled_repairs_equal_rebuilds(5000, 60);
}

TEST(DelaunayRepair, InParallelEqualsARebuildAtEveryStepAtOneTwoAndFourThreads) {
  // 5,000 fish (over the size from which the repair uses threads), 80 steps of a real run (the
  // FMM flow): at every step, the repair on 1, 2 and 4 threads gives the rebuild's graph, and
  // on 2 and 4 threads most flips are made by the threads at once, each among its own swimmers.
  using Space = Kokkos::DefaultHostExecutionSpace;
  const int n = 5000, steps = 80;
  shoal::Simulation<Space> sim(Space(), shoal::ModelParameters{}, 5,
                               shoal::disk_initial_state(n, 5), {shoal::FlowMethod::fmm, 1e-8});
  std::vector<std::vector<double>> xs, ys;
  for (int s = 0; s <= steps; ++s) {
    const shoal::HostState state = sim.state();
    xs.push_back(state.x);
    ys.push_back(state.y);
    sim.step();
  }
  std::vector<Rows> rebuilt;
  auto rows_of = [&](const Graph& g) {
    Rows rows(n);
    for (int i = 0; i < n; ++i)
      for (int k = g.offsets(i); k < g.offsets(i + 1); ++k) rows[i].push_back(g.indices(k));
    return rows;
  };
  for (int s = 0; s <= steps; ++s) {
    shoal::DelaunayNeighbours fresh(shoal::DelaunayMethod::rebuild);
    Graph g;
    fresh.build(to_view(xs[s], "x"), to_view(ys[s], "y"), g);
    rebuilt.push_back(rows_of(g));
  }
  const int threads_before = omp_get_max_threads();
  for (const int threads : {1, 2, 4}) {
    omp_set_num_threads(threads);
    shoal::DelaunayNeighbours dn;  // takes the thread count of its constructing thread
    Graph g;
    int differing = 0;
    for (int s = 0; s <= steps; ++s) {
      dn.build(to_view(xs[s], "x"), to_view(ys[s], "y"), g);
      if (rows_of(g) != rebuilt[s]) ++differing;
    }
    const shoal::DelaunayCounters& c = dn.counters();
    EXPECT_EQ(differing, 0) << threads << " threads";
    EXPECT_EQ(c.rebuilds, 1 + c.fallbacks + c.reorders) << threads << " threads";
    EXPECT_GT(c.repairs, steps - 5) << threads << " threads";
    EXPECT_GT(c.flips, 10 * steps) << threads << " threads";
    if (threads == 1)
      EXPECT_EQ(c.parallel_flips, 0);
    else
      EXPECT_GT(c.parallel_flips, c.flips / 2) << threads << " threads: " << c.flips << " flips";
    // The parallel regions' timing: a thread is at work only inside a region, so the threads'
    // work is at most the threads times the regions' wall time.
    EXPECT_GT(c.parallel_seconds, 0) << threads << " threads";
    EXPECT_GT(c.busy_thread_seconds, 0) << threads << " threads";
    EXPECT_LE(c.busy_thread_seconds, threads * c.parallel_seconds) << threads << " threads";
    std::printf("%d threads: %lld flips, %lld of them in parallel, %lld fallbacks\n", threads,
                (long long)c.flips, (long long)c.parallel_flips, (long long)c.fallbacks);
  }
  omp_set_num_threads(threads_before);
}

TEST(DelaunayRepair, LargeJumpOfEveryFishFallsBackToARebuild) {
  const int n = 2000;
  std::vector<double> x = uniform(n, -25.0, 25.0, 51), y = uniform(n, -25.0, 25.0, 52);
  shoal::DelaunayNeighbours dn;
  Repaired r = repaired_and_rebuilt(dn, x, y);
  EXPECT_EQ(r.repaired, r.rebuilt);
  const std::vector<double> dx = uniform(n, -3.0, 3.0, 53), dy = uniform(n, -3.0, 3.0, 54);
  for (int i = 0; i < n; ++i) {
    x[i] += dx[i];
    y[i] += dy[i];
  }
  r = repaired_and_rebuilt(dn, x, y);
  EXPECT_EQ(r.repaired, r.rebuilt);
  EXPECT_EQ(dn.counters().fallbacks, 1);
  EXPECT_EQ(dn.counters().rebuilds, 2);
  EXPECT_EQ(dn.counters().repairs, 0);
  // ...and the rebuilt triangulation is repaired from again.
  for (int i = 0; i < n; ++i) x[i] += 1e-3 * dy[i];
  r = repaired_and_rebuilt(dn, x, y);
  EXPECT_EQ(r.repaired, r.rebuilt);
  EXPECT_EQ(dn.counters().repairs, 1);
}

TEST(DelaunayRepair, SmallRandomMovesAreRepairedWithFlips) {
  const int n = 3000;
  std::vector<double> x = uniform(n, -30.0, 30.0, 61), y = uniform(n, -30.0, 30.0, 62);
  shoal::DelaunayNeighbours dn;
  repaired_and_rebuilt(dn, x, y);
  std::mt19937_64 rng(63);
  std::normal_distribution<double> step(0.0, 0.01);
  for (int s = 0; s < 50; ++s) {
    for (int i = 0; i < n; ++i) {
      x[i] += step(rng);
      y[i] += step(rng);
    }
    const Repaired r = repaired_and_rebuilt(dn, x, y);
    ASSERT_EQ(r.repaired, r.rebuilt) << "move " << s;
  }
  EXPECT_GT(dn.counters().repairs, 40);
  EXPECT_GT(dn.counters().flips, 0);
}

TEST(DelaunayRepair, HullCornerMovingInsideIsFlippedOffTheHull) {
  // b = swimmer 1 is a hull corner below the chord a-c; it moves above the chord, so the hull
  // must skip it, but no triangle turns over: the repair flips the infinite edge at b.
  std::vector<double> x = {-1.0, 0.0, 1.0, -0.5, 0.5, 0.0};
  std::vector<double> y = {0.0, -0.1, 0.0, 0.6, 0.6, 1.5};
  shoal::DelaunayNeighbours dn;
  Repaired r = repaired_and_rebuilt(dn, x, y);
  EXPECT_EQ(r.repaired, r.rebuilt);
  EXPECT_FALSE(std::binary_search(r.rebuilt[0].begin(), r.rebuilt[0].end(), 2));
  y[1] = 0.05;
  r = repaired_and_rebuilt(dn, x, y);
  EXPECT_EQ(r.repaired, r.rebuilt);
  EXPECT_TRUE(std::binary_search(r.rebuilt[0].begin(), r.rebuilt[0].end(), 2));  // a-c: hull
  EXPECT_EQ(dn.counters().repairs, 1);
  EXPECT_EQ(dn.counters().fallbacks, 0);
  // ...and back out: the triangle a-b-c turns over, so b is held back and moved on its own.
  y[1] = -0.1;
  r = repaired_and_rebuilt(dn, x, y);
  EXPECT_EQ(r.repaired, r.rebuilt);
  EXPECT_FALSE(std::binary_search(r.rebuilt[0].begin(), r.rebuilt[0].end(), 2));
  EXPECT_EQ(dn.counters().repairs, 2);
  EXPECT_GE(dn.counters().moves, 1);
  EXPECT_EQ(dn.counters().fallbacks, 0);
}

TEST(DelaunayRepair, SchoolSpreadingAndShrinkingAcrossItsHull) {
  // Every fish moves away from (or toward) a point off centre, plus noise: fish cross the hull
  // both ways at every step.
  const int n = 800;
  std::vector<double> x = uniform(n, -10.0, 10.0, 71), y = uniform(n, -10.0, 10.0, 72);
  shoal::DelaunayNeighbours dn;
  repaired_and_rebuilt(dn, x, y);
  std::mt19937_64 rng(73);
  std::normal_distribution<double> noise(0.0, 0.005);
  for (int s = 0; s < 40; ++s) {
    const double scale = s < 20 ? 1.004 : 0.996;
    for (int i = 0; i < n; ++i) {
      x[i] = 3.0 + (x[i] - 3.0) * scale + noise(rng);
      y[i] = -2.0 + (y[i] + 2.0) * scale + noise(rng);
    }
    const Repaired r = repaired_and_rebuilt(dn, x, y);
    ASSERT_EQ(r.repaired, r.rebuilt) << "move " << s;
  }
  EXPECT_GT(dn.counters().repairs, 0);
}

TEST(DelaunayRepair, CocircularLatticeEqualsARebuildByTheSameTieRule) {
  // A square lattice jittered inside (its border kept straight), then the exact lattice: every
  // cell's four corners are cocircular. The flips and CGAL's insertion break those ties by the
  // same symbolic perturbation, so the repaired triangulation is the rebuilt one, diagonals and
  // all.
  const int side = 30, n = side * side;
  std::vector<double> x(n), y(n);
  const std::vector<double> jx = uniform(n, -0.05, 0.05, 81), jy = uniform(n, -0.05, 0.05, 82);
  for (int i = 0; i < n; ++i) {
    const int a = i % side, b = i / side;
    const bool border = a == 0 || b == 0 || a == side - 1 || b == side - 1;
    x[i] = a + (border ? 0.0 : jx[i]);
    y[i] = b + (border ? 0.0 : jy[i]);
  }
  for (auto edges : {shoal::NeighbourEdges::delaunay, shoal::NeighbourEdges::voronoi}) {
    shoal::DelaunayNeighbours dn;
    repaired_and_rebuilt(dn, x, y, edges);
    std::vector<double> lx(n), ly(n);
    for (int i = 0; i < n; ++i) {
      lx[i] = i % side;
      ly[i] = i / side;
    }
    const Repaired r = repaired_and_rebuilt(dn, lx, ly, edges);
    EXPECT_EQ(r.repaired, r.rebuilt);
    EXPECT_EQ(dn.counters().repairs, 1);
    EXPECT_EQ(dn.counters().moves, 0);
    expect_well_formed(r.repaired);
  }
}

TEST(DelaunayRepair, FewSwimmersAndCollinearSchoolsBetweenRepairs) {
  shoal::DelaunayNeighbours dn;
  // Same sizes in turn: two, three collinear, three in a triangle, collinear again, then a
  // triangulated school flattened onto a line (its faces turn flat: a rebuild gives the chain).
  const std::vector<std::pair<std::vector<double>, std::vector<double>>> schools = {
      {{0.0, 3.0}, {1.0, -1.0}},
      {{0.0, 3.5}, {1.0, -1.0}},
      {{1.0, 2.0, 0.0}, {1.0, 2.0, 0.0}},
      {{1.0, 2.0, 0.0}, {1.0, 2.5, 0.0}},
      {{1.0, 2.0, 0.0}, {1.0, 2.0, 0.0}},
      {{0.0, 1.0, 2.0, 3.0, 0.5}, {0.0, 0.2, 0.0, 0.3, 1.0}},
      {{0.0, 1.0, 2.0, 3.0, 0.5}, {0.0, 0.2, 0.0, 0.3, 1.1}},
      {{0.0, 1.0, 2.0, 3.0, 4.0}, {0.0, 1.0, 2.0, 3.0, 4.0}},
      {{0.0, 1.0, 2.0, 3.0, 4.0}, {0.0, 1.0, 2.0, 3.0, 4.5}},
  };
  for (std::size_t k = 0; k < schools.size(); ++k) {
    const Repaired r = repaired_and_rebuilt(dn, schools[k].first, schools[k].second);
    EXPECT_EQ(r.repaired, r.rebuilt) << "school " << k;
  }
  Graph graph;
  EXPECT_EQ(build_rows(dn, {1.0, 2.0, 0.0}, {1.0, 2.0, 0.0}, graph), (Rows{{1, 2}, {0}, {0}}));
}

TEST(DelaunayRepair, CoincidentSwimmersAreStillFound) {
  const GridPoints p = random_grid_points(200, 91);
  for (double gap : {1e-12, 0.3}) {
    SCOPED_TRACE("gap " + std::to_string(gap));
    shoal::DelaunayNeighbours dn;
    Graph graph;
    auto x = p.x, y = p.y;
    x[17] = x[3] + gap;
    y[17] = y[3];
    build_rows(dn, x, y, graph);
    x[17] = x[3];  // exactly on swimmer 3: a small move for gap 1e-12
    try {
      build_rows(dn, x, y, graph);
      FAIL() << "no exception";
    } catch (const shoal::CoincidentSwimmers& e) {
      EXPECT_EQ(e.first, 3);
      EXPECT_EQ(e.second, 17);
    }
    // The object recovers: the next call rebuilds.
    x[17] = x[3] + 0.5 * gap;
    EXPECT_EQ(build_rows(dn, x, y, graph), build_rows(x, y));
  }
}

TEST(DelaunayRepair, NonFinitePositionIsRefusedBeforeTheRepair) {
  const GridPoints p = random_grid_points(100, 92);
  shoal::DelaunayNeighbours dn;
  Graph graph;
  const Rows before = build_rows(dn, p.x, p.y, graph);
  auto x = p.x;
  x[40] = std::nan("");
  EXPECT_THROW(dn.build(to_view(x, "x"), to_view(p.y, "y"), graph), std::domain_error);
  x[40] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(dn.build(to_view(x, "x"), to_view(p.y, "y"), graph), std::domain_error);
  EXPECT_EQ(build_rows(dn, p.x, p.y, graph), before);
  EXPECT_EQ(dn.counters().rebuilds, 1);  // the refused calls left the triangulation alone
}

TEST(DelaunayRepair, RebuildMethodNeverRepairs) {
  const int n = 500;
  std::vector<double> x = uniform(n, -10.0, 10.0, 93), y = uniform(n, -10.0, 10.0, 94);
  shoal::DelaunayNeighbours dn(shoal::DelaunayMethod::rebuild);
  for (int s = 0; s < 3; ++s) {
    repaired_and_rebuilt(dn, x, y);
    for (double& v : x) v += 1e-3;
  }
  EXPECT_EQ(dn.counters().rebuilds, 3);
  EXPECT_EQ(dn.counters().repairs, 0);
  // Switched to repair: the first call triangulates (a rebuild keeps nothing), the next repairs.
  dn.set_method(shoal::DelaunayMethod::repair);
  repaired_and_rebuilt(dn, x, y);
  EXPECT_EQ(dn.counters().rebuilds, 4);
  for (double& v : y) v += 1e-3;
  const Repaired r = repaired_and_rebuilt(dn, x, y);
  EXPECT_EQ(r.repaired, r.rebuilt);
  EXPECT_EQ(dn.counters().repairs, 1);
}

TEST(DelaunayInput, TheFirstNonFinitePositionIsNamedOnEveryThreadCount) {
  // 10,000 swimmers (the check runs on the threads from 4,096): three bad positions, in two
  // threads' quarters at 4 threads, so that one thread's find must give way to another's lower
  // one, and in one thread's share at 2 (the lowest of its own finds).
  const int n = 10000;
  std::vector<double> x = uniform(n, -50.0, 50.0, 95), y = uniform(n, -50.0, 50.0, 96);
  x[9000] = std::nan("");
  y[8000] = -std::numeric_limits<double>::infinity();
  x[7000] = std::numeric_limits<double>::infinity();
  const int threads_before = omp_get_max_threads();
  for (const int threads : {1, 2, 4}) {
    omp_set_num_threads(threads);
    shoal::DelaunayNeighbours dn;
    Graph graph;
    try {
      dn.build(to_view(x, "x"), to_view(y, "y"), graph);
      ADD_FAILURE() << threads << " threads: no error";
    } catch (const std::domain_error& e) {
      EXPECT_NE(std::string(e.what()).find("swimmer 7000 "), std::string::npos)
          << threads << " threads: " << e.what();
    }
  }
  omp_set_num_threads(threads_before);
}
