// Particle shifting (sim/particle_shifting.hpp) and the disorder measure (sim/disorder.hpp): what
// the shift conserves and what the boundaries forbid.
#include "sim/disorder.hpp"
#include "sim/free_surface.hpp"
#include "sim/particle_shifting.hpp"
#include "sim/solver.hpp"
#include "sim/walls.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

namespace sph {
namespace {

constexpr int kN = 20;
constexpr double kDx = 1.0 / kN;

SolverParams<2> params() {
  SolverParams<2> p;
  p.h = 1.3 * kDx;
  p.spacing = kDx;
  p.nu = 0.01;
  p.scheme = Scheme::ProjectionDensity;
  p.shifting = Shifting::Fickian;
  p.shifting_coefficient = 2.0;
  return p;
}

// The same in a box periodic on every side.
SolverParams<2> periodic_params() {
  SolverParams<2> p = params();
  for (int k = 0; k < 2; ++k)
    for (int s = 0; s < 2; ++s) p.sides[k][s].kind = SideKind::Periodic;
  return p;
}

// A jittered lattice in the unit box with a swirling velocity; phase 1 above y = 0.5 when
// `two_fluids`.
Particles<2> particles(bool two_fluids) {
  Particles<2> ps;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const Vec<2> x((i + 0.5 + u(rng)) * kDx, (j + 0.5 + u(rng)) * kDx);
      const int phase = two_fluids && j >= kN / 2 ? 1 : 0;
      ps.push_back(x, Vec<2>(x[1] - 0.5, 0.5 - x[0]), kDx * kDx, 1.0, phase, j * kN + i);
    }
  return ps;
}

struct Shifted {
  ShiftingResult<2> res;
  std::unique_ptr<Neighbourhood<2>> nb;
};

Shifted shifts(const SolverParams<2>& p, const Particles<2>& ps, const std::vector<char>& frozen,
               const CubicSpline<2>& w, StepTimings& timings) {
  Shifted s;
  s.nb = std::make_unique<Neighbourhood<2>>(p, w, timings);
  s.nb->set_cell_bounds(Box<2>{Vec<2>::Constant(-w.support()), Vec<2>::Constant(1 + w.support())});
  s.nb->build(ps);
  s.res = particle_shifts(ps, *s.nb, w, p, 0.01, frozen);
  return s;
}

double max_norm(const std::vector<Vec<2>>& v) {
  double m = 0;
  for (const auto& x : v) m = std::max(m, x.norm());
  return m;
}

TEST(ParticleShifting, NoneLeavesTheParticlesAlone) {
  auto p = params();
  p.shifting = Shifting::None;
  const CubicSpline<2> w(p.h);
  StepTimings t;
  auto ps = particles(false);
  const auto before = ps;
  Neighbourhood<2> nb(p, w, t);
  nb.set_cell_bounds(Box<2>{Vec<2>::Constant(-1), Vec<2>::Constant(2)});
  shift_particles(ps, nb, w, p, 0.01, {});
  EXPECT_EQ(ps.r, before.r);
  EXPECT_EQ(ps.u, before.u);
}

// No shift takes a particle through a wall of the unit box or nearer to it than the shift's
// bound: half a spacing, or where it already was when it was nearer.

void expect_no_approach_past_half_a_spacing(const Particles<2>& ps, const ShiftingResult<2>& res) {
  for (std::size_t a = 0; a < ps.size(); ++a)
    for (int k = 0; k < 2; ++k)
      for (double wall : {0.0, 1.0}) {
        const double before = std::abs(ps.r[a][k] - wall);
        const double after = std::abs(ps.r[a][k] + res.shift[a][k] - wall);
        const bool same_side = (ps.r[a][k] - wall) * (ps.r[a][k] + res.shift[a][k] - wall) > 0;
        EXPECT_TRUE(same_side) << a;
        EXPECT_GE(after, std::min(before, 0.5 * kDx) - 1e-15) << a << " axis " << k;
      }
}

// Mass and phase untouched, every particle stays inside the walled box, no shift takes a particle
// nearer a wall than half a spacing (or nearer than it was), and next to a wall the shift does
// move particles along its normal: the mirrors give them full support.
TEST(ParticleShifting, ConservesMassAndPhaseAndRespectsWalls) {
  const auto p = params();
  const CubicSpline<2> w(p.h);
  StepTimings t;
  auto ps = particles(false);
  const auto before = ps;
  const Shifted s = shifts(p, ps, {}, w, t);
  ASSERT_GT(max_norm(s.res.shift), 1e-6);  // a disordered set does shift
  EXPECT_LE(max_norm(s.res.shift), 0.2 * p.h + 1e-15);
  expect_no_approach_past_half_a_spacing(ps, s.res);
  int normal_at_wall = 0;
  for (std::size_t a = 0; a < ps.size(); ++a)
    if (ps.r[a][1] < kDx && std::abs(s.res.shift[a][1]) > 1e-3 * kDx) ++normal_at_wall;
  EXPECT_GT(normal_at_wall, kN / 4);
  Neighbourhood<2> nb(p, w, t);
  nb.set_cell_bounds(Box<2>{Vec<2>::Constant(-w.support()), Vec<2>::Constant(1 + w.support())});
  shift_particles(ps, nb, w, p, 0.01, {});
  ASSERT_EQ(ps.size(), before.size());
  EXPECT_EQ(ps.m, before.m);
  EXPECT_EQ(ps.phase, before.phase);
  EXPECT_EQ(ps.id, before.id);
  for (const auto& x : ps.r) EXPECT_TRUE(p.domain.contains(x)) << x.transpose();
  EXPECT_FALSE(nb.current());
}

// The lattice next to a no-slip floor whose first row has sunk to a fifth of a spacing above it
// (as the projection's wall-normal residual sinks it in the Rayleigh-Taylor box: a gap of 1.3
// spacings above the row): shifting lifts the row back to half a spacing, the lattice's place,
// and keeps the second row there too. Dropping the wall-normal part of the shift within the
// support left the row on the floor.
TEST(ParticleShifting, KeepsTheFirstRowsSpacingAtANoSlipWall) {
  const auto p = params();
  const CubicSpline<2> w(p.h);
  StepTimings t;
  Particles<2> ps;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const double y = j == 0 ? 0.2 * kDx : (j + 0.5) * kDx;
      ps.push_back(Vec<2>((i + 0.5) * kDx, y), Vec<2>::Zero(), kDx * kDx, 1.0, 0, j * kN + i);
    }
  Neighbourhood<2> nb(p, w, t);
  nb.set_cell_bounds(Box<2>{Vec<2>::Constant(-w.support()), Vec<2>::Constant(1 + w.support())});
  auto row_mean = [&](int j) {
    double sum = 0;
    for (int i = 0; i < kN; ++i) sum += ps.r[j * kN + i][1];
    return sum / kN;
  };
  for (int step = 0; step < 100; ++step) {
    for (auto& u : ps.u) u = Vec<2>(1.0, 0.0);  // the speed that sets the Fickian coefficient
    nb.build(ps);
    const auto res = particle_shifts(ps, nb, w, p, 0.01, {});
    expect_no_approach_past_half_a_spacing(ps, res);
    for (std::size_t a = 0; a < ps.size(); ++a) ps.r[a] += res.shift[a];
  }
  EXPECT_NEAR(row_mean(0), 0.5 * kDx, 0.05 * kDx);
  EXPECT_NEAR(row_mean(1) - row_mean(0), kDx, 0.1 * kDx);
  for (const auto& x : ps.r) EXPECT_GE(x[1], 0.2 * kDx);
}

// Momentum: with a uniform velocity (periodic box, so no mirror reverses it) the first-order
// correction is zero and sum_a m_a U_a is unchanged; with the swirl it changes by exactly the sum
// of the corrections, which is small against the momentum's scale.
TEST(ParticleShifting, ConservesMomentumUpToTheFirstOrderCorrection) {
  const auto p = periodic_params();
  const CubicSpline<2> w(p.h);
  StepTimings t;
  auto ps = particles(false);
  for (auto& u : ps.u) u = Vec<2>(0.3, -0.2);
  auto momentum = [](const Particles<2>& q) {
    Vec<2> s = Vec<2>::Zero();
    for (std::size_t a = 0; a < q.size(); ++a) s += q.m[a] * q.u[a];
    return s;
  };
  const Vec<2> before = momentum(ps);
  Neighbourhood<2> nb(p, w, t);
  nb.set_cell_bounds(Box<2>{Vec<2>::Constant(-w.support()), Vec<2>::Constant(1 + w.support())});
  shift_particles(ps, nb, w, p, 0.01, {});
  EXPECT_LT((momentum(ps) - before).norm(), 1e-14);
  auto swirl = particles(false);
  const Shifted s = shifts(p, swirl, {}, w, t);
  Vec<2> change = Vec<2>::Zero(), scale = Vec<2>::Zero();
  for (std::size_t a = 0; a < swirl.size(); ++a) {
    change += swirl.m[a] * s.res.velocity[a];
    scale += swirl.m[a] * swirl.u[a].cwiseAbs();
  }
  EXPECT_LT(change.norm(), 0.01 * scale.norm());
}

// Periodic sides: the particles near them shift across and wrap to the other side.
TEST(ParticleShifting, WrapsAtPeriodicSides) {
  const auto p = periodic_params();
  const CubicSpline<2> w(p.h);
  StepTimings t;
  auto ps = particles(false);
  const Shifted s = shifts(p, ps, {}, w, t);
  bool near_side_shifts = false;
  for (std::size_t a = 0; a < ps.size(); ++a)
    near_side_shifts |= ps.r[a][0] < w.support() && std::abs(s.res.shift[a][0]) > 0;
  EXPECT_TRUE(near_side_shifts);  // no wall: full freedom near the periodic sides
  Neighbourhood<2> nb(p, w, t);
  nb.set_cell_bounds(Box<2>{Vec<2>::Constant(-w.support()), Vec<2>::Constant(1 + w.support())});
  shift_particles(ps, nb, w, p, 0.01, {});
  for (const auto& x : ps.r) {
    EXPECT_GE(x.minCoeff(), 0.0);
    EXPECT_LT(x.maxCoeff(), 1.0);
  }
}

// Two fluids: a particle with a neighbour of the other fluid shifts only along the interface,
// normal to the gradient of the colour function.
TEST(ParticleShifting, OnlyAlongATwoFluidInterface) {
  auto p = params();
  p.phases = {PhaseParams{1.0, 0.01}, PhaseParams{2.0, 0.01}};
  const CubicSpline<2> w(p.h);
  StepTimings t;
  const auto ps = particles(true);
  const Shifted s = shifts(p, ps, {}, w, t);
  int at_interface = 0;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    if (ps.r[a][0] < w.support() || ps.r[a][0] > 1 - w.support()) continue;  // walls
    Vec<2> colour = Vec<2>::Zero();  // brute force: sum over the other fluid's neighbours
    for (std::size_t b = 0; b < ps.size(); ++b) {
      const Vec<2> rab = ps.r[a] - ps.r[b];
      if (ps.phase[b] != ps.phase[a] && rab.norm() < w.support())
        colour += (ps.m[b] / ps.rho[b]) * w.gradient(rab, rab.norm());
    }
    if (colour.norm() == 0) continue;
    ++at_interface;
    EXPECT_NEAR(s.res.shift[a].dot(colour.normalized()), 0.0, 1e-15) << a;
  }
  EXPECT_GT(at_interface, kN);
}

// Where an interface inclined to a wall meets it, the shift neither crosses the interface nor
// moves towards the wall: removing the two components one after the other would bring the wall's
// back (a particle on the floor under an impinging finger was carried through it).
TEST(ParticleShifting, AtAWallAndAnInterfaceNeitherIsCrossed) {
  auto p = params();
  p.phases = {PhaseParams{1.0, 0.01}, PhaseParams{2.0, 0.01}};
  const CubicSpline<2> w(p.h);
  StepTimings t;
  auto ps = particles(false);
  // The interface y = 2 (x - 0.4), meeting the floor at x = 0.4.
  auto side = [](const Vec<2>& r) { return (r[1] - 2 * (r[0] - 0.4)) / std::sqrt(5.0); };
  for (std::size_t a = 0; a < ps.size(); ++a) ps.phase[a] = side(ps.r[a]) > 0 ? 1 : 0;
  const Shifted s = shifts(p, ps, {}, w, t);
  expect_no_approach_past_half_a_spacing(ps, s.res);
  const Vec<2> normal = Vec<2>(-2.0, 1.0) / std::sqrt(5.0);
  int checked = 0;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    if (std::abs(side(ps.r[a])) > w.support()) continue;  // away from the interface
    if (ps.r[a][1] < w.support()) {                       // near the floor
      Vec<2> colour = Vec<2>::Zero();                     // brute force, with the floor's mirrors
      for (std::size_t b = 0; b < ps.size(); ++b)
        for (double flip : {1.0, -1.0}) {
          const Vec<2> rb(ps.r[b][0], flip * ps.r[b][1]);
          const Vec<2> rab = ps.r[a] - rb;
          if (ps.phase[b] != ps.phase[a] && rab.norm() < w.support())
            colour += (ps.m[b] / ps.rho[b]) * w.gradient(rab, rab.norm());
        }
      if (colour.norm() > 0) {
        EXPECT_NEAR(s.res.shift[a].dot(colour.normalized()), 0.0, 1e-15) << a;
      }
      checked += colour.norm() > 0 && std::abs(colour.normalized().dot(normal)) > 0.5;
    }
  }
  EXPECT_GT(checked, 2);
}

// Frozen (inlet and outlet zone) particles neither shift nor have their velocity corrected.
TEST(ParticleShifting, FrozenParticlesStay) {
  const auto p = params();
  const CubicSpline<2> w(p.h);
  StepTimings t;
  const auto ps = particles(false);
  std::vector<char> frozen(ps.size(), 0);
  for (std::size_t a = 0; a < ps.size(); ++a) frozen[a] = ps.r[a][1] > 0.5;
  const Shifted s = shifts(p, ps, frozen, w, t);
  for (std::size_t a = 0; a < ps.size(); ++a)
    if (frozen[a]) {
      EXPECT_EQ(s.res.shift[a], Vec<2>::Zero());
      EXPECT_EQ(s.res.velocity[a], Vec<2>::Zero());
    }
}

// The velocity correction is (delta r . grad) U with the SPH gradient: for a linear velocity
// field, away from the walls (whose mirrors reverse U), the exact change to the SPH gradient's
// accuracy on a disordered set.
TEST(ParticleShifting, VelocityFollowsToFirstOrder) {
  auto p = params();
  const CubicSpline<2> w(p.h);
  StepTimings t;
  const auto ps = particles(false);
  const Shifted s = shifts(p, ps, {}, w, t);
  double err = 0, size = 0;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    if ((ps.r[a].array() < 2 * w.support()).any() || (ps.r[a].array() > 1 - 2 * w.support()).any())
      continue;
    const Vec<2> dr = s.res.shift[a];
    const Vec<2> exact(dr[1], -dr[0]);  // U = (y - 1/2, 1/2 - x)
    err += (s.res.velocity[a] - exact).squaredNorm();
    size += exact.squaredNorm();
  }
  ASSERT_GT(size, 0.0);
  EXPECT_LT(std::sqrt(err / size), 0.5);
}

// The collapsing lattice of a Taylor-Green vortex (periodic unit box, u = -cos 2 pi x sin 2 pi y,
// v = sin 2 pi x cos 2 pi y, nu = 0.01, projection-density, h = 1.6 dx, coarse: 25 x 25): the
// particles pile up at the stagnation points past the warning's threshold without shifting, and
// stay below it with Fickian shifting.
double taylor_green_peak_disorder(Shifting shifting) {
  constexpr int n = 25;
  const double dx = 1.0 / n;
  SolverParams<2> p;
  for (int k = 0; k < 2; ++k)
    for (int s = 0; s < 2; ++s) p.sides[k][s].kind = SideKind::Periodic;
  p.h = 1.6 * dx;
  p.spacing = dx;
  p.aux_spacing = dx;
  p.nu = 0.01;
  p.velocity_scale = 1.0;
  p.scheme = Scheme::ProjectionDensity;
  p.shifting = shifting;
  Particles<2> ps;
  const double pi = std::acos(-1.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec<2> x((i + 0.5) * dx, (j + 0.5) * dx);
      const Vec<2> u(-std::cos(2 * pi * x[0]) * std::sin(2 * pi * x[1]),
                     std::sin(2 * pi * x[0]) * std::cos(2 * pi * x[1]));
      ps.push_back(x, u, dx * dx, 1.0, 0, j * n + i);
    }
  Solver<2> solver(p, std::move(ps));
  double peak = solver.disorder_rms();
  while (solver.time() < 1.0) {
    solver.step();
    peak = std::max(peak, solver.disorder_rms());
  }
  return peak;
}

TEST(Disorder, WarnsOnTheCollapsingTaylorGreenLatticeUnlessShifted) {
  EXPECT_GT(taylor_green_peak_disorder(Shifting::None), kDisorderWarning);
  EXPECT_LT(taylor_green_peak_disorder(Shifting::Fickian), kDisorderWarning);
}

// The disorder is zero on the lattice (walls mirrored, so full support) and grows with jitter.
TEST(Disorder, ZeroOnTheLatticeAndGrowsWithJitter) {
  const auto p = params();
  const CubicSpline<2> w(p.h);
  StepTimings t;
  const double lattice = lattice_number_density(w, kDx);
  Particles<2> ps;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i)
      ps.push_back(Vec<2>((i + 0.5) * kDx, (j + 0.5) * kDx), Vec<2>::Zero(), kDx * kDx, 1.0, 0,
                   j * kN + i);
  Neighbourhood<2> nb(p, w, t);
  nb.set_cell_bounds(Box<2>{Vec<2>::Constant(-w.support()), Vec<2>::Constant(1 + w.support())});
  nb.build(ps);
  for (double d : particle_disorder(nb, w, lattice)) EXPECT_NEAR(d, 0.0, 1e-12);
  nb.build(particles(false));
  const auto d = particle_disorder(nb, w, lattice);
  const double rms = std::sqrt(std::inner_product(d.begin(), d.end(), d.begin(), 0.0) /
                               static_cast<double>(d.size()));
  EXPECT_GT(rms, 0.01);
}

}  // namespace
}  // namespace sph

namespace sph {
namespace {

// The lower half of the jittered box (a free surface at y = 0.5), its free-surface particles
// flagged.
Particles<2> lower_half(const SolverParams<2>& p, const CubicSpline<2>& w, StepTimings& t) {
  Particles<2> all = particles(false), ps;
  for (std::size_t a = 0; a < all.size(); ++a)
    if (all.r[a][1] < 0.5) ps.push_back(all.r[a], all.u[a], all.m[a], all.rho[a], 0, all.id[a]);
  Neighbourhood<2> nb(p, w, t);
  nb.set_cell_bounds(Box<2>{Vec<2>::Constant(-w.support()), Vec<2>::Constant(1 + w.support())});
  nb.build(ps);
  ps.free_surface = free_surface_flags<2>(position_divergence(nb, w));
  return ps;
}

// With a free surface (the lower half of the jittered box filled), the surface layer is not
// shifted: without that its truncated concentration pushes the top row out of the fluid.
TEST(ParticleShifting, NotAtAFreeSurface) {
  auto p = params();
  const CubicSpline<2> w(p.h);
  StepTimings t;
  const Particles<2> ps = lower_half(p, w, t);
  const Shifted free = shifts(p, ps, {}, w, t);
  p.free_surface = true;
  const Shifted kept = shifts(p, ps, {}, w, t);
  double out = 0, interior = 0;
  int surface = 0;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    if (ps.free_surface[a]) {
      ++surface;
      EXPECT_EQ(kept.res.shift[a].norm(), 0.0) << a;
      if (ps.r[a][1] > 0.4) out += free.res.shift[a][1];
    } else if (ps.r[a][1] < 0.5 - 2 * w.support()) {
      interior = std::max(interior, kept.res.shift[a].norm());
    }
  }
  EXPECT_GT(surface, kN / 2);
  EXPECT_GT(out, 0.0);  // outwards, without the surface's treatment
  EXPECT_GT(interior, 0.0);
}

// Delta-plus takes its strength from the velocity scale: a disordered set at rest shifts (Fickian,
// whose strength is the flow's largest speed, does not move it).
TEST(ParticleShifting, DeltaPlusActsAtRest) {
  auto p = params();
  p.velocity_scale = 1.0;
  const CubicSpline<2> w(p.h);
  StepTimings t;
  auto ps = particles(false);
  for (auto& u : ps.u) u = Vec<2>::Zero();
  EXPECT_EQ(max_norm(shifts(p, ps, {}, w, t).res.shift), 0.0);
  p.shifting = Shifting::DeltaPlus;
  const Shifted s = shifts(p, ps, {}, w, t);
  EXPECT_GT(max_norm(s.res.shift), 1e-4 * kDx);
  EXPECT_LE(max_norm(s.res.shift), 0.2 * p.h + 1e-15);
  EXPECT_EQ(max_norm(s.res.velocity), 0.0);  // nothing to carry at rest
}

// At a free surface delta-plus shifts the surface layer along the surface: the surface rows'
// outward (upward) shift is a small part of the untreated one, their sideways shift is not zero;
// an isolated particle (spray) does not shift.
TEST(ParticleShifting, DeltaPlusAlongAFreeSurfaceAndNotTheSpray) {
  auto p = params();
  p.shifting = Shifting::DeltaPlus;
  p.velocity_scale = 1.0;
  const CubicSpline<2> w(p.h);
  StepTimings t;
  Particles<2> ps = lower_half(p, w, t);
  const std::size_t spray = ps.size();
  // A drop a little above the surface: a few neighbours of the top row within its support.
  ps.push_back(Vec<2>(0.5, 0.5 + 1.2 * p.h), Vec<2>(0.1, 0.0), kDx * kDx, 1.0, 0, 9999);
  ps.free_surface.back() = 1;
  const Shifted untreated = shifts(p, ps, {}, w, t);
  p.free_surface = true;
  const Shifted s = shifts(p, ps, {}, w, t);
  double up_untreated = 0, up = 0, sideways = 0;
  for (std::size_t a = 0; a < spray; ++a) {
    if (!ps.free_surface[a]) continue;
    up_untreated += untreated.res.shift[a][1];
    up += s.res.shift[a][1];
    sideways = std::max(sideways, std::abs(s.res.shift[a][0]));
  }
  EXPECT_GT(up_untreated, 0.0);
  EXPECT_LT(std::abs(up), 0.1 * up_untreated);
  EXPECT_GT(sideways, 0.0);
  EXPECT_EQ(s.res.shift[spray].norm(), 0.0);
  EXPECT_GT(untreated.res.shift[spray].norm(), 0.0);
}

// With the continuity density the density is carried to the shifted position to first order: a
// density linear in y (a hydrostatic one) stays that function of the new positions.
TEST(ParticleShifting, CarriesTheContinuityDensity) {
  auto p = params();
  p.shifting = Shifting::DeltaPlus;
  p.velocity_scale = 1.0;
  p.scheme = Scheme::Wcsph;
  p.continuity_density = true;
  const CubicSpline<2> w(p.h);
  StepTimings t;
  auto ps = particles(false);
  auto rho_of = [](const Vec<2>& x) { return 1.0 + 0.01 * (1.0 - x[1]); };
  for (std::size_t a = 0; a < ps.size(); ++a) ps.rho[a] = rho_of(ps.r[a]);
  auto moved = ps;
  Neighbourhood<2> nb(p, w, t);
  nb.set_cell_bounds(Box<2>{Vec<2>::Constant(-w.support()), Vec<2>::Constant(1 + w.support())});
  shift_particles(moved, nb, w, p, 0.01, {});
  double before = 0, after = 0;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    const double away = std::min({ps.r[a][0], ps.r[a][1], 1 - ps.r[a][0], 1 - ps.r[a][1]});
    if (away < w.support()) continue;
    before = std::max(before, std::abs(ps.rho[a] - rho_of(moved.r[a])));
    after = std::max(after, std::abs(moved.rho[a] - rho_of(moved.r[a])));
  }
  EXPECT_GT(before, 0.0);
  EXPECT_LT(after, 0.2 * before);
}

}  // namespace
}  // namespace sph
