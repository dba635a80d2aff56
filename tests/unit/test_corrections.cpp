// The two pressure corrections on the auxiliary mesh, applied once: the divergence projection
// (eq. 3.4) removes the divergence of a velocity field, the density correction (eq. 3.12) evens out
// the density of a perturbed lattice, and the factors are computed once per run.
#include "sim/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace sph {
namespace {

constexpr double kPi = std::numbers::pi;

SolverParams<2> box_params(int n, bool periodic, Scheme scheme) {
  SolverParams<2> p;
  p.h = 1.3 / n;
  p.nu = 0.01;
  p.scheme = scheme;
  p.velocity_scale = 1;
  p.aux_spacing = 1.0 / n;
  if (periodic)
    for (auto& axis : p.sides)
      for (auto& side : axis) side.kind = SideKind::Periodic;
  return p;
}

Particles<2> lattice(int n, double jitter, unsigned seed) {
  Particles<2> ps;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dx = 1.0 / n;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      ps.push_back(Vec<2>((i + 0.5 + jitter * u(rng)) * dx, (j + 0.5 + jitter * u(rng)) * dx),
                   Vec<2>::Zero(), dx * dx, 1.0, 0, j * n + i);
  return ps;
}

// A random smooth velocity field made of a few Fourier modes; with walls, each mode has zero normal
// component on the walls (u ~ sin(m pi x), v ~ sin(n pi y)).
void random_modes(Particles<2>& ps, bool periodic, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  struct Mode {
    int m, n;
    double a, b, pa, pb;
  };
  std::vector<Mode> modes;
  for (int m = 1; m <= 2; ++m)
    for (int n = 1; n <= 2; ++n) modes.push_back({m, n, g(rng), g(rng), g(rng), g(rng)});
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const double x = ps.r[k][0], y = ps.r[k][1];
    Vec<2> u = Vec<2>::Zero();
    for (const auto& md : modes) {
      if (periodic) {
        u[0] += md.a * std::sin(2 * kPi * (md.m * x + md.n * y) + md.pa);
        u[1] += md.b * std::sin(2 * kPi * (md.n * x - md.m * y) + md.pb);
      } else {
        u[0] += md.a * std::sin(md.m * kPi * x) * std::cos(md.n * kPi * y);
        u[1] += md.b * std::cos(md.m * kPi * x) * std::sin(md.n * kPi * y);
      }
    }
    ps.u[k] = u;
  }
}

double projection_reduction(bool periodic, int passes) {
  const int n = 48;
  auto ps = lattice(n, 0.0, 1);
  random_modes(ps, periodic, 7);
  auto p = box_params(n, periodic, Scheme::Projection);
  p.projection_passes = passes;
  Solver<2> s(p, ps);
  const double before = s.mesh_divergence_rms();
  s.apply_projection(1e-3);
  const double after = s.mesh_divergence_rms();
  ::testing::Test::RecordProperty("divergence_reduction", std::to_string(before / after));
  return before / after;
}

// The modes of the walled box (sin(m pi x), m <= 2) are long against the kernel: one pass
// suffices. The periodic modes are twice as short (k h up to 0.5): the SPH divergence and the
// mesh Laplacian disagree by O((k h)^2), so one pass removes about 97 % and a second pass the
// rest; each pass must shrink the residual by a large factor.
TEST(Projection, OnePassRemovesTheDivergenceOfASmoothRandomFieldWithWalls) {
  EXPECT_GT(projection_reduction(false, 1), 100.0);
}
TEST(Projection, TwoPassesRemoveTheDivergenceOfAShorterRandomFieldPeriodic) {
  EXPECT_GT(projection_reduction(true, 2), 100.0);
}
TEST(Projection, EachPassShrinksTheResidual) {
  const double one = projection_reduction(true, 1), two = projection_reduction(true, 2);
  EXPECT_GT(one, 10.0);
  EXPECT_GT(two, 5.0 * one);
}

// A lattice perturbed by a smooth displacement field (a few modes; with walls, zero normal
// displacement on the walls). Disorder below the mesh spacing cannot be seen by the mesh: the
// correction is a mesh-scale one.
Particles<2> smoothly_perturbed_lattice(int n, bool periodic, double amplitude, unsigned seed) {
  auto ps = lattice(n, 0.0, 1);
  random_modes(ps, periodic, seed);  // a smooth field in ps.u, used as displacement
  double umax = 0;
  for (const auto& u : ps.u) umax = std::max(umax, u.norm());
  for (std::size_t k = 0; k < ps.size(); ++k) {
    ps.r[k] += (amplitude / n / umax) * ps.u[k];
    ps.u[k].setZero();
  }
  return ps;
}

void check_density_correction(bool periodic) {
  const int n = 48;
  Solver<2> s(box_params(n, periodic, Scheme::ProjectionDensity),
              smoothly_perturbed_lattice(n, periodic, 0.3, 3));
  const double before = s.mesh_density_rms();
  s.apply_density_correction();
  const double after = s.mesh_density_rms();
  ::testing::Test::RecordProperty("density_rms_reduction", std::to_string(before / after));
  EXPECT_GT(before / after, 10.0) << "before " << before << " after " << after;
}

TEST(DensityCorrection, EvensOutAPerturbedLatticePeriodic) { check_density_correction(true); }
TEST(DensityCorrection, EvensOutAPerturbedLatticeWithWalls) { check_density_correction(false); }

TEST(Corrections, FactorsAreComputedOncePerRun) {
  const int n = 20;
  auto p = box_params(n, false, Scheme::ProjectionDensity);
  p.sides[1][1].velocity = Vec<2>(1, 0);
  Solver<2> s(p, lattice(n, 0.0, 1));
  const int after_setup = s.poisson_factorisations();
  // The filled box's solves (and the PCG's preconditioner) are separable
  // (sim/separable_poisson.hpp).
  EXPECT_EQ(after_setup, 0) << "no factor for (3.4) nor for (3.12)";
  for (int i = 0; i < 20; ++i) s.step();
  EXPECT_EQ(s.poisson_factorisations(), after_setup) << "no refactorisation during the steps";
}

}  // namespace
}  // namespace sph
