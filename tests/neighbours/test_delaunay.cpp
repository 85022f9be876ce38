// The Voronoi neighbours (CGAL's Delaunay turned into CSR): against scipy's lists, against an exact
// brute force, on the degenerate schools (few swimmers, collinear, coincident) and bad input.
#include "delaunay_test_support.hpp"

using namespace shoal::delaunay_test;


TEST(DelaunayReference, MatchesScipyNeighboursN64) {
  const auto ref = shoal::test::load_reference("static_N64_If0.01.json");
  const auto x = ref.at("x").get<std::vector<double>>();
  const auto y = ref.at("y").get<std::vector<double>>();
  const auto expected = ref.at("neighbours").get<Rows>();
  ASSERT_EQ(x.size(), 64u);
  ASSERT_EQ(expected.size(), 64u);
  const Rows rows = build_rows(x, y);
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i], expected[i]) << "swimmer " << i;
}

TEST(DelaunayBruteForce, EqualsEmptyCircleTrianglesOnRandomPoints) {
  for (const auto& [n, seed] : {std::pair{50, 1u}, std::pair{50, 2u}, std::pair{120, 3u},
                                std::pair{200, 4u}, std::pair{300, 5u}}) {
    SCOPED_TRACE("N = " + std::to_string(n) + ", seed " + std::to_string(seed));
    const GridPoints p = random_grid_points(n, seed);
    int triangles = 0;
    const Rows expected = brute_force_rows(p, &triangles);
    const Rows rows = build_rows(p.x, p.y);
    expect_well_formed(rows);
    for (int i = 0; i < n; ++i) EXPECT_EQ(rows[i], expected[i]) << "swimmer " << i;
    // Euler: a triangulation of n points with h hull corners has 2n - 2 - h triangles and
    // 3n - 3 - h edges; checks that the brute force found a whole triangulation.
    const int h = hull_vertices(p);
    std::size_t degree_sum = 0;
    for (const auto& r : rows) degree_sum += r.size();
    EXPECT_EQ(triangles, 2 * n - 2 - h);
    EXPECT_EQ(degree_sum, static_cast<std::size_t>(2 * (3 * n - 3 - h)));
  }
}

TEST(DelaunayStructure, SymmetricSortedNoSelfOnLargeRandomSchool) {
  const int n = 5000;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-40.0, 40.0);
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = u(rng);
    y[i] = u(rng);
  }
  const Rows rows = build_rows(x, y);
  expect_well_formed(rows);
  std::size_t degree_sum = 0;
  for (const auto& r : rows) {
    EXPECT_GE(r.size(), 2u);
    degree_sum += r.size();
  }
  // At most 3n - 6 edges; a random school has close to that.
  EXPECT_LE(degree_sum, static_cast<std::size_t>(2 * (3 * n - 6)));
  EXPECT_GT(degree_sum, static_cast<std::size_t>(2 * (3 * n - 200)));
}

TEST(DelaunayDegenerate, EmptyAndSingleSwimmer) {
  EXPECT_TRUE(build_rows({}, {}).empty());
  const Rows one = build_rows({0.5}, {-2.0});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_TRUE(one[0].empty());
}

TEST(DelaunayDegenerate, TwoSwimmersShareOneEdge) {
  const Rows rows = build_rows({0.0, 3.0}, {1.0, -1.0});
  EXPECT_EQ(rows, (Rows{{1}, {0}}));
}

TEST(DelaunayDegenerate, ThreeInATriangleAreAllNeighbours) {
  const Rows rows = build_rows({0.0, 1.0, 0.2}, {0.0, 0.1, 1.0});
  EXPECT_EQ(rows, (Rows{{1, 2}, {0, 2}, {0, 1}}));
}

TEST(DelaunayDegenerate, ThreeCollinearGiveTheChain) {
  // The middle one (index 0) separates the other two.
  const Rows rows = build_rows({1.0, 2.0, 0.0}, {1.0, 2.0, 0.0});
  EXPECT_EQ(rows, (Rows{{1, 2}, {0}, {0}}));
}

TEST(DelaunayDegenerate, TenCollinearInRandomOrderGiveTheSortedChain) {
  // Exactly collinear in doubles: y = 2 t - 3 with integer t, listed in a shuffled order.
  std::vector<int> t(10);
  std::iota(t.begin(), t.end(), -4);
  std::mt19937 rng(7);
  std::shuffle(t.begin(), t.end(), rng);
  std::vector<double> x, y;
  for (int v : t) {
    x.push_back(v);
    y.push_back(2.0 * v - 3.0);
  }
  const Rows rows = build_rows(x, y);
  std::vector<int> order(10);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return t[a] < t[b]; });
  Rows expected(10);
  for (int k = 0; k + 1 < 10; ++k) {
    expected[order[k]].push_back(order[k + 1]);
    expected[order[k + 1]].push_back(order[k]);
  }
  for (auto& r : expected) std::sort(r.begin(), r.end());
  EXPECT_EQ(rows, expected);
}

TEST(DelaunayCoincident, EqualPositionsThrowWithBothIndices) {
  const GridPoints p = random_grid_points(40, 11);
  auto x = p.x, y = p.y;
  x[17] = x[3];
  y[17] = y[3];
  try {
    build_rows(x, y);
    FAIL() << "no exception";
  } catch (const shoal::CoincidentSwimmers& e) {
    EXPECT_EQ(e.first, 3);
    EXPECT_EQ(e.second, 17);
    EXPECT_STREQ(e.what(), "swimmers 3 and 17 are at the same position");
  }
}

TEST(DelaunayCoincident, TwoEqualSwimmersThrow) {
  try {
    build_rows({1.0, 1.0}, {2.0, 2.0});
    FAIL() << "no exception";
  } catch (const shoal::CoincidentSwimmers& e) {
    EXPECT_EQ(e.first, 0);
    EXPECT_EQ(e.second, 1);
  }
}

TEST(DelaunayCoincident, NearCoincidentDoNotThrowAndAreNeighbours) {
  const GridPoints p = random_grid_points(40, 12);
  auto x = p.x, y = p.y;
  x[17] = x[3] + 1e-12;
  y[17] = y[3];
  Rows rows;
  ASSERT_NO_THROW(rows = build_rows(x, y));
  expect_well_formed(rows);
  // A nearest neighbour is always a Delaunay neighbour.
  EXPECT_TRUE(std::binary_search(rows[3].begin(), rows[3].end(), 17));
  EXPECT_TRUE(std::binary_search(rows[17].begin(), rows[17].end(), 3));
}

TEST(DelaunayReuse, RebuildWithOtherSizesOnTheSameObjects) {
  shoal::DelaunayNeighbours dn;
  Graph graph;
  for (const auto& [n, seed] : {std::pair{200, 21u}, std::pair{50, 22u}, std::pair{300, 23u},
                                std::pair{3, 24u}, std::pair{0, 25u}, std::pair{120, 26u}}) {
    SCOPED_TRACE("N = " + std::to_string(n));
    const GridPoints p = random_grid_points(n, seed);
    const Rows reused = build_rows(dn, p.x, p.y, graph);
    EXPECT_EQ(reused, build_rows(p.x, p.y));  // a fresh object
  }
}

TEST(DelaunayReuse, MovedObjectStillBuilds) {
  const GridPoints p = random_grid_points(30, 31);
  shoal::DelaunayNeighbours a;
  Graph graph;
  const Rows first = build_rows(a, p.x, p.y, graph);
  shoal::DelaunayNeighbours b(std::move(a));
  EXPECT_EQ(build_rows(b, p.x, p.y, graph), first);
}

TEST(DelaunayInvariance, TranslationAndQuarterTurnKeepTheGraph) {
  // Grid points shifted by dyadic amounts and turned by 90 degrees stay exact doubles.
  const GridPoints p = random_grid_points(500, 41);
  const Rows rows = build_rows(p.x, p.y);
  std::vector<double> tx(p.x), ty(p.y), rx(p.x), ry(p.y);
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    tx[i] = p.x[i] + 3.5;
    ty[i] = p.y[i] - 1.25;
    rx[i] = -p.y[i];
    ry[i] = p.x[i];
  }
  EXPECT_EQ(build_rows(tx, ty), rows);
  EXPECT_EQ(build_rows(rx, ry), rows);
}

TEST(DelaunayInput, MismatchedLengthsAndNonFinitePositionsAreRefused) {
  shoal::DelaunayNeighbours dn;
  Graph graph;
  EXPECT_THROW(dn.build(to_view({0.0, 1.0}, "x"), to_view({0.0}, "y"), graph), std::invalid_argument);
  EXPECT_THROW(dn.build(to_view({0.0, std::nan("")}, "x"), to_view({0.0, 1.0}, "y"), graph),
               std::domain_error);
}
