// Direct tests of the pair evaluators of the SPH sums (sim/sph_sums.hpp): a pair evaluated both
// ways gives the same sums (F_ab = -F_ba), a ghost partner accumulates nothing, and the forces of
// a random periodic set conserve momentum to round-off.
#include "sim/solver.hpp"
#include "sim/sph_sums.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace sph {
namespace {

// Two particles (indices 0 and 1), optionally followed by a ghost copy of particle 1 (index 2),
// with unequal masses, densities, pressures, viscosities and velocities.
template <int D>
struct TwoParticles {
  std::vector<Vec<D>> x, u;
  std::vector<double> m{0.011, 0.0093, 0.0093}, rho{1.02, 0.97, 0.97}, p{3.1, 1.7, 1.7},
      mu{0.012, 0.019, 0.019};
  std::vector<Vec<D>> acc;
  std::vector<double> sum;
  CubicSpline<D> w{0.1};
  std::size_t n_real = 2;
  double eta2 = 0.01 * 0.1 * 0.1;

  TwoParticles() {
    Vec<D> xa, xb, ua, ub;
    for (int k = 0; k < D; ++k) {
      xa[k] = 0.3 + 0.01 * k;
      xb[k] = 0.3 + 0.07 - 0.03 * k;  // within the support 2h = 0.2
      ua[k] = 0.5 - 0.2 * k;
      ub[k] = -0.1 + 0.3 * k;
    }
    x = {xa, xb, xb};
    u = {ua, ub, ub};
    reset();
  }
  void reset() {
    acc.assign(3, Vec<D>::Zero());
    sum.assign(3, 0.0);
  }
  Vec<D> rab(int a, int b) const { return x[a] - x[b]; }
  double r(int a, int b) const { return rab(a, b).norm(); }
  MomentumSum<D> momentum(bool with_pressure) {
    return {w, u, m, rho, p, mu, acc, n_real, eta2, with_pressure};
  }
};

template <int D>
void expect_vec_near(const Vec<D>& a, const Vec<D>& b, double tol) {
  for (int k = 0; k < D; ++k) EXPECT_NEAR(a[k], b[k], tol * (std::abs(b[k]) + 1e-300)) << k;
}

template <int D>
void check_momentum_antisymmetry(bool with_pressure) {
  TwoParticles<D> t;
  ASSERT_LT(t.r(0, 1), t.w.support());
  const auto f = t.momentum(with_pressure);
  f(0, 1, t.rab(0, 1), t.r(0, 1));
  const std::vector<Vec<D>> ab = t.acc;
  t.reset();
  f(1, 0, t.rab(1, 0), t.r(1, 0));
  const std::vector<Vec<D>> ba = t.acc;
  // The pair term is nonzero and the same whichever particle comes first.
  EXPECT_GT(ab[0].norm(), 0.0);
  expect_vec_near<D>(ab[0], ba[0], 1e-15);
  expect_vec_near<D>(ab[1], ba[1], 1e-15);
  // F_ab = -F_ba: m_a acc_a = -m_b acc_b.
  expect_vec_near<D>(t.m[0] * ab[0], Vec<D>(-t.m[1] * ab[1]), 1e-15);
}

TEST(PairEvaluators, MomentumSumIsAntisymmetric) {
  check_momentum_antisymmetry<1>(true);
  check_momentum_antisymmetry<2>(true);
  check_momentum_antisymmetry<3>(true);
}

TEST(PairEvaluators, MomentumSumWithoutPressureIsAntisymmetric) {
  check_momentum_antisymmetry<2>(false);
  check_momentum_antisymmetry<3>(false);
}

template <int D>
void check_viscous_sum() {
  TwoParticles<D> t;
  const ViscousSum<D> v{t.momentum(false)};
  v(0, 1, t.r(0, 1));
  const std::vector<Vec<D>> ab = t.acc;
  t.reset();
  v(1, 0, t.r(1, 0));
  expect_vec_near<D>(ab[0], t.acc[0], 1e-15);
  expect_vec_near<D>(ab[1], t.acc[1], 1e-15);
  expect_vec_near<D>(t.m[0] * ab[0], Vec<D>(-t.m[1] * ab[1]), 1e-15);
  // The viscous term pulls a towards b's velocity: acc_a . (u_b - u_a) > 0.
  EXPECT_GT(ab[0].dot(t.u[1] - t.u[0]), 0.0);
  // ViscousSum is MomentumSum without the pressure term.
  t.reset();
  t.momentum(false)(0, 1, t.rab(0, 1), t.r(0, 1));
  expect_vec_near<D>(ab[0], t.acc[0], 0.0);
  expect_vec_near<D>(ab[1], t.acc[1], 0.0);
}

TEST(PairEvaluators, ViscousSumIsAntisymmetric) {
  check_viscous_sum<1>();
  check_viscous_sum<2>();
  check_viscous_sum<3>();
}

template <int D>
void check_density_sum(bool number_density) {
  TwoParticles<D> t;
  const DensitySum<D> d{t.w, t.m, t.sum, t.n_real, number_density};
  d(0, 1, t.rab(0, 1), t.r(0, 1));
  const std::vector<double> ab = t.sum;
  t.reset();
  d(1, 0, t.r(1, 0));
  EXPECT_EQ(ab, t.sum);
  const double wab = t.w.value(t.r(0, 1));
  EXPECT_GT(wab, 0.0);
  EXPECT_DOUBLE_EQ(ab[0], number_density ? wab : t.m[1] * wab);
  EXPECT_DOUBLE_EQ(ab[1], number_density ? wab : t.m[0] * wab);
}

TEST(PairEvaluators, DensitySumIsSymmetric) {
  for (bool nd : {false, true}) {
    check_density_sum<1>(nd);
    check_density_sum<2>(nd);
    check_density_sum<3>(nd);
  }
}

// A ghost partner (index >= n_real) receives nothing; the real particle gets what it gets from
// the real original.
TEST(PairEvaluators, GhostPartnerAccumulatesNothing) {
  TwoParticles<2> t;
  t.momentum(true)(0, 1, t.rab(0, 1), t.r(0, 1));
  const Vec<2> from_real = t.acc[0];
  t.reset();
  t.momentum(true)(0, 2, t.rab(0, 2), t.r(0, 2));
  EXPECT_EQ(t.acc[0], from_real);
  EXPECT_EQ(t.acc[2], Vec<2>::Zero());
  EXPECT_EQ(t.acc[1], Vec<2>::Zero());
  const DensitySum<2> d{t.w, t.m, t.sum, t.n_real, false};
  d(0, 2, t.r(0, 2));
  EXPECT_GT(t.sum[0], 0.0);
  EXPECT_EQ(t.sum[2], 0.0);
}

// A wcsph solver on a box periodic on all sides with no body force: the forces are internal, so
// sum_a m_a acc_a vanishes to round-off (relative to sum_a |m_a acc_a|), with random positions
// and velocities.
// Returns |sum_a m_a acc_a| / sum_a |m_a acc_a| for the first step's accelerations.
template <int D>
double momentum_imbalance(std::uint64_t seed, double nu, double body_force = 0.0) {
  SolverParams<D> p;
  for (int k = 0; k < D; ++k)
    for (int s = 0; s < 2; ++s) p.sides[k][s].kind = SideKind::Periodic;
  const int per_axis = D == 1 ? 200 : D == 2 ? 16 : 7;
  std::size_t n = 1;
  for (int k = 0; k < D; ++k) n *= per_axis;
  const double dx = 1.0 / per_axis;
  p.h = 1.3 * dx;
  p.rho0 = 1.0;
  p.nu = nu;
  p.scheme = Scheme::Wcsph;
  p.eos = Eos::Tait;
  p.sound_speed = 10.0;
  p.dt = 1e-6;
  p.velocity_scale = 1.0;
  p.gravity = Vec<D>::Constant(body_force);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(0.0, 1.0), vel(-1.0, 1.0), mass(0.5, 1.5);
  Particles<D> ps;
  for (std::size_t a = 0; a < n; ++a) {
    Vec<D> x, u;
    for (int k = 0; k < D; ++k) x[k] = pos(rng), u[k] = vel(rng);
    ps.push_back(x, u, mass(rng) * std::pow(dx, D), 1.0, 0, static_cast<std::int64_t>(a));
  }
  Solver<D> solver(p, ps);
  solver.step();
  const auto& acc = solver.accelerations();
  const auto& m = solver.particles().m;
  EXPECT_EQ(acc.size(), n);
  Vec<D> total = Vec<D>::Zero();
  double magnitude = 0.0;
  for (std::size_t a = 0; a < acc.size(); ++a) {
    total += m[a] * acc[a];
    magnitude += (m[a] * acc[a]).norm();
  }
  EXPECT_GT(magnitude, 0.0);
  return total.norm() / magnitude;
}

TEST(PairEvaluators, MomentumConservedOnARandomPeriodicSet) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    EXPECT_LE(momentum_imbalance<1>(seed, 0.01), 1e-13) << "1-D, seed " << seed;
    EXPECT_LE(momentum_imbalance<2>(seed, 0.01), 1e-13) << "2-D, seed " << seed;
    EXPECT_LE(momentum_imbalance<3>(seed, 0.01), 1e-13) << "3-D, seed " << seed;
    EXPECT_LE(momentum_imbalance<2>(seed, 0.0), 1e-13) << "2-D inviscid, seed " << seed;
  }
  // The check is not vacuous: an external force (a body force) shows as an imbalance.
  EXPECT_GT(momentum_imbalance<2>(1, 0.01, 0.01), 1e-6);
}

}  // namespace
}  // namespace sph
