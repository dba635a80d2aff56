// Auxiliary mesh and Poisson solvers (paper section 3, eqs. 3.4 and 3.12): indexing, interpolation
// and gradient of cell fields, second-order convergence on manufactured solutions with Neumann
// walls and periodic sides, the compatibility condition, and reuse of the CHOLMOD factors.
#include "sim/aux_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

namespace sph {
namespace {

constexpr double kPi = std::numbers::pi;

template <int D>
Box<D> unit_box() {
  return Box<D>{Vec<D>::Zero(), Vec<D>::Ones()};
}

template <int D>
std::vector<double> sample(const AuxMesh<D>& mesh, const std::function<double(const Vec<D>&)>& f) {
  std::vector<double> v(mesh.size());
  for (std::size_t i = 0; i < mesh.size(); ++i) v[i] = f(mesh.centre(i));
  return v;
}

void remove_mean(std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  for (double& x : v) x -= m;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

// Observed orders between successive halvings of the spacing.
void expect_order(const std::vector<double>& errors, double min_order) {
  for (std::size_t k = 1; k < errors.size(); ++k) {
    const double order = std::log2(errors[k - 1] / errors[k]);
    EXPECT_GE(order, min_order) << "between levels " << k - 1 << " and " << k << ": errors "
                                << errors[k - 1] << " -> " << errors[k];
  }
}

struct Problem {
  std::function<double(const Vec<2>&)> phi, q, beta;  // beta empty: constant 1
};

// Max error at the cell centres of the solution of div(beta grad phi) = q on n^D cells (the
// exact solution's discrete mean removed), for the given strategy.
template <int D>
double solve_error(int n, const std::array<bool, D>& periodic,
                   const std::function<double(const Vec<D>&)>& phi,
                   const std::function<double(const Vec<D>&)>& q,
                   const std::function<double(const Vec<D>&)>& beta = {},
                   typename PoissonSolver<D>::VariableStrategy strategy =
                       PoissonSolver<D>::VariableStrategy::Refactor,
                   std::vector<double>* solution = nullptr) {
  AuxMesh<D> mesh(unit_box<D>(), 1.0 / n, periodic);
  EXPECT_EQ(mesh.cells(0), n);
  PoissonSolver<D> solver(mesh);
  if (beta) {
    solver.set_coefficient(sample<D>(mesh, beta), strategy);
  } else {
    solver.set_constant_coefficient(1.0);
  }
  std::vector<double> exact = sample<D>(mesh, phi);
  remove_mean(exact);
  std::vector<double> out(mesh.size());
  solver.solve(sample<D>(mesh, q), out);
  EXPECT_LT(solver.last_residual(), 1e-9);
  if (solution) *solution = out;
  return max_abs_diff(out, exact);
}

// ------------------------------------------------------------------------------------------------
// AuxMesh

TEST(AuxMesh, CellsSpacingAndIndexing) {
  Box<2> box{Vec<2>(-1.0, 0.0), Vec<2>(2.0, 1.0)};
  AuxMesh<2> mesh(box, 0.26, {true, false});
  EXPECT_EQ(mesh.cells(0), 12);  // round(3 / 0.26) = 12
  EXPECT_EQ(mesh.cells(1), 4);   // round(1 / 0.26) = 4
  EXPECT_DOUBLE_EQ(mesh.spacing(0), 0.25);
  EXPECT_DOUBLE_EQ(mesh.spacing(1), 0.25);
  EXPECT_EQ(mesh.size(), 48u);
  EXPECT_DOUBLE_EQ(mesh.cell_volume(), 0.0625);
  EXPECT_TRUE(mesh.periodic(0));
  EXPECT_FALSE(mesh.periodic(1));
  for (std::size_t i = 0; i < mesh.size(); ++i) EXPECT_EQ(mesh.index(mesh.ijk(i)), i);
  EXPECT_EQ(mesh.index({3, 2}), 3u + 2u * 12u);  // x fastest
  const Vec<2> c = mesh.centre(mesh.index({3, 2}));
  EXPECT_DOUBLE_EQ(c[0], -1.0 + 3.5 * 0.25);
  EXPECT_DOUBLE_EQ(c[1], 2.5 * 0.25);
  AuxMesh<1> tiny(unit_box<1>(), 5.0, {false});
  EXPECT_EQ(tiny.cells(0), 1);
}

TEST(AuxMesh, InterpolateAndGradientExactForLinearFieldsInTheInterior) {
  AuxMesh<3> mesh(Box<3>{Vec<3>(0.0, -1.0, 2.0), Vec<3>(1.0, 1.0, 3.5)}, 0.1,
                  {false, false, false});
  const Vec<3> g(0.7, -1.3, 2.1);
  const auto lin = [&](const Vec<3>& x) { return 0.4 + g.dot(x); };
  const auto f = sample<3>(mesh, lin);
  std::mt19937 rng(7);
  for (int k = 0; k < 200; ++k) {
    Vec<3> x;
    for (int a = 0; a < 3; ++a) {
      // Away from the walls by one cell: both bracketing faces are interior.
      const double lo = mesh.domain().lo[a] + mesh.spacing(a);
      const double hi = mesh.domain().hi[a] - mesh.spacing(a);
      x[a] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    EXPECT_NEAR(mesh.interpolate(f, x), lin(x), 1e-12);
    const Vec<3> gh = mesh.gradient(f, x);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(gh[a], g[a], 1e-11);
  }
  // At a cell centre the interpolation returns the cell value.
  EXPECT_DOUBLE_EQ(mesh.interpolate(f, mesh.centre(123)), f[123]);
}

TEST(AuxMesh, ZeroNormalGradientAtWallsAndMirrorContinuation) {
  AuxMesh<2> mesh(unit_box<2>(), 0.1, {false, false});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> f(mesh.size());
  for (double& v : f) v = u(rng);
  for (int k = 0; k < 50; ++k) {
    const double s = u(rng);
    // Points exactly on the walls (and the corners).
    for (const Vec<2>& x : {Vec<2>(0.0, s), Vec<2>(1.0, s), Vec<2>(s, 0.0), Vec<2>(s, 1.0)}) {
      const Vec<2> g = mesh.gradient(f, x);
      const int normal = (x[0] == 0.0 || x[0] == 1.0) ? 0 : 1;
      EXPECT_EQ(g[normal], 0.0);
      EXPECT_TRUE(std::isfinite(g[1 - normal]));
      EXPECT_TRUE(std::isfinite(mesh.interpolate(f, x)));
    }
    // Between a wall and the first centres the field is continued with zero normal derivative.
    EXPECT_DOUBLE_EQ(mesh.interpolate(f, Vec<2>(0.0, s)), mesh.interpolate(f, Vec<2>(0.05, s)));
    EXPECT_DOUBLE_EQ(mesh.interpolate(f, Vec<2>(s, 1.0)), mesh.interpolate(f, Vec<2>(s, 0.96)));
  }
  for (const Vec<2>& corner : {Vec<2>(0, 0), Vec<2>(1, 0), Vec<2>(0, 1), Vec<2>(1, 1)}) {
    EXPECT_EQ(mesh.gradient(f, corner).norm(), 0.0);
  }
}

TEST(AuxMesh, PeriodicSidesWrap) {
  AuxMesh<2> mesh(unit_box<2>(), 1.0 / 20, {true, false});
  const auto phi = [](const Vec<2>& x) { return std::sin(2 * kPi * x[0]) * std::cos(kPi * x[1]); };
  const auto f = sample<2>(mesh, phi);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const double y = u(rng);
    // The two periodic sides are the same points.
    EXPECT_NEAR(mesh.interpolate(f, Vec<2>(0.0, y)), mesh.interpolate(f, Vec<2>(1.0, y)), 1e-14);
    EXPECT_NEAR((mesh.gradient(f, Vec<2>(0.0, y)) - mesh.gradient(f, Vec<2>(1.0, y))).norm(), 0.0,
                1e-12);
    // In the wrap region (between the last and the first centre) the values are the exact ones to
    // second order (truncation about 1 % here); a wall treatment would give a zero gradient at x =
    // 0 where the exact one is 2 pi cos(pi y).
    for (double x : {0.0, 0.01, 0.99, 1.0}) {
      const Vec<2> p(x, y);
      EXPECT_NEAR(mesh.interpolate(f, p), phi(p), 0.03);
      EXPECT_NEAR(mesh.gradient(f, p)[0], 2 * kPi * std::cos(2 * kPi * x) * std::cos(kPi * y), 0.1);
    }
  }
  // A point beyond the box on a periodic axis wraps.
  EXPECT_NEAR(mesh.interpolate(f, Vec<2>(1.23, 0.4)), mesh.interpolate(f, Vec<2>(0.23, 0.4)),
              1e-13);
}

// Interpolation and gradient of fields that honour the boundary conditions converge at second
// order everywhere, walls and periodic sides included.
TEST(AuxMesh, InterpolationAndGradientConvergeSecondOrder) {
  struct Case {
    std::array<bool, 2> periodic;
    std::function<double(const Vec<2>&)> f;
    std::function<Vec<2>(const Vec<2>&)> g;
  };
  const std::vector<Case> cases = {
      {{false, false},
       [](const Vec<2>& x) { return std::cos(kPi * x[0]) * std::cos(kPi * x[1]); },
       [](const Vec<2>& x) {
         return Vec<2>(-kPi * std::sin(kPi * x[0]) * std::cos(kPi * x[1]),
                       -kPi * std::cos(kPi * x[0]) * std::sin(kPi * x[1]));
       }},
      {{true, true},
       [](const Vec<2>& x) { return std::sin(2 * kPi * x[0]) * std::cos(2 * kPi * x[1]); },
       [](const Vec<2>& x) {
         return Vec<2>(2 * kPi * std::cos(2 * kPi * x[0]) * std::cos(2 * kPi * x[1]),
                       -2 * kPi * std::sin(2 * kPi * x[0]) * std::sin(2 * kPi * x[1]));
       }},
  };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec<2>> points(300);
  for (auto& p : points) p = Vec<2>(u(rng), u(rng));
  for (const auto& c : cases) {
    std::vector<double> ef, eg;
    for (int n : {16, 32, 64}) {
      AuxMesh<2> mesh(unit_box<2>(), 1.0 / n, c.periodic);
      const auto f = sample<2>(mesh, c.f);
      double e1 = 0.0, e2 = 0.0;
      for (const auto& p : points) {
        e1 = std::max(e1, std::abs(mesh.interpolate(f, p) - c.f(p)));
        e2 = std::max(e2, (mesh.gradient(f, p) - c.g(p)).norm());
      }
      ef.push_back(e1);
      eg.push_back(e2);
    }
    expect_order(ef, 1.8);
    expect_order(eg, 1.8);
  }
}

// ------------------------------------------------------------------------------------------------
// PoissonSolver: manufactured solutions

TEST(PoissonSolver, NeumannConvergesSecondOrder1D) {
  std::vector<double> e;
  for (int n : {16, 32, 64}) {
    e.push_back(solve_error<1>(
        n, {false}, [](const Vec<1>& x) { return std::cos(kPi * x[0]); },
        [](const Vec<1>& x) { return -kPi * kPi * std::cos(kPi * x[0]); }));
  }
  expect_order(e, 1.8);
  EXPECT_LT(e.back(), 1e-3);
}

TEST(PoissonSolver, PeriodicConvergesSecondOrder1D) {
  std::vector<double> e;
  for (int n : {16, 32, 64}) {
    e.push_back(solve_error<1>(
        n, {true}, [](const Vec<1>& x) { return std::sin(2 * kPi * x[0]); },
        [](const Vec<1>& x) { return -4 * kPi * kPi * std::sin(2 * kPi * x[0]); }));
  }
  expect_order(e, 1.8);
}

TEST(PoissonSolver, NeumannConvergesSecondOrder2D) {
  std::vector<double> e;
  for (int n : {16, 32, 64}) {
    e.push_back(solve_error<2>(
        n, {false, false},
        [](const Vec<2>& x) { return std::cos(kPi * x[0]) * std::cos(kPi * x[1]); },
        [](const Vec<2>& x) {
          return -2 * kPi * kPi * std::cos(kPi * x[0]) * std::cos(kPi * x[1]);
        }));
  }
  expect_order(e, 1.8);
}

// An outlet face (x = 1: phi = 0, Dirichlet) with walls elsewhere, constant and variable
// coefficient: phi = cos(pi x / 2) cos(pi y), regular problem (no mean removed), second order;
// the mesh gradient at the face is the one-sided difference to the zero face value.
double dirichlet_error(int n, bool variable, PoissonSolver<2>::VariableStrategy strategy) {
  std::array<std::array<bool, 2>, 2> dir{};
  dir[0][1] = true;
  AuxMesh<2> mesh(unit_box<2>(), 1.0 / n, {false, false}, dir);
  PoissonSolver<2> solver(mesh);
  const double a = kPi / 2, b = kPi;
  auto phi = [&](const Vec<2>& x) { return std::cos(a * x[0]) * std::cos(b * x[1]); };
  // beta = 1 + x / 2: div(beta grad phi) = beta lap phi + (1/2) d phi/dx
  auto beta = [&](const Vec<2>& x) { return variable ? 1.0 + 0.5 * x[0] : 1.0; };
  auto q = [&](const Vec<2>& x) {
    return -beta(x) * (a * a + b * b) * phi(x) -
           (variable ? 0.5 * a * std::sin(a * x[0]) * std::cos(b * x[1]) : 0.0);
  };
  if (variable)
    solver.set_coefficient(sample<2>(mesh, beta), strategy);
  else
    solver.set_constant_coefficient(1.0);
  std::vector<double> out(mesh.size());
  solver.solve(sample<2>(mesh, q), out);
  EXPECT_LT(solver.last_residual(), 1e-9);
  // Interpolation decays linearly to zero on the face and is zero beyond it.
  EXPECT_NEAR(mesh.interpolate(out, Vec<2>(1.0, 0.3)), 0.0, 1e-12);
  EXPECT_NEAR(mesh.interpolate(out, Vec<2>(1.2, 0.3)), 0.0, 1e-12);
  return max_abs_diff(out, sample<2>(mesh, phi));
}

TEST(PoissonSolver, DirichletOutletFaceConvergesSecondOrder2D) {
  for (bool variable : {false, true})
    for (auto strategy : {PoissonSolver<2>::VariableStrategy::Refactor,
                          PoissonSolver<2>::VariableStrategy::PreconditionedCG}) {
      std::vector<double> e;
      for (int n : {16, 32, 64}) e.push_back(dirichlet_error(n, variable, strategy));
      expect_order(e, 1.8);
      EXPECT_LT(e.back(), 2e-3) << "variable " << variable;
    }
}

TEST(AuxMesh, GradientAtADirichletFaceIsTheOneSidedDifference) {
  std::array<std::array<bool, 2>, 2> dir{};
  dir[0][0] = true;
  AuxMesh<2> mesh(unit_box<2>(), 0.25, {false, false}, dir);
  std::vector<double> f(mesh.size(), 1.0);
  // On the face x = 0: (phi_0 - (-phi_0)) / dx = 2 / 0.25; tangential gradient zero.
  const Vec<2> g = mesh.gradient(f, Vec<2>(0.0, 0.4));
  EXPECT_NEAR(g[0], 8.0, 1e-12);
  EXPECT_NEAR(g[1], 0.0, 1e-12);
  EXPECT_THROW(AuxMesh<2>(unit_box<2>(), 0.25, {true, false}, dir), std::invalid_argument);
}

// flux() from the face differences computed once (the particle loops' way back) equals the flux()
// of the field itself bit for bit: walls, periodic sides, a Dirichlet face, with and without beta,
// at points inside, on faces, at the corners and beyond the box.
template <int D>
void expect_face_differences_flux_identical(const AuxMesh<D>& mesh) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), b(0.5, 2.0), x(-0.05, 1.05);
  std::vector<double> field(mesh.size()), beta(mesh.size());
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    field[c] = u(rng);
    beta[c] = b(rng);
  }
  typename AuxMesh<D>::FaceDifferences plain, weighted;
  mesh.face_differences(field, {}, plain);
  mesh.face_differences(field, beta, weighted);
  std::vector<Vec<D>> points = {Vec<D>::Zero(), Vec<D>::Ones(), Vec<D>::Constant(0.5)};
  for (int i = 0; i < 2000; ++i) {
    Vec<D> p;
    for (int k = 0; k < D; ++k) p[k] = x(rng);
    points.push_back(p);
  }
  for (const auto& p : points) {
    double v0 = 0, v1 = 0;
    const Vec<D> g0 = mesh.flux(field, {}, p, &v0), g1 = mesh.flux(plain, field, p, &v1);
    const Vec<D> f0 = mesh.flux(field, beta, p), f1 = mesh.flux(weighted, field, p);
    EXPECT_EQ(v0, v1);
    for (int k = 0; k < D; ++k) {
      EXPECT_EQ(g0[k], g1[k]) << "axis " << k;
      EXPECT_EQ(f0[k], f1[k]) << "axis " << k;
    }
  }
}

TEST(AuxMesh, FluxFromFaceDifferencesEqualsFluxBitForBit) {
  expect_face_differences_flux_identical(AuxMesh<2>(unit_box<2>(), 1.0 / 13, {false, false}));
  expect_face_differences_flux_identical(AuxMesh<2>(unit_box<2>(), 1.0 / 9, {true, false}));
  expect_face_differences_flux_identical(
      AuxMesh<2>(unit_box<2>(), 1.0 / 11, {false, false}, {{{false, true}, {true, false}}}));
  expect_face_differences_flux_identical(AuxMesh<3>(unit_box<3>(), 1.0 / 5, {false, true, false}));
  expect_face_differences_flux_identical(AuxMesh<1>(unit_box<1>(), 1.0 / 7, {true}));
}

TEST(PoissonSolver, PeriodicConvergesSecondOrder2D) {
  std::vector<double> e;
  for (int n : {16, 32, 64}) {
    e.push_back(solve_error<2>(
        n, {true, true},
        [](const Vec<2>& x) { return std::sin(2 * kPi * x[0]) * std::cos(2 * kPi * x[1]); },
        [](const Vec<2>& x) {
          return -8 * kPi * kPi * std::sin(2 * kPi * x[0]) * std::cos(2 * kPi * x[1]);
        }));
  }
  expect_order(e, 1.8);
}

TEST(PoissonSolver, MixedPeriodicAndWallsConvergesSecondOrder2D) {
  std::vector<double> e;
  for (int n : {16, 32, 64}) {
    e.push_back(solve_error<2>(
        n, {true, false},
        [](const Vec<2>& x) { return std::sin(2 * kPi * x[0]) * std::cos(kPi * x[1]); },
        [](const Vec<2>& x) {
          return -5 * kPi * kPi * std::sin(2 * kPi * x[0]) * std::cos(kPi * x[1]);
        }));
  }
  expect_order(e, 1.8);
}

TEST(PoissonSolver, MixedConvergesSecondOrder3D) {
  std::vector<double> e;
  for (int n : {8, 16}) {
    e.push_back(solve_error<3>(
        n, {false, true, false},
        [](const Vec<3>& x) {
          return std::cos(kPi * x[0]) * std::sin(2 * kPi * x[1]) * std::cos(kPi * x[2]);
        },
        [](const Vec<3>& x) {
          return -6 * kPi * kPi * std::cos(kPi * x[0]) * std::sin(2 * kPi * x[1]) *
                 std::cos(kPi * x[2]);
        }));
  }
  expect_order(e, 1.8);
}

// div(beta grad phi) with beta = 1 + 0.5 sin(pi x) sin(pi y) (walls) or a periodic beta.
TEST(PoissonSolver, VariableCoefficientBothStrategiesConvergeAndAgree) {
  using S = PoissonSolver<2>::VariableStrategy;
  const auto phi = [](const Vec<2>& x) { return std::cos(kPi * x[0]) * std::cos(kPi * x[1]); };
  const auto beta = [](const Vec<2>& x) {
    return 1.0 + 0.5 * std::sin(kPi * x[0]) * std::sin(kPi * x[1]);
  };
  const auto q = [&](const Vec<2>& x) {
    const double sx = std::sin(kPi * x[0]), cx = std::cos(kPi * x[0]);
    const double sy = std::sin(kPi * x[1]), cy = std::cos(kPi * x[1]);
    const Vec<2> gb(0.5 * kPi * cx * sy, 0.5 * kPi * sx * cy);
    const Vec<2> gp(-kPi * sx * cy, -kPi * cx * sy);
    return beta(x) * (-2 * kPi * kPi * cx * cy) + gb.dot(gp);
  };
  std::vector<double> er, ec;
  for (int n : {16, 32, 64}) {
    std::vector<double> sr, sc;
    er.push_back(solve_error<2>(n, {false, false}, phi, q, beta, S::Refactor, &sr));
    ec.push_back(solve_error<2>(n, {false, false}, phi, q, beta, S::PreconditionedCG, &sc));
    EXPECT_LT(max_abs_diff(sr, sc), 1e-8);
  }
  expect_order(er, 1.8);
  expect_order(ec, 1.8);

  // Periodic in x and y: phi = sin(2 pi x) cos(2 pi y), beta = 1 + 0.5 sin(2 pi (x + y)).
  const auto phip = [](const Vec<2>& x) {
    return std::sin(2 * kPi * x[0]) * std::cos(2 * kPi * x[1]);
  };
  const auto betap = [](const Vec<2>& x) { return 1.0 + 0.5 * std::sin(2 * kPi * (x[0] + x[1])); };
  const auto qp = [&](const Vec<2>& x) {
    const double k = 2 * kPi;
    const double c = 0.5 * k * std::cos(k * (x[0] + x[1]));
    const Vec<2> gb(c, c);
    const Vec<2> gp(k * std::cos(k * x[0]) * std::cos(k * x[1]),
                    -k * std::sin(k * x[0]) * std::sin(k * x[1]));
    return betap(x) * (-2 * k * k * phip(x)) + gb.dot(gp);
  };
  er.clear();
  ec.clear();
  for (int n : {16, 32, 64}) {
    std::vector<double> sr, sc;
    er.push_back(solve_error<2>(n, {true, true}, phip, qp, betap, S::Refactor, &sr));
    ec.push_back(solve_error<2>(n, {true, true}, phip, qp, betap, S::PreconditionedCG, &sc));
    EXPECT_LT(max_abs_diff(sr, sc), 1e-8);
  }
  expect_order(er, 1.8);
  expect_order(ec, 1.8);
}

// ------------------------------------------------------------------------------------------------
// PoissonSolver: compatibility, constants, factor reuse

// Through the factor and the separable solver (sim/separable_poisson.hpp) alike.
class Compatibility : public ::testing::TestWithParam<PoissonSolver<2>::BoxSolver> {};

TEST_P(Compatibility, MeanOfRhsRemovedAndSolutionHasZeroMean) {
  AuxMesh<2> mesh(unit_box<2>(), 1.0 / 24, {false, true});
  PoissonSolver<2> solver(mesh);
  solver.set_box_solver(GetParam());
  solver.set_constant_coefficient(1.0);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> q(mesh.size());
  for (double& v : q) v = u(rng);
  remove_mean(q);
  std::vector<double> shifted = q;
  for (double& v : shifted) v += 3.7;  // mean 3.7: incompatible as given
  std::vector<double> a(mesh.size()), b(mesh.size());
  solver.solve(q, a);
  solver.solve(shifted, b);
  EXPECT_LT(max_abs_diff(a, b), 1e-12);
  double mean = 0.0;
  for (double v : b) mean += v;
  EXPECT_NEAR(mean / static_cast<double>(b.size()), 0.0, 1e-13);
  // The pinned cell's equation holds too: the full residual is at round-off level.
  EXPECT_LT(solver.last_residual(), 1e-12);
  // A constant right-hand side is entirely incompatible: phi = 0.
  std::vector<double> c(mesh.size(), 2.0);
  solver.solve(c, b);
  for (double v : b) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(solver.uses_separable(), GetParam() == PoissonSolver<2>::BoxSolver::Separable);
}

INSTANTIATE_TEST_SUITE_P(PoissonSolver, Compatibility,
                         ::testing::Values(PoissonSolver<2>::BoxSolver::Cholmod,
                                           PoissonSolver<2>::BoxSolver::Separable));

TEST(PoissonSolver, FactorsAreReused) {
  using S = PoissonSolver<2>::VariableStrategy;
  AuxMesh<2> mesh(unit_box<2>(), 1.0 / 32, {false, false});
  PoissonSolver<2> solver(mesh);
  solver.set_box_solver(PoissonSolver<2>::BoxSolver::Cholmod);  // the factors, not the separable
  EXPECT_EQ(solver.symbolic_analyses(), 0);
  EXPECT_EQ(solver.numeric_factorisations(), 0);
  std::vector<double> q = sample<2>(mesh, [](const Vec<2>& x) { return x[0] * x[0] - x[1]; });
  std::vector<double> phi(mesh.size()), phi2(mesh.size());

  solver.set_constant_coefficient(1.0);
  for (int k = 0; k < 5; ++k) solver.solve(q, phi);
  solver.set_constant_coefficient(1.0);
  solver.solve(q, phi);
  EXPECT_EQ(solver.symbolic_analyses(), 1);
  EXPECT_EQ(solver.numeric_factorisations(), 1);
  EXPECT_EQ(solver.last_iterations(), 0);

  // Another constant only scales the back-substitution.
  solver.set_constant_coefficient(4.0);
  solver.solve(q, phi2);
  for (std::size_t i = 0; i < phi.size(); ++i) EXPECT_NEAR(phi2[i], phi[i] / 4.0, 1e-13);
  EXPECT_EQ(solver.numeric_factorisations(), 1);

  // Variable coefficient, refactored: numeric factorisations grow, the symbolic one is reused.
  std::vector<double> beta(mesh.size());
  for (int step = 0; step < 3; ++step) {
    for (std::size_t i = 0; i < beta.size(); ++i) {
      beta[i] = 1.0 + 0.05 * std::sin(0.37 * static_cast<double>(i) + step);
    }
    solver.set_coefficient(beta, S::Refactor);
    solver.solve(q, phi);
    solver.solve(q, phi);
    EXPECT_EQ(solver.symbolic_analyses(), 1);
    EXPECT_EQ(solver.numeric_factorisations(), 2 + step);
    EXPECT_LT(solver.last_residual(), 1e-12);
  }
  // Preconditioned CG with the constant factor: no new factorisation, few iterations.
  solver.set_coefficient(beta, S::PreconditionedCG);
  solver.solve(q, phi2);
  EXPECT_EQ(solver.symbolic_analyses(), 1);
  EXPECT_EQ(solver.numeric_factorisations(), 4);
  EXPECT_GT(solver.last_iterations(), 0);
  EXPECT_LE(solver.last_iterations(), 15);
  EXPECT_LT(solver.last_residual(), 1e-9);
  EXPECT_LT(max_abs_diff(phi, phi2), 1e-9);
  // Back to the constant coefficient: the original factor is still there.
  solver.set_constant_coefficient(1.0);
  solver.solve(q, phi2);
  EXPECT_EQ(solver.numeric_factorisations(), 4);
}

// Edge cases: one cell, a periodic axis of two cells (two faces join the same pair), all periodic
// in 3-D, and every CHOLMOD factorisation / ordering (METIS in Debian's build included).
TEST(PoissonSolver, EdgeCasesAndOrderings) {
  {
    AuxMesh<1> one(unit_box<1>(), 2.0, {false});
    PoissonSolver<1> solver(one);
    std::vector<double> q{1.0}, phi{5.0};
    solver.solve(q, phi);
    EXPECT_EQ(phi[0], 0.0);
  }
  {
    // Two cells (one unknown after pinning), through METIS.
    AuxMesh<2> two(Box<2>{Vec<2>(0, 0), Vec<2>(2.0, 1.0)}, 1.0, {false, false});
    ASSERT_EQ(two.size(), 2u);
    PoissonSolver<2> solver(two);
    std::vector<double> q{1.0, -1.0}, phi(2);
    solver.solve(q, phi);
    EXPECT_NEAR(phi[0], -0.5, 1e-14);  // (phi1 - phi0) / 1^2 = q0 = 1, zero mean
    EXPECT_NEAR(phi[1], 0.5, 1e-14);
  }
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  {
    AuxMesh<2> mesh(Box<2>{Vec<2>(0, 0), Vec<2>(0.2, 1.0)}, 0.1, {true, false});
    ASSERT_EQ(mesh.cells(0), 2);
    PoissonSolver<2> solver(mesh);
    std::vector<double> q(mesh.size()), phi(mesh.size());
    for (double& v : q) v = u(rng);
    solver.solve(q, phi);
    EXPECT_LT(solver.last_residual(), 1e-12);
  }
  {
    AuxMesh<3> mesh(unit_box<3>(), 1.0 / 6, {true, true, true});
    PoissonSolver<3> solver(mesh);
    std::vector<double> q(mesh.size()), phi(mesh.size());
    for (double& v : q) v = u(rng);
    solver.solve(q, phi);
    EXPECT_LT(solver.last_residual(), 1e-12);
  }
  using F = PoissonSolver<2>::Factorisation;
  using O = PoissonSolver<2>::Ordering;
  AuxMesh<2> mesh(unit_box<2>(), 1.0 / 40, {true, false});
  std::vector<double> q(mesh.size()), ref(mesh.size()), phi(mesh.size());
  for (double& v : q) v = u(rng);
  PoissonSolver<2>(mesh, F::Simplicial, O::Amd).solve(q, ref);  // the separable solver
  for (F f : {F::Auto, F::Simplicial, F::Supernodal}) {
    for (O o : {O::Auto, O::Amd, O::Metis, O::NestedDissection}) {
      PoissonSolver<2> solver(mesh, f, o);
      solver.set_box_solver(PoissonSolver<2>::BoxSolver::Cholmod);
      solver.solve(q, phi);
      EXPECT_LT(solver.last_residual(), 1e-12);
      EXPECT_LT(max_abs_diff(phi, ref), 1e-10);
      if (f != F::Auto) {
        EXPECT_EQ(solver.factor_is_supernodal(), f == F::Supernodal);
      }
      EXPECT_GT(solver.factor_nonzeros(), 0.0);
    }
  }
}

}  // namespace
}  // namespace sph
