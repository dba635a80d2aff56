// Neighbour search: the cell-list pair loop finds exactly the pairs the brute-force loop finds,
// each once, on random sets with and without periodic sides and walls (ghosts included).
#include "sim/cell_list.hpp"
#include "sim/mirror_particles.hpp"
#include "sim/sph_sums.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <utility>

namespace sph {
namespace {

template <int D>
std::vector<Vec<D>> random_points(std::size_t n, const Box<D>& box, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec<D>> x(n);
  for (auto& p : x)
    for (int k = 0; k < D; ++k) p[k] = box.lo[k] + u(rng) * (box.hi[k] - box.lo[k]);
  return x;
}

template <int D>
using PairSet = std::set<std::pair<int, int>>;

template <int D>
void check_against_brute_force(const Sides<D>& sides, std::size_t n, double h, unsigned seed) {
  Box<D> box;
  for (int k = 0; k < D; ++k) {
    box.lo[k] = -0.3 * (k + 1);
    box.hi[k] = 0.7 + 0.2 * k;
  }
  auto real = random_points<D>(n, box, seed);
  GhostSet<D> ghosts;
  build_ghosts<D>(real, box, sides, 2 * h, ghosts);
  std::vector<Vec<D>> all = real;
  all.insert(all.end(), ghosts.r.begin(), ghosts.r.end());

  Box<D> bounds = box;
  for (int k = 0; k < D; ++k) {
    bounds.lo[k] -= 2 * h;
    bounds.hi[k] += 2 * h;
  }
  CellList<D> cl;
  cl.build(all, bounds, 2 * h);

  PairSet<D> fast, slow;
  int fast_count = 0;
  // The pair loop runs on several threads: the checks and the set are guarded.
  cl.for_each_pair(all, n, 2 * h, [&](int a, int b, const Vec<D>& rab, double r) {
#pragma omp critical
    {
      EXPECT_LT(static_cast<std::size_t>(a), n) << "a must be real";
      EXPECT_NEAR((all[a] - all[b] - rab).norm(), 0.0, 1e-15);
      EXPECT_NEAR(rab.norm(), r, 1e-15);
      fast.insert({std::min(a, b), std::max(a, b)});
      ++fast_count;
    }
  });
  for_each_pair_brute_force<D>(all, n, 2 * h, [&](int a, int b, const Vec<D>&, double) {
    slow.insert({std::min(a, b), std::max(a, b)});
  });
  EXPECT_EQ(fast_count, static_cast<int>(fast.size())) << "a pair was visited twice";
  EXPECT_EQ(fast, slow);
  EXPECT_GT(slow.size(), n) << "test set too sparse to mean anything";

  // The pair list replays the loop exactly: the same pairs in the same order with the same
  // arguments (one thread), and per-particle sums equal bit for bit on several threads.
  cl.list_pairs(all, n, 2 * h);
  using Visit = std::tuple<int, int, double, double>;
  std::vector<Visit> direct, listed;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  cl.for_each_pair(all, n, 2 * h, [&](int a, int b, const Vec<D>& rab, double r) {
    direct.emplace_back(a, b, rab[0], r);
  });
  cl.for_each_listed_pair(all, [&](int a, int b, const Vec<D>& rab, double r) {
    listed.emplace_back(a, b, rab[0], r);
  });
  // The portable listing loop gives the same list (the AVX2 one is the default in 2-D).
  cl.use_portable_pair_list(true);
  cl.list_pairs(all, n, 2 * h);
  std::vector<Visit> portable;
  cl.for_each_listed_pair(all, [&](int a, int b, const Vec<D>& rab, double r) {
    portable.emplace_back(a, b, rab[0], r);
  });
  cl.use_portable_pair_list(false);
  cl.list_pairs(all, n, 2 * h);
  omp_set_num_threads(saved);
  EXPECT_EQ(direct, listed);
  EXPECT_EQ(direct, portable);
  std::vector<double> s1(n, 0.0), s2(n, 0.0);
  auto into = [&](std::vector<double>& sum) {
    return [&](int a, int b, const Vec<D>& rab, double r) {
      sum[static_cast<std::size_t>(a)] += r * rab[0];
      if (static_cast<std::size_t>(b) < n) sum[static_cast<std::size_t>(b)] -= r * rab[0];
    };
  };
  cl.for_each_pair(all, n, 2 * h, into(s1));
  cl.for_each_listed_pair(all, into(s2));
  EXPECT_EQ(s1, s2);

  // The evaluators replayed four pairs at a time (the AVX2 replay of DensitySum and ViscousSum,
  // 2-D) give the sums of their scalar calls bit for bit.
  const CubicSpline<D> w(h);
  std::vector<double> m(all.size()), mu(all.size(), 0.01), rho(all.size()), p(all.size(), 0.0);
  std::vector<Vec<D>> u(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    m[i] = 1.0 + 0.1 * std::sin(static_cast<double>(i));
    rho[i] = 1.0 + 0.05 * std::cos(static_cast<double>(i));
    for (int k = 0; k < D; ++k) u[i][k] = std::sin(3.0 * all[i][k] + k);
  }
  std::vector<double> d1(all.size(), 0.0), d2(all.size(), 0.0);
  std::vector<Vec<D>> a1(all.size(), Vec<D>::Zero()), a2(all.size(), Vec<D>::Zero());
  const DensitySum<D> dens1{w, m, d1, n, false}, dens2{w, m, d2, n, false};
  const MomentumSum<D> mom1{w, u, m, rho, p, mu, a1, n, 1e-4, false};
  const MomentumSum<D> mom2{w, u, m, rho, p, mu, a2, n, 1e-4, false};
  cl.for_each_listed_pair(all, dens1);
  cl.for_each_listed_pair(all, ViscousSum<D>{mom1});
  cl.use_portable_pair_list(true);
  cl.for_each_listed_pair(all, dens2);
  cl.for_each_listed_pair(all, ViscousSum<D>{mom2});
  cl.use_portable_pair_list(false);
  EXPECT_EQ(d1, d2);
  EXPECT_EQ(a1, a2);
}

template <int D>
Sides<D> all_sides(SideKind kind) {
  Sides<D> s;
  for (auto& axis : s)
    for (auto& side : axis) side.kind = kind;
  return s;
}

TEST(NeighbourSearch, MatchesBruteForce1D) {
  check_against_brute_force<1>(all_sides<1>(SideKind::NoSlip), 300, 0.01, 1);
  check_against_brute_force<1>(all_sides<1>(SideKind::Periodic), 300, 0.01, 2);
}

TEST(NeighbourSearch, MatchesBruteForce2DWalls) {
  check_against_brute_force<2>(all_sides<2>(SideKind::NoSlip), 1500, 0.03, 3);
}

TEST(NeighbourSearch, MatchesBruteForce2DPeriodic) {
  check_against_brute_force<2>(all_sides<2>(SideKind::Periodic), 1500, 0.03, 4);
}

TEST(NeighbourSearch, MatchesBruteForce2DPeriodicXWallsY) {
  auto s = all_sides<2>(SideKind::NoSlip);
  s[0][0].kind = s[0][1].kind = SideKind::Periodic;
  check_against_brute_force<2>(s, 1500, 0.03, 5);
}

TEST(NeighbourSearch, MatchesBruteForce3D) {
  auto s = all_sides<3>(SideKind::FreeSlip);
  s[1][0].kind = s[1][1].kind = SideKind::Periodic;
  check_against_brute_force<3>(s, 1500, 0.06, 6);
}

TEST(NeighbourSearch, PointQueryMatchesBruteForce) {
  Box<2> box;
  auto x = random_points<2>(2000, box, 9);
  CellList<2> cl;
  cl.build(x, box, 0.05);
  auto q = random_points<2>(50, box, 10);
  for (const auto& p : q) {
    std::set<int> fast, slow;
    cl.for_each_near(x, p, 0.05, [&](int b, const Vec<2>&, double) { fast.insert(b); });
    for (std::size_t b = 0; b < x.size(); ++b)
      if ((p - x[b]).norm() < 0.05) slow.insert(static_cast<int>(b));
    EXPECT_EQ(fast, slow);
  }
}

TEST(Ghosts, PeriodicCopiesAreShiftedAndKeepVelocity) {
  Box<2> box;
  Sides<2> s = all_sides<2>(SideKind::Periodic);
  std::vector<Vec<2>> x{Vec<2>(0.01, 0.5)};
  GhostSet<2> g;
  build_ghosts<2>(x, box, s, 0.1, g);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_NEAR(g.r[0][0], 1.01, 1e-15);
  EXPECT_EQ(g.velocity(0, Vec<2>(3, 4)), Vec<2>(3, 4));
}

TEST(Ghosts, CornerGetsDoublyMirroredParticle) {
  Box<2> box;
  Sides<2> s = all_sides<2>(SideKind::NoSlip);
  s[1][1].velocity = Vec<2>(1, 0);  // moving lid
  std::vector<Vec<2>> x{Vec<2>(0.02, 0.97)};
  GhostSet<2> g;
  build_ghosts<2>(x, box, s, 0.1, g);
  ASSERT_EQ(g.size(), 3u);  // across x = 0, across y = 1, and the corner
  bool corner = false;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (std::abs(g.r[i][0] + 0.02) < 1e-15 && std::abs(g.r[i][1] - 1.03) < 1e-15) {
      corner = true;
      // Two no-slip mirrors: sign +1; the offset averages both orders of mirroring (0 here).
      EXPECT_EQ(g.velocity(i, Vec<2>(0.3, 0.1)), Vec<2>(0.3, 0.1));
    }
  EXPECT_TRUE(corner);
}

}  // namespace
}  // namespace sph
