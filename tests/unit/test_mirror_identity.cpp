// The mirror identity, paper eq. (4.3): with mirror particles U_b' = 2 U_w - U_b (no-slip), the SPH
// velocity interpolated at a wall equals the wall velocity, whatever the particle velocities. Also
// the free-slip mirror: zero normal velocity at the wall, tangential velocity free.
#include "sim/solver.hpp"

#include <gtest/gtest.h>

#include <random>

namespace sph {
namespace {

Particles<2> jittered_lattice(int n, double jitter, unsigned seed) {
  Particles<2> ps;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dx = 1.0 / n;
  long id = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      Vec<2> x((i + 0.5 + jitter * u(rng)) * dx, (j + 0.5 + jitter * u(rng)) * dx);
      Vec<2> v(u(rng), u(rng));  // arbitrary velocities
      ps.push_back(x, v, dx * dx, 1.0, 0, id++);
    }
  return ps;
}

SolverParams<2> cavity_params(int n, SideKind lid_kind) {
  SolverParams<2> p;
  p.h = 1.3 / n;
  p.nu = 0.01;
  p.scheme = Scheme::Wcsph;
  p.sound_speed = 10;
  p.velocity_scale = 1;
  p.sides[1][1].kind = lid_kind;
  p.sides[1][1].velocity = Vec<2>(1.0, 0.0);
  return p;
}

TEST(MirrorIdentity, SphVelocityAtANoSlipWallEqualsTheWallVelocity) {
  const int n = 30;
  Solver<2> s(cavity_params(n, SideKind::NoSlip), jittered_lattice(n, 0.3, 11));
  std::vector<Vec<2>> top, bottom;
  for (int i = 1; i < 20; ++i) {
    // Away from the corners, where two walls meet (eq. 4.3 holds for one flat wall).
    const double x = 0.1 + 0.8 * i / 20.0;
    top.push_back(Vec<2>(x, 1.0));
    bottom.push_back(Vec<2>(x, 0.0));
  }
  for (const auto& u : s.interpolate_velocity(top)) {
    EXPECT_NEAR(u[0], 1.0, 1e-12);
    EXPECT_NEAR(u[1], 0.0, 1e-12);
  }
  for (const auto& u : s.interpolate_velocity(bottom)) EXPECT_NEAR(u.norm(), 0.0, 1e-12);
}

TEST(MirrorIdentity, FreeSlipWallHasZeroNormalVelocityOnly) {
  const int n = 30;
  Solver<2> s(cavity_params(n, SideKind::FreeSlip), jittered_lattice(n, 0.3, 12));
  std::vector<Vec<2>> top;
  for (int i = 1; i < 20; ++i) top.push_back(Vec<2>(0.1 + 0.8 * i / 20.0, 1.0));
  double tangential = 0;
  for (const auto& u : s.interpolate_velocity(top)) {
    EXPECT_NEAR(u[1], 0.0, 1e-12);
    tangential += std::abs(u[0]);
  }
  EXPECT_GT(tangential, 0.1) << "free slip must not impose the tangential velocity";
}

TEST(MirrorIdentity, DensityNearAWallIsCompleteOnALattice) {
  // With mirrors, a particle next to a wall sees a full kernel: its summed density equals that of
  // an interior particle on a regular lattice.
  const int n = 40;
  Solver<2> s(cavity_params(n, SideKind::NoSlip), jittered_lattice(n, 0.0, 1));
  const auto& rho = s.particles().rho;
  const double interior = rho[static_cast<std::size_t>(n / 2 * n + n / 2)];
  for (double r : rho) EXPECT_NEAR(r, interior, 1e-12 * interior);
}

}  // namespace
}  // namespace sph
