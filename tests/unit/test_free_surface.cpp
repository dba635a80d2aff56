// Free surfaces (sim/free_surface.hpp and what uses it): the detection of the surface particles.
#include "sim/equation_of_state.hpp"
#include "sim/free_surface.hpp"
#include "sim/solver.hpp"

#include "sim/surface_cells.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace sph {
namespace {

constexpr int kN = 20;
constexpr double kDx = 1.0 / kN;

// A lattice column of ni x nj particles in the corner (0, 0) of the unit box, walls all round.
Particles<2> column(int ni, int nj) {
  Particles<2> ps;
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i)
      ps.push_back(Vec<2>((i + 0.5) * kDx, (j + 0.5) * kDx), Vec<2>::Zero(), kDx * kDx, 1.0, 0,
                   j * ni + i);
  return ps;
}

std::vector<std::int32_t> flags(const Particles<2>& ps, double h_factor) {
  SolverParams<2> p;
  p.h = h_factor * kDx;
  const CubicSpline<2> w(p.h);
  StepTimings t;
  Neighbourhood<2> nb(p, w, t);
  nb.set_cell_bounds(Box<2>{Vec<2>::Constant(-w.support()), Vec<2>::Constant(1 + w.support())});
  nb.build(ps);
  return free_surface_flags<2>(position_divergence(nb, w));
}

// On a lattice column against the left wall and the floor: the top row and the right column are
// the surface; the walls' mirrors keep the rows along them inside. With h = 1.3 dx (the default)
// that is all; a wider kernel sees the convex corner's emptiness from one row further in too.
TEST(FreeSurface, TheOuterRowsOfAColumnAndNotTheWalls) {
  for (double hf : {1.3, 1.6, 2.0}) {
    const int ni = 8, nj = 12;
    const auto ps = column(ni, nj);
    const auto f = flags(ps, hf);
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const bool outer = i == ni - 1 || j == nj - 1;
        const bool near_corner = hf > 1.3 && i >= ni - 3 && j >= nj - 3;
        const std::int32_t v = f[static_cast<std::size_t>(j * ni + i)];
        if (outer || !near_corner) {
          EXPECT_EQ(v, outer ? 1 : 0) << "h = " << hf << " dx, particle (" << i << ", " << j << ")";
        }
      }
  }
}

// A box full of fluid has no surface; a lone particle (spray) is all surface.
TEST(FreeSurface, NoneInAFullBoxAndALoneParticleIsSurface) {
  for (std::int32_t v : flags(column(kN, kN), 1.3)) EXPECT_EQ(v, 0);
  Particles<2> one;
  one.push_back(Vec<2>(0.5, 0.5), Vec<2>::Zero(), kDx * kDx, 1.0, 0, 0);
  EXPECT_EQ(flags(one, 1.3)[0], 1);
}

}  // namespace
}  // namespace sph

namespace sph {
namespace {

// A manufactured solution with a free boundary: on the unit square, phi = cos(pi x) cos(pi y / 2)
// (zero normal derivative at the walls x = 0, 1 and y = 0) in the cells below the curve
// y_s(x) = 0.6 + 0.2 sin(2 pi x), the cells above Empty with phi's values there (SurfaceCells::lift
// and the solver's phi = 0 at Empty cells), q = lap phi. The error at the Fluid cells falls at
// second order with the spacing.
double manufactured_error(int n) {
  const double pi = std::numbers::pi;
  const AuxMesh<2> mesh(Box<2>{}, 1.0 / n, {false, false});
  std::vector<double> fraction(mesh.size()), exact(mesh.size()), q(mesh.size());
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    const Vec<2> x = mesh.centre(c);
    fraction[c] = x.y() < 0.6 + 0.2 * std::sin(2 * pi * x.x()) ? 1.0 : 0.0;
    exact[c] = std::cos(pi * x.x()) * std::cos(0.5 * pi * x.y());
    q[c] = -1.25 * pi * pi * exact[c];
  }
  SurfaceCells<2> cells;
  cells.classify(mesh, fraction, 0.0);
  cells.lift(mesh, exact, 1.0, q);
  PoissonSolver<2> solver(mesh);
  solver.set_constant_coefficient(1.0);
  solver.set_geometry(cells.geometry);
  std::vector<double> phi(mesh.size());
  solver.solve(q, phi);
  double worst = 0;
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    if (cells.fluid(c)) {
      worst = std::max(worst, std::abs(phi[c] - exact[c]));
    } else {
      EXPECT_EQ(phi[c], 0.0);  // the solver's Empty cells
    }
  }
  return worst;
}

TEST(FreeSurface, ManufacturedPoissonSolutionWithAFreeBoundaryConverges) {
  const double e20 = manufactured_error(20), e40 = manufactured_error(40),
               e80 = manufactured_error(80);
  EXPECT_LT(e40, 1e-2);
  EXPECT_GT(e20 / e40, 3.0) << e20 << " " << e40;
  EXPECT_GT(e40 / e80, 3.0) << e40 << " " << e80;
}

}  // namespace
}  // namespace sph

namespace sph {
namespace {

// wcsph with the continuity density (params.continuity_density): a column 1 wide and 0.5 deep in
// the unit box, walls all round, under gravity, c = 10 (g H)^(1/2).
SolverParams<2> wcsph_column_params(bool continuity) {
  SolverParams<2> p;
  p.h = 1.3 * kDx;
  p.spacing = kDx;
  p.rho0 = 1000.0;
  p.nu = 0.01;
  p.gravity = Vec<2>(0.0, -9.81);
  p.scheme = Scheme::Wcsph;
  p.sound_speed = 10.0 * std::sqrt(9.81 * 0.5);
  p.velocity_scale = std::sqrt(9.81 * 0.5);
  p.free_surface = true;
  p.continuity_density = continuity;
  return p;
}

Particles<2> water_column(const SolverParams<2>& p, bool hydrostatic) {
  Particles<2> ps = column(kN, kN / 2);
  for (std::size_t a = 0; a < ps.size(); ++a) {
    ps.m[a] = p.rho0 * kDx * kDx;
    ps.rho[a] = p.rho0;
  }
  if (hydrostatic) set_hydrostatic_densities<2>(ps, p, kDx);
  return ps;
}

// Tait's inverse of rho0 g d, d the depth below the column's top (the top row's d is dx / 2).
TEST(FreeSurface, HydrostaticDensitiesGiveTheHydrostaticTaitPressure) {
  const SolverParams<2> p = wcsph_column_params(true);
  const Particles<2> ps = water_column(p, true);
  const double c2 = p.sound_speed * p.sound_speed;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    const double tait = p.rho0 * c2 / 7.0 * (std::pow(ps.rho[a] / p.rho0, 7.0) - 1.0);
    EXPECT_NEAR(tait, p.rho0 * 9.81 * (0.5 - ps.r[a][1]), 1e-9 * p.rho0 * 9.81 * 0.5) << a;
  }
  SolverParams<2> tilted = p;
  tilted.gravity = Vec<2>(1.0, -9.81);
  Particles<2> copy = ps;
  EXPECT_THROW(set_hydrostatic_densities<2>(copy, tilted, kDx), std::invalid_argument);
}

// The largest speed over (g H)^(1/2) and the largest pressure error below the surface layer
// (deeper than 2h) over rho0 g H, after 0.3 s.
std::pair<double, double> column_after(bool continuity) {
  const SolverParams<2> p = wcsph_column_params(continuity);
  Solver<2> s(p, water_column(p, continuity));
  while (s.time() < 0.3) s.step(s.next_dt());
  double speed = 0, perr = 0;
  const auto& ps = s.particles();
  for (std::size_t a = 0; a < ps.size(); ++a) {
    speed = std::max(speed, ps.u[a].norm());
    if (ps.r[a][1] < 0.5 - 2 * p.h)
      perr = std::max(perr, std::abs(ps.p[a] - p.rho0 * 9.81 * (0.5 - ps.r[a][1])));
  }
  return {speed / std::sqrt(9.81 * 0.5), perr / (p.rho0 * 9.81 * 0.5)};
}

// Started hydrostatic, the continuity density keeps the column at rest (the summed density starts
// it at rho0 everywhere: it falls, and rings at a tenth of (g H)^(1/2), 50 % off in pressure).
TEST(FreeSurface, ContinuityDensityKeepsAColumnAtRest) {
  const auto [speed, perr] = column_after(true);
  EXPECT_LT(speed, 1e-3);
  EXPECT_LT(perr, 0.015);  // 1.1 % at 20 x 10, at the floor
  const auto [speed_sum, perr_sum] = column_after(false);
  EXPECT_GT(speed_sum, 10 * speed);
  EXPECT_GT(perr_sum, 0.1);
}

}  // namespace
}  // namespace sph
